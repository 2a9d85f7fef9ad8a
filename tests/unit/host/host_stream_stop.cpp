// A stop lost on the link is sent again until the controller shows it (StreamSession, the
// pending stop: host/include/lieact/host/stream/session.hpp). A fake controller on the far
// end of a socketpair Link, driven in the test's own thread one control cycle at a time:
// it reads what the session sent, loses the stops it is told to lose, keeps the control
// task's states (a stop from Idle or Moving gives Stopping, then Stopped; Init refuses it;
// Fault stays Fault; a Reset leaves them), and answers each cycle with one status frame in a
// controller clock the test advances. Every check is on the frames decoded from the wire
// (sequence numbers, kinds, stamps), beside the session's counts. No wall clock: the session's
// controller_clock is the test's clock, so the retry interval counts in it. The last test
// puts the firmware's ControlTask itself behind the link (the states are its own, not the
// fake's).
#include "../control/control_support.hpp"

#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact_test/test.hpp>

#include <Eigen/Geometry>
#include <sys/socket.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace ls = lieact::host::stream;
namespace wire = lieact::wire;
using lieact::TimeNs;

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kPeriod = 7 * kMs;  // one control cycle (the controllers run at 7.1 ms)
constexpr TimeNs kHostOffset = 3'000'000'000;  // fake controller's clock for the clock exchange

/// One frame the fake read, as the wire decoder gives it.
struct Rx {
  wire::FrameType type = wire::FrameType::Feature;
  wire::CommandKind kind = wire::CommandKind::Heartbeat;  ///< commands
  std::uint32_t seq = 0;
  TimeNs stamp = 0;  ///< commands
  bool lost = false;  ///< a stop the fake was told to lose
};

/// The far end of the link: reads frames with the wire decoder, logs them, loses the stops it
/// is told to lose, answers clock requests (its clock = host clock + kHostOffset) and sends
/// status frames; what it read goes to the callbacks.
class FakeLinkEnd {
 public:
  explicit FakeLinkEnd(int fd, bool datagram = false) : link_(fd, datagram, "fake controller") {}

  int lose_stops = 0;  ///< the next this many stops are lost on the way
  std::vector<Rx> rx;

  using CommandFn = std::function<void(const wire::Command<double>&, std::uint32_t)>;
  using FeatureFn = std::function<void(const wire::FeatureMessage<double>&, std::uint32_t)>;
  /// Reads everything the session has sent; lost stops reach no callback.
  void read(const CommandFn& on_command, const FeatureFn& on_feature) {
    for (std::uint64_t before = ~0ull; before != link_.bytes_received();) {
      before = link_.bytes_received();
      LIEACT_CHECK(link_.poll(0, [&](const std::uint8_t* f, std::size_t n) { on_frame(f, n, on_command, on_feature); },
                              [](wire::CobsError) { LIEACT_CHECK(false); }));
    }
  }
  void send_status(const wire::Status<double>& st) {
    std::uint8_t out[wire::kMaxFrameSize];
    const auto e = wire::encode_status(st, tx_seq_++, out, sizeof out);
    LIEACT_CHECK(e.ok());
    link_.send_frame(out, e.size);
  }
  std::vector<Rx> stops() const { return of_kind(wire::CommandKind::Stop); }
  std::vector<Rx> of_kind(wire::CommandKind k) const {
    std::vector<Rx> v;
    for (const Rx& r : rx)
      if (r.type == wire::FrameType::Command && r.kind == k) v.push_back(r);
    return v;
  }

 private:
  void on_frame(const std::uint8_t* f, std::size_t n, const CommandFn& on_command, const FeatureFn& on_feature) {
    const wire::FrameView v = wire::check_frame(f, n);
    LIEACT_CHECK(v.ok());
    if (!v.ok()) return;
    Rx r;
    r.type = v.header.type;
    if (v.header.type == wire::FrameType::ClockSyncRequest) {
      const auto q = wire::decode_clock_request(f, n);
      LIEACT_CHECK(q.ok());
      const TimeNs t = ls::host_now() + kHostOffset;
      std::uint8_t out[wire::kMaxFrameSize];
      const auto e = wire::encode_clock_response(wire::answer(q.value, t, t), q.sequence, out, sizeof out);
      LIEACT_CHECK(e.ok());
      link_.send_frame(out, e.size);
      r.seq = q.sequence;
      rx.push_back(r);
      return;
    }
    if (v.header.type == wire::FrameType::Command) {
      const auto c = wire::decode_command<double>(f, n);
      LIEACT_CHECK(c.ok());
      r.kind = c.value.kind;
      r.seq = c.sequence;
      r.stamp = c.value.stamp;
      if (r.kind == wire::CommandKind::Stop && lose_stops > 0) {
        r.lost = true;
        --lose_stops;
      }
      rx.push_back(r);
      if (!r.lost) on_command(c.value, c.sequence);
      return;
    }
    if (v.header.type == wire::FrameType::Feature) {
      const auto d = wire::decode_feature<double>(f, n);
      LIEACT_CHECK(d.ok());
      r.seq = d.sequence;
      rx.push_back(r);
      on_feature(d.value, d.sequence);
      return;
    }
    LIEACT_CHECK(false);
  }

