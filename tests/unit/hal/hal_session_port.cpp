/// SessionPort (hal/session_port.hpp): the unchanged v1 WireLink on an authenticated v2 link,
/// over a simulated null-modem pair, with the host side played by a wire::Session. Commands
/// and clock-sync requests reach the controller only sealed; raw v1, forged, tampered and
/// replayed frames never reach the sink and are counted; status and clock-sync answers leave
/// sealed and authenticate on the host; nothing is sent before a session; a flood of sealed
/// commands in one write loses none; the insecure policy passes v1 through by name only; the
/// refusals show in every status frame; CounterNonces (boards without entropy) against
/// reference values.

#include <lieact/hal/counter_nonces.hpp>
#include <lieact/hal/session_port.hpp>
#include <lieact/hal/sim/sim.hpp>
#include <lieact/hal/wire_link.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact_test/test.hpp>
#include <lieact_test/frames.hpp>

#include <cstring>
#include <type_traits>

using namespace lieact;
using namespace lieact::hal;
using Sess = wire::Session<wire::HmacSha256>;
using Port = SessionPort<wire::HmacSha256>;

namespace {

constexpr std::uint8_t kKey[32] = {9, 8, 7, 6, 5, 4, 3, 2, 1, 0, 11, 22, 33, 44, 55, 66,
                                   77, 88, 99, 110, 121, 132, 143, 154, 165, 176, 187, 198, 209, 220, 231, 242};
constexpr std::uint32_t kKeyId = 0x51u;

struct Sink {
  int features = 0, commands = 0;
  wire::Command<float> last_command{};
  bool push_feature(const wire::FeatureMessage<float>&) {
    ++features;
    return true;
  }
  bool push_command(const wire::Command<float>& c) {
    ++commands;
    last_command = c;
    return true;
  }
};

/// A deterministic nonce source for the test (a board uses its random source).
struct CountingNonces final : NonceSource {
  std::uint8_t next = 1;
  bool fill(std::uint8_t* out, std::size_t n) noexcept override {
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(next * 31 + i);
    ++next;
    return true;
  }
};

using Link = SimSerialLink<8192, 8192>;

/// The controller side: WireLink on a SessionPort on the raw end a().
struct Rig {
  Link link;
  SimClock clock{1000};
  Sink sink;
  CountingNonces nonces;
  Sess ctrl_session{wire::Role::Controller};
  Sess host{wire::Role::Host};
  Port port;
  WireLink<float, Sink> wl;
  explicit Rig(Port::Policy policy = Port::Policy::V2Only)
      : port(link.a(), ctrl_session, nonces, policy), wl(port, clock, sink) {
    LIEACT_CHECK(link.a().start(115200) == HalStatus::Ok && link.b().start(115200) == HalStatus::Ok);
    LIEACT_CHECK(ctrl_session.set_key(kKeyId, kKey, sizeof kKey) && host.set_key(kKeyId, kKey, sizeof kKey));
  }
  void cycle() {
    link.transfer();
    wl.poll();
    link.transfer();
  }
  /// Writes frame f COBS-encoded between delimiters on the host end.
  void send_raw(const std::uint8_t* f, std::size_t n) { test::write_frame_whole(link.b(), f, n); }
  std::size_t seal(const std::uint8_t* inner, std::size_t n, std::uint8_t* out) {
    const wire::Sealed s = host.seal(inner, n, out, wire::kMaxSessionFrameSize);
    LIEACT_CHECK(s.ok());
    return s.size;
  }
  /// Host side: reads every frame arriving at b() and lets the host session check it.
  /// Returns the number of Data frames accepted; the last inner frame is copied to `inner`.
  int drain(std::uint8_t* inner = nullptr, std::size_t* inner_n = nullptr) {
    wire::CobsStreamDecoder<300> d;
    std::uint8_t buf[64];
    int n = 0;
    for (;;) {
      std::size_t got = 0;
      if (link.b().read(buf, sizeof buf, got) != HalStatus::Ok) break;
      for (std::size_t i = 0; i < got; ++i) {
        if (d.feed(buf[i]) != decltype(d)::Event::Frame) continue;
        const wire::Received r = host.receive(d.frame(), d.frame_size());
        if (r.ok() && r.kind == wire::SessionKind::Data) {
          ++n;
          if (inner) std::memcpy(inner, r.inner, r.inner_size);
          if (inner_n) *inner_n = r.inner_size;
        }
      }
    }
    return n;
  }
  bool handshake(std::uint8_t salt) {
    std::uint8_t nh[wire::kNonceSize], f[wire::kMaxSessionFrameSize];
    for (std::size_t i = 0; i < sizeof nh; ++i) nh[i] = static_cast<std::uint8_t>(salt + i);
    const wire::Sealed h = host.hello(nh, f, sizeof f);
    if (!h.ok()) return false;
    send_raw(f, h.size);
    cycle();
    drain();
    return host.established();
  }
};

std::size_t command_frame(std::uint8_t* out, wire::CommandKind kind, std::uint32_t seq) {
  wire::Command<float> c;
  c.kind = kind;
  c.stamp = 500;
  const auto e = wire::encode_command(c, seq, out, wire::kMaxFrameSize);
  LIEACT_CHECK(e.ok());
  return e.size;
}

}  // namespace

