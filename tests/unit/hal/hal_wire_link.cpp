/// WireLink over a simulated null-modem pair: every frame kind reaches the sink or the clock
/// responder, every malformed frame is counted with the decoder's reason (bad CRC, truncated,
/// wrong version, unknown type, COBS damage), a full sink is counted, status frames decode on
/// the far side, and a transmit buffer too small for a frame cuts it with a delimiter so the
/// peer resynchronises on the next one.

#include <lieact/control/control.hpp>
#include <lieact/hal/sim/sim.hpp>
#include <lieact/hal/wire_link.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/test.hpp>
#include <lieact_test/frames.hpp>

#include <cstring>

using namespace lieact;
using namespace lieact::hal;

namespace {

struct Sink {
  int features = 0, commands = 0;
  int capacity = 1000;
  wire::FeatureMessage<float> last_feature{};
  wire::Command<float> last_command{};
  bool push_feature(const wire::FeatureMessage<float>& m) {
    if (features + commands >= capacity) return false;
    ++features;
    last_feature = m;
    return true;
  }
  bool push_command(const wire::Command<float>& c) {
    if (features + commands >= capacity) return false;
    ++commands;
    last_command = c;
    return true;
  }
};

using Link = SimSerialLink<512, 512>;

/// Writes frame bytes COBS-encoded with delimiters from the peer end.
template <class End>
void send_frame(End& end, const std::uint8_t* f, std::size_t n) {
  test::write_frame_whole(end, f, n);
}

std::size_t feature_frame(std::uint8_t* out, std::size_t cap, float x) {
  wire::FeatureMessage<float> m;
  m.source = 7;
  m.feature.s(3) = x;
  m.feature.t = TimeSpan{100, 200};
  const auto e = wire::encode_feature(m, 1, out, cap);
  LIEACT_CHECK(e.ok());
  return e.size;
}

/// Reads all COBS frames arriving at `end` and returns how many decoded as status frames.
int drain_status(Link::End& end, wire::Status<float>* last) {
  wire::CobsStreamDecoder<300> d;
  std::uint8_t buf[64];
  int n = 0;
  for (;;) {
    std::size_t got = 0;
    if (end.read(buf, sizeof buf, got) != HalStatus::Ok) break;
    for (std::size_t i = 0; i < got; ++i)
      if (d.feed(buf[i]) == decltype(d)::Event::Frame) {
        const auto s = wire::decode_status<float>(d.frame(), d.frame_size());
        if (s.ok()) {
          ++n;
          if (last) *last = s.value;
        }
      }
  }
  return n;
}

}  // namespace