  ls::Link link_;
  std::uint32_t tx_seq_ = 1;
};

/// A controller stand-in on the far end, with the control task's states: a stop from Idle or
/// Moving gives Stopping, then Stopped; Init refuses it; Fault stays Fault; a Reset leaves
/// them; features and other commands are numbered in last_sequence (stops and resets are not).
class FakeController : public FakeLinkEnd {
 public:
  using FakeLinkEnd::FakeLinkEnd;

  wire::WireState state = wire::WireState::Moving;
  int stopping_cycles = 3;  ///< Stopping for this many cycles, then Stopped
  std::uint32_t last_seq = 0;

  /// Puts the fake in a state (Stopping: for stopping_cycles more cycles).
  void set_state(wire::WireState s) {
    state = s;
    stopping_left_ = stopping_cycles;
  }
  void read() {
    FakeLinkEnd::read([this](const wire::Command<double>& c, std::uint32_t seq) { on_command(c, seq); },
                      [this](const wire::FeatureMessage<double>&, std::uint32_t seq) {
                        last_seq = seq;  // in order, then refused in a stopped state
                        if (state == wire::WireState::Idle) state = wire::WireState::Moving;
                      });
  }
  /// One cycle's status, sampled at `time` (controller clock).
  void status(TimeNs time, std::optional<std::uint32_t> last_sequence = std::nullopt) {
    if (state == wire::WireState::Stopping && --stopping_left_ <= 0) state = wire::WireState::Stopped;
    wire::Status<double> st;
    st.time = time;
    st.state = state;
    st.joint_count = 6;
    st.last_sequence = last_sequence.value_or(last_seq);
    send_status(st);
  }

 private:
  bool stopped() const {
    return state == wire::WireState::Stopping || state == wire::WireState::Stopped || state == wire::WireState::Fault;
  }
  void on_command(const wire::Command<double>& c, std::uint32_t seq) {
    if (c.kind == wire::CommandKind::Stop) {
      // The task: latched, ahead of the inbox; refused before the first feedback (Init); no
      // change in a stopped state or a fault.
      if (state == wire::WireState::Idle || state == wire::WireState::Moving) {
        state = wire::WireState::Stopping;
        stopping_left_ = stopping_cycles;
      }
    } else if (c.kind == wire::CommandKind::Reset) {
      if (stopped()) state = wire::WireState::Idle;
    } else {
      last_seq = seq;
    }
  }

  int stopping_left_ = 0;
};

/// Session and fake on the two ends of a socketpair (byte stream with COBS, or one frame per
/// datagram), the session's controller clock being the test's.
struct Rig {
  explicit Rig(bool datagram, ls::SessionOptions o = {}) : Rig(pair(datagram), datagram, std::move(o)) {}

  TimeNs clock = 40'000'000'000;  // controller time
  FakeController ctrl;
  ls::Link link;
  ls::StreamSession session;

  /// One control cycle later: the fake reads, answers with a status; the session reads it.
  void cycle(TimeNs dt = kPeriod) {
    clock += dt;
    ctrl.read();
    ctrl.status(clock);
    LIEACT_CHECK(session.pump(0));
  }
  void send(ls::StepKind k) {
    ls::Step st;
    st.kind = k;
    st.p[0] = 0.4;
    st.p[2] = 0.45;
    session.send_step(st);
  }

 private:
  struct Fds {
    int host, ctrl;
  };
  static Fds pair(bool datagram) {
    int sv[2] = {-1, -1};
    LIEACT_CHECK(socketpair(AF_UNIX, (datagram ? SOCK_DGRAM : SOCK_STREAM) | SOCK_CLOEXEC, 0, sv) == 0);
    return {sv[0], sv[1]};
  }
  static ls::SessionOptions with_clock(ls::SessionOptions o, const TimeNs* clock) {
    o.controller_clock = [clock]() -> std::optional<TimeNs> { return *clock; };
    return o;
  }
  Rig(Fds fds, bool datagram, ls::SessionOptions o)
      : ctrl(fds.ctrl, datagram),
        link(fds.host, datagram, datagram ? "socketpair datagrams" : "socketpair"),
        session(link, with_clock(std::move(o), &clock)) {}
};

