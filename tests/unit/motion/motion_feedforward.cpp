/// Moving targets with velocity feed-forward (set_target(pose, twist), issue 5): a target at
/// constant velocity is tracked with zero steady-state error within a stated time; reversals
/// and jumps of a moving target keep every limit (finite differences of the emitted poses,
/// never the generator's state); a target faster than the limits is followed at the limit;
/// joint mode likewise.

#include "motion_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

/// A spatial twist whose target origin moves at `pdot` and rotates at `w` (base frame).
Twist<double> twist_of(const Vec3<double>& w, const Vec3<double>& pdot, const Vec3<double>& p) {
  Twist<double> t;
  t.head<3>() = w;
  t.tail<3>() = pdot - cross(w, p);
  return t;
}

}  // namespace

// Zero steady-state error: within 1e-9 m / 1e-9 rad of the moving target after at most
// t_bound = 4 s (worst measured 2.6 s at scale 10: see the printed value) and for the rest of
// the run (targets at 0.05-0.8 V starting 0.2 m / 0.4 rad away).
LIEACT_TEST(motion_feedforward_constant_velocity_zero_lag) {
  Rng rng = rng_for(611);
  const int n = cases(20, 2);
  double worst_t = 0;
  double worst_err = 0;
  for (int c = 0; c < n; ++c) {
    const SE3<double> start = random_pose(rng, SE3<double>());
    const Vec3<double> pdot = unit3(rng) * kLim.v_lin * rng.uniform(0.05, 0.8);
    const Vec3<double> w = unit3(rng) * kLim.v_ang * rng.uniform(0.05, 0.8);
    const SE3<double> t0(SO3<double>::exp(Vec3<double>(0.4 * unit3(rng))) * start.rotation(),
                         Vec3<double>(start.translation() + 0.2 * unit3(rng)));
    MotionGenerator<double> g(kLim, kT, start);
    // Set once: the generator extrapolates the target.
    g.set_target(t0, twist_of(w, pdot, t0.translation()));
    LIEACT_CHECK(g.target_moving());
    FdChecker fd(kLim, kT, start);
    int k_in = -1;
    const int steps = 6000;
    for (int k = 1; k <= steps; ++k) {
      const MotionSample<double> s = g.step();
      fd.add(s.pose);
      LIEACT_CHECK(!s.reached);
      // The analytic target at this sample.
      const SE3<double> tk(SO3<double>::exp(Vec3<double>(k * kT * w)) * t0.rotation(),
                           Vec3<double>(t0.translation() + k * kT * pdot));
      const bool in = lin_err(s.pose, tk) <= 1e-9 && ang_err(s.pose, tk) <= 1e-9;
      if (in && k_in < 0) k_in = k;
      if (!in) k_in = -1;
      if (k > 4000) worst_err = std::fmax(worst_err, std::fmax(lin_err(s.pose, tk), ang_err(s.pose, tk)));
    }
    LIEACT_CHECK(k_in > 0);
    worst_t = std::fmax(worst_t, k_in < 0 ? 1e9 : k_in * kT);
    LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
    // Velocity matches the target's (the emitted twist is the target twist).
    LIEACT_CHECK_LE((g.twist() - g.target_twist()).norm(), 1e-9);
  }
  lieact::test::print_value("motion feed-forward: worst time to 1e-9 of a constant-velocity target [s]", worst_t);
  lieact::test::print_value("motion feed-forward: worst error after 4 s [m or rad]", worst_err);
  LIEACT_CHECK_LE(worst_t, 4.0);
  LIEACT_CHECK_LE(worst_err, 1e-9);
}

// The control task's use: the target pose and twist refreshed every cycle (here from the same
// analytic trajectory) give the same tracking as a target set once.
LIEACT_TEST(motion_feedforward_refreshed_every_cycle) {
  const SE3<double> start;
  const Vec3<double> pdot(0.3, -0.2, 0.1);
  const Vec3<double> w(0.0, 0.0, 0.5);
  const SE3<double> t0(SO3<double>(), Vec3<double>(0.25, 0.1, -0.05));
  MotionGenerator<double> g(kLim, kT, start);
  FdChecker fd(kLim, kT, start);
  double err = 1;
  for (int k = 0; k < 4000; ++k) {
    const SE3<double> tk(SO3<double>::exp(Vec3<double>(k * kT * w)) * t0.rotation(),
                         Vec3<double>(t0.translation() + k * kT * pdot));
    g.set_target(tk, twist_of(w, pdot, tk.translation()));
    const MotionSample<double> s = g.step();
    fd.add(s.pose);
    const SE3<double> tn(SO3<double>::exp(Vec3<double>((k + 1) * kT * w)) * t0.rotation(),
                         Vec3<double>(t0.translation() + (k + 1) * kT * pdot));
    err = std::fmax(lin_err(s.pose, tn), ang_err(s.pose, tn));
  }
  lieact::test::print_value("motion feed-forward: error after 4 s, refreshed every cycle", err);
  LIEACT_CHECK_LE(err, 1e-9);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
}

