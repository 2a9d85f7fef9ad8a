// Board cost of the wire v2 session (firmware/include/lieact/wire/session.hpp): instructions
// per frame on the controller side, measured call by call with SysTick under QEMU -icount
// (ticks proportional to executed instructions; the ratio is calibrated against a loop of
// known length, the cost of reading the counter is subtracted). Reports p50, p99 and max
// over the calls. Run through
// `LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh mps2-an386 bench_session_target.elf [calls=N]`.
#include <lieact/board/board.hpp>
#include <lieact/hal/counter_nonces.hpp>
#include <lieact/util/format.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact/wire/session.hpp>

#include <algorithm>

#include "board_ticks.hpp"

namespace {

namespace board_ticks = lieact::bench::board_ticks;
using board_ticks::put_fixed;
using board_ticks::ticks;
using namespace lieact::wire;
using Sess = Session<HmacSha256>;

constexpr int kMaxCalls = 256;
constexpr std::uint8_t kKey[32] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
                                   17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32};

std::uint8_t g_frames[kMaxCalls][kMaxSessionFrameSize];
std::size_t g_sizes[kMaxCalls];
double g_samples[kMaxCalls];
double g_overhead = 0.0;
double g_ticks_per_instruction = 1.0;
volatile std::uint32_t g_sink = 0;

void put(const char* s) { lieact::board::write(s); }

void report(const char* name, int calls) {
  std::sort(g_samples, g_samples + calls);
  const auto at = [calls](double q) { return g_samples[static_cast<int>(q * (calls - 1) + 0.5)]; };
  put("| ");
  put(name);
  put(" | ");
  put_fixed(at(0.5));
  put(" | ");
  put_fixed(at(0.99));
  put(" | ");
  put_fixed(g_samples[calls - 1]);
  put(" |\n");
}

/// Instructions of one call of f, the counter reading subtracted.
template <typename F>
double measure(F&& f) {
  const std::uint64_t t0 = ticks();
  f();
  const std::uint64_t t1 = ticks();
  return static_cast<double>(t1 - t0) / g_ticks_per_instruction - g_overhead;
}

/// A connected pair: the host side produces the frames the controller side is timed on.
struct Pair {
  Sess host{Role::Host};
  Sess ctrl{Role::Controller};
  bool connect() {
    std::uint8_t nh[kNonceSize], nc[kNonceSize], buf[kMaxSessionFrameSize], inner[kMaxFrameSize];
    for (std::size_t i = 0; i < kNonceSize; ++i) {
      nh[i] = static_cast<std::uint8_t>(i);
      nc[i] = static_cast<std::uint8_t>(0x80 + i);
    }
    if (!host.set_key(1, kKey, sizeof kKey) || !ctrl.set_key(1, kKey, sizeof kKey)) return false;
    const Sealed h = host.hello(nh, buf, sizeof buf);
    if (!h.ok() || !ctrl.receive(buf, h.size).ok()) return false;
    const Sealed a = ctrl.accept(nc, buf, sizeof buf);
    if (!a.ok() || !host.receive(buf, a.size).ok()) return false;
    const Encoded q = encode_clock_request(ClockSyncRequest{}, 0, inner, sizeof inner);
    const Sealed s = host.seal(inner, q.size, buf, sizeof buf);
    return q.ok() && s.ok() && ctrl.receive(buf, s.size).ok();
  }
};

/// Seals `calls` copies of the v1 frame inner (host to controller) into g_frames.
bool prepare(Pair& p, const std::uint8_t* inner, std::size_t n, int calls) {
  for (int i = 0; i < calls; ++i) {
    const Sealed s = p.host.seal(inner, n, g_frames[i], sizeof g_frames[i]);
    if (!s.ok()) return false;
    g_sizes[i] = s.size;
  }
  return true;
}

void time_receive(Pair& p, const char* name, const std::uint8_t* inner, std::size_t n, int calls, bool tamper) {
  if (!prepare(p, inner, n, calls)) {
    put("prepare failed\n");
    return;
  }
  for (int i = 0; i < calls; ++i) {
    if (tamper) g_frames[i][g_sizes[i] - 1] ^= 0x01u;
    g_samples[i] = measure([&] {
      const Received r = p.ctrl.receive(g_frames[i], g_sizes[i]);
      g_sink = g_sink + static_cast<std::uint32_t>(r.inner_size) + static_cast<std::uint32_t>(r.error);
    });
  }
  report(name, calls);
}

}  // namespace

