/// The command path of the control task under hostile input (issue 13): a stop that always
/// wins (latched outside the inbox, acted on at the next cycle whatever is queued), freshness
/// that cannot be bypassed by a long span, sequence numbers and target stamps in order, the
/// command-link deadman, frozen feedback and the following error, overload in every status.
#include "control_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::control;
using namespace lieact::control_test;
using wire::CommandKind;

namespace {

using Vec = JointVector<double, 6>;

/// Synced, then moving toward a target 0.2 m away for `n` cycles.
void start_moving(Bench<double>& b, int n) {
  b.cycle();
  LIEACT_CHECK(b.task.push_command(absolute(shifted(b.tool(), 0.2, 0.0, -0.05), b.now)));
  b.run(n);
  LIEACT_CHECK(b.task.state() == State::Following);
}

}  // namespace

// Defect 1: with the inbox full, 30 resets and a stop in one burst: the stop is honoured at the
// next cycle; nothing of it is refused.
LIEACT_TEST(command_stop_wins_over_a_full_inbox) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  start_moving(b, 20);
  const TimeNs now = b.now;
  Twist<double> s = Twist<double>::Zero();
  int refused = 0;
  for (int i = 0; i < 40; ++i)
    if (!t.push_feature(feature(s, b.tool(), now, now))) ++refused;
  LIEACT_CHECK(refused == 40 - 16);  // the inbox holds 16
  for (int i = 0; i < 30; ++i) LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, now)));
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::StopCommand));
  LIEACT_CHECK(t.counters().stop_requests == 1u);
  LIEACT_CHECK(t.counters().reset_requests == 4u);
  LIEACT_CHECK(t.counters().resets_coalesced == 26u);
  // Overload is visible in the status of that cycle: the flag and the counter.
  LIEACT_CHECK((b.out->status.faults & wire::fault::kInputDropped) != 0u);
  LIEACT_CHECK(b.out->status.inbox_dropped == 24u);
  b.cycle();
  LIEACT_CHECK((b.out->status.faults & wire::fault::kInputDropped) == 0u);  // per cycle
  LIEACT_CHECK(b.out->status.inbox_dropped == 24u);                          // counter stays
}

// Stop and reset in either order within one cycle: the stop wins.
LIEACT_TEST(command_stop_wins_whatever_the_order) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  b.cycle();  // synced, idle: a reset after the stop would be accepted at rest
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, b.now)));
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
}

// Defect 2 at the task: a stop queued behind a full inbox of targets acts in the next cycle,
// not after the backlog has been drained (max_items_per_cycle per cycle).
LIEACT_TEST(command_stop_does_not_wait_behind_the_backlog) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.max_items_per_cycle = 1;
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  start_moving(b, 10);
  for (int i = 0; i < 16; ++i) LIEACT_CHECK(t.push_command(absolute(shifted(b.tool(), 0.1, 0.0, 0.0), b.now)));
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  // The queued targets are refused, not acted on.
  b.run(16);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 16u);
}

// Defect 6: a stop before the first feedback counts once, as refused.
LIEACT_TEST(command_stop_before_feedback_counted_once) {
  Task<double>& t = fresh_task(ur5_config<double>());
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, 0)));
  CycleInput<double, 6> none;
  none.now = 1000000000;
  t.cycle(none);
  LIEACT_CHECK(t.counters().commands_accepted == 0u);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  LIEACT_CHECK(t.counters().rejected_total() == 1u);
}

