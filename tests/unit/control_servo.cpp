/// The Cartesian servo (servo.hpp, docs/control.md "The Cartesian servo" and "Joint limits that
/// always hold"): its result values, and a seeded fuzz over the four shipped models checking
/// that every joint command keeps the model's own joint limits.
///
/// Fuzz (seeded, every limit checked by finite differences): per case a random model, period (1, 2, 4 ms), user Cartesian limits
/// (each of the six scaled by 0.3..3 from the model's own, so also far beyond what the joints
/// can follow), a random start inside the joint limits; then 400 cycles of random segments:
/// static targets, moving targets (with their twist), a target that jumps every cycle, random
/// protective stops, restarts while moving and resets at rest. Every command's finite
/// differences (velocity, acceleration, jerk over 1, 2, 3 periods; before the start and after
/// a reset the arm rests) are checked against the model's limits, ratio <= 1 + 1e-9, the
/// position inside [lower, upper], no NaN. Last a near static target (joints within 0.2 rad)
/// must be reached unless the look-ahead stopped for a singularity or a joint limit ahead.
/// CI: 16 cases per model (about 2 s); long run 25 000 per model (10^5 cases):
/// `build/host/tests/unit/test_control_servo scale=1563` (LIEACT_TEST_SCALE on the host);
/// seed with LIEACT_SEED.
#include <lieact/control/servo.hpp>
#include <lieact/kinematics/models/panda.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/test.hpp>

#include <cmath>