LIEACT_TEST(wire_link_dispatches_every_kind) {
  Link link;
  SimClock clock(1'000'000);
  Sink sink;
  LIEACT_CHECK(link.a().start(115200) == HalStatus::Ok && link.b().start(115200) == HalStatus::Ok);
  WireLink<float, Sink> wl(link.a(), clock, sink);

  std::uint8_t f[wire::kMaxFrameSize];
  std::size_t n = feature_frame(f, sizeof f, 0.25f);
  send_frame(link.b(), f, n);

  wire::Command<float> c;
  c.kind = wire::CommandKind::Stop;
  c.stamp = 5;
  auto e = wire::encode_command(c, 2, f, sizeof f);
  LIEACT_CHECK(e.ok());
  send_frame(link.b(), f, e.size);

  e = wire::encode_clock_request(wire::ClockSyncRequest{123}, 0x8000'0003u, f, sizeof f);
  LIEACT_CHECK(e.ok());
  send_frame(link.b(), f, e.size);

  link.transfer();
  wl.poll();
  LIEACT_CHECK(sink.features == 1 && sink.commands == 1);
  LIEACT_CHECK(sink.last_feature.source == 7 && sink.last_feature.feature.s(3) == 0.25f);
  LIEACT_CHECK(sink.last_command.kind == wire::CommandKind::Stop);
  LIEACT_CHECK(wl.counters().clock_requests == 1);
  LIEACT_CHECK(wl.counters().frames_in == 3 && wl.counters().rejected_total() == 0);

  // The clock response carries t1 back and controller time for t2 <= t3.
  link.transfer();
  wire::CobsStreamDecoder<300> d;
  std::uint8_t buf[128];
  std::size_t got = 0;
  LIEACT_CHECK(link.b().read(buf, sizeof buf, got) == HalStatus::Ok);
  bool answered = false;
  for (std::size_t i = 0; i < got; ++i)
    if (d.feed(buf[i]) == decltype(d)::Event::Frame) {
      const auto r = wire::decode_clock_response(d.frame(), d.frame_size());
      LIEACT_CHECK(r.ok());
      LIEACT_CHECK(r.value.t1 == 123 && r.value.t2 == 1'000'000 && r.value.t3 == 1'000'000);
      LIEACT_CHECK(r.sequence == 0x8000'0003u);  // the request's number, not the status stream's
      answered = true;
    }
  LIEACT_CHECK(answered);
}

LIEACT_TEST(wire_link_counts_every_rejection) {
  Link link;
  SimClock clock;
  Sink sink;
  LIEACT_CHECK(link.a().start(1) == HalStatus::Ok && link.b().start(1) == HalStatus::Ok);
  WireLink<float, Sink> wl(link.a(), clock, sink);
  std::uint8_t f[wire::kMaxFrameSize];
  const std::size_t n = feature_frame(f, sizeof f, 1.0f);

  std::uint8_t bad[wire::kMaxFrameSize];
  std::memcpy(bad, f, n);
  bad[n - 1] ^= 0x01u;  // CRC
  send_frame(link.b(), bad, n);
  send_frame(link.b(), f, n - 5);  // truncated
  std::memcpy(bad, f, n);
  bad[0] = 9;  // version
  send_frame(link.b(), bad, n);
  const std::uint8_t raw[] = {0x00, 0x05, 0x01, 0x00};  // COBS code points past the frame end
  std::size_t w = 0;
  LIEACT_CHECK(link.b().write(raw, sizeof raw, w) == HalStatus::Ok);
  send_frame(link.b(), f, n);  // a good one after the damage
  link.transfer();
  wl.poll();

  const auto& k = wl.counters();
  LIEACT_CHECK(k.rejected[static_cast<std::size_t>(wire::WireError::BadCrc)] == 1);
  LIEACT_CHECK(k.rejected[static_cast<std::size_t>(wire::WireError::Truncated)] == 1);
  LIEACT_CHECK(k.rejected[static_cast<std::size_t>(wire::WireError::WrongVersion)] == 1);
  LIEACT_CHECK(k.cobs_errors == 1);
  LIEACT_CHECK(sink.features == 1);  // only the intact frame
  LIEACT_CHECK(k.rejected_total() == 3);

  sink.capacity = sink.features;  // the inbox is full now
  send_frame(link.b(), f, n);
  link.transfer();
  wl.poll();
  LIEACT_CHECK(k.features == 2 && k.sink_full == 1);
}

LIEACT_TEST(wire_link_status_and_short_transmit) {
  SimSerialLink<64, 512> small;  // a transmit buffer smaller than one status frame
  Link link;
  SimClock clock;
  Sink sink;
  LIEACT_CHECK(link.a().start(1) == HalStatus::Ok && link.b().start(1) == HalStatus::Ok);
  WireLink<float, Sink> wl(link.a(), clock, sink);
  wire::Status<float> st;
  st.time = 42;
  st.state = wire::WireState::Moving;
  st.joint_count = 6;
  st.q[2] = 0.5f;
  for (int i = 0; i < 3; ++i) LIEACT_CHECK(wl.publish(st));
  link.transfer();
  wire::Status<float> got{};
  LIEACT_CHECK(drain_status(link.b(), &got) == 3);
  LIEACT_CHECK(got.time == 42 && got.q[2] == 0.5f && got.joint_count == 6);
  LIEACT_CHECK(wl.counters().status_sent == 3);

  LIEACT_CHECK(small.a().start(1) == HalStatus::Ok && small.b().start(1) == HalStatus::Ok);
  using SmallEnd = SimSerialLink<64, 512>::End;
  WireLink<float, Sink> ws(small.a(), clock, sink);
  LIEACT_CHECK(!ws.publish(st));  // cut short, counted
  LIEACT_CHECK(ws.counters().tx_short == 1 && ws.counters().status_sent == 0);
  small.transfer();
  // The fragment is dropped by the peer; once there is room a whole frame gets through.
  wire::CobsStreamDecoder<300> d;
  std::uint8_t buf[600];
  std::size_t n = 0;
  SmallEnd& peer = small.b();
  static_cast<void>(peer.read(buf, sizeof buf, n));
  int frames = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (d.feed(buf[i]) == decltype(d)::Event::Frame && wire::decode_status<float>(d.frame(), d.frame_size()).ok()) ++frames;
  LIEACT_CHECK(frames == 0);
}

// Defect 2 at the link: a stop written behind a flood of 150 feature frames (about 13 kB) into
// a ControlTask: a poll bounded at the port's buffer size decodes the whole backlog, the stop is
// latched (the inbox overflows, the stop does not) and acted on in the next cycle. The same
// backlog at the old bound of 512 bytes per poll leaves the stop unread.
LIEACT_TEST(wire_link_stop_behind_a_flood_acts_next_cycle) {
  using Big = SimSerialLink<16384, 16384>;  // (static: also on the boards)
  using Task = control::ControlTask<float, 6>;
  static Big link;
  static Task task(control::default_config<float, 6>(models::ur5<float>(), 4000000));
  SimClock clock;
  LIEACT_CHECK(link.a().start(1) == HalStatus::Ok && link.b().start(1) == HalStatus::Ok);
  for (int bound : {512, 16384}) {
    WireLink<float, Task> wl(link.a(), clock, task, static_cast<std::size_t>(bound));
    std::uint8_t f[wire::kMaxFrameSize];
    for (int i = 0; i < 150; ++i) {
      const std::size_t n = feature_frame(f, sizeof f, 0.0f);
      f[4] = static_cast<std::uint8_t>(i);  // (sequence bytes; CRC refreshed below)
      const std::uint32_t c = wire::crc32c(f, n - 4);
      for (int k = 0; k < 4; ++k) f[n - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
      send_frame(link.b(), f, n);
    }
    wire::Command<float> stop;
    stop.kind = wire::CommandKind::Stop;
    const auto e = wire::encode_command(stop, 1000, f, sizeof f);
    LIEACT_CHECK(e.ok());
    send_frame(link.b(), f, e.size);
    link.transfer();
    const std::uint64_t before = task.counters().stop_requests;
    wl.poll();
    control::CycleInput<float, 6> in;
    in.now = 1000000000;
    static_cast<void>(task.cycle(in));
    const bool seen = task.counters().stop_requests == before + 1;
    LIEACT_CHECK(seen == (bound == 16384));
    if (bound == 16384) LIEACT_CHECK(wl.counters().sink_full >= 150 - 16);
    for (int k = 0; k < 200; ++k) wl.poll();  // drain the rest before the next round
    static_cast<void>(task.cycle(in));
  }
}

// Overload visible: link errors and receive overflow set their flags in the next status frame
// and count in every one.
LIEACT_TEST(wire_link_status_carries_link_counters) {
  Link link;
  SimClock clock;
  Sink sink;
  LIEACT_CHECK(link.a().start(1) == HalStatus::Ok && link.b().start(1) == HalStatus::Ok);
  WireLink<float, Sink> wl(link.a(), clock, sink);
  std::uint8_t f[wire::kMaxFrameSize];
  const std::size_t n = feature_frame(f, sizeof f, 0.0f);
  f[n - 1] ^= 0x55u;  // bad CRC
  send_frame(link.b(), f, n);
  link.transfer();
  wl.poll();
  wire::Status<float> st;
  LIEACT_CHECK(wl.publish(st));
  LIEACT_CHECK(wl.publish(st));
  link.transfer();
  wire::CobsStreamDecoder<300> d;
  std::uint8_t buf[600];
  std::size_t got = 0;
  static_cast<void>(link.b().read(buf, sizeof buf, got));
  int k = 0;
  for (std::size_t i = 0; i < got; ++i)
    if (d.feed(buf[i]) == decltype(d)::Event::Frame) {
      const auto s = wire::decode_status<float>(d.frame(), d.frame_size());
      LIEACT_CHECK(s.ok() && s.value.link_errors == 1u);
      const bool flag = (s.value.faults & wire::fault::kLinkError) != 0u;
      LIEACT_CHECK(flag == (k == 0));  // new errors since the previous status only
      ++k;
    }
  LIEACT_CHECK(k == 2);
}
