/// Joint-limit rescaling (closed-form cases and a seeded fuzz of the invariants) and
/// incremental FK against absolute FK over 10^5 cycles.
#include "kinematics_support.hpp"

#include <lieact/kinematics/incremental.hpp>
#include <lieact/kinematics/limits.hpp>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

JointLimits<double, 6> simple_limits() {
  JointLimits<double, 6> l;
  l.lower = JointVector<double, 6>::Constant(-1.0);
  l.upper = JointVector<double, 6>::Constant(1.0);
  l.velocity = JointVector<double, 6>::Constant(2.0);
  l.acceleration = JointVector<double, 6>::Constant(10.0);
  l.jerk = JointVector<double, 6>::Constant(1000.0);
  return l;
}

}  // namespace

LIEACT_TEST(limits_velocity_rescales_keeping_direction) {
  JointLimits<double, 6> l = simple_limits();
  l.acceleration = JointVector<double, 6>::Constant(1e3);
  l.jerk = JointVector<double, 6>::Constant(1e6);
  JointState<double, 6> st;
  st.qd = JointVector<double, 6>::Constant(0.0);
  st.qd(2) = 1.9;  // moving at 1.9 rad/s already: acceleration allows up to 1.9 + 10 * dt
  const double dt = 0.01;
  JointVector<double, 6> dq = JointVector<double, 6>::Zero();
  dq(2) = 0.03;  // 3 rad/s requested
  dq(4) = -0.01;
  const LimitScale<double> s = limit_scale(l, st, dq, dt);
  LIEACT_CHECK(s.error == KinError::None && s.feasible);
  LIEACT_CHECK_NEAR(s.scale, 2.0 * dt / 0.03, 1e-15);  // velocity binds
  LIEACT_CHECK(s.joint == 2 && s.binding == LimitKind::Velocity);
  // Position: 0.05 rad of room, increment 0.1 -> half of it.
  l = simple_limits();
  JointState<double, 6> st2;
  st2.q(1) = 0.95;
  st2.qd(1) = 5.0;  // (fictitious) so that acceleration does not bind
  JointLimits<double, 6> l2 = l;
  l2.velocity(1) = 100.0;
  l2.acceleration(1) = 1e6;
  l2.jerk(1) = 1e9;
  JointVector<double, 6> dq2 = JointVector<double, 6>::Zero();
  dq2(1) = 0.1;
  const LimitScale<double> p = limit_scale(l2, st2, dq2, dt);
  LIEACT_CHECK_NEAR(p.scale, 0.5, 1e-12);
  LIEACT_CHECK(p.binding == LimitKind::Position && p.joint == 1);
  // Within all limits: s = 1, no binding.
  JointVector<double, 6> dq3 = JointVector<double, 6>::Constant(0.0001);
  const LimitScale<double> f = limit_scale(l, JointState<double, 6>{}, dq3, dt);
  LIEACT_CHECK(f.scale == 1.0 && f.joint == -1 && f.binding == LimitKind::None && f.feasible);
}

LIEACT_TEST(limits_acceleration_and_jerk) {
  const JointLimits<double, 6> l = simple_limits();
  const double dt = 0.01;
  // From rest, acceleration allows |qd| <= 10 dt = 0.1 rad/s -> dq <= 0.001; jerk allows
  // |qdd| <= 1000 dt = 10 -> the same bound here.
  JointVector<double, 6> dq = JointVector<double, 6>::Zero();
  dq(0) = 0.004;
  const LimitScale<double> s = limit_scale(l, JointState<double, 6>{}, dq, dt);
  LIEACT_CHECK(s.feasible);
  LIEACT_CHECK_NEAR(s.scale, 0.25, 1e-12);
  LIEACT_CHECK(s.binding == LimitKind::Acceleration || s.binding == LimitKind::Jerk);
  // Moving at 2 rad/s and asked to reverse: no scale of the reversed direction meets the
  // acceleration limit -> infeasible, reported, and s = 0 (hard limits still hold).
  JointState<double, 6> st;
  st.qd(0) = 2.0;
  dq(0) = -0.01;
  const LimitScale<double> r = limit_scale(l, st, dq, dt);
  LIEACT_CHECK(!r.feasible && r.binding == LimitKind::Acceleration && r.joint == 0);
  LIEACT_CHECK_NEAR(r.scale, 0.0, 1e-6);
}

LIEACT_TEST(limits_bad_input) {
  JointLimits<double, 6> l = simple_limits();
  JointVector<double, 6> dq = JointVector<double, 6>::Zero();
  LIEACT_CHECK(limit_scale(l, JointState<double, 6>{}, dq, 0.0).error == KinError::BadArgument);
  dq(3) = __builtin_nan("");
  const LimitScale<double> s = limit_scale(l, JointState<double, 6>{}, dq, 0.01);
  LIEACT_CHECK(s.error == KinError::NonFinite && s.scale == 0.0);
  LIEACT_CHECK(l.validate() == KinError::None);
  l.lower(2) = 2.0;
  LIEACT_CHECK(l.validate() == KinError::BadLimits);
  l = simple_limits();
  l.jerk(5) = 0.0;
  LIEACT_CHECK(l.validate() == KinError::BadLimits);
  l.jerk(5) = __builtin_inf();
  LIEACT_CHECK(l.validate() == KinError::NonFinite);
}