std::uint64_t sent_stops(const ls::StreamSession& s) {
  const auto it = s.counts().sent.find("stop");
  return it == s.counts().sent.end() ? 0 : it->second;
}

void print_summary(const ls::StreamSession& s) {
  std::ostringstream os;
  s.print_summary(os);
  lieact::test::print(os.str().c_str());
}

}  // namespace

// The first three stops are lost: the stop goes again each time it is 20 ms old (in the
// controller clock, cycles of 7 ms: at +21, +42, +63 ms), each time a new frame with the next
// sequence number, stamped when it leaves; the fourth arrives, the stopping status confirms it,
// and no stop follows. Over a byte stream and over datagrams.
LIEACT_TEST(host_stream_stop_lost_stops_are_repeated_until_shown) {
  for (const bool datagram : {false, true}) {
    Rig rig(datagram);
    rig.send(ls::StepKind::Feature);
    rig.cycle();
    rig.ctrl.lose_stops = 3;
    const TimeNs t0 = rig.clock;
    rig.send(ls::StepKind::Stop);
    LIEACT_CHECK(rig.session.pending_stop().has_value() && rig.session.pending_stop()->sequence == 2u);
    for (int k = 0; k < 30; ++k) rig.cycle();
    const std::vector<Rx> stops = rig.ctrl.stops();
    LIEACT_CHECK(stops.size() == 4);
    if (stops.size() == 4) {
      for (std::size_t i = 0; i < 4; ++i) {
        LIEACT_CHECK(stops[i].seq == 2u + i);  // nothing else was sent in between
        LIEACT_CHECK(stops[i].stamp == t0 + static_cast<TimeNs>(i) * 3 * kPeriod);
        LIEACT_CHECK(stops[i].lost == (i < 3));
      }
    }
    LIEACT_CHECK(rig.ctrl.rx.size() == 5);  // the feature and the four stops
    LIEACT_CHECK(rig.ctrl.state == wire::WireState::Stopped);
    const ls::SessionCounts& c = rig.session.counts();
    LIEACT_CHECK(c.stop_repeats == 3 && c.stops_confirmed == 1 && c.stops_given_up == 0);
    LIEACT_CHECK(sent_stops(rig.session) == 4);
    LIEACT_CHECK(!rig.session.pending_stop().has_value());
    if (datagram) print_summary(rig.session);
  }
}

// Nothing lost: the first status after the stop's arrival confirms it, no repeat; a stop from
// Idle gives Stopped at once (the task's stop at rest).
LIEACT_TEST(host_stream_stop_shown_at_once_is_not_repeated) {
  Rig rig(false);
  rig.ctrl.state = wire::WireState::Idle;
  rig.ctrl.stopping_cycles = 0;
  rig.send(ls::StepKind::Stop);
  rig.cycle();
  LIEACT_CHECK(rig.ctrl.state == wire::WireState::Stopped);
  LIEACT_CHECK(!rig.session.pending_stop().has_value());
  for (int k = 0; k < 20; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 1);
  LIEACT_CHECK(rig.session.counts().stops_confirmed == 1 && rig.session.counts().stop_repeats == 0);
}

// The controller read a frame sent after the stop (its status shows that frame's sequence
// number) but is still Moving: the stop was lost, it goes again in the same status's handling,
// long before the retry interval. A status that shows only frames before the stop does not.
LIEACT_TEST(host_stream_stop_overtaken_is_repeated_at_once) {
  Rig rig(false);
  rig.send(ls::StepKind::Feature);  // seq 1
  rig.cycle();
  rig.ctrl.lose_stops = 1;
  rig.send(ls::StepKind::Stop);  // seq 2, lost
  rig.cycle(kMs);                 // status: last_sequence 1, 1 ms old: nothing
  LIEACT_CHECK(rig.ctrl.stops().size() == 1);
  rig.send(ls::StepKind::Heartbeat);  // seq 3
  rig.cycle(kMs);  // the fake reads it: last_sequence 3, Moving
  const TimeNs t_repeat = rig.clock;
  rig.ctrl.read();
  const std::vector<Rx> stops = rig.ctrl.stops();
  LIEACT_CHECK(stops.size() == 2);
  if (stops.size() == 2) {
    LIEACT_CHECK(stops[0].seq == 2u && stops[0].lost);
    LIEACT_CHECK(stops[1].seq == 4u && !stops[1].lost && stops[1].stamp == t_repeat);
  }
  LIEACT_CHECK(rig.ctrl.state == wire::WireState::Stopping);
  for (int k = 0; k < 10; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 2);
  LIEACT_CHECK(rig.session.counts().stop_repeats == 1 && rig.session.counts().stops_confirmed == 1);
}

