/// Control task: configuration, state machine with reasons, inbox validation, following a
/// moving target within the joint limits, protective stop, watchdog, overruns, singularity and
/// joint-limit stops, joint jog, gripper state machine (docs/control.md).
#include "control_support.hpp"

#include <cmath>
#include <cstring>
#include <type_traits>

using namespace lieact;
using namespace lieact::control;
using namespace lieact::control_test;
using wire::CommandKind;

namespace {

using Vec = JointVector<double, 6>;

int cycles(int host, int target) {
  return (lieact::test::on_target() ? target : host) * static_cast<int>(lieact::test::scale());
}

/// Commanded joint position / velocity / acceleration / jerk within the limits, checked from
/// the finite differences of the commanded q (1st, 2nd, 3rd backward differences over T).
struct JointLimitCheck {
  Vec q_hist[4];  ///< q_hist[3] is the newest sample
  int have = 0;
  double worst_v = 0.0;  ///< max |dq_i| / (v_max_i T)
  double worst_a = 0.0;  ///< max |d2q_i| / (a_max_i T^2)
  double worst_j = 0.0;  ///< max |d3q_i| / (j_max_i T^3)
  bool inside = true;
  void add(const Vec& q, const JointLimits<double, 6>& l, double T) {
    for (int i = 0; i < 6; ++i)
      if (q(i) < l.lower(i) || q(i) > l.upper(i)) inside = false;
    for (int k = 0; k < 3; ++k) q_hist[k] = q_hist[k + 1];
    q_hist[3] = q;
    if (have < 4) ++have;
    const Vec* h = q_hist;
    for (int i = 0; i < 6; ++i) {
      if (have >= 2) worst(worst_v, (h[3](i) - h[2](i)) / (l.velocity(i) * T));
      if (have >= 3) worst(worst_a, (h[3](i) - 2.0 * h[2](i) + h[1](i)) / (l.acceleration(i) * T * T));
      if (have >= 4)
        worst(worst_j, (h[3](i) - 3.0 * h[2](i) + 3.0 * h[1](i) - h[0](i)) / (l.jerk(i) * T * T * T));
    }
  }
  static void worst(double& w, double r) {
    if (std::fabs(r) > w) w = std::fabs(r);
  }
};

}  // namespace

/// The task keeps its configuration once, in its servo (servo().config() is config()); a task
/// rebuilt with another configuration reads the new one everywhere (the servo's period, the
/// drain bound). The task is neither copyable nor movable, so no copy can refer to another's.
LIEACT_TEST(control_task_keeps_its_config_once) {
  static_assert(!std::is_copy_constructible_v<Task<double>> && !std::is_move_constructible_v<Task<double>>);
  static_assert(!std::is_copy_assignable_v<Task<float>> && !std::is_move_assignable_v<Task<float>>);
  static_assert(std::is_same_v<Task<float>::Servo::Config, ControlConfig<float, 6>>);
  ControlConfig<double, 6> c = default_config<double, 6>(models::ur5<double>(), 2000000);
  c.max_items_per_cycle = 3;
  Task<double>& t = fresh_task(c);
  LIEACT_CHECK(&t.config() == &t.servo().config());
  LIEACT_CHECK(t.config_error() == ConfigError::None);
  LIEACT_CHECK(t.config().period_ns == 2000000 && t.config().max_items_per_cycle == 3u);
  LIEACT_CHECK(t.period_s() == 0.002 && t.servo().period_s() == 0.002);
  ControlConfig<double, 6> d = default_config<double, 6>(models::ur5<double>(), 4000000);
  d.max_items_per_cycle = 5;
  Task<double>& u = fresh_task(d);
  LIEACT_CHECK(u.config().period_ns == 4000000 && u.config().max_items_per_cycle == 5u);
  LIEACT_CHECK(u.period_s() == 0.004 && u.servo().period_s() == 0.004);
  LIEACT_CHECK(&u.config() == &u.servo().config());
}