int main() {
  int calls = board_ticks::cmdline_count("calls=", 128);
  if (calls > kMaxCalls) calls = kMaxCalls;
  if (calls < 2) calls = 2;
  const std::uint64_t calibration = board_ticks::calibrate();
  g_ticks_per_instruction = static_cast<double>(calibration) / (2.0 * board_ticks::kCalibrationLoop);
  for (int i = 0; i < calls; ++i) g_samples[i] = measure([] { g_sink = g_sink + 1u; });
  std::sort(g_samples, g_samples + calls);
  g_overhead = g_samples[0];

  put("lieact wire v2 session cost on ");
  put(lieact_board_name());
  put(" (instructions per call, QEMU -icount, HMAC-SHA256 over mbedTLS SHA-256)\n");
  {
    char buf[24];
    put("calls: ");
    lieact::fmt::put_u64(buf, sizeof buf, static_cast<std::uint64_t>(calls));
    put(buf);
    put("\n\n");
  }
  put("| controller operation | p50 | p99 | max |\n|---|---:|---:|---:|\n");

  Pair p;
  if (!p.connect()) {
    put("handshake failed\n");
    return 1;
  }
  std::uint8_t inner[kMaxFrameSize];
  Command<float> stop;
  stop.kind = CommandKind::Stop;
  stop.stamp = 1000;
  const Encoded es = encode_command(stop, 1, inner, sizeof inner);
  time_receive(p, "receive stop command (24 B v1, 52 B v2)", inner, es.size, calls, false);
  Command<float> target;
  target.kind = CommandKind::AbsoluteTarget;
  target.stamp = 1000;
  const Encoded et = encode_command(target, 2, inner, sizeof inner);
  time_receive(p, "receive absolute target (52 B v1, 80 B v2)", inner, et.size, calls, false);
  FeatureMessage<float> fm;
  const Encoded ef = encode_feature(fm, 3, inner, sizeof inner);
  time_receive(p, "receive feature (84 B v1, 112 B v2)", inner, ef.size, calls, false);
  time_receive(p, "refuse tampered feature (bad tag)", inner, ef.size, calls, true);

  Status<float> st;
  const Encoded e = encode_status(st, 4, inner, sizeof inner);
  std::uint8_t out[kMaxSessionFrameSize];
  for (int i = 0; i < calls; ++i) {
    g_samples[i] = measure([&] {
      const Sealed s = p.ctrl.seal(inner, e.size, out, sizeof out);
      g_sink = g_sink + static_cast<std::uint32_t>(s.size);
    });
  }
  report("seal status (144 B v1, 172 B v2)", calls);

  // Handshake on the controller: a Hello, then the Accept (one fresh session state).
  std::uint8_t nh[kNonceSize] = {}, nc[kNonceSize] = {}, hello[kMaxSessionFrameSize];
  for (int i = 0; i < calls; ++i) {
    nh[0] = static_cast<std::uint8_t>(i);
    const Sealed h = p.host.hello(nh, hello, sizeof hello);
    g_samples[i] = measure([&] {
      const Received r = p.ctrl.receive(hello, h.size);
      g_sink = g_sink + static_cast<std::uint32_t>(r.reply_needed);
    });
  }
  report("receive Hello", calls);
  for (int i = 0; i < calls; ++i) {
    nh[0] = static_cast<std::uint8_t>(i);
    const Sealed h = p.host.hello(nh, hello, sizeof hello);
    static_cast<void>(p.ctrl.receive(hello, h.size));
    nc[0] = static_cast<std::uint8_t>(i);
    g_samples[i] = measure([&] {
      const Sealed a = p.ctrl.accept(nc, out, sizeof out);
      g_sink = g_sink + static_cast<std::uint32_t>(a.size);
    });
  }
  report("send Accept (new pending session)", calls);
  // The M4F image's controller nonce (hal::CounterNonces: a keyed PRF of the boot counter).
  lieact::hal::CounterNonces<HmacSha256> nonces;
  static_cast<void>(nonces.start(kKey, sizeof kKey, 1));
  for (int i = 0; i < calls; ++i) {
    g_samples[i] = measure([&] {
      const bool ok = nonces.fill(nc, sizeof nc);
      g_sink = g_sink + static_cast<std::uint32_t>(ok);
    });
  }
  report("draw a nonce (CounterNonces, no entropy source)", calls);
  put("\n");
  return 0;
}