LIEACT_TEST(session_port_commands_and_status_only_sealed) {
  Rig r;
  std::uint8_t inner[wire::kMaxFrameSize], f[wire::kMaxSessionFrameSize];
  // Before any session: a raw v1 stop is refused, and status is not sent.
  std::size_t n = command_frame(inner, wire::CommandKind::Stop, 1);
  r.send_raw(inner, n);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 0);
  LIEACT_CHECK(r.port.session_counters().v1_refused == 1);
  wire::Status<float> st;
  st.state = wire::WireState::Stopped;
  LIEACT_CHECK(!r.wl.publish(st));
  LIEACT_CHECK(r.port.session_counters().tx_no_session == 1);

  LIEACT_CHECK(r.handshake(0x10));
  LIEACT_CHECK(r.port.session_counters().accepts_sent == 1);
  // A sealed reset reaches the sink (and completes the switch on the controller).
  n = command_frame(inner, wire::CommandKind::Reset, 2);
  std::size_t fn = r.seal(inner, n, f);
  r.send_raw(f, fn);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1 && r.sink.last_command.kind == wire::CommandKind::Reset);
  LIEACT_CHECK(r.ctrl_session.established());
  // The same frame again (replay), and the raw v1 frame: refused, not delivered.
  r.send_raw(f, fn);
  r.send_raw(inner, n);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1);
  LIEACT_CHECK(r.ctrl_session.counters().refused[static_cast<std::size_t>(wire::SessionError::Replayed)] == 1);
  LIEACT_CHECK(r.port.session_counters().v1_refused == 2);
  // A tampered stop (the command kind byte flipped) is refused.
  n = command_frame(inner, wire::CommandKind::Stop, 3);
  fn = r.seal(inner, n, f);
  f[12 + 8] ^= 0x03u;
  r.send_raw(f, fn);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1);
  LIEACT_CHECK(r.ctrl_session.counters().refused[static_cast<std::size_t>(wire::SessionError::BadTag)] == 1);

  // Status leaves sealed and authenticates on the host.
  LIEACT_CHECK(r.wl.publish(st));
  r.link.transfer();
  std::size_t in_n = 0;
  LIEACT_CHECK(r.drain(inner, &in_n) == 1);
  const auto ds = wire::decode_status<float>(inner, in_n);
  LIEACT_CHECK(ds.ok() && ds.value.state == wire::WireState::Stopped);
  // A clock-sync request is answered, sealed.
  const auto q = wire::encode_clock_request(wire::ClockSyncRequest{123}, 9, inner, sizeof inner);
  LIEACT_CHECK(q.ok());
  fn = r.seal(inner, q.size, f);
  r.send_raw(f, fn);
  r.cycle();
  LIEACT_CHECK(r.drain(inner, &in_n) == 1);
  const auto dr = wire::decode_clock_response(inner, in_n);
  LIEACT_CHECK(dr.ok() && dr.value.t1 == 123);
  LIEACT_CHECK(r.host.counters().refused_total() == 0);
}