LIEACT_TEST(control_create_refuses_bad_config) {
  ControlConfig<double, 6> c = ur5_config<double>();
  LIEACT_CHECK(validate(c) == ConfigError::None);
  {
    ControlConfig<double, 6> b = c;
    b.period_ns = 0;
    LIEACT_CHECK(validate(b) == ConfigError::BadPeriod);
  }
  {
    ControlConfig<double, 6> b = c;
    b.watchdog_ns = b.period_ns - 1;
    LIEACT_CHECK(validate(b) == ConfigError::BadWatchdog);
  }
  {
    ControlConfig<double, 6> b = c;
    b.max_feature_rotation = std::nan("");
    LIEACT_CHECK(validate(b) == ConfigError::BadMagnitude);
  }
  {
    ControlConfig<double, 6> b = c;
    b.motion.j_lin = 0.0;
    LIEACT_CHECK(validate(b) == ConfigError::BadMotionLimits);
  }
  {
    // More than 1 rad per period at the angular velocity limit.
    ControlConfig<double, 6> b = c;
    b.motion.v_ang = 1.01e9 / static_cast<double>(b.period_ns);
    LIEACT_CHECK(validate(b) == ConfigError::BadMotionLimits);
    b.motion.v_ang = 0.99e9 / static_cast<double>(b.period_ns);
    LIEACT_CHECK(validate(b) == ConfigError::None);
  }
  {
    ControlConfig<double, 6> b = c;
    b.model.limits.velocity(2) = -1.0;
    LIEACT_CHECK(validate(b) == ConfigError::BadJointLimits);
  }
  {
    ControlConfig<double, 6> b = c;
    b.max_items_per_cycle = 0;
    LIEACT_CHECK(validate(b) == ConfigError::BadDrain);
  }
  {
    ControlConfig<double, 6> b = c;
    b.gripper.max_width_um = b.gripper.min_width_um;
    LIEACT_CHECK(validate(b) == ConfigError::BadGripper);
  }
  {
    ControlConfig<double, 6> b = c;
    b.overrun_stop_count = 0;
    LIEACT_CHECK(validate(b) == ConfigError::BadOverrun);
  }
  // An inert task: never commands, rejects everything, reports Fault.
  ControlConfig<double, 6> b = c;
  b.period_ns = -5;
  Task<double>& t = fresh_task(b);
  LIEACT_CHECK(t.config_error() == ConfigError::BadPeriod);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, 0)));
  Bench<double> bench(t);
  const CycleOutput<double, 6>& o = bench.cycle();
  LIEACT_CHECK(!o.send_command);
  LIEACT_CHECK(o.status.state == wire::WireState::Fault);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
}

LIEACT_TEST(control_state_machine_transitions_with_reasons) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK(t.wire_state() == wire::WireState::Init);
  b.cycle();
  LIEACT_CHECK(b.saw(State::Idle, Reason::FeedbackSynced));
  LIEACT_CHECK(b.out->status.state == wire::WireState::Idle);
  LIEACT_CHECK(b.out->send_command);

  const SE3<double> home = b.tool();
  LIEACT_CHECK(t.push_command(absolute(shifted(home, 0.05, 0.0, -0.03), b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Following);
  LIEACT_CHECK(b.saw(State::Following, Reason::NewTarget));
  LIEACT_CHECK(b.out->status.state == wire::WireState::Moving);
  for (int i = 0; i < 1000 && t.state() == State::Following; ++i) b.cycle();
  LIEACT_CHECK(t.state() == State::Holding);
  LIEACT_CHECK(b.saw(State::Holding, Reason::TargetReached));
  LIEACT_CHECK_NEAR((b.tool().translation() - t.target().translation()).norm(), 0.0, 1e-9);

  // Stop while moving: Stopping, reset refused until at rest, targets refused.
  LIEACT_CHECK(t.push_command(absolute(home, b.now)));
  b.run(40);
  LIEACT_CHECK(t.state() == State::Following);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, 0)));  // any stamp
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::StopCommand));
  LIEACT_CHECK(b.out->status.state == wire::WireState::Stopping);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  LIEACT_CHECK(t.push_command(absolute(home, b.now)));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 2u);
  for (int i = 0; i < 500 && b.out->status.state != wire::WireState::Stopped; ++i) b.cycle();
  LIEACT_CHECK(b.out->status.state == wire::WireState::Stopped);
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK(b.saw(State::Idle, Reason::ResetCommand));
  // After the reset the global target is where the arm is: it does not resume by itself.
  LIEACT_CHECK_NEAR((t.target().translation() - b.tool().translation()).norm(), 0.0, 1e-6);
  LIEACT_CHECK(t.push_command(absolute(home, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Following);
}

LIEACT_TEST(control_inbox_validation_counts_each_reason) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  // Before the first feedback every target is refused as bad state.
  LIEACT_CHECK(t.push_command(absolute(cfg.model.chain.forward_tool(cfg.model.ready), b.now)));
  CycleInput<double, 6> none;
  none.now = b.now;
  t.cycle(none);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  b.now += b.period;
  b.cycle();
  const SE3<double> p = b.tool();
  const TimeNs now = b.now;
  Twist<double> s = Twist<double>::Zero();
  s(3) = 0.02;
  // stale, future, invalid time
  LIEACT_CHECK(t.push_feature(feature(s, p, now - cfg.freshness.max_age - 10, now - cfg.freshness.max_age - 1)));
  LIEACT_CHECK(t.push_feature(feature(s, p, now + cfg.freshness.max_lead + 1, now + cfg.freshness.max_lead + 2)));
  LIEACT_CHECK(t.push_feature(feature(s, p, now, now - 1)));
  // non-finite s, too large rotation and translation
  Twist<double> bad = s;
  bad(1) = std::nan("");
  LIEACT_CHECK(t.push_feature(feature(bad, p, now, now)));
  Twist<double> big = Twist<double>::Zero();
  big(0) = cfg.max_feature_rotation * 1.01;
  LIEACT_CHECK(t.push_feature(feature(big, p, now, now)));
  big.setZero();
  big(5) = cfg.max_feature_translation * 1.01;
  LIEACT_CHECK(t.push_feature(feature(big, p, now, now)));
  // out of workspace: the result exp(s) p lies below the mounting plane
  const SE3<double> low = shifted(p, 0.0, 0.0, -0.6);
  LIEACT_CHECK(t.push_feature(feature(s, low, now, now)));
  // not rigid context
  Mat3<double> r = p.rotation_matrix() * 1.01;
  LIEACT_CHECK(t.push_feature(feature(s, SE3<double>::from_rotation_translation_unchecked(r, p.translation()), now, now)));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::Stale) == 1u);
  LIEACT_CHECK(t.counters().count(Reject::Future) == 1u);
  LIEACT_CHECK(t.counters().count(Reject::InvalidTime) == 1u);
  LIEACT_CHECK(t.counters().count(Reject::NonFinite) == 1u);
  LIEACT_CHECK(t.counters().count(Reject::TooLarge) == 2u);
  LIEACT_CHECK(t.counters().count(Reject::OutOfWorkspace) == 1u);
  LIEACT_CHECK(t.counters().count(Reject::NotRigid) == 1u);
  LIEACT_CHECK(t.counters().rejected_total() == 9u);
  LIEACT_CHECK((b.out->status.faults & wire::fault::kBadInput) != 0u);
  LIEACT_CHECK(t.state() == State::Idle);  // rejected input does not move the arm
  b.cycle();
  LIEACT_CHECK((b.out->status.faults & wire::fault::kBadInput) == 0u);  // per cycle, not latched

  // An accepted feature: the target becomes exp(s) p (thesis eq. 3.2).
  LIEACT_CHECK(t.push_feature(feature(s, p, b.now - 1000, b.now)));
  b.cycle();
  LIEACT_CHECK(t.counters().features_accepted == 1u);
  const SE3<double> want = SE3<double>::exp(s) * p;
  LIEACT_CHECK_NEAR((t.target().translation() - want.translation()).norm(), 0.0, 1e-12);
  LIEACT_CHECK(t.state() == State::Following);

  // Relative targets in the base and the tool frame.
  Twist<double> x = Twist<double>::Zero();
  x(2) = 0.1;  // rotation about z
  wire::Command<double> rel = simple<double>(CommandKind::RelativeTarget, b.now);
  rel.increment = x;
  rel.frame = wire::IncrementFrame::Tool;
  const SE3<double> before = t.target();
  LIEACT_CHECK(t.push_command(rel));
  b.cycle();
  const SE3<double> tool_want = before * SE3<double>::exp(x);
  LIEACT_CHECK_NEAR((t.target().translation() - tool_want.translation()).norm(), 0.0, 1e-12);
  LIEACT_CHECK_NEAR((t.target().rotation_matrix() - tool_want.rotation_matrix()).norm(), 0.0, 1e-12);
  rel.frame = wire::IncrementFrame::Base;
  rel.stamp = b.now;
  const SE3<double> before2 = t.target();
  LIEACT_CHECK(t.push_command(rel));
  b.cycle();
  const SE3<double> base_want = SE3<double>::exp(x) * before2;
  LIEACT_CHECK_NEAR((t.target().translation() - base_want.translation()).norm(), 0.0, 1e-12);
  LIEACT_CHECK(t.counters().rejected_total() == 9u);
}

