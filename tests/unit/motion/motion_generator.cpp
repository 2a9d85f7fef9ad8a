/// The SE(3) and joint-space generators: checked construction, synchronised arrival, the
/// spatial twist convention (eq. 4.21, corrected), tool-frame targets, state injection, speed
/// override, protective stop, determinism. Limits are always checked by finite differences of
/// the emitted poses (FdChecker), never by the generator's own state.

#include "motion_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

/// Runs to `reached` (or max_steps) with the FD checker; returns the step count.
int run_to_reach(MotionGenerator<double>& g, FdChecker& fd, int max_steps) {
  for (int k = 1; k <= max_steps; ++k) {
    const MotionSample<double> s = g.step();
    fd.add(s.pose);
    if (s.reached) return k;
  }
  return -1;
}

}  // namespace

LIEACT_TEST(motion_checked_construction_refuses_bad_input) {
  const SE3<double> id;
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, kT, id).ok());
  MotionLimits<double> bad = kLim;
  bad.j_ang = 0.0;
  LIEACT_CHECK(MotionGenerator<double>::create(bad, kT, id).error == MotionError::NonPositiveLimit);
  bad = kLim;
  bad.v_lin = -1.0;
  LIEACT_CHECK(MotionGenerator<double>::create(bad, kT, id).error == MotionError::NonPositiveLimit);
  bad = kLim;
  bad.a_lin = std::nan("");
  LIEACT_CHECK(MotionGenerator<double>::create(bad, kT, id).error == MotionError::NonFinite);
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, 0.0, id).error == MotionError::NonPositivePeriod);
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, INFINITY, id).error == MotionError::NonFinite);
  // More than 1 rad of rotation per period at the angular velocity limit (v_ang = 2 rad/s).
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, 0.5, id).ok());
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, 0.51, id).error == MotionError::BadArgument);
  const SE3<double> nan_pose(SO3<double>(), Vec3<double>(std::nan(""), 0, 0));
  LIEACT_CHECK(MotionGenerator<double>::create(kLim, kT, nan_pose).error == MotionError::NonFinite);
  MotionGenerator<double> g(kLim, kT, id);
  LIEACT_CHECK(g.set_target_checked(nan_pose) == MotionError::NonFinite);
  LIEACT_CHECK(g.set_speed_override_checked(1.5) == MotionError::BadArgument);
  LIEACT_CHECK(g.set_speed_override_checked(0.5) == MotionError::None);
  std::array<motion::AxisLimits<double>, 6> jl;
  jl.fill({1.0, 1.0, 1.0});
  LIEACT_CHECK((JointMotionGenerator<double, 6>::create(jl, kT, Eigen::Matrix<double, 6, 1>::Zero()).ok()));
  jl[3].a = 0.0;
  LIEACT_CHECK((JointMotionGenerator<double, 6>::create(jl, kT, Eigen::Matrix<double, 6, 1>::Zero()).error ==
                MotionError::NonPositiveLimit));
}

LIEACT_TEST(motion_static_target_reached_synchronised_and_held) {
  Rng rng = rng_for(601);
  const int n = cases(40, 2);
  for (int i = 0; i < n; ++i) {
    const SE3<double> start = random_pose(rng, SE3<double>());
    SE3<double> goal = start;
    while (lin_err(goal, start) < 0.05 || ang_err(goal, start) < 0.05) goal = random_pose(rng, start);
    MotionGenerator<double> g(kLim, kT, start);
    g.set_target(goal);
    FdChecker fd(kLim, kT, start);
    // Synchronisation: record when each part comes within 1e-6 of its goal.
    int k_lin = -1, k_ang = -1, k = 0;
    for (k = 1; k < 100000; ++k) {
      const MotionSample<double> s = g.step();
      fd.add(s.pose);
      if (k_lin < 0 && lin_err(s.pose, goal) < 1e-6) k_lin = k;
      if (k_ang < 0 && ang_err(s.pose, goal) < 1e-6) k_ang = k;
      if (s.reached) break;
    }
    LIEACT_CHECK(k < 100000);
    LIEACT_CHECK_LE(std::abs(k_lin - k_ang), 0.02 * k + 3);  // arrive together
    LIEACT_CHECK_LE(lin_err(g.pose(), goal), g.reach_tolerance_lin());
    LIEACT_CHECK_LE(ang_err(g.pose(), goal), g.reach_tolerance_ang() * 4);
    // Held at rest: more steps emit the same pose and a zero twist.
    const SE3<double> held = g.pose();
    for (int h = 0; h < 10; ++h) {
      const MotionSample<double> s = g.step();
      fd.add(s.pose);
      LIEACT_CHECK(s.reached);
      LIEACT_CHECK(s.pose.translation() == held.translation());
      LIEACT_CHECK(s.twist.isZero(0.0));
    }
    LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  }
}