LIEACT_TEST(session_port_flood_loses_no_sealed_frame) {
  Rig r;
  LIEACT_CHECK(r.handshake(0x20));
  std::uint8_t inner[wire::kMaxFrameSize], f[wire::kMaxSessionFrameSize];
  // 60 sealed commands and a stop, written in one go, then polled cycle by cycle.
  for (int i = 0; i < 60; ++i) {
    const std::size_t n = command_frame(inner, wire::CommandKind::Reset, static_cast<std::uint32_t>(i));
    r.send_raw(f, r.seal(inner, n, f));
  }
  const std::size_t n = command_frame(inner, wire::CommandKind::Stop, 60);
  r.send_raw(f, r.seal(inner, n, f));
  for (int k = 0; k < 40 && r.sink.commands < 61; ++k) r.cycle();
  LIEACT_CHECK(r.sink.commands == 61);
  LIEACT_CHECK(r.sink.last_command.kind == wire::CommandKind::Stop);
  LIEACT_CHECK(r.port.session_counters().up_full == 0);
  LIEACT_CHECK(r.port.session_counters().delivered == 61);
}

LIEACT_TEST(session_port_a_new_handshake_replaces_the_session) {
  Rig r;
  LIEACT_CHECK(r.handshake(0x30));
  std::uint8_t inner[wire::kMaxFrameSize], f[wire::kMaxSessionFrameSize], old[wire::kMaxSessionFrameSize];
  std::size_t n = command_frame(inner, wire::CommandKind::Reset, 1);
  const std::size_t on = r.seal(inner, n, old);
  r.send_raw(old, on);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1);
  const std::size_t old2 = r.seal(inner, n, f);  // recorded, never delivered
  std::uint8_t kept[wire::kMaxSessionFrameSize];
  std::memcpy(kept, f, old2);
  LIEACT_CHECK(r.handshake(0x40));
  n = command_frame(inner, wire::CommandKind::Stop, 2);
  r.send_raw(f, r.seal(inner, n, f));
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 2 && r.sink.last_command.kind == wire::CommandKind::Stop);
  // The old session's unused frame is refused now.
  r.send_raw(kept, old2);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 2);
  LIEACT_CHECK(r.port.session_counters().accepts_sent == 2);
}

LIEACT_TEST(session_port_insecure_policy_passes_v1_by_name) {
  Rig r(Port::Policy::InsecureV1);
  LIEACT_CHECK(r.port.policy() == Port::Policy::InsecureV1);
  std::uint8_t inner[wire::kMaxFrameSize];
  const std::size_t n = command_frame(inner, wire::CommandKind::Stop, 1);
  r.send_raw(inner, n);
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1);
  wire::Status<float> st;
  LIEACT_CHECK(r.wl.publish(st));
}