LIEACT_TEST(control_inbox_is_bounded) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.max_items_per_cycle = 5;
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.cycle();
  for (int i = 0; i < 16; ++i) LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Heartbeat, b.now)));
  LIEACT_CHECK(!t.push_command(simple<double>(CommandKind::Heartbeat, b.now)));
  LIEACT_CHECK(t.inbox_dropped() == 1u);
  // Stop and Reset never enter the inbox: never refused (latched, command_path tests).
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.counters().heartbeats == 5u);
  LIEACT_CHECK(t.counters().commands_accepted == 1u);  // the reset
  b.run(3);
  LIEACT_CHECK(t.counters().heartbeats == 16u);
}

namespace {

/// Follows a target moving on a circle (one feature per cycle), then stopping; joint positions
/// and velocities checked from the commanded q. Returns the number of rescaled cycles.
template <typename S>
std::uint64_t follow_circle(double joint_speed_scale, int n, double tol_v, JointLimitCheck& chk,
                            double& final_error) {
  ControlConfig<S, 6> cfg = ur5_config<S>();
  for (int i = 0; i < 6; ++i) cfg.model.limits.velocity(i) *= static_cast<S>(joint_speed_scale);
  Task<S>& t = fresh_task(cfg);
  Bench<S> b(t);
  b.cycle();
  const SE3<S> c0 = b.tool();
  const double radius = 0.08;
  const double omega = 2.5;  // rad/s: 0.3 m/s along the circle
  const double T = static_cast<double>(cfg.period_ns) * 1e-9;
  JointLimits<double, 6> lim;
  lim.lower = cfg.model.limits.lower.template cast<double>();
  lim.upper = cfg.model.limits.upper.template cast<double>();
  lim.velocity = cfg.model.limits.velocity.template cast<double>();
  lim.acceleration = cfg.model.limits.acceleration.template cast<double>();
  lim.jerk = cfg.model.limits.jerk.template cast<double>();
  SE3<S> goal = c0;
  for (int k = 0; k < n; ++k) {
    if (k < n / 2) {
      const double a = omega * T * k;
      // s moves the context c0 to the point on the circle (a pure translation).
      Twist<S> s = Twist<S>::Zero();
      s(4) = static_cast<S>(radius * std::sin(a));
      s(5) = static_cast<S>(radius * (std::cos(a) - 1.0));
      if (!t.push_feature(feature(s, c0, b.now - 2000000, b.now))) chk.inside = false;
      goal = SE3<S>::exp(s) * c0;
    }
    b.cycle();
    chk.add(b.out->q_command.template cast<double>(), lim, T);
    if (std::isnan(static_cast<double>(b.out->q_command.sum()))) chk.inside = false;
  }
  (void)tol_v;
  final_error = static_cast<double>((b.tool().translation() - goal.translation()).norm());
  LIEACT_CHECK(t.counters().rejected_total() == 0u);
  return t.counters().rescaled_cycles;
}

}  // namespace