// Every stop lost; the user sends a Reset after two repeats: nothing follows it on the wire
// however long the statuses say Moving. The same when the Reset is sent from on_status (the
// session decides on the repeat after the callback).
LIEACT_TEST(host_stream_stop_reset_ends_the_repeats) {
  for (const bool from_callback : {false, true}) {
    Rig rig(false);
    rig.ctrl.lose_stops = 1000;
    rig.send(ls::StepKind::Stop);
    while (rig.session.counts().stop_repeats < 2) rig.cycle();
    bool reset_due = false, reset_sent = false;
    if (from_callback) {
      rig.session.on_status = [&](const wire::Status<double>&, TimeNs) {
        if (!reset_due || reset_sent) return;
        reset_sent = true;
        rig.send(ls::StepKind::Reset);
      };
      // The next repeat is due at this status (the stop is 21 ms old then).
      reset_due = true;
      rig.cycle(21 * kMs);
      LIEACT_CHECK(reset_sent);
    } else {
      rig.send(ls::StepKind::Reset);
    }
    LIEACT_CHECK(!rig.session.pending_stop().has_value());
    for (int k = 0; k < 40; ++k) rig.cycle();
    rig.ctrl.read();
    std::size_t reset_at = rig.ctrl.rx.size();
    for (std::size_t i = 0; i < rig.ctrl.rx.size(); ++i)
      if (rig.ctrl.rx[i].type == wire::FrameType::Command && rig.ctrl.rx[i].kind == wire::CommandKind::Reset) reset_at = i;
    LIEACT_CHECK(reset_at == rig.ctrl.rx.size() - 1);  // the Reset is the last frame on the wire
    LIEACT_CHECK(rig.ctrl.stops().size() == 3);
    LIEACT_CHECK(rig.session.counts().stop_repeats == 2 && rig.session.counts().stops_confirmed == 0);
  }
}

// A controller that never shows the stop: at most stop_retry_max repeats, then the session
// gives up (counted) and sends no more. stop_retry 0: no repeat at all, the stop stays pending.
LIEACT_TEST(host_stream_stop_repeats_are_bounded) {
  ls::SessionOptions o;
  o.stop_retry_max = 5;
  Rig rig(true, o);
  rig.ctrl.lose_stops = 1000;
  rig.send(ls::StepKind::Stop);
  for (int k = 0; k < 100; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 6);
  LIEACT_CHECK(rig.session.counts().stop_repeats == 5 && rig.session.counts().stops_given_up == 1);
  LIEACT_CHECK(!rig.session.pending_stop().has_value());
  LIEACT_CHECK(rig.ctrl.state == wire::WireState::Moving);
  print_summary(rig.session);

  // A new stop starts its own count.
  rig.send(ls::StepKind::Stop);
  for (int k = 0; k < 100; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 12);
  LIEACT_CHECK(rig.session.counts().stop_repeats == 10 && rig.session.counts().stops_given_up == 2);

  ls::SessionOptions never;
  never.stop_retry = 0;
  Rig quiet(false, never);
  quiet.send(ls::StepKind::Feature);
  quiet.cycle();
  quiet.ctrl.lose_stops = 1;
  quiet.send(ls::StepKind::Stop);
  quiet.send(ls::StepKind::Heartbeat);  // overtakes the stop: still no repeat
  for (int k = 0; k < 50; ++k) quiet.cycle();
  LIEACT_CHECK(quiet.ctrl.stops().size() == 1 && quiet.session.counts().stop_repeats == 0);
  LIEACT_CHECK(quiet.session.pending_stop().has_value());
}