// Defect 4: a span [0, 2^62] is not "fresh for ever"; a replay of an accepted frame, duplicated
// and reordered sequence numbers and an older target after a newer one are refused.
LIEACT_TEST(command_freshness_cannot_be_bypassed) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  b.cycle();
  const SE3<double> p = b.tool();
  Twist<double> s = Twist<double>::Zero();
  s(3) = 0.04;
  LIEACT_CHECK(t.push_feature(feature(s, p, 0, kTimeMax)));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::LongSpan) == 1u);
  LIEACT_CHECK(t.counters().features_accepted == 0u);
  LIEACT_CHECK(t.state() == State::Idle);
  // The longest span allowed passes.
  const TimeNs span = t.config().max_span_ns;
  LIEACT_CHECK(t.push_feature(feature(s, p, b.now - span, b.now), 10u));
  b.cycle();
  LIEACT_CHECK(t.counters().features_accepted == 1u);
  // The same frame again (same sequence): refused; replayed 4 s later: stale.
  LIEACT_CHECK(t.push_feature(feature(s, p, b.now - span, b.now), 10u));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Repeated) == 1u);
  const wire::FeatureMessage<double> captured = feature(s, p, b.now - 1000, b.now);
  LIEACT_CHECK(t.push_feature(captured, 11u));
  b.cycle();
  LIEACT_CHECK(t.counters().features_accepted == 2u);
  b.run(1000);  // 4 s
  LIEACT_CHECK(t.push_feature(captured, 12u));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Stale) == 1u);
  LIEACT_CHECK(t.counters().features_accepted == 2u);
  // Reordered: 14 before 13; 13 is refused.
  Twist<double> s2 = s;
  s2(3) = 0.0;
  LIEACT_CHECK(t.push_feature(feature(s2, p, b.now, b.now), 14u));
  LIEACT_CHECK(t.push_feature(feature(s, p, b.now, b.now), 13u));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Repeated) == 2u);
  LIEACT_CHECK_NEAR((t.target().translation() - p.translation()).norm(), 0.0, 1e-12);
  // Without sequence numbers (another producer): the older target after a newer is refused,
  // the arm stays on the newer one.
  const SE3<double> newer = shifted(p, 0.05, 0.0, 0.0);
  const SE3<double> older = shifted(p, -0.05, 0.0, 0.0);
  LIEACT_CHECK(t.push_command(absolute(newer, b.now)));
  LIEACT_CHECK(t.push_command(absolute(older, b.now - 1000000)));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Older) == 1u);
  LIEACT_CHECK_NEAR((t.target().translation() - newer.translation()).norm(), 0.0, 1e-12);
  LIEACT_CHECK(t.push_feature(feature(s2, older, b.now - 20000000, b.now - 20000000)));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Older) == 2u);
  // The status reports the newest sequence number accepted in order, and the refusals.
  LIEACT_CHECK(b.out->status.last_sequence == 14u);
  LIEACT_CHECK(b.out->status.rejected == t.counters().rejected_total());
  // A new peer starts its numbering again.
  t.restart_sequence();
  LIEACT_CHECK(t.push_feature(feature(s2, newer, b.now, b.now), 1u));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Repeated) == 2u);
  // Serial-number order across the wrap.
  LIEACT_CHECK(t.push_command(wire::Command<double>{CommandKind::Heartbeat, b.now}, 0xFFFFFFF0u));
  LIEACT_CHECK(t.push_command(wire::Command<double>{CommandKind::Heartbeat, b.now}, 0xFFFFFFF0u + 0x7FFFFFFFu));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Repeated) == 3u);  // 1 -> 0xFFFFFFF0 is "older"
}