LIEACT_TEST(control_follows_moving_target_within_joint_limits) {
  const int n = cycles(1500, 600);
  JointLimitCheck chk;
  double err = 1.0;
  const std::uint64_t rescaled = follow_circle<double>(1.0, n, 1e-9, chk, err);
  lieact::test::print_value("follow double: worst |dq|/(v_max T)", chk.worst_v);
  lieact::test::print_value("follow double: final position error (m)", err);
  lieact::test::print_u64("follow double: rescaled cycles", rescaled);
  LIEACT_CHECK(chk.inside);
  LIEACT_CHECK_LE(chk.worst_v, 1.0 + 1e-9);
  LIEACT_CHECK_LE(err, 1e-6);
}

LIEACT_TEST(control_slow_joints_rescale_and_feed_back_to_the_generator) {
  // Joint speeds at 10 %: the Cartesian plan is too fast, the limits bind, the generator is
  // slowed (override + state injection) and still arrives.
  const int n = cycles(3000, 1500);
  JointLimitCheck chk;
  double err = 1.0;
  const std::uint64_t rescaled = follow_circle<double>(0.1, n, 1e-9, chk, err);
  lieact::test::print_value("slow joints: worst |dq|/(v_max T)", chk.worst_v);
  lieact::test::print_value("slow joints: final position error (m)", err);
  lieact::test::print_u64("slow joints: rescaled cycles", rescaled);
  LIEACT_CHECK(chk.inside);
  LIEACT_CHECK(rescaled > 0u);
  LIEACT_CHECK_LE(chk.worst_v, 1.0 + 1e-9);
  LIEACT_CHECK_LE(err, 1e-6);
}

LIEACT_TEST(control_follows_moving_target_float) {
  const int n = cycles(1500, 600);
  JointLimitCheck chk;
  double err = 1.0;
  follow_circle<float>(1.0, n, 1e-5, chk, err);
  lieact::test::print_value("follow float: worst |dq|/(v_max T)", chk.worst_v);
  lieact::test::print_value("follow float: final position error (m)", err);
  LIEACT_CHECK(chk.inside);
  LIEACT_CHECK_LE(chk.worst_v, 1.0 + 1e-5);
  LIEACT_CHECK_LE(err, 2e-4);
}

namespace {

/// A stop while accelerating toward a static target (UR5, 4 ms): joint rates by finite
/// differences, the tool's distance from the straight line home -> target (the Cartesian
/// plan's path toward a static target from rest) and the tool origin's Cartesian jerk.
struct StopRun {
  JointLimitCheck chk;
  double worst_cart_jerk = 0.0;
  double worst_dev = 0.0;
  int cycles = 0;
  bool stopped = false;
};

StopRun stop_while_moving(Task<double>& t, Bench<double>& b, const ControlConfig<double, 6>& cfg,
                          SE3<double>& home) {
  StopRun run;
  b.cycle();
  home = b.tool();
  const SE3<double> goal = shifted(home, 0.2, 0.1, -0.1);
  LIEACT_CHECK(t.push_command(absolute(goal, b.now)));
  const double T = t.period_s();
  for (int k = 0; k < 60; ++k) {  // accelerating
    b.cycle();
    run.chk.add(b.out->q_command, cfg.model.limits, T);
  }
  LIEACT_CHECK(t.state() == State::Following);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Stop, b.now)));
  const Vec3<double> p0 = home.translation();
  const Vec3<double> dir = (goal.translation() - p0).normalized();
  Vec3<double> p[4];
  int have = 0;
  for (; run.cycles < 1000; ++run.cycles) {
    b.cycle();
    run.chk.add(b.out->q_command, cfg.model.limits, T);
    for (int i = 0; i < 3; ++i) p[i] = p[i + 1];
    p[3] = b.tool().translation();
    const Vec3<double> r = p[3] - p0;
    const double dev = (r - r.dot(dir) * dir).norm();
    if (dev > run.worst_dev) run.worst_dev = dev;
    if (++have >= 4) {
      const Vec3<double> j3 = (p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0]) / (T * T * T);
      if (j3.norm() > run.worst_cart_jerk) run.worst_cart_jerk = j3.norm();
    }
    if (b.out->status.state == wire::WireState::Stopped) break;
  }
  run.stopped = b.out->status.state == wire::WireState::Stopped;
  return run;
}

}  // namespace