// What each status state says about a pending stop. Stopping, Stopped, Fault confirm it (the
// task holds the arm stopped in all three; a stop in Fault changes nothing there, so Fault
// must confirm or the stop would be repeated for nothing); a stopped status sampled before the
// stop left does not (an old picture), a later one does. Init holds it: the task refuses a stop
// before its first feedback, so no repeat however old; once the controller is Idle the stop
// goes again at once (it is overdue) and gives Stopped.
LIEACT_TEST(host_stream_stop_confirmation_by_state) {
  for (const wire::WireState s : {wire::WireState::Stopping, wire::WireState::Stopped, wire::WireState::Fault}) {
    Rig rig(false);
    rig.ctrl.stopping_cycles = 1000;
    rig.ctrl.set_state(s);
    rig.ctrl.lose_stops = 1000;
    const TimeNs t0 = rig.clock;
    rig.send(ls::StepKind::Stop);
    rig.ctrl.read();
    rig.ctrl.status(t0 - kMs);  // sampled before the stop left
    LIEACT_CHECK(rig.session.pump(0));
    LIEACT_CHECK(rig.session.pending_stop().has_value() && rig.session.counts().stops_confirmed == 0);
    rig.cycle(25 * kMs);  // older than the interval, but the controller is stopped: confirmed
    LIEACT_CHECK(!rig.session.pending_stop().has_value() && rig.session.counts().stops_confirmed == 1);
    for (int k = 0; k < 10; ++k) rig.cycle();
    LIEACT_CHECK(rig.ctrl.stops().size() == 1 && rig.session.counts().stop_repeats == 0);
    LIEACT_CHECK(rig.ctrl.state == s);
  }
  Rig rig(false);
  rig.ctrl.state = wire::WireState::Init;
  rig.ctrl.stopping_cycles = 0;
  rig.send(ls::StepKind::Stop);  // refused by the fake, as by the task
  for (int k = 0; k < 20; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 1 && rig.session.pending_stop().has_value());
  rig.ctrl.state = wire::WireState::Idle;  // the first feedback
  rig.cycle();
  rig.ctrl.read();
  LIEACT_CHECK(rig.ctrl.stops().size() == 2);
  rig.cycle();
  LIEACT_CHECK(rig.ctrl.state == wire::WireState::Stopped && !rig.session.pending_stop().has_value());
  LIEACT_CHECK(rig.session.counts().stop_repeats == 1 && rig.session.counts().stops_confirmed == 1);
}

// Sequence numbers across 2^32: a status showing a frame after the stop on the other side of
// the wrap counts as "past the stop" (serial-number order), one showing a frame before it does
// not; a controller that has read nothing (last_sequence 0) is not taken for one that read past
// a stop numbered in the upper half.
LIEACT_TEST(host_stream_stop_sequence_wraparound) {
  ls::SessionOptions o;
  o.first_sequence = 0xFFFFFFFDu;
  Rig rig(false, o);
  rig.send(ls::StepKind::Feature);  // 0xFFFFFFFD
  rig.cycle();
  rig.ctrl.lose_stops = 1;
  rig.send(ls::StepKind::Stop);  // 0xFFFFFFFE, lost
  rig.send(ls::StepKind::Heartbeat);  // 0xFFFFFFFF
  rig.send(ls::StepKind::Feature);    // 0
  rig.send(ls::StepKind::Feature);    // 1
  rig.ctrl.read();
  LIEACT_CHECK(rig.ctrl.last_seq == 1u);
  rig.ctrl.status(rig.clock + kMs, 0xFFFFFFFDu);  // before the stop: nothing
  LIEACT_CHECK(rig.session.pump(0));
  rig.ctrl.read();
  LIEACT_CHECK(rig.ctrl.stops().size() == 1);
  rig.ctrl.status(rig.clock + kMs);  // last_sequence 1: past the stop
  LIEACT_CHECK(rig.session.pump(0));
  rig.ctrl.read();
  const std::vector<Rx> stops = rig.ctrl.stops();
  LIEACT_CHECK(stops.size() == 2);
  if (stops.size() == 2) LIEACT_CHECK(stops[0].seq == 0xFFFFFFFEu && stops[1].seq == 2u && !stops[1].lost);
  rig.cycle();
  LIEACT_CHECK(rig.session.counts().stops_confirmed == 1 && rig.session.counts().stop_repeats == 1);

  ls::SessionOptions high;
  high.first_sequence = 0xFFFFFFF0u;
  Rig fresh(false, high);
  fresh.ctrl.lose_stops = 1;
  fresh.send(ls::StepKind::Stop);  // 0xFFFFFFF0; the fake has read nothing in order: shows 0
  fresh.cycle(kMs);
  fresh.ctrl.read();
  LIEACT_CHECK(fresh.ctrl.last_seq == 0u && fresh.ctrl.stops().size() == 1);
  LIEACT_CHECK(fresh.session.counts().stop_repeats == 0);
}

// Through a v2-style Channel (set_channel, as SecureLink::attach sets one): the repeats take
// the same path as every frame, none goes to the link directly.
LIEACT_TEST(host_stream_stop_repeats_through_the_channel) {
  Rig rig(false);
  std::vector<std::vector<std::uint8_t>> through;
  ls::StreamSession::Channel ch;
  ch.send = [&](const std::uint8_t* f, std::size_t n) {
    through.emplace_back(f, f + n);
    rig.link.send_frame(f, n);
  };
  ch.poll = [&](std::int64_t t, const ls::Deframer::FrameFn& frame, const ls::Deframer::ErrorFn& error) {
    return rig.link.poll(t, frame, error);
  };
  rig.session.set_channel(ch);
  rig.ctrl.lose_stops = 2;
  rig.send(ls::StepKind::Stop);
  for (int k = 0; k < 20; ++k) rig.cycle();
  const std::vector<Rx> stops = rig.ctrl.stops();
  LIEACT_CHECK(stops.size() == 3 && through.size() == 3 && rig.ctrl.rx.size() == 3);
  for (std::size_t i = 0; i < through.size() && i < stops.size(); ++i) {
    const auto c = wire::decode_command<double>(through[i].data(), through[i].size());
    LIEACT_CHECK(c.ok() && c.value.kind == wire::CommandKind::Stop && c.sequence == stops[i].seq);
  }
  LIEACT_CHECK(rig.session.counts().stops_confirmed == 1);
}