/// Random walks of requested increments (including jumps, zeros, reversals): position and
/// velocity are never exceeded; acceleration and jerk hold whenever the report says feasible.
LIEACT_TEST(limits_fuzz_invariants) {
  Rng rng = lieact::test::rng_for(4401);
  const RobotModel<double, 6> m = models::rv6s<double>();
  const double dt = 0.00711;  // MXT cycle of the RV-6S (thesis 4.1.1)
  JointState<double, 6> st;
  st.q = m.ready;
  int infeasible = 0;
  double worst_v = 0, worst_a = 0, worst_j = 0;
  const int n = cases(20000, 500);
  JointVector<double, 6> dq_req = JointVector<double, 6>::Zero();
  for (int c = 0; c < n; ++c) {
    const std::uint32_t kind = rng.below(10);
    if (kind == 0) dq_req.setZero();
    else if (kind == 1) dq_req = -dq_req;
    else if (kind < 4)
      for (int i = 0; i < 6; ++i) dq_req(i) = rng.uniform(-1, 1) * m.limits.velocity(i) * dt * 3;
    const LimitScale<double> s = limit_scale(m.limits, st, dq_req, dt);
    LIEACT_CHECK(s.error == KinError::None && s.scale >= 0 && s.scale <= 1);
    const JointState<double, 6> before = st;
    st.advance(s.scale * dq_req, dt);
    for (int i = 0; i < 6; ++i) {
      LIEACT_CHECK(st.q(i) >= m.limits.lower(i) - 1e-12 && st.q(i) <= m.limits.upper(i) + 1e-12);
      worst_v = std::max(worst_v, std::fabs(st.qd(i)) / m.limits.velocity(i));
      if (s.feasible) {
        worst_a = std::max(worst_a, std::fabs(st.qdd(i)) / m.limits.acceleration(i));
        worst_j = std::max(worst_j, std::fabs((st.qdd(i) - before.qdd(i)) / dt) / m.limits.jerk(i));
      }
    }
    if (!s.feasible) ++infeasible;
  }
  lieact::test::print_value("cycles", n);
  lieact::test::print_value("infeasible (reported) cycles", infeasible);
  lieact::test::print_value("max |qd| / v_max", worst_v);
  lieact::test::print_value("max |qdd| / a_max (feasible cycles)", worst_a);
  lieact::test::print_value("max |jerk| / j_max (feasible cycles)", worst_j);
  LIEACT_CHECK_LE(worst_v, 1.0 + 1e-9);
  LIEACT_CHECK_LE(worst_a, 1.0 + 1e-9);
  LIEACT_CHECK_LE(worst_j, 1.0 + 1e-9);
}

/// 10^5 cycles of incremental FK (random smooth joint motion within limits) against absolute FK.
template <typename S>
void incremental_run(std::uint64_t salt, int rederive, double tol, const char* label) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<S, 6> m = models::ur5<S>();
  JointVector<S, 6> q0 = m.ready;
  IncrementalFk<S, 6> inc(m.chain, q0, 64, rederive);
  const int n = cases(100000, 2000);
  double worst = 0, worst_j = 0;
  JointVector<double, 6> phase, freq;
  for (int i = 0; i < 6; ++i) {
    phase(i) = rng.uniform(0, 6.28);
    freq(i) = rng.uniform(0.2, 1.5);
  }
  const double dt = 0.004;
  for (int c = 0; c < n; ++c) {
    JointVector<S, 6> dq;
    for (int i = 0; i < 6; ++i)
      dq(i) = static_cast<S>(0.8 * dt * std::cos(freq(i) * c * dt + phase(i)));  // |qd| <= 0.8 rad/s
    inc.step(dq);
    if (c % 97 == 0 || c == n - 1) {
      worst = std::max(worst, max_abs(inc.base_T_flange().matrix() - m.chain.forward(inc.q()).matrix()));
      worst_j = std::max(worst_j, max_abs(inc.spatial_jacobian() - m.chain.spatial_jacobian(inc.q())));
    }
  }
  lieact::test::print(label);
  lieact::test::print_value("  cycles", n);
  lieact::test::print_value("  max |T_incremental - T_absolute|", worst);
  lieact::test::print_value("  max |J_incremental - J_absolute|", worst_j);
  LIEACT_CHECK_LE(worst, tol);
  LIEACT_CHECK_LE(worst_j, tol);
}

LIEACT_TEST(incremental_fk_matches_absolute) {
  incremental_run<double>(4410, 0, 1e-11, "double, renormalised every 64 cycles, never re-derived");
  incremental_run<float>(4411, 1000, 2e-4, "float, re-derived every 1000 cycles");
}