LIEACT_TEST(control_protective_stop_is_jerk_limited_and_latched) {
  // The Cartesian-only plan (joint_filter off) as the reference: its stop stays on the line
  // (which makes the line the plan's path) with its tool jerk within the Cartesian limit.
  {
    ControlConfig<double, 6> c0 = ur5_config<double>();
    c0.joint_filter = false;
    Task<double>& t0 = fresh_task(c0);
    Bench<double> b0(t0);
    SE3<double> h0;
    const StopRun plan = stop_while_moving(t0, b0, c0, h0);
    lieact::test::print_value("stop, no filter: distance from the line (m)", plan.worst_dev);
    lieact::test::print_value("stop, no filter: worst |d3q|/(j_max T^3)", plan.chk.worst_j);
    lieact::test::print_u64("stop, no filter: cycles to rest", static_cast<std::uint64_t>(plan.cycles));
    LIEACT_CHECK(plan.stopped);
    LIEACT_CHECK_LE(plan.worst_dev, 1e-3);
    LIEACT_CHECK_LE(plan.worst_cart_jerk, c0.motion.j_lin * 1.05);
  }
  // The default (joint filter on): every joint's velocity, acceleration and jerk within its
  // limit by finite differences of the commanded q; the tool leaves the line for the joints'
  // sake, by a measured, bounded distance (3.3 cm here; docs/control.md).
  ControlConfig<double, 6> cfg = ur5_config<double>();
  LIEACT_CHECK(cfg.joint_filter);  // the default for double
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  SE3<double> home;
  const StopRun run = stop_while_moving(t, b, cfg, home);
  lieact::test::print_value("stop: worst |jerk| of the tool origin (m/s^3, not bounded)", run.worst_cart_jerk);
  lieact::test::print_value("stop: worst joint |d2q|/(a_max T^2)", run.chk.worst_a);
  lieact::test::print_value("stop: worst joint |d3q|/(j_max T^3)", run.chk.worst_j);
  lieact::test::print_value("stop: worst distance from the Cartesian line (m)", run.worst_dev);
  lieact::test::print_u64("stop: cycles to rest", static_cast<std::uint64_t>(run.cycles));
  LIEACT_CHECK(run.stopped);
  LIEACT_CHECK(run.chk.inside);
  LIEACT_CHECK_LE(run.chk.worst_v, 1.0 + 1e-9);
  LIEACT_CHECK_LE(run.chk.worst_a, 1.0 + 1e-9);
  LIEACT_CHECK_LE(run.chk.worst_j, 1.0 + 1e-9);
  LIEACT_CHECK_LE(run.worst_dev, 0.05);
  // Latched: the arm stays where it stopped, new targets are refused until Reset.
  const Vec q_stop = b.q_arm;
  LIEACT_CHECK(t.push_command(absolute(home, b.now)));
  b.run(50);
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK_NEAR((b.q_arm - q_stop).norm(), 0.0, 1e-9);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  LIEACT_CHECK(t.push_command(absolute(home, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Following);
}

LIEACT_TEST(control_watchdog_on_lost_feedback) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.cycle();
  LIEACT_CHECK(t.push_command(absolute(shifted(b.tool(), 0.1, 0.0, 0.0), b.now)));
  b.run(30);
  b.feedback = false;
  const int allowed = static_cast<int>(cfg.watchdog_ns / cfg.period_ns);
  b.run(allowed);
  LIEACT_CHECK(t.state() == State::Following);  // within the watchdog
  b.run(2);
  LIEACT_CHECK(t.state() == State::Fault);
  LIEACT_CHECK(b.saw(State::Fault, Reason::LostFeedback));
  LIEACT_CHECK((b.out->status.faults & wire::fault::kLinkLost) != 0u);
  LIEACT_CHECK(b.out->status.state == wire::WireState::Fault);
  // The set-point ramps down (jerk-limited stop) and holds.
  b.run(300);
  const Vec q_rest = b.out->q_command;
  b.run(5);
  LIEACT_CHECK_NEAR((b.out->q_command - q_rest).norm(), 0.0, 1e-9);
  // Reset refused while the feedback is missing, accepted once it is back.
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Fault);
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  b.feedback = true;
  b.cycle();
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  LIEACT_CHECK(b.out->status.faults == 0u);
}

LIEACT_TEST(control_drive_fault_and_bad_feedback) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  b.cycle();
  b.fault_code = 42;
  b.cycle();
  LIEACT_CHECK(t.state() == State::Fault);
  LIEACT_CHECK(b.saw(State::Fault, Reason::DriveFault));
  LIEACT_CHECK((b.out->status.faults & wire::fault::kDrive) != 0u);
  b.fault_code = 0;
  b.cycle();
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
  b.q_arm(1) = std::nan("");
  b.cycle();
  LIEACT_CHECK(b.saw(State::Fault, Reason::BadFeedback));
  LIEACT_CHECK(b.out->q_command.allFinite());
}