// A moving target that reverses its velocity, then jumps to a new pose with a new velocity,
// then stops (static target): limits hold throughout, each moving phase converges again,
// and the final static target is reached and held.
LIEACT_TEST(motion_feedforward_reversal_and_jump) {
  Rng rng = rng_for(612);
  const int n = cases(20, 2);
  for (int c = 0; c < n; ++c) {
    const SE3<double> start = random_pose(rng, SE3<double>());
    MotionGenerator<double> g(kLim, kT, start);
    FdChecker fd(kLim, kT, start);
    // Up to 0.7 V: catching up a lag needs speed above the target's (phases of 6 s).
    const Vec3<double> pdot = unit3(rng) * kLim.v_lin * rng.uniform(0.1, 0.7);
    const Vec3<double> w = unit3(rng) * kLim.v_ang * rng.uniform(0.1, 0.7);
    g.set_target(start, twist_of(w, pdot, start.translation()));
    for (int k = 0; k < 6000; ++k) fd.add(g.step().pose);
    LIEACT_CHECK_LE(lin_err(g.pose(), g.target()), 1e-9);
    // Reversal (eq. 4.44's worst case, now of the velocity too).
    const SE3<double> here = g.target();
    g.set_target(here, twist_of(Vec3<double>(-w), Vec3<double>(-pdot), here.translation()));
    for (int k = 0; k < 6000; ++k) fd.add(g.step().pose);
    LIEACT_CHECK_LE(lin_err(g.pose(), g.target()), 1e-9);
    LIEACT_CHECK_LE(ang_err(g.pose(), g.target()), 1e-9);
    // Jump to a random pose moving with a random velocity.
    const SE3<double> jump = random_pose(rng, g.pose());
    const Vec3<double> pdot2 = unit3(rng) * kLim.v_lin * rng.uniform(0.1, 0.9);
    const Vec3<double> w2 = unit3(rng) * kLim.v_ang * rng.uniform(0.1, 0.9);
    g.set_target(jump, twist_of(w2, pdot2, jump.translation()));
    // A jump of up to 50 m while the target keeps moving: give it the time of the distance.
    // The velocity change (up to 1.8 V relative) first carries the frame past the target;
    // it comes back at the speed the goal leaves its axis: a part off its line runs the
    // per-axis law, whose share c_i V on an axis with goal speed u_i exceeds |u_i| by as
    // little as 3.4 % of V at |u| = 0.9 V (docs/motion.md). Measured over seeds 1-40: at
    // most 13 s; the ball law of the along/cross-track decomposition needed 6 s.
    const double d = lin_err(g.pose(), jump);
    const int kmax = 20000 + static_cast<int>(3.0 * d / (kLim.v_lin * 0.1) / kT);
    int k = 0;
    for (; k < kmax; ++k) {
      fd.add(g.step().pose);
      if (lin_err(g.pose(), g.target()) <= 1e-9 && ang_err(g.pose(), g.target()) <= 1e-9) break;
    }
    LIEACT_CHECK(k < kmax);
    // Target stops: reached and held.
    const SE3<double> fin = g.target();
    g.set_target(fin);
    LIEACT_CHECK(!g.target_moving());
    int r = 0;
    for (; r < 20000; ++r) {
      const MotionSample<double> s = g.step();
      fd.add(s.pose);
      if (s.reached) break;
    }
    LIEACT_CHECK(r < 20000);
    LIEACT_CHECK_LE(lin_err(g.pose(), fin), g.reach_tolerance_lin());
    LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  }
}