namespace {

using namespace lieact;
using namespace lieact::control;
using lieact::test::rng_for;
using lieact::test::Rng;

/// Worst ratios of the finite differences to the limits, and outcome counts.
struct Tally {
  double v = 0, a = 0, j = 0;
  double pos = 0;  ///< worst excursion beyond a position limit (rad; 0 = never)
  std::uint64_t nan = 0, commands = 0, cases = 0, reached = 0, guarded = 0, unreached = 0;
};

/// The last four command samples of the arm; restart() = at rest at q.
template <int N>
struct History {
  JointVector<double, N> q[4];
  void restart(const JointVector<double, N>& x) noexcept {
    for (auto& h : q) h = x;
  }
  void push(const JointVector<double, N>& x) noexcept {
    q[3] = q[2];
    q[2] = q[1];
    q[1] = q[0];
    q[0] = x;
  }
  bool at_rest() const noexcept { return q[0] == q[1] && q[1] == q[2] && q[2] == q[3]; }
};

template <int N>
void check_sample(const RobotModel<double, N>& m, History<N>& h, const JointVector<double, N>& q, double dt,
                  Tally& t) noexcept {
  ++t.commands;
  if (!q.allFinite()) {
    ++t.nan;
    return;
  }
  h.push(q);
  for (int i = 0; i < N; ++i) {
    const double v = (h.q[0](i) - h.q[1](i)) / dt;
    const double a = (h.q[0](i) - 2.0 * h.q[1](i) + h.q[2](i)) / (dt * dt);
    const double j = (h.q[0](i) - 3.0 * h.q[1](i) + 3.0 * h.q[2](i) - h.q[3](i)) / (dt * dt * dt);
    t.v = std::fmax(t.v, std::fabs(v) / m.limits.velocity(i));
    t.a = std::fmax(t.a, std::fabs(a) / m.limits.acceleration(i));
    t.j = std::fmax(t.j, std::fabs(j) / m.limits.jerk(i));
    t.pos = std::fmax(t.pos, std::fmax(q(i) - m.limits.upper(i), m.limits.lower(i) - q(i)));
  }
}

template <int N>
JointVector<double, N> random_inside(const RobotModel<double, N>& m, Rng& rng, const JointVector<double, N>& around,
                                     double spread, double keep) noexcept {
  JointVector<double, N> q;
  for (int i = 0; i < N; ++i) {
    const double lo = m.limits.lower(i) + keep;
    const double hi = m.limits.upper(i) - keep;
    q(i) = std::fmin(hi, std::fmax(lo, around(i) + rng.uniform(-spread, spread)));
  }
  return q;
}

template <int N>
void fuzz_case(const RobotModel<double, N>& m, Rng& rng, Tally& t) noexcept {
  using Servo = CartesianServo<double, N>;
  const TimeNs periods[3] = {1000000, 2000000, 4000000};
  const TimeNs period = periods[rng.below(3)];
  typename Servo::Config cfg = Servo::Config::for_model(m, period);
  double* lims[6] = {&cfg.motion.v_lin, &cfg.motion.a_lin, &cfg.motion.j_lin,
                     &cfg.motion.v_ang, &cfg.motion.a_ang, &cfg.motion.j_ang};
  for (double* l : lims) *l *= rng.uniform(0.3, 3.0);
  static Servo servo(Servo::Config::for_model(m));  // one per model type (large: static storage)
  servo = Servo(cfg);
  LIEACT_CHECK(servo.config_error() == ConfigError::None);
  const double dt = static_cast<double>(period) * 1e-9;
  JointVector<double, N> q = random_inside(m, rng, m.ready, 1.0, 0.3);
  servo.reset(q);
  History<N> h;
  h.restart(q);
  ServoInput<double> in;
  ServoOutput<double, N> out;
  in.target = m.chain.forward_tool(q);
  int mode = 0, left = 0;
  Twist<double> tw = Twist<double>::Zero();
  for (int k = 0; k < 400; ++k) {
    if (left-- <= 0) {
      mode = static_cast<int>(rng.below(3));  // 0 static, 1 moving, 2 jumping
      left = 10 + static_cast<int>(rng.below(140));
      in.target = m.chain.forward_tool(random_inside(m, rng, out.q.allFinite() && k > 0 ? out.q : q, 0.8, 0.05));
      tw.setZero();
      if (mode == 1) {
        for (int c = 0; c < 3; ++c) tw(c) = rng.uniform(-0.5, 0.5);
        for (int c = 3; c < 6; ++c) tw(c) = rng.uniform(-0.3, 0.3);
        tw.tail<3>() -= cross(Vec3<double>(tw.head<3>()), Vec3<double>(in.target.translation()));  // v of the base origin
      }
    }
    if (mode == 1) in.target = SE3d::exp(Twist<double>(tw * dt)) * in.target;
    if (mode == 2) in.target = m.chain.forward_tool(random_inside(m, rng, q, 1.0, 0.05));
    in.target_twist = tw;
    const double e = rng.uniform();
    if (e < 0.004) servo.protective_stop();
    else if (e < 0.006) servo.restart();  // possibly while the joints move
    if (out.result == ServoResult::Stopped && h.at_rest() && rng.uniform() < 0.2) {
      servo.reset(h.q[0]);  // the arm rests there: the history stays valid
    } else if ((out.result == ServoResult::Stopped || out.result == ServoResult::SolverFailure) &&
               rng.uniform() < 0.1) {
      servo.restart();
    }
    servo.update(in, out);
    check_sample(m, h, out.q, dt, t);
  }
  // A near static target (joints within 0.2 rad of where the arm is): reached, unless the
  // look-ahead stopped the way to it.
  servo.restart();
  const JointVector<double, N> goal = random_inside(m, rng, h.q[0], 0.2, 0.1);
  in.target = m.chain.forward_tool(goal);
  in.target_twist.setZero();
  bool reached = false;
  for (int k = 0; k < 20000 && !reached; ++k) {
    servo.update(in, out);
    check_sample(m, h, out.q, dt, t);
    reached = out.result == ServoResult::Reached;
    if (out.result == ServoResult::SingularityAhead || out.result == ServoResult::JointLimitAhead) break;
  }
  ++t.cases;
  if (reached) ++t.reached;
  else if (out.result == ServoResult::SingularityAhead || out.result == ServoResult::JointLimitAhead) ++t.guarded;
  else ++t.unreached;
}

template <int N>
void fuzz_model(const RobotModel<double, N>& m, std::uint64_t salt) noexcept {
  Rng rng = rng_for(salt);
  Tally t;
  const std::uint32_t cases = 16u * lieact::test::scale();
  for (std::uint32_t c = 0; c < cases; ++c) fuzz_case(m, rng, t);
  lieact::test::print(m.name);
  lieact::test::print_u64("cases", t.cases);
  lieact::test::print_u64("commands", t.commands);
  lieact::test::print_value("worst velocity ratio", t.v);
  lieact::test::print_value("worst acceleration ratio", t.a);
  lieact::test::print_value("worst jerk ratio", t.j);
  lieact::test::print_value("worst position excursion (rad)", t.pos);
  lieact::test::print_u64("reached", t.reached);
  lieact::test::print_u64("stopped by the look-ahead", t.guarded);
  LIEACT_CHECK(t.nan == 0);
  LIEACT_CHECK(t.v <= 1.0 + 1e-9);
  LIEACT_CHECK(t.a <= 1.0 + 1e-9);
  LIEACT_CHECK(t.j <= 1.0 + 1e-9);
  LIEACT_CHECK(t.pos <= 0.0);
  LIEACT_CHECK(t.unreached == 0);
  LIEACT_CHECK(t.reached > t.cases / 2);
}

}  // namespace