LIEACT_TEST(control_overruns_counted_then_stop) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.overrun_stop_count = 3;
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.run(2);
  b.now += cfg.period_ns;  // one late start
  b.cycle();
  LIEACT_CHECK(t.counters().late_starts == 1u);
  LIEACT_CHECK(t.counters().overruns == 1u);
  LIEACT_CHECK(b.saw_kind(EventKind::Overrun));
  LIEACT_CHECK(t.state() == State::Idle);
  b.cycle();  // on time: the run of overruns is broken
  b.last_cycle_ns = cfg.cycle_budget_ns + 1;  // long cycles from now on
  b.run(2);
  LIEACT_CHECK(t.counters().long_cycles == 2u);
  LIEACT_CHECK(t.state() == State::Idle);
  b.cycle();
  LIEACT_CHECK(t.state() == State::ProtectiveStop);
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::LateCycle));
  LIEACT_CHECK((b.out->status.faults & wire::fault::kLateCycle) != 0u);
  LIEACT_CHECK(t.counters().overruns == 4u);
  b.last_cycle_ns = 1000;
  b.cycle();
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Idle);
}

LIEACT_TEST(control_singularity_ahead_stops_and_allows_leaving) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.cycle();
  const SE3<double> ready = b.tool();
  // Target: the wrist-singular configuration q5 = 0 (|det[w4 w5 w6]| = |sin q5| = 0).
  Vec qs = cfg.model.ready;
  qs(4) = 0.0;
  const SE3<double> singular = cfg.model.chain.forward_tool(qs);
  LIEACT_CHECK(t.push_command(absolute(singular, b.now)));
  JointLimitCheck chk;
  for (int k = 0; k < 1500 && t.state() != State::ProtectiveStop; ++k) {
    b.cycle();
    chk.add(b.out->q_command, cfg.model.limits, t.period_s());
  }
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::SingularityAhead));
  LIEACT_CHECK((t.faults() & wire::fault::kSingularity) != 0u);
  for (int k = 0; k < 500 && b.out->status.state != wire::WireState::Stopped; ++k) {
    b.cycle();
    chk.add(b.out->q_command, cfg.model.limits, t.period_s());
  }
  LIEACT_CHECK(b.out->status.state == wire::WireState::Stopped);
  lieact::test::print_value("singularity: |sin q5| at rest", std::fabs(std::sin(b.q_arm(4))));
  LIEACT_CHECK(std::fabs(std::sin(b.q_arm(4))) > 0.02);
  LIEACT_CHECK(chk.inside);
  LIEACT_CHECK_LE(chk.worst_v, 1.0 + 1e-9);
  // After a reset, moving away from the singularity is allowed.
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  LIEACT_CHECK(t.push_command(absolute(ready, b.now)));
  b.clear_log();
  for (int k = 0; k < 2000 && t.state() != State::Holding; ++k) b.cycle();
  if (t.state() != State::Holding) b.dump();
  LIEACT_CHECK(t.state() == State::Holding);
  LIEACT_CHECK(!b.saw(State::ProtectiveStop, Reason::SingularityAhead));
}

LIEACT_TEST(control_joint_limit_ahead_stops_before_the_limit) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.model.limits.upper(0) = cfg.model.ready(0) + 0.15;
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.cycle();
  // Turning the base: rotate the target about the base z axis by 0.6 rad (joint 1 would need +0.6).
  Twist<double> x = Twist<double>::Zero();
  x(2) = 0.45;
  wire::Command<double> rel = simple<double>(CommandKind::RelativeTarget, b.now);
  rel.increment = x;
  LIEACT_CHECK(t.push_command(rel));
  double q0_max = -10.0;
  for (int k = 0; k < 1500; ++k) {
    b.cycle();
    if (b.q_arm(0) > q0_max) q0_max = b.q_arm(0);
    if (b.out->status.state == wire::WireState::Stopped) break;
  }
  // With the joint filter (the default) the reference joints stop before the margin and the
  // look-ahead counts the filtered joint's own braking distance (docs/control.md); the joint
  // brakes at its own acceleration / jerk limits, may pass the reference's rest position a
  // little and comes back to it (measured: 4.3e-3 rad past it, peak 0.078 rad inside the
  // limit). The hard limit always holds; the rest position keeps half the margin; the
  // overshoot of the peak over the rest position stays below the margin.
  const double q_rest = b.q_arm(0);
  lieact::test::print_value("joint limit: max q1 - upper", q0_max - cfg.model.limits.upper(0));
  lieact::test::print_value("joint limit: rest q1 - upper", q_rest - cfg.model.limits.upper(0));
  lieact::test::print_value("joint limit: peak past the rest position (rad)", q0_max - q_rest);
  LIEACT_CHECK(b.out->status.state == wire::WireState::Stopped);
  LIEACT_CHECK(b.saw(State::ProtectiveStop, Reason::JointLimit));
  LIEACT_CHECK((t.faults() & wire::fault::kJointLimit) != 0u);
  LIEACT_CHECK(q0_max < cfg.model.limits.upper(0));
  LIEACT_CHECK(q_rest < cfg.model.limits.upper(0) - 0.5 * cfg.joint_margin);
  LIEACT_CHECK(q0_max - q_rest < cfg.joint_margin);
}