LIEACT_TEST(motion_twist_is_spatial) {
  // v = p_dot - w x p (eq. 4.21, corrected): the velocity of the point at the base origin. Compared
  // with the finite-difference spatial twist log(T_k+1 T_k^-1)/T (eq. 4.5, corrected) at mid-step.
  const SE3<double> start(SO3<double>::exp(Vec3<double>(0.3, -0.2, 0.1)), Vec3<double>(0.5, 0.4, 0.3));
  const SE3<double> goal(SO3<double>::exp(Vec3<double>(-0.5, 0.6, 0.9)), Vec3<double>(-0.2, 0.7, 0.1));
  MotionGenerator<double> g(kLim, kT, start);
  g.set_target(goal);
  SE3<double> prev = start;
  Twist<double> prev_twist = Twist<double>::Zero();
  for (int k = 0; k < 600; ++k) {
    const MotionSample<double> s = g.step();
    const Twist<double> fd = (s.pose * prev.inverse()).log() / kT;
    const Twist<double> mid = 0.5 * (s.twist + prev_twist);
    LIEACT_CHECK_LE((fd - mid).norm(), 0.05 * (1.0 + mid.norm()) * 1e-1 + 5e-3);
    prev = s.pose;
    prev_twist = s.twist;
  }
}

LIEACT_TEST(motion_tool_frame_target) {
  // The generator drives whatever frame it is given: a tool frame flange_T_tool is driven by
  // giving it base_T_tool poses; the flange pose follows as base_T_tool * tool_T_flange.
  const SE3<double> flange_T_tool(SO3<double>::exp(Vec3<double>(0, 0.4, 0)), Vec3<double>(0, 0, 0.15));
  const SE3<double> base_T_flange0(SO3<double>(), Vec3<double>(0.4, 0, 0.5));
  const SE3<double> base_T_tool0 = base_T_flange0 * flange_T_tool;
  const SE3<double> base_T_tool1(SO3<double>::exp(Vec3<double>(0.2, 0, 0.3)), Vec3<double>(0.3, 0.2, 0.4));
  MotionGenerator<double> g(kLim, kT, base_T_tool0);
  g.set_target(base_T_tool1);
  FdChecker fd(kLim, kT, base_T_tool0);
  LIEACT_CHECK(run_to_reach(g, fd, 100000) > 0);
  LIEACT_CHECK_LE(lin_err(g.pose(), base_T_tool1), 1e-12);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
}

LIEACT_TEST(motion_state_injection_and_override_keep_continuity) {
  const SE3<double> start;
  const SE3<double> goal(SO3<double>::exp(Vec3<double>(0, 0, 2.5)), Vec3<double>(1.5, -0.5, 0.2));
  MotionGenerator<double> g(kLim, kT, start);
  g.set_target(goal);
  FdChecker fd(kLim, kT, start);
  for (int k = 0; k < 400; ++k) fd.add(g.step().pose);
  // Override to 0.3 then back to 1: velocity and acceleration continuous (FD checker keeps
  // running across the change), the lowered speed is reached and respected.
  g.set_speed_override(0.3);
  for (int k = 0; k < 800; ++k) fd.add(g.step().pose);
  LIEACT_CHECK_LE(g.origin_velocity().norm(), 0.3 * kLim.v_lin * (1 + 1e-9));
  g.set_speed_override(1.0);
  for (int k = 0; k < 100; ++k) fd.add(g.step().pose);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  // Inject the state the generator has (as an arm that followed exactly would report it):
  // the emitted poses stay continuous to the third difference and reach the goal.
  g.inject_state(g.pose(), g.twist(), g.acceleration());
  LIEACT_CHECK(run_to_reach(g, fd, 100000) > 0);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  // A slightly different injected state (the arm lagged): own state stays within limits.
  MotionGenerator<double> lag(kLim, kT, start);
  lag.set_target(goal);
  for (int k = 0; k < 300; ++k) lag.step();
  Twist<double> tw = lag.twist();
  tw.tail<3>() *= 0.9;
  lag.inject_state(lag.pose(), tw, lag.acceleration());
  Vec3<double> a_prev = lag.acceleration().tail<3>();
  for (int k = 0; k < 3000; ++k) {
    lag.step();
    const Vec3<double> a = lag.acceleration().tail<3>();
    LIEACT_CHECK_LE((a - a_prev).norm() / kT, kLim.j_lin * (1 + 1e-9));
    LIEACT_CHECK_LE(a.norm(), kLim.a_lin * (1 + 1e-9));
    LIEACT_CHECK_LE(lag.origin_velocity().norm(), kLim.v_lin * (1 + 1e-9));
    a_prev = a;
  }
  // Injection of a state beyond the limits: jerk and acceleration stay bounded while the
  // velocity comes back inside.
  MotionGenerator<double> h(kLim, kT, start);
  h.set_target(goal);
  Twist<double> fast = Twist<double>::Zero();
  fast(3) = 2.0 * kLim.v_lin;
  h.inject_state(start, fast, Twist<double>::Zero());
  double max_a = 0;
  for (int k = 0; k < 5000; ++k) {
    h.step();
    max_a = std::fmax(max_a, h.acceleration().tail<3>().norm());
  }
  LIEACT_CHECK_LE(max_a, kLim.a_lin * (1 + 1e-12));
  LIEACT_CHECK_LE(h.origin_velocity().norm(), kLim.v_lin * (1 + 1e-12));
}