// The bridge's path: a Stop stamped in host time (send_command_host_time, after a clock
// exchange) is pending like any other and repeated; a host-time Reset clears it.
LIEACT_TEST(host_stream_stop_host_time_commands) {
  Rig rig(false);
  rig.send(ls::StepKind::ClockSync);
  rig.ctrl.read();  // answers the request
  LIEACT_CHECK(rig.session.pump(0));
  LIEACT_CHECK(rig.session.clock().has_estimate());
  rig.ctrl.lose_stops = 2;
  wire::Command<double> stop;
  stop.kind = wire::CommandKind::Stop;
  stop.stamp = ls::host_now();
  using Send = ls::StreamSession::HostSend;
  LIEACT_CHECK(rig.session.send_command_host_time(stop) == Send::Sent);
  LIEACT_CHECK(rig.session.pending_stop().has_value());
  for (int k = 0; k < 20; ++k) rig.cycle();
  LIEACT_CHECK(rig.ctrl.stops().size() == 3 && rig.session.counts().stops_confirmed == 1);

  rig.ctrl.state = wire::WireState::Moving;
  rig.ctrl.lose_stops = 1000;
  LIEACT_CHECK(rig.session.send_command_host_time(stop) == Send::Sent);
  rig.cycle(25 * kMs);  // one repeat
  wire::Command<double> reset;
  reset.kind = wire::CommandKind::Reset;
  reset.stamp = ls::host_now();
  LIEACT_CHECK(rig.session.send_command_host_time(reset) == Send::Sent);
  LIEACT_CHECK(!rig.session.pending_stop().has_value());
  for (int k = 0; k < 20; ++k) rig.cycle();
  rig.ctrl.read();
  LIEACT_CHECK(rig.ctrl.stops().size() == 5);
  LIEACT_CHECK(rig.ctrl.rx.back().kind == wire::CommandKind::Reset);
}

// Random traffic (seed printed): features, heartbeats, user stops and resets at random cycles
// of random length, each stop lost with probability 1/2, the fake reporting states as the task.
// Checked on the wire: a Stop that is not the user's always follows a Stop, never a Reset
// (the last stop-or-reset frame before it is a Stop); at most stop_retry_max repeats follow
// one user stop; every stop frame is counted; and a last user stop ends in a stopped arm.
LIEACT_TEST(host_stream_stop_random_loss) {
  auto rng = lieact::test::rng_for(0x5707);
  lieact::test::print_u64("seed ", lieact::test::seed());
  const int cycles = 3000 * static_cast<int>(lieact::test::scale());
  for (const bool datagram : {false, true}) {
    ls::SessionOptions o;
    o.stop_retry_max = 8;
    Rig rig(datagram, o);
    rig.ctrl.state = wire::WireState::Idle;
    std::set<std::uint32_t> user_stops;
    int lost = 0;
    for (int k = 0; k < cycles; ++k) {
      const std::uint32_t r = rng.below(100);
      if (r < 20) rig.send(ls::StepKind::Feature);
      else if (r < 25) rig.send(ls::StepKind::Heartbeat);
      else if (r < 29) {
        rig.send(ls::StepKind::Stop);
        user_stops.insert(rig.session.last_sequence_sent());
      } else if (r < 32) {
        rig.send(ls::StepKind::Reset);
      }
      if (rng.below(2) == 0) {
        rig.ctrl.lose_stops = 1;  // the first stop the fake reads this cycle (if any) is lost
        ++lost;
      }
      rig.cycle(static_cast<TimeNs>(1 + rng.below(12)) * kMs);
      rig.ctrl.lose_stops = 0;
    }
    rig.ctrl.lose_stops = 3;
    rig.send(ls::StepKind::Stop);
    user_stops.insert(rig.session.last_sequence_sent());
    for (int k = 0; k < 50; ++k) rig.cycle();
    rig.ctrl.read();

    std::uint64_t wire_stops = 0;
    int since_user = 0, max_run = 0;
    bool last_was_stop = false, ok_order = true;
    for (const Rx& x : rig.ctrl.rx) {
      if (x.type != wire::FrameType::Command) continue;
      if (x.kind == wire::CommandKind::Reset) last_was_stop = false;
      if (x.kind != wire::CommandKind::Stop) continue;
      ++wire_stops;
      if (user_stops.count(x.seq) != 0) {
        since_user = 0;
      } else {
        if (!last_was_stop) ok_order = false;
        ++since_user;
        if (since_user > max_run) max_run = since_user;
      }
      last_was_stop = true;
    }
    const ls::SessionCounts& c = rig.session.counts();
    LIEACT_CHECK(ok_order);
    LIEACT_CHECK(max_run <= o.stop_retry_max);
    LIEACT_CHECK(wire_stops == user_stops.size() + c.stop_repeats);
    LIEACT_CHECK(sent_stops(rig.session) == wire_stops);
    LIEACT_CHECK(c.stop_repeats > 0 && c.stops_confirmed > 0);
    LIEACT_CHECK(rig.ctrl.state == wire::WireState::Stopped);
    LIEACT_CHECK(!rig.session.pending_stop().has_value());
    char line[200];
    std::snprintf(line, sizeof line,
                  "%s: %zu user stops, %llu repeats, %llu confirmed, %llu given up, longest run %d, loss draws %d\n",
                  datagram ? "datagrams" : "stream", user_stops.size(), static_cast<unsigned long long>(c.stop_repeats),
                  static_cast<unsigned long long>(c.stops_confirmed), static_cast<unsigned long long>(c.stops_given_up),
                  max_run, lost);
    lieact::test::print(line);
  }
}