// The deadman: once the host has talked, silence for longer than command_timeout_ns stops the
// arm with the reason "link lost"; heartbeats keep it alive; latched until reset.
LIEACT_TEST(command_deadman_stops_on_a_silent_link) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.command_timeout_ns = 25 * cfg.period_ns;
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.run(40);  // no input yet: not armed
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK(t.push_command(absolute(shifted(b.tool(), 0.2, 0.0, 0.0), b.now)));
  b.cycle();
  for (int i = 0; i < 60; ++i) {
    if (i % 20 == 0) LIEACT_CHECK(t.push_command(wire::Command<double>{CommandKind::Heartbeat, b.now}));
    b.cycle();
  }
  LIEACT_CHECK(t.state() == State::Following || t.state() == State::Holding);
  LIEACT_CHECK(t.counters().heartbeats == 3u);
  int k = 0;
  for (; k < 100 && t.state() != State::ProtectiveStop; ++k) b.cycle();
  // Last input 20 cycles before the silence began: the stop comes at 25 + 1 cycles after it.
  LIEACT_CHECK(k == 25 - 19 + 1 || k == 25 - 19);
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::LinkLost));
  LIEACT_CHECK((b.out->status.faults & wire::fault::kCommandLinkLost) != 0u);
  for (int i = 0; i < 500 && b.out->status.state != wire::WireState::Stopped; ++i) b.cycle();
  LIEACT_CHECK(b.out->status.state == wire::WireState::Stopped);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK((b.out->status.faults & wire::fault::kCommandLinkLost) == 0u);
}

// Frozen feedback: fresh samples that repeat the sequence number (or the stamp) do not feed the
// watchdog; after watchdog_ns the task faults with "frozen feedback".
LIEACT_TEST(command_frozen_feedback_faults) {
  for (int by_stamp = 0; by_stamp < 2; ++by_stamp) {
    ControlConfig<double, 6> cfg = ur5_config<double>();
    Task<double>& t = fresh_task(cfg);
    Bench<double> b(t);
    start_moving(b, 30);
    const std::uint32_t seq = b.seq;
    const TimeNs stamp = b.now;
    int k = 0;
    for (; k < 50 && t.state() != State::Fault; ++k) {
      CycleInput<double, 6> in;
      in.now = b.now;
      in.arm.time = by_stamp != 0 ? stamp : b.now;
      in.arm.sequence = by_stamp != 0 ? ++b.seq : seq;
      in.arm.q = b.q_arm;
      in.arm.fresh = true;
      in.arm.valid = true;
      t.cycle(in);
      b.now += b.period;
    }
    LIEACT_CHECK(t.state() == State::Fault);
    LIEACT_CHECK(t.reason() == Reason::FrozenFeedback);
    LIEACT_CHECK((t.faults() & wire::fault::kFrozenFeedback) != 0u);
    LIEACT_CHECK(k <= static_cast<int>(cfg.watchdog_ns / cfg.period_ns) + 2);
    LIEACT_CHECK(t.counters().frozen_feedback >= static_cast<std::uint64_t>(k - 1));
  }
}

// Following error: the arm stops following its set-point (0.36 rad on one joint, the hostile
// test's case): a fault with its reason in the cycle the sample shows it.
LIEACT_TEST(command_following_error_faults) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  start_moving(b, 30);
  b.q_arm(1) += 0.5 * cfg.following_error;  // within the bound: nothing
  b.cycle();
  LIEACT_CHECK(t.state() == State::Following);
  b.q_arm(1) += 0.36;
  b.cycle();
  LIEACT_CHECK(t.state() == State::Fault);
  LIEACT_CHECK(t.reason() == Reason::FollowingError);
  LIEACT_CHECK((b.out->status.faults & wire::fault::kFollowingError) != 0u);
  // Reset once the feedback is good again: commands from where the arm is.
  for (int i = 0; i < 300; ++i) b.cycle();
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK_NEAR((b.out->q_command - b.q_arm).norm(), 0.0, 1e-12);
  // Off when the bound is 0; a negative bound is refused.
  ControlConfig<double, 6> off = cfg;
  off.following_error = -1.0;
  LIEACT_CHECK(validate(off) == ConfigError::BadLink);
  off.following_error = 0.0;
  off.command_timeout_ns = off.period_ns - 1;
  LIEACT_CHECK(validate(off) == ConfigError::BadLink);
  off.command_timeout_ns = 0;
  off.max_span_ns = 0;
  LIEACT_CHECK(validate(off) == ConfigError::BadLink);
}