LIEACT_TEST(motion_protective_stop_is_fast_and_jerk_limited) {
  const SE3<double> start;
  const SE3<double> goal(SO3<double>::exp(Vec3<double>(0, 1.5, 0)), Vec3<double>(3, 0, 0));
  MotionGenerator<double> g(kLim, kT, start);
  g.set_target(goal);
  FdChecker fd(kLim, kT, start);
  for (int k = 0; k < 1500; ++k) fd.add(g.step().pose);  // cruising
  const double v0 = g.origin_velocity().norm();
  const double a0 = g.acceleration().tail<3>().norm();
  const double w0 = g.twist().head<3>().norm();
  g.protective_stop();
  int k = 0;
  for (k = 1; k < 10000 && !g.at_rest(); ++k) fd.add(g.step().pose);
  // Reference: time-optimal stop from (v0, a0 ~ 0) = the deceleration half of an S-ramp.
  const motion::AxisLimits<double> l{kLim.v_lin, kLim.a_lin, kLim.j_lin};
  auto t_stop = [](double v, double A, double J) {  // time-optimal stop from (v, 0)
    return v * J >= A * A ? A / J + v / A : 2.0 * std::sqrt(v / J);
  };
  const double t_ref = std::fmax(t_stop(v0, kLim.a_lin, kLim.j_lin), t_stop(w0, kLim.a_ang, kLim.j_ang));
  LIEACT_CHECK(a0 < 1e-6);
  LIEACT_CHECK_LE(k * kT, t_ref + 12 * kT);  // includes settling to |v| <= 64 eps J T^2
  LIEACT_CHECK(g.at_rest());
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  (void)l;
  // Stays at rest until resumed, then reaches the target.
  const SE3<double> rest = g.pose();
  for (int h = 0; h < 10; ++h) LIEACT_CHECK(g.step().pose.translation() == rest.translation());
  g.resume();
  LIEACT_CHECK(run_to_reach(g, fd, 100000) > 0);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
}

LIEACT_TEST(motion_deterministic_bit_identical) {
  Rng r1 = rng_for(602);
  Rng r2 = rng_for(602);
  MotionGenerator<double> a(kLim, kT, SE3<double>());
  MotionGenerator<double> b(kLim, kT, SE3<double>());
  for (int k = 0; k < 3000; ++k) {
    if (k % 7 == 0) a.set_target(random_pose(r1, SE3<double>()));
    if (k % 7 == 0) b.set_target(random_pose(r2, SE3<double>()));
    const MotionSample<double> sa = a.step();
    const MotionSample<double> sb = b.step();
    LIEACT_CHECK(sa.pose.matrix() == sb.pose.matrix());
    LIEACT_CHECK(sa.twist == sb.twist);
  }
}

LIEACT_TEST(motion_joint_mode_synchronised_within_limits) {
  Rng rng = rng_for(603);
  const int n = cases(30, 1);
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  double worst_spread = 0;
  for (int i = 0; i < n; ++i) {
    std::array<motion::AxisLimits<double>, 6> jl;
    for (auto& l : jl) l = {log_uniform(rng, 0.5, 3), log_uniform(rng, 2, 20), log_uniform(rng, 20, 400)};
    Vec6 q0, q1;
    for (int j = 0; j < 6; ++j) {
      q0(j) = rng.uniform(-2, 2);
      q1(j) = rng.uniform(-2, 2);
    }
    JointMotionGenerator<double, 6> g(jl, kT, q0);
    g.set_target(q1);
    Vec6 prev = q0, pv = Vec6::Zero(), pa = Vec6::Zero();
    double worst = 0;
    int arrive[6] = {-1, -1, -1, -1, -1, -1};
    int k = 0;
    for (k = 1; k < 100000; ++k) {
      const JointSample<double, 6> s = g.step();
      const Vec6 v = (s.q - prev) / kT, a = (v - pv) / kT, jk = (a - pa) / kT;
      for (int j = 0; j < 6; ++j) {
        const auto& l = jl[static_cast<std::size_t>(j)];
        worst = std::fmax(worst, std::fabs(v(j)) / l.v);
        if (k > 1) worst = std::fmax(worst, std::fabs(a(j)) / l.a);
        if (k > 2) worst = std::fmax(worst, (std::fabs(jk(j)) - 1e-5) / l.j);
        if (arrive[j] < 0 && std::fabs(s.q(j) - q1(j)) < 1e-6) arrive[j] = k;
      }
      prev = s.q;
      pv = v;
      pa = a;
      if (s.reached) break;
    }
    LIEACT_CHECK(k < 100000);
    LIEACT_CHECK_LE(worst, 1.0 + 1e-9);
    int lo = arrive[0], hi = arrive[0];
    for (int j : arrive) {
      lo = j < lo ? j : lo;
      hi = j > hi ? j : hi;
    }
    LIEACT_CHECK_LE(hi - lo, 0.08 * k + 5);  // time scaling synchronises up to the law's optimality gap
    worst_spread = std::fmax(worst_spread, (hi - lo) / static_cast<double>(k));
  }
  lieact::test::print_value("motion joint mode: worst arrival spread / motion time", worst_spread);
}