namespace {

namespace ct = lieact::control_test;

/// The firmware's control task (UR5, 4 ms period, the ideal arm of the control suites) behind
/// the far end of a socketpair: frames decoded by the wire decoder and pushed with their
/// sequence numbers, as the controllers' WireLink does; one status per cycle.
struct TaskRig {
  /// `watchdog`: the task's feedback watchdog (0: the default, 5 periods).
  explicit TaskRig(TimeNs watchdog = 0) : TaskRig(pair(), config(watchdog)) {}

  ct::Task<double>& task;
  ct::Bench<double> bench;
  FakeLinkEnd far;
  ls::Link link;
  ls::StreamSession session;
  bool feedback = true;  ///< false: cycles without any arm sample (the task stays in Init)

  void cycle() {
    far.read([this](const wire::Command<double>& c, std::uint32_t seq) {
      LIEACT_CHECK(task.push_command(c, seq));
    }, [this](const wire::FeatureMessage<double>& m, std::uint32_t seq) {
      static_cast<void>(task.push_feature(m, seq));
    });
    const wire::Status<double>* st = nullptr;
    if (feedback) {
      st = &bench.cycle().status;
    } else {
      lieact::control::CycleInput<double, 6> in;
      in.now = bench.now;
      st = &task.cycle(in).status;
      bench.now += bench.period;
    }
    far.send_status(*st);
    LIEACT_CHECK(session.pump(0));
  }
  void run(int n) {
    for (int k = 0; k < n; ++k) cycle();
  }
  lieact::control::State state() const { return task.state(); }
  void send(ls::StepKind k) {
    ls::Step st;
    st.kind = k;
    session.send_step(st);
  }
  /// An absolute target `dx` m along the base x axis from the tool's pose now.
  void target(double dx) {
    const auto t = lieact::control_test::shifted(bench.tool(), dx, 0.0, 0.0);
    const Eigen::Quaterniond q(t.rotation().matrix());
    ls::Step st;
    st.kind = ls::StepKind::AbsoluteTarget;
    for (int i = 0; i < 3; ++i) st.p[i] = t.translation()(i);
    st.q[0] = q.w();
    st.q[1] = q.x();
    st.q[2] = q.y();
    st.q[3] = q.z();
    session.send_step(st);
  }