LIEACT_TEST(session_port_stop_behind_noise_in_one_poll) {
  // 6 kB of line noise and a forged stop, then a sealed stop, all before one poll: with the
  // raw bound at least the backlog, the stop is opened in that poll (with the default bound
  // of 512 bytes it is not: the poll ends on the first read that delivers nothing).
  Link link;
  SimClock clock{1000};
  Sink sink;
  CountingNonces nonces;
  Sess ctrl{wire::Role::Controller};
  Sess host{wire::Role::Host};
  Port port(link.a(), ctrl, nonces, Port::Policy::V2Only, 8192);
  WireLink<float, Sink> wl(port, clock, sink);
  LIEACT_CHECK(link.a().start(115200) == HalStatus::Ok && link.b().start(115200) == HalStatus::Ok);
  LIEACT_CHECK(ctrl.set_key(kKeyId, kKey, sizeof kKey) && host.set_key(kKeyId, kKey, sizeof kKey));
  std::uint8_t nh[wire::kNonceSize] = {1, 2, 3}, f[wire::kMaxSessionFrameSize + 8];
  auto send = [&](const std::uint8_t* p, std::size_t n) { test::write_frame_whole(link.b(), p, n); };
  wire::Sealed s = host.hello(nh, f, sizeof f);
  send(f, s.size);
  link.transfer();
  wl.poll();
  link.transfer();
  wire::CobsStreamDecoder<300> d;
  std::uint8_t b[64];
  std::size_t got = 0;
  while (link.b().read(b, sizeof b, got) == HalStatus::Ok)
    for (std::size_t i = 0; i < got; ++i)
      if (d.feed(b[i]) == decltype(d)::Event::Frame) LIEACT_CHECK(host.receive(d.frame(), d.frame_size()).ok());
  LIEACT_CHECK(host.established());
  lieact::test::Rng rng = lieact::test::rng_for(0x5709);
  std::uint8_t noise[256];
  for (int k = 0; k < 24; ++k) {
    for (std::uint8_t& x : noise) x = static_cast<std::uint8_t>(rng.next_u64());
    std::size_t w = 0;
    LIEACT_CHECK(link.b().write(noise, sizeof noise, w) == HalStatus::Ok);
  }
  std::uint8_t inner[wire::kMaxFrameSize];
  const std::size_t n = command_frame(inner, wire::CommandKind::Stop, 1);
  s = host.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(s.ok() && s.size > 0 && s.size <= sizeof f);
  const std::size_t last = s.size > 0 && s.size <= sizeof f ? s.size - 1 : 0;
  f[last] ^= 1u;  // a forged copy first
  send(f, s.size);
  f[last] ^= 1u;
  send(f, s.size);
  link.transfer();
  wl.poll();
  LIEACT_CHECK(sink.commands == 1 && sink.last_command.kind == wire::CommandKind::Stop);
}

LIEACT_TEST(session_port_refusals_in_every_status_and_new_session_hook) {
  // Issue 13: forged, replayed and raw v1 frames refused by the session layer are counted in
  // the status frames' link_errors (with the link-error flag) while it happens, not only in
  // the end-of-run report; a new session calls the hook before its first frame goes up.
  Rig r;
  int hooked = 0;
  int commands_at_hook = -1;
  struct Ctx {
    int* hooked;
    int* at;
    Sink* sink;
  } ctx{&hooked, &commands_at_hook, &r.sink};
  r.port.on_new_session(
      [](void* p) {
        auto* c = static_cast<Ctx*>(p);
        ++*c->hooked;
        *c->at = c->sink->commands;
      },
      &ctx);
  LIEACT_CHECK(r.handshake(0x50));
  LIEACT_CHECK(hooked == 0);  // the switch happens with the first Data frame
  std::uint8_t inner[wire::kMaxFrameSize], f[wire::kMaxSessionFrameSize];
  std::size_t n = command_frame(inner, wire::CommandKind::Reset, 1);
  const std::size_t fn = r.seal(inner, n, f);
  r.send_raw(f, fn);
  r.cycle();
  LIEACT_CHECK(hooked == 1 && commands_at_hook == 0 && r.sink.commands == 1);
  auto status_errors = [&](std::uint32_t& faults) {
    wire::Status<float> st;
    LIEACT_CHECK(r.wl.publish(st));
    r.link.transfer();
    std::size_t in_n = 0;
    LIEACT_CHECK(r.drain(inner, &in_n) == 1);
    const auto ds = wire::decode_status<float>(inner, in_n);
    LIEACT_CHECK(ds.ok());
    faults = ds.value.faults;
    return ds.value.link_errors;
  };
  std::uint32_t faults = 0;
  const std::uint32_t e0 = status_errors(faults);
  LIEACT_CHECK(e0 == 0);
  // A replay, a forged copy (last tag byte flipped) and a raw v1 frame: three refusals.
  r.send_raw(f, fn);
  f[fn - 1] ^= 0x80u;
  r.send_raw(f, fn);
  r.send_raw(inner, command_frame(inner, wire::CommandKind::Stop, 2));
  r.cycle();
  LIEACT_CHECK(r.sink.commands == 1);
  const std::uint32_t e1 = status_errors(faults);
  LIEACT_CHECK(e1 == 3);
  LIEACT_CHECK((faults & wire::fault::kLinkError) != 0u);
  LIEACT_CHECK(r.port.counters().rx_refused == 3);
  // Nothing new: the counter stays, the flag clears.
  LIEACT_CHECK(status_errors(faults) == 3 && (faults & wire::fault::kLinkError) == 0u);
  LIEACT_CHECK(hooked == 1);
}