LIEACT_TEST(control_joint_jog) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.cycle();
  const Vec q0 = b.q_arm;
  wire::Command<double> jog = simple<double>(CommandKind::JointJog, b.now);
  jog.joint_count = 6;
  jog.joint_velocity[4] = 0.5;
  jog.jog_duration = 400000000;  // 0.4 s -> +0.2 rad
  LIEACT_CHECK(t.push_command(jog));
  JointLimitCheck chk;
  for (int k = 0; k < 1000 && !(t.state() == State::Holding); ++k) {
    b.cycle();
    chk.add(b.out->q_command, cfg.model.limits, t.period_s());
  }
  LIEACT_CHECK(b.saw(State::Following, Reason::JointJog));
  if (!b.saw(State::Holding, Reason::JogFinished)) {
    b.dump();
    lieact::test::print_value("jog dq5", b.q_arm(4) - q0(4));
  }
  LIEACT_CHECK(b.saw(State::Holding, Reason::JogFinished));
  LIEACT_CHECK_NEAR(b.q_arm(4) - q0(4), 0.2, 1e-9);
  LIEACT_CHECK_NEAR(b.q_arm(0) - q0(0), 0.0, 1e-12);
  LIEACT_CHECK_LE(chk.worst_v, 1.0 + 1e-9);
  // Too fast, wrong count, zero duration: out of range.
  jog.stamp = b.now;
  jog.joint_velocity[4] = 10.0;
  LIEACT_CHECK(t.push_command(jog));
  jog.joint_velocity[4] = 0.1;
  jog.joint_count = 5;
  LIEACT_CHECK(t.push_command(jog));
  jog.joint_count = 6;
  jog.jog_duration = 0;
  LIEACT_CHECK(t.push_command(jog));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::OutOfRange) == 3u);
  // After the jog, Cartesian targets are accepted again from where the jog ended.
  LIEACT_CHECK(t.push_command(absolute(shifted(b.tool(), 0.0, 0.0, 0.02), b.now)));
  b.cycle();
  LIEACT_CHECK(t.state() == State::Following);
}

LIEACT_TEST(control_gripper_state_machine) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& t = fresh_task(cfg);
  Bench<double> b(t);
  b.gripper.valid = true;
  b.gripper.state = GripperDeviceState::Idle;
  b.gripper.width_um = 80000;
  b.cycle();
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Idle);
  LIEACT_CHECK_NEAR(b.out->status.gripper_width, 0.08, 1e-12);
  // Grip at 0.03 m with 20 N.
  wire::Command<double> g = simple<double>(CommandKind::Gripper, b.now);
  g.gripper_width = 0.03;
  g.gripper_force = 20.0;
  LIEACT_CHECK(t.push_command(g));
  b.cycle();
  LIEACT_CHECK(b.out->gripper.action == GripperAction::Grip);
  LIEACT_CHECK(b.out->gripper.width_um == 30000);
  LIEACT_CHECK(b.out->gripper.force_mN == 20000);
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Requested);
  b.gripper.state = GripperDeviceState::Moving;
  b.cycle();
  LIEACT_CHECK(b.out->gripper.action == GripperAction::None);  // one request, not repeated
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Moving);
  b.gripper.state = GripperDeviceState::Holding;
  b.gripper.width_um = 31000;
  b.cycle();
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Holding);
  b.gripper.state = GripperDeviceState::Lost;
  b.cycle();
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Lost);
  // Open (speed 0, force 0, width >= max): Open request; finishing within one cycle is seen.
  g.stamp = b.now;
  g.gripper_width = 0.085;
  g.gripper_force = 0.0;
  LIEACT_CHECK(t.push_command(g));
  b.gripper.state = GripperDeviceState::Idle;
  b.cycle();
  LIEACT_CHECK(b.out->gripper.action == GripperAction::Open);
  b.gripper.width_um = 85000;
  b.cycle();
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Idle);
  // Out of range width and force.
  g.stamp = b.now;
  g.gripper_width = 0.2;
  LIEACT_CHECK(t.push_command(g));
  g.gripper_width = 0.02;
  g.gripper_force = 1000.0;
  LIEACT_CHECK(t.push_command(g));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::OutOfRange) == 2u);
  // A move the device never reacts to: Fault after the timeout, latched until Reset.
  g.stamp = b.now;
  g.gripper_force = 0.0;
  g.gripper_speed = 0.05;
  g.gripper_width = 0.04;
  LIEACT_CHECK(t.push_command(g));
  b.cycle();
  LIEACT_CHECK(b.out->gripper.action == GripperAction::Move);
  LIEACT_CHECK(b.out->gripper.speed_um_s == 50000);
  b.run(static_cast<int>(cfg.gripper.timeout_ns / cfg.period_ns) + 1);
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Fault);
  LIEACT_CHECK((b.out->status.faults & wire::fault::kGripper) != 0u);
  LIEACT_CHECK(t.state() == State::Idle);  // the arm is not stopped by a gripper fault
  g.stamp = b.now;
  LIEACT_CHECK(t.push_command(g));
  b.cycle();
  LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  LIEACT_CHECK(t.push_command(simple<double>(CommandKind::Reset, b.now)));
  b.cycle();
  LIEACT_CHECK(b.out->gripper.action == GripperAction::Reset);
  LIEACT_CHECK(t.gripper_phase() == GripperPhase::Idle);
  LIEACT_CHECK((b.out->status.faults & wire::fault::kGripper) == 0u);
}