 private:
  struct Fds {
    int host, ctrl;
  };
  static Fds pair() {
    int sv[2] = {-1, -1};
    LIEACT_CHECK(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
    return {sv[0], sv[1]};
  }
  static lieact::control::ControlConfig<double, 6> config(TimeNs watchdog) {
    auto c = ct::ur5_config<double>();
    if (watchdog > 0) c.watchdog_ns = watchdog;
    return c;
  }
  TaskRig(Fds fds, const lieact::control::ControlConfig<double, 6>& cfg)
      : task(ct::fresh_task<double>(cfg)),
        bench(task),
        far(fds.ctrl),
        link(fds.host, false, "socketpair"),
        session(link, clocked(&bench.now)) {}
  static ls::SessionOptions clocked(const TimeNs* now) {
    ls::SessionOptions o;
    o.controller_clock = [now]() -> std::optional<TimeNs> { return *now; };
    return o;
  }
};

}  // namespace

// Against the control task itself. Moving toward a target, two stops lost: repeated, the
// third reaches the task, which stops once (one stop request) to rest (Stopped); a Reset
// after that and no stop follows. A stop lost with a heartbeat behind it: the task numbers
// the heartbeat in last_sequence (stops are latched, not numbered), the status shows it while
// Moving, the stop goes again one cycle later, not 20 ms. A drive fault: Fault confirms the
// stop (the task stays in Fault, a stop changes nothing there). Before the first feedback
// (Init) the task refuses a stop: the session holds it (the task's watchdog turns Init into
// Fault after 20 ms without feedback, which confirms it) and repeats it when the task is Idle,
// which stops at rest (Stopped).
LIEACT_TEST(host_stream_stop_against_the_control_task) {
  using lieact::control::State;
  {
    TaskRig rig;
    rig.run(3);
    LIEACT_CHECK(rig.session.last_status() && rig.session.last_status()->state == wire::WireState::Idle);
    rig.target(0.10);
    rig.run(10);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Moving);
    rig.far.lose_stops = 2;
    const TimeNs t0 = rig.bench.now;
    rig.send(ls::StepKind::Stop);
    for (int k = 0; k < 150 && rig.state() != State::ProtectiveStop; ++k) rig.cycle();
    rig.run(150);  // to rest (a jerk-limited stop of about 300 ms)
    const std::vector<Rx> stops = rig.far.stops();
    LIEACT_CHECK(stops.size() == 3);
    if (stops.size() == 3) {
      LIEACT_CHECK(stops[0].lost && stops[1].lost && !stops[2].lost);
      LIEACT_CHECK(stops[1].stamp - stops[0].stamp >= 20 * kMs && stops[2].stamp - stops[1].stamp >= 20 * kMs);
      LIEACT_CHECK(stops[0].stamp == t0);
    }
    LIEACT_CHECK(rig.task.counters().stop_requests == 1u);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Stopped);
    LIEACT_CHECK(rig.session.counts().stop_repeats == 2 && rig.session.counts().stops_confirmed == 1);
    rig.send(ls::StepKind::Reset);
    rig.run(20);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Idle);
    LIEACT_CHECK(rig.far.stops().size() == 3);

    rig.target(-0.10);
    rig.run(10);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Moving);
    rig.far.lose_stops = 1;
    const TimeNs t1 = rig.bench.now;
    rig.send(ls::StepKind::Stop);
    rig.send(ls::StepKind::Heartbeat);
    rig.cycle();  // the task takes the heartbeat in order: last_sequence past the stop, Moving
    rig.cycle();  // the repeat arrives
    const std::vector<Rx> again = rig.far.stops();
    LIEACT_CHECK(again.size() == 5);
    if (again.size() == 5) LIEACT_CHECK(again[4].stamp - t1 == rig.bench.period && !again[4].lost);
    LIEACT_CHECK(rig.state() == State::ProtectiveStop && rig.task.counters().stop_requests == 2u);
    rig.run(5);
    LIEACT_CHECK(rig.session.counts().stops_confirmed == 2 && !rig.session.pending_stop());
  }
  {
    TaskRig rig;
    rig.run(3);
    rig.bench.fault_code = 1;
    rig.run(2);
    LIEACT_CHECK(rig.state() == State::Fault);
    rig.far.lose_stops = 1000;
    rig.send(ls::StepKind::Stop);
    rig.run(30);
    LIEACT_CHECK(rig.far.stops().size() == 1 && rig.session.counts().stops_confirmed == 1);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Fault);
  }
  {
    // Init ends in Fault when no feedback comes (the watchdog, 20 ms): that confirms the stop.
    TaskRig rig;
    rig.feedback = false;
    rig.send(ls::StepKind::Stop);
    rig.run(10);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Fault);
    LIEACT_CHECK(rig.far.stops().size() == 1 && rig.session.counts().stops_confirmed == 1);
  }
  {
    TaskRig rig(1'000'000'000);  // a watchdog of 1 s: Init lasts
    rig.feedback = false;
    rig.run(3);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Init);
    rig.send(ls::StepKind::Stop);
    rig.run(20);  // 80 ms: the task refuses the stop (bad state), the session waits
    LIEACT_CHECK(rig.far.stops().size() == 1 && rig.session.pending_stop().has_value());
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Init);
    rig.feedback = true;
    rig.run(5);
    LIEACT_CHECK(rig.far.stops().size() == 2);
    LIEACT_CHECK(rig.session.last_status()->state == wire::WireState::Stopped);
    LIEACT_CHECK(rig.session.counts().stop_repeats == 1 && rig.session.counts().stops_confirmed == 1);
  }
}