/// SessionNonces (the board's nonces from the session's keyed state, no keyed state of its
/// own): byte for byte CounterNonces of the session's key; nothing while the session has no
/// key; after a new key the nonces are those of the new key (the session's current state, never
/// a stale copy).
LIEACT_TEST(session_nonces_are_counter_nonces_of_the_session_key) {
  static_assert(!std::is_copy_constructible_v<SessionNonces<wire::HmacSha256>> &&
                !std::is_copy_assignable_v<SessionNonces<wire::HmacSha256>>);
  Sess s{wire::Role::Controller};
  SessionNonces<wire::HmacSha256> a;
  std::uint8_t out[16] = {}, ref[16] = {};
  LIEACT_CHECK(!a.fill(out, sizeof out));  // not started
  a.start(s, 7);
  LIEACT_CHECK(!a.fill(out, sizeof out));  // the session has no key
  LIEACT_CHECK(s.set_key(kKeyId, kKey, sizeof kKey));
  CounterNonces<wire::HmacSha256> b;
  LIEACT_CHECK(b.start(kKey, sizeof kKey, 7));
  bool same = true;
  for (int i = 0; i < 5; ++i) same = same && a.fill(out, sizeof out) && b.fill(ref, sizeof ref) && std::memcmp(out, ref, 16) == 0;
  LIEACT_CHECK(same);
  LIEACT_CHECK(a.drawn() == 5 && a.boot() == 7);
  LIEACT_CHECK(!a.fill(out, 33));  // longer than the MAC
  s.wipe();
  LIEACT_CHECK(!a.fill(out, sizeof out));
  std::uint8_t key2[32];
  for (std::size_t i = 0; i < sizeof key2; ++i) key2[i] = static_cast<std::uint8_t>(0xA0u + i);
  LIEACT_CHECK(s.set_key(kKeyId + 1, key2, sizeof key2));
  CounterNonces<wire::HmacSha256> c;
  LIEACT_CHECK(c.start(key2, sizeof key2, 7));
  for (int i = 0; i < 5; ++i) LIEACT_CHECK(c.fill(ref, sizeof ref));  // to draw number 5, as a
  LIEACT_CHECK(a.fill(out, sizeof out) && c.fill(ref, sizeof ref) && std::memcmp(out, ref, 16) == 0);
  LIEACT_CHECK(b.fill(ref, sizeof ref) && std::memcmp(out, ref, 16) != 0);  // not the old key's
}