// A target faster than the velocity limits (and one under a lowered speed override): the
// generator follows at the limit, never above it.
LIEACT_TEST(motion_feedforward_faster_than_limits) {
  const SE3<double> start;
  MotionGenerator<double> g(kLim, kT, start);
  FdChecker fd(kLim, kT, start);
  const Vec3<double> pdot(1.5 * kLim.v_lin, 0, 0);
  const Vec3<double> w(0, 0, 1.5 * kLim.v_ang);
  g.set_target(SE3<double>(SO3<double>(), Vec3<double>(0, 0.1, 0)), twist_of(w, pdot, Vec3<double>(0, 0.1, 0)));
  for (int k = 0; k < 3000; ++k) fd.add(g.step().pose);
  LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
  LIEACT_CHECK_NEAR(g.origin_velocity().norm(), kLim.v_lin, 1e-3);  // at the limit, not above
  // Override 0.5: a target at 0.8 V is followed at 0.5 V; back to 1: it catches up.
  MotionGenerator<double> h(kLim, kT, start);
  FdChecker fh(kLim, kT, start);
  const Vec3<double> slow(0.8 * kLim.v_lin, 0, 0);
  h.set_target(start, twist_of(Vec3<double>::Zero(), slow, start.translation()));
  h.set_speed_override(0.5);
  for (int k = 0; k < 2000; ++k) fh.add(h.step().pose);
  LIEACT_CHECK_LE(h.origin_velocity().norm(), 0.5 * kLim.v_lin * (1 + 1e-9));
  h.set_speed_override(1.0);
  for (int k = 0; k < 6000; ++k) fh.add(h.step().pose);
  LIEACT_CHECK_LE(lin_err(h.pose(), h.target()), 1e-9);
  LIEACT_CHECK_LE(fh.worst(), 1.0 + 1e-9);
  // Protective stop ends the velocity reference; the target freezes.
  h.protective_stop();
  LIEACT_CHECK(!h.target_moving());
  const SE3<double> frozen = h.target();
  for (int k = 0; k < 2000 && !h.at_rest(); ++k) fh.add(h.step().pose);
  LIEACT_CHECK(h.at_rest());
  LIEACT_CHECK(h.target().translation() == frozen.translation());
  LIEACT_CHECK_LE(fh.worst(), 1.0 + 1e-9);
}

// Joint mode: a constant joint-velocity target is tracked with zero lag within 3 s.
LIEACT_TEST(motion_feedforward_joint_mode) {
  Rng rng = rng_for(613);
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const int n = cases(20, 2);
  for (int c = 0; c < n; ++c) {
    std::array<motion::AxisLimits<double>, 6> jl;
    for (auto& l : jl) l = {log_uniform(rng, 0.5, 3), log_uniform(rng, 2, 20), log_uniform(rng, 20, 400)};
    Vec6 q0, q1, qd;
    for (int j = 0; j < 6; ++j) {
      q0(j) = rng.uniform(-2, 2);
      q1(j) = q0(j) + rng.uniform(-0.3, 0.3);
      qd(j) = jl[static_cast<std::size_t>(j)].v * rng.uniform(-0.8, 0.8);
    }
    JointMotionGenerator<double, 6> g(jl, kT, q0);
    g.set_target(q1, qd);
    Vec6 prev = q0, pv = Vec6::Zero(), pa = Vec6::Zero();
    double worst = 0;
    int k_in = -1;
    for (int k = 1; k <= 4000; ++k) {
      const JointSample<double, 6> s = g.step();
      const Vec6 v = (s.q - prev) / kT, a = (v - pv) / kT, jk = (a - pa) / kT;
      for (int j = 0; j < 6; ++j) {
        const auto& l = jl[static_cast<std::size_t>(j)];
        worst = std::fmax(worst, std::fabs(v(j)) / l.v);
        if (k > 1) worst = std::fmax(worst, std::fabs(a(j)) / l.a);
        if (k > 2) worst = std::fmax(worst, (std::fabs(jk(j)) - 1e-5) / l.j);
      }
      const Vec6 tk = q1 + (k * kT) * qd;
      const bool in = (s.q - tk).cwiseAbs().maxCoeff() <= 1e-9;
      if (in && k_in < 0) k_in = k;
      if (!in) k_in = -1;
      prev = s.q;
      pv = v;
      pa = a;
    }
    LIEACT_CHECK(k_in > 0 && k_in * kT <= 3.0);
    LIEACT_CHECK_LE(worst, 1.0 + 1e-9);
  }
}

// Float: the same constant-velocity tracking converges to the float resolution.
LIEACT_TEST(motion_feedforward_float) {
  const MotionLimits<float> lf{1.0f, 4.0f, 40.0f, 2.0f, 8.0f, 80.0f};
  MotionGenerator<float> g(lf, 1e-3f, SE3<float>());
  Twist<float> tw;
  tw << 0.0f, 0.0f, 0.4f, 0.3f, -0.2f, 0.1f;
  const SE3<float> t0(SO3<float>(), Vec3<float>(0.2f, 0.1f, 0.0f));
  g.set_target(t0, tw);
  for (int k = 0; k < 4000; ++k) g.step();
  const float el = (g.pose().translation() - g.target().translation()).norm();
  const float ea = (g.target().rotation() * g.pose().rotation().inverse()).log().norm();
  lieact::test::print_value("motion feed-forward float: error after 4 s [m]", el);
  LIEACT_CHECK_LE(el, 64 * 1.2e-7 * 2);
  LIEACT_CHECK_LE(ea, 64 * 1.2e-7 * 4);
}