LIEACT_TEST(control_status_encodes_every_cycle) {
  Task<double>& t = fresh_task(ur5_config<double>());
  Bench<double> b(t);
  b.cycle();
  LIEACT_CHECK(t.push_command(absolute(shifted(b.tool(), 0.05, 0.05, 0.0), b.now)));
  std::uint8_t buf[wire::kMaxFrameSize];
  bool all = true;
  for (int k = 0; k < 200; ++k) {
    b.cycle();
    const wire::Encoded e = wire::encode_status(b.out->status, static_cast<std::uint32_t>(k), buf, sizeof buf);
    if (e.error != wire::WireError::None) all = false;
  }
  LIEACT_CHECK(all);
  LIEACT_CHECK(b.out->status.joint_count == 6u);
  const SE3<double> fk = t.config().model.chain.forward(b.q_arm);
  LIEACT_CHECK_NEAR((b.out->status.pose.translation() - fk.translation()).norm(), 0.0, 0.02);
}

namespace {
// The task without a gripper (Gripper = false, the production MXT images) beside the task
// with one that has no gripper feedback (the images' NoGripper before): the same set-points,
// states and reasons bit for bit every cycle; a Gripper command refused as UnknownKind
// (the task with a gripper takes it and faults the gripper after its timeout).
template <bool G>
using FloatTask = ControlTask<float, 6, 4, float, G>;

template <bool G>
FloatTask<G>& float_task(const ControlConfig<float, 6>& cfg) noexcept {
  alignas(FloatTask<G>) static unsigned char storage[sizeof(FloatTask<G>)];
  return *::new (static_cast<void*>(storage)) FloatTask<G>(cfg);
}
}  // namespace

LIEACT_TEST(control_task_without_gripper_is_the_task_bit_for_bit) {
  const ControlConfig<float, 6> cfg = ur5_config<float>();
  FloatTask<true>& with = float_task<true>(cfg);
  FloatTask<false>& without = float_task<false>(cfg);
  static_assert(FloatTask<true>::kHasGripper && !FloatTask<false>::kHasGripper);
  static_assert(sizeof(FloatTask<false>) < sizeof(FloatTask<true>));
  JointVector<float, 6> q = cfg.model.ready;
  TimeNs now = 1'000'000'000;
  bool gripper_faulted = false;
  for (int k = 0; k < 600; ++k) {
    CycleInput<float, 6> in;
    in.now = now;
    in.arm.time = now;
    in.arm.sequence = static_cast<std::uint32_t>(k + 1);
    in.arm.q = q;
    in.arm.qd.setZero();
    in.arm.fresh = in.arm.valid = true;
    if (k == 5) {
      const SE3<float> goal = shifted(cfg.model.chain.forward_tool(q), 0.05f, -0.03f, 0.02f);
      LIEACT_CHECK(with.push_command(absolute(goal, now)) && without.push_command(absolute(goal, now)));
    }
    if (k == 8) {
      wire::Command<float> g = simple<float>(CommandKind::Gripper, now);
      g.gripper_width = 0.03f;
      g.gripper_force = 20.0f;
      LIEACT_CHECK(with.push_command(g) && without.push_command(g));
    }
    const CycleOutput<float, 6>& a = with.cycle(in);
    const CycleOutput<float, 6>& b = without.cycle(in);
    LIEACT_CHECK(a.send_command == b.send_command && a.state == b.state && a.reason == b.reason);
    LIEACT_CHECK(std::memcmp(a.q_command.data(), b.q_command.data(), sizeof(float) * 6) == 0);
    LIEACT_CHECK(std::memcmp(&a.status.pose, &b.status.pose, sizeof a.status.pose) == 0);
    LIEACT_CHECK(b.gripper.action == GripperAction::None && b.status.gripper_width == 0.0f);
    LIEACT_CHECK((b.status.faults & wire::fault::kGripper) == 0u);
    if ((a.status.faults & wire::fault::kGripper) != 0u) gripper_faulted = true;
    if (a.send_command) q = a.q_command;
    now += cfg.period_ns;
  }
  LIEACT_CHECK(with.state() == State::Holding && without.state() == State::Holding);
  LIEACT_CHECK(gripper_faulted);  // no reaction of a gripper that is not there: its timeout
  LIEACT_CHECK(without.counters().count(Reject::UnknownKind) == 1u);
  LIEACT_CHECK(with.counters().commands_accepted == without.counters().commands_accepted + 1u);
  LIEACT_CHECK(without.gripper_phase() == GripperPhase::Unknown);
}