LIEACT_TEST(counter_nonces_are_the_keyed_prf_of_boot_and_count) {
  // Reference values: HMAC-SHA256 of "lieactnc" || boot (u64 LE) || n (u64 LE) under kKey,
  // first 16 bytes, computed independently with Python's hmac module.
  constexpr std::uint8_t k7n0[16] = {0x5e, 0xcf, 0x12, 0x8b, 0x41, 0x88, 0x05, 0xa2,
                                     0xcb, 0x4d, 0xa7, 0x3b, 0x9e, 0x9b, 0x60, 0xd5};
  constexpr std::uint8_t k7n1[16] = {0x4b, 0x9a, 0x0c, 0x60, 0x5b, 0x90, 0xa0, 0xd8,
                                     0xf4, 0x0e, 0x8b, 0x11, 0x56, 0x7c, 0x53, 0xee};
  constexpr std::uint8_t k8n0[16] = {0x4f, 0x6f, 0xfa, 0x5d, 0xed, 0xfc, 0x0b, 0xca,
                                     0x0c, 0xa9, 0x66, 0x96, 0xae, 0xaf, 0xf0, 0xd7};
  CounterNonces<wire::HmacSha256> a;
  std::uint8_t out[16];
  LIEACT_CHECK(!a.fill(out, sizeof out));  // not keyed
  LIEACT_CHECK(a.start(kKey, sizeof kKey, 7));
  LIEACT_CHECK(a.fill(out, sizeof out) && std::memcmp(out, k7n0, 16) == 0);
  LIEACT_CHECK(a.fill(out, sizeof out) && std::memcmp(out, k7n1, 16) == 0);
  LIEACT_CHECK(a.drawn() == 2);
  // The next boot starts a new sequence; a restart with the same counter repeats it (why the
  // counter must persist and only grow).
  CounterNonces<wire::HmacSha256> b;
  LIEACT_CHECK(b.start(kKey, sizeof kKey, 8) && b.fill(out, sizeof out) && std::memcmp(out, k8n0, 16) == 0);
  LIEACT_CHECK(b.start(kKey, sizeof kKey, 7) && b.fill(out, sizeof out) && std::memcmp(out, k7n0, 16) == 0);
  LIEACT_CHECK(!b.fill(out, 33));  // longer than the MAC
  // A controller behind SessionPort answers two Hellos with the two nonces of its boot.
  Link link;
  SimClock clock{1000};
  Sink sink;
  Sess ctrl{wire::Role::Controller};
  CounterNonces<wire::HmacSha256> nonces;
  LIEACT_CHECK(nonces.start(kKey, sizeof kKey, 7));
  Port port(link.a(), ctrl, nonces);
  WireLink<float, Sink> wl(port, clock, sink);
  LIEACT_CHECK(link.a().start(115200) == HalStatus::Ok && link.b().start(115200) == HalStatus::Ok);
  LIEACT_CHECK(ctrl.set_key(kKeyId, kKey, sizeof kKey));
  for (int h = 0; h < 2; ++h) {
    Sess host{wire::Role::Host};
    LIEACT_CHECK(host.set_key(kKeyId, kKey, sizeof kKey));
    std::uint8_t nh[wire::kNonceSize] = {static_cast<std::uint8_t>(h + 1)}, f[wire::kMaxSessionFrameSize];
    const wire::Sealed s = host.hello(nh, f, sizeof f);
    test::write_frame_whole(link.b(), f, s.size);
    link.transfer();
    wl.poll();
    link.transfer();
    wire::CobsStreamDecoder<300> d;
    std::uint8_t buf[64];
    std::size_t got = 0;
    bool accept_seen = false;
    while (link.b().read(buf, sizeof buf, got) == HalStatus::Ok)
      for (std::size_t i = 0; i < got; ++i)
        if (d.feed(buf[i]) == decltype(d)::Event::Frame) {
          // Accept body: Nh (16) then Nc (16), after the 12-byte header.
          LIEACT_CHECK(d.frame_size() == wire::kAcceptFrameSize);
          LIEACT_CHECK(std::memcmp(d.frame() + 12 + 16, h == 0 ? k7n0 : k7n1, 16) == 0);
          accept_seen = host.receive(d.frame(), d.frame_size()).ok();
        }
    LIEACT_CHECK(accept_seen && host.established());
  }
}