LIEACT_TEST(servo_fuzz_joint_limits_ur5) { fuzz_model(models::ur5<double>(), 9101); }
LIEACT_TEST(servo_fuzz_joint_limits_rv6s) { fuzz_model(models::rv6s<double>(), 9102); }
LIEACT_TEST(servo_fuzz_joint_limits_rv6sl) { fuzz_model(models::rv6sl<double>(), 9103); }
LIEACT_TEST(servo_fuzz_joint_limits_panda) { fuzz_model(models::panda<double>(), 9104); }

/// for_model takes the model's Cartesian limits and its singularity geometry (the inverse's
/// default geometry is "not classified").
LIEACT_TEST(servo_for_model_classifies_singularities) {
  const RobotModel<double, 6> m = models::ur5<double>();
  const ServoConfig<double, 6> c = ServoConfig<double, 6>::for_model(m, 2000000);
  LIEACT_CHECK(c.period_ns == 2000000);
  LIEACT_CHECK(c.motion.v_lin == m.cartesian.v_lin && c.motion.j_ang == m.cartesian.j_ang);
  LIEACT_CHECK(c.inverse.geometry.wrist[0] == m.geometry.wrist[0]);
  LIEACT_CHECK(c.inverse.geometry.elbow == m.geometry.elbow);
  LIEACT_CHECK(validate(c) == ConfigError::None);
  ServoConfig<double, 6> bad = c;
  bad.motion.a_lin = -1.0;
  CartesianServo<double, 6> inert(bad);
  LIEACT_CHECK(inert.config_error() == ConfigError::BadMotionLimits);
  ServoOutput<double, 6> out;
  LIEACT_CHECK(inert.update(ServoInput<double>{}, out) == ServoResult::InvalidConfig);
}

/// Results: working then reached for a static target, invalid target (NaN) ignored, a stop runs
/// to Stopped and restart() moves again.
LIEACT_TEST(servo_results_reach_stop_restart) {
  using Servo = CartesianServo<double, 6>;
  const RobotModel<double, 6> m = models::ur5<double>();
  static Servo servo(Servo::Config::for_model(m));
  ServoInput<double> in;
  ServoOutput<double, 6> out;
  in.target = servo.command_pose();
  in.target = SE3d(in.target.rotation(), Vec3<double>(in.target.translation() + Vec3<double>(0.05, 0.0, 0.0)));
  LIEACT_CHECK(servo.update(in, out) == ServoResult::Working);
  int k = 0;
  while (servo.update(in, out) != ServoResult::Reached && k < 5000) ++k;
  LIEACT_CHECK(out.result == ServoResult::Reached);
  LIEACT_CHECK((m.chain.forward_tool(out.q).translation() - in.target.translation()).norm() < 1e-9);
  ServoInput<double> nan = in;
  nan.target_twist(0) = std::nan("");
  LIEACT_CHECK(servo.update(nan, out) == ServoResult::InvalidTarget);
  LIEACT_CHECK(servo.update(in, out) == ServoResult::Reached);
  in.target = SE3d(in.target.rotation(), Vec3<double>(in.target.translation() + Vec3<double>(0.0, 0.1, 0.0)));
  for (int i = 0; i < 50; ++i) (void)servo.update(in, out);
  servo.protective_stop();
  LIEACT_CHECK(servo.update(in, out) == ServoResult::Stopping);
  k = 0;
  while (servo.update(in, out) != ServoResult::Stopped && k < 5000) ++k;
  LIEACT_CHECK(out.result == ServoResult::Stopped);
  servo.restart();
  k = 0;
  while (servo.update(in, out) != ServoResult::Reached && k < 5000) ++k;
  LIEACT_CHECK(out.result == ServoResult::Reached);
}

/// A target beyond a joint limit: the look-ahead stops before the limit (JointLimitAhead).
LIEACT_TEST(servo_joint_limit_ahead) {
  using Servo = CartesianServo<double, 6>;
  RobotModel<double, 6> m = models::ur5<double>();
  m.limits.upper(0) = m.ready(0) + 0.1;  // base joint: 0.1 rad of room
  static Servo servo(Servo::Config::for_model(m));
  servo.reset(m.ready);
  ServoInput<double> in;
  ServoOutput<double, 6> out;
  JointVector<double, 6> far = m.ready;
  far(0) += 0.6;
  in.target = m.chain.forward_tool(far);
  bool ahead = false;
  for (int k = 0; k < 3000; ++k) {
    if (servo.update(in, out) == ServoResult::JointLimitAhead) ahead = true;
    LIEACT_CHECK(out.q(0) <= m.limits.upper(0));
  }
  LIEACT_CHECK(ahead);
  LIEACT_CHECK(out.result == ServoResult::Stopped);
}
