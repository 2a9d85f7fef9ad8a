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
///
/// The same fuzz on the float servo (CartesianServo<float, N>, the M4F task's): the float
/// samples' finite differences are whole ulp over dt^k, so where the grid is coarser than the
/// filter's reserve (a UR5 joint near 2 pi at 1 ms) they are checked against half the limit
/// plus 2^k ulp / dt^k (check_sample; docs/control.md, "Float samples and the jerk limit").
/// CI: 4 cases per model, and 6 per model and period (1, 4 ms) started near the joints'
/// limits and near 0.
///
/// The same fuzz on the fixed-point servo (CartesianServo<LieFixed, N, PlanFixed>, the fixed
/// control task's: Q28 commands, its joint filter planning in Q40), configured from the same
/// random double configuration by to_fixed_config. The finite differences of the Q28 samples
/// (exact, from the raw values) are checked against the larger of the limit and half the
/// limit plus 2, 4, 8 LSB / dt, dt^2, dt^3 (the rounding reserve of the filter, servo.hpp
/// filter_limits: the limit itself wherever the Q28 resolution is finer than half of it);
/// ratio <= 1 + 1e-9, position inside the limits. UR5, RV-6S and Panda (the RV-6SL's joint
/// 6 velocity is beyond Q28). CI: 4 cases per model (about 5 s); long run `scale=8334`
/// (10^5 cases).
#include <lieact/control/fixed_config.hpp>
#include <lieact/control/servo.hpp>
#include <lieact/control/task.hpp>
#include <lieact/kinematics/models/panda.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>

namespace {

using namespace lieact;
using namespace lieact::control;
using lieact::test::rng_for;
using lieact::test::Rng;

/// Worst ratios of the finite differences to the limits, and outcome counts.
struct Tally {
  double v = 0, a = 0, j = 0;
  double pos = 0;  ///< worst excursion beyond a position limit (rad; 0 = never)
  /// float: the largest excess of a finite difference over the limit, in ulp / dt^k of the
  /// samples (< 0: below the limit), and the largest jerk / limit
  double v_ulp = -1e30, a_ulp = -1e30, j_ulp = -1e30, j_raw = 0;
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

/// The bound a finite difference of order k (1 velocity, 2 acceleration, 3 jerk) of the
/// samples is checked against: the limit; on fixed point (lsb > 0) at least half of it plus
/// 2^k LSB / dt^k (see the file comment).
inline double allowed(double limit, int k, double lsb, double dt) noexcept {
  if (lsb == 0.0) return limit;
  return std::fmax(limit, 0.5 * limit + std::ldexp(lsb, k) / std::pow(dt, k));
}

/// The ulp of a float sample stream at joint i: the spacing of float values at the largest
/// |q| of the four samples (2^(e - 23) for |q| in [2^e, 2^(e+1))).
template <int N>
double float_ulp(const History<N>& h, int i) noexcept {
  double x = 0.0;
  for (const auto& q : h.q) x = std::fmax(x, std::fabs(q(i)));
  return x < 0x1p-126 ? 0x1p-149 : std::ldexp(1.0, std::ilogb(x) - 23);
}

/// lsb: the resolution of the commands (0: double; < 0: float, the ulp of the samples, see
/// float_ulp). On fixed point and float the differences are exact: the samples are multiples
/// of lsb below 8 (Q28) or floats of one or two binades, their sums of a few stay exact in
/// double.
///
/// Float: a float sample stream has no finite difference of order k between 0 and 1 ulp /
/// dt^k (the samples lie on the float grid), so any motion has a third difference of at least
/// one ulp: 477 rad/s^3 at 1 ms for |q| in [4, 8), 7.6 x a UR5 jerk limit. No float command
/// stream can keep such a limit by finite differences; the filter's samples keep the limit
/// where the rounding fits the filter's reserve, and half the limit plus 2^k ulp / dt^k
/// (twice the rounding the filter adds, servo.hpp filter_limits) where it does not.
template <int N>
void check_sample(const RobotModel<double, N>& m, History<N>& h, const JointVector<double, N>& q, double dt,
                  Tally& t, double lsb = 0.0) noexcept {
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
    const double u = lsb < 0.0 ? float_ulp(h, i) : lsb;
    if (lsb < 0.0) {  // the excess over the limit in ulp / dt^k (reported)
      t.v_ulp = std::fmax(t.v_ulp, (std::fabs(v) - m.limits.velocity(i)) * dt / u);
      t.a_ulp = std::fmax(t.a_ulp, (std::fabs(a) - m.limits.acceleration(i)) * dt * dt / u);
      t.j_ulp = std::fmax(t.j_ulp, (std::fabs(j) - m.limits.jerk(i)) * dt * dt * dt / u);
      t.j_raw = std::fmax(t.j_raw, std::fabs(j) / m.limits.jerk(i));
    }
    t.v = std::fmax(t.v, std::fabs(v) / allowed(m.limits.velocity(i), 1, u, dt));
    t.a = std::fmax(t.a, std::fabs(a) / allowed(m.limits.acceleration(i), 2, u, dt));
    t.j = std::fmax(t.j, std::fabs(j) / allowed(m.limits.jerk(i), 3, u, dt));
    t.pos = std::fmax(t.pos, std::fmax(q(i) - m.limits.upper(i), m.limits.lower(i) - q(i)));
  }
}

/// A servo configuration for the fuzz: the model's own, the six Cartesian limits scaled by
/// 0.3..3; on fixed point converted from that double configuration (to_fixed_config), with
/// the joint filter.
template <typename S, int N, typename P>
ServoConfig<S, N, P> fuzz_config(const RobotModelTable<N>& tab, TimeNs period, Rng& rng) noexcept {
  ServoConfig<double, N> d = ServoConfig<double, N>::for_model(make_model<double, N>(tab), period);
  double* lims[6] = {&d.motion.v_lin, &d.motion.a_lin, &d.motion.j_lin,
                     &d.motion.v_ang, &d.motion.a_ang, &d.motion.j_ang};
  for (double* l : lims) *l *= rng.uniform(0.3, 3.0);
  if constexpr (std::is_same_v<S, double>) {
    return d;
  } else if constexpr (std::is_same_v<S, float>) {
    ServoConfig<float, N> f = ServoConfig<float, N>::for_model(make_model<float, N>(tab), period);
    f.motion = MotionLimits<float>{static_cast<float>(d.motion.v_lin), static_cast<float>(d.motion.a_lin),
                                   static_cast<float>(d.motion.j_lin), static_cast<float>(d.motion.v_ang),
                                   static_cast<float>(d.motion.a_ang), static_cast<float>(d.motion.j_ang)};
    return f;
  } else {
    ControlConfig<double, N> c = default_config(d.model, period);
    c.motion = d.motion;
    const Result<FixedControlConfig<N>, ConfigError> r = to_fixed_config(c);
    LIEACT_CHECK(r.ok());
    const FixedControlConfig<N>& f = r.value;
    return ServoConfig<S, N, P>{f.model, f.motion, f.inverse, period, f.joint_margin, f.override_recovery_per_s,
                                false, false, f.rates, true};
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

/// Where a fuzz case starts (float: the rounding of the samples grows with |q|).
enum class Start { Ready, NearUpper, NearLower, NearZero };
/// A fuzz case's period (0: random 1 / 2 / 4 ms) and start.
struct FuzzOptions {
  TimeNs period = 0;
  Start start = Start::Ready;
};

template <typename S, int N, typename P = S>
void fuzz_case(const RobotModelTable<N>& tab, Rng& rng, Tally& t, FuzzOptions opt = {}) noexcept {
  using Servo = CartesianServo<S, N, P>;
  using VecD = JointVector<double, N>;
  const RobotModel<double, N> m = make_model<double, N>(tab);
  const TimeNs periods[3] = {1000000, 2000000, 4000000};
  const TimeNs period = opt.period != 0 ? opt.period : periods[rng.below(3)];
  const typename Servo::Config cfg = fuzz_config<S, N, P>(tab, period, rng);
  static Servo servo(cfg);  // one per servo type (large: static storage)
  servo = Servo(cfg);
  LIEACT_CHECK(servo.config_error() == ConfigError::None);
  double lsb = 0.0;
  if constexpr (std::is_same_v<S, float>) lsb = -1.0;  // the samples' ulp (check_sample)
  else if constexpr (!std::is_same_v<S, double>) lsb = ScalarTraits<S>::epsilon().to_double();
  const double dt = static_cast<double>(period) * 1e-9;
  auto q_of = [](const ServoOutput<S, N>& o) { return VecD(o.q.template cast<double>()); };
  VecD start = m.ready;
  for (int i = 0; i < N; ++i) {
    if (opt.start == Start::NearUpper) start(i) = m.limits.upper(i) - 0.35;
    if (opt.start == Start::NearLower) start(i) = m.limits.lower(i) + 0.35;
    if (opt.start == Start::NearZero) start(i) = 0.0;
  }
  VecD q = random_inside(m, rng, start, opt.start == Start::Ready ? 1.0 : 0.05, 0.3);
  if constexpr (!std::is_same_v<S, double>) q = q.template cast<S>().template cast<double>();  // a Q28 / float start
  servo.reset(q.template cast<S>());
  History<N> h;
  h.restart(q);
  ServoInput<S> in;
  ServoOutput<S, N> out;
  SE3<double> target = m.chain.forward_tool(q);
  int mode = 0, left = 0;
  Twist<double> tw = Twist<double>::Zero();
  for (int k = 0; k < 400; ++k) {
    if (left-- <= 0) {
      mode = static_cast<int>(rng.below(3));  // 0 static, 1 moving, 2 jumping
      left = 10 + static_cast<int>(rng.below(140));
      const VecD around = q_of(out).allFinite() && k > 0 ? q_of(out) : q;
      target = m.chain.forward_tool(random_inside(m, rng, around, 0.8, 0.05));
      tw.setZero();
      if (mode == 1) {
        for (int c = 0; c < 3; ++c) tw(c) = rng.uniform(-0.5, 0.5);
        for (int c = 3; c < 6; ++c) tw(c) = rng.uniform(-0.3, 0.3);
        tw.tail<3>() -= cross(Vec3<double>(tw.head<3>()), Vec3<double>(target.translation()));  // v of the base origin
      }
    }
    if (mode == 1) target = SE3d::exp(Twist<double>(tw * dt)) * target;
    if (mode == 2) target = m.chain.forward_tool(random_inside(m, rng, q, 1.0, 0.05));
    in.target = target.template cast<S>();
    in.target_twist = tw.template cast<S>();
    const double e = rng.uniform();
    if (e < 0.004) servo.protective_stop();
    else if (e < 0.006) servo.restart();  // possibly while the joints move
    if (out.result == ServoResult::Stopped && h.at_rest() && rng.uniform() < 0.2) {
      servo.reset(h.q[0].template cast<S>());  // the arm rests there: the history stays valid
    } else if ((out.result == ServoResult::Stopped || out.result == ServoResult::SolverFailure) &&
               rng.uniform() < 0.1) {
      servo.restart();
    }
    servo.update(in, out);
    check_sample(m, h, q_of(out), dt, t, lsb);
  }
  // A near static target (joints within 0.2 rad of where the arm is): reached, unless the
  // look-ahead stopped the way to it.
  servo.restart();
  const VecD goal = random_inside(m, rng, h.q[0], 0.2, 0.1);
  in.target = m.chain.forward_tool(goal).template cast<S>();
  in.target_twist.setZero();
  bool reached = false;
  for (int k = 0; k < 20000 && !reached; ++k) {
    servo.update(in, out);
    check_sample(m, h, q_of(out), dt, t, lsb);
    reached = out.result == ServoResult::Reached;
    if (out.result == ServoResult::SingularityAhead || out.result == ServoResult::JointLimitAhead) break;
  }
  ++t.cases;
  if (reached) ++t.reached;
  else if (out.result == ServoResult::SingularityAhead || out.result == ServoResult::JointLimitAhead) ++t.guarded;
  else ++t.unreached;
}

/// `per_scale` cases per unit of the test scale.
template <typename S>
void print_tally(const char* name, const Tally& t) noexcept {
  lieact::test::print(name);
  lieact::test::print(std::is_same_v<S, double>  ? "double"
                      : std::is_same_v<S, float> ? "float (checked against the limit or half of it + 2^k ulp / dt^k)"
                                                 : "fixed point (Q28 commands, Q40 filter)");
  lieact::test::print_u64("cases", t.cases);
  lieact::test::print_u64("commands", t.commands);
  lieact::test::print_value("worst velocity ratio", t.v);
  lieact::test::print_value("worst acceleration ratio", t.a);
  lieact::test::print_value("worst jerk ratio", t.j);
  lieact::test::print_value("worst position excursion (rad)", t.pos);
  if constexpr (std::is_same_v<S, float>) {
    lieact::test::print_value("worst velocity excess over the limit (ulp / dt)", t.v_ulp);
    lieact::test::print_value("worst acceleration excess over the limit (ulp / dt^2)", t.a_ulp);
    lieact::test::print_value("worst jerk excess over the limit (ulp / dt^3)", t.j_ulp);
    lieact::test::print_value("worst jerk / limit", t.j_raw);
  }
}

template <typename S, int N, typename P = S>
void fuzz_model(const RobotModelTable<N>& tab, std::uint64_t salt, std::uint32_t per_scale = 16u) noexcept {
  Rng rng = rng_for(salt);
  Tally t;
  const std::uint32_t cases = per_scale * lieact::test::scale();
  for (std::uint32_t c = 0; c < cases; ++c) {
    fuzz_case<S, N, P>(tab, rng, t);
    lieact::test::progress(c + 1u, cases);
  }
  print_tally<S>(tab.name, t);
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

template <int N>
void fuzz_model_fixed(const RobotModelTable<N>& tab, std::uint64_t salt) noexcept {
  fuzz_model<LieFixed, N, PlanFixed>(tab, salt, 4u);
}

/// The float servo where the rounding of its samples is largest and smallest: per period (1
/// and 4 ms) and start (every joint near its upper limit, near its lower limit, near 0; a UR5
/// joint near +-2 pi), `per_scale` fuzz cases (random Cartesian limits, moving / jumping
/// targets, stops, restarts, resets). Asserted as the fuzz (check_sample, float); reported:
/// the excess over the limits in ulp / dt^k.
template <int N>
void float_rounding_model(const RobotModelTable<N>& tab, std::uint64_t salt, std::uint32_t per_scale) noexcept {
  Rng rng = rng_for(salt);
  for (const TimeNs period : {TimeNs(1000000), TimeNs(4000000)}) {
    Tally t;
    for (const Start st : {Start::NearUpper, Start::NearLower, Start::NearZero})
      for (std::uint32_t c = 0; c < per_scale * lieact::test::scale(); ++c) fuzz_case<float, N>(tab, rng, t, {period, st});
    lieact::test::print_value("period (s)", static_cast<double>(period) * 1e-9);
    print_tally<float>(tab.name, t);
    LIEACT_CHECK(t.nan == 0);
    LIEACT_CHECK(t.v <= 1.0 + 1e-9);
    LIEACT_CHECK(t.a <= 1.0 + 1e-9);
    LIEACT_CHECK(t.j <= 1.0 + 1e-9);
    LIEACT_CHECK(t.pos <= 0.0);
    LIEACT_CHECK(t.unreached == 0);
  }
}

}  // namespace

LIEACT_TEST(servo_fuzz_joint_limits_ur5) { fuzz_model<double>(models::ur5_table, 9101); }
LIEACT_TEST(servo_fuzz_joint_limits_rv6s) { fuzz_model<double>(models::rv6s_table, 9102); }
LIEACT_TEST(servo_fuzz_joint_limits_rv6sl) { fuzz_model<double>(models::rv6sl_table, 9103); }
LIEACT_TEST(servo_fuzz_joint_limits_panda) { fuzz_model<double>(models::panda_table, 9104); }
/// Float (the M4F task's scalar): the samples' finite differences against the limits, or,
/// where the float grid is coarser than the filter's reserve, half the limit plus 2^k ulp /
/// dt^k (check_sample). 4 cases per model in CI.
LIEACT_TEST(servo_fuzz_joint_limits_float_ur5) { fuzz_model<float>(models::ur5_table, 9121, 4u); }
LIEACT_TEST(servo_fuzz_joint_limits_float_rv6s) { fuzz_model<float>(models::rv6s_table, 9122, 4u); }
LIEACT_TEST(servo_fuzz_joint_limits_float_rv6sl) { fuzz_model<float>(models::rv6sl_table, 9123, 4u); }
LIEACT_TEST(servo_fuzz_joint_limits_float_panda) { fuzz_model<float>(models::panda_table, 9124, 4u); }
LIEACT_TEST(servo_float_rounding_near_large_and_zero_joints) {
  float_rounding_model(models::ur5_table, 9131, 2u);
  float_rounding_model(models::rv6s_table, 9132, 2u);
  float_rounding_model(models::rv6sl_table, 9133, 2u);
  float_rounding_model(models::panda_table, 9134, 2u);
}
LIEACT_TEST(servo_fuzz_joint_limits_fixed_ur5) { fuzz_model_fixed(models::ur5_table, 9111); }
LIEACT_TEST(servo_fuzz_joint_limits_fixed_rv6s) { fuzz_model_fixed(models::rv6s_table, 9112); }
/// The RV-6SL is outside the fixed envelope (joint 6 at 11.5 rad/s, Q28 ends at 8): the
/// conversion refuses it, so the fixed task never runs it.
LIEACT_TEST(servo_fuzz_joint_limits_fixed_rv6sl_refused) {
  const Result<FixedControlConfig<6>, ConfigError> r = to_fixed_config(default_config(models::rv6sl<double>(), 4000000));
  LIEACT_CHECK(r.error == ConfigError::BadJointLimits);
}
LIEACT_TEST(servo_fuzz_joint_limits_fixed_panda) { fuzz_model_fixed(models::panda_table, 9114); }

/// Joint limit ahead with the joint filter, driven fast (docs/control.md, "Joint limit
/// ahead"): per model, joint and direction, that joint's limit is moved to 0.25 rad from the
/// ready pose, the user Cartesian limits are twice the model's own, and the static target is
/// the tool pose of the ready joints with that joint 0.9 rad further (beyond the limit). The
/// look-ahead includes each filtered joint's own braking distance (its stop under its
/// acceleration and jerk limits from its filter state), so the commanded joints never enter
/// the margin before any limit, and a JointLimitAhead stop rests outside it. Reported: how many
/// runs the look-ahead stopped for a joint limit, the deepest entry into a margin (rad; <= 0:
/// never entered) over all commands, and the closest rest to a limit.
template <typename S, int N, typename P>
ServoConfig<S, N, P> near_limit_config(const RobotModelTable<N>& t, int joint, int dir, double room,
                                       TimeNs period) noexcept {
  RobotModel<double, N> md = make_model<double, N>(t);
  if (dir > 0) md.limits.upper(joint) = md.ready(joint) + room;
  else md.limits.lower(joint) = md.ready(joint) - room;
  ControlConfig<double, N> c = default_config(md, period);
  MotionLimits<double>& l = c.motion;
  for (double* x : {&l.v_lin, &l.a_lin, &l.j_lin, &l.v_ang, &l.a_ang, &l.j_ang}) *x *= 2.0;
  if constexpr (std::is_same_v<S, P>) {
    RobotModel<S, N> m = make_model<S, N>(t);
    m.limits.lower = md.limits.lower.template cast<S>();
    m.limits.upper = md.limits.upper.template cast<S>();
    ServoConfig<S, N> s = ServoConfig<S, N>::for_model(m, period);
    MotionLimits<S>& u = s.motion;
    for (S* x : {&u.v_lin, &u.a_lin, &u.j_lin, &u.v_ang, &u.a_ang, &u.j_ang}) *x *= S(2);
    return s;
  } else {
    const Result<FixedControlConfig<N>, ConfigError> r = to_fixed_config(c);
    LIEACT_CHECK(r.ok());
    const FixedControlConfig<N>& f = r.value;
    return ServoConfig<S, N, P>{f.model, f.motion, f.inverse, period, f.joint_margin, f.override_recovery_per_s,
                                false, false, f.rates, true};
  }
}

template <typename S, int N, typename P = S>
void joint_limit_ahead_fast(const RobotModelTable<N>& t, const char* scalar) noexcept {
  using Servo = CartesianServo<S, N, P>;
  const RobotModel<double, N> md = make_model<double, N>(t);
  const double margin = 0.02;
  double deepest = -1e9, closest_rest = -1e9, worst_ratio = 0.0;
  int runs = 0, ahead_runs = 0;
  double lsb = 0.0;
  if constexpr (std::is_same_v<S, float>) lsb = -1.0;  // float: the samples' ulp (check_sample)
  else if constexpr (!std::is_same_v<S, P>) lsb = ScalarTraits<S>::epsilon().to_double();
  const TimeNs periods[2] = {TimeNs(1000000), TimeNs(4000000)};
  for (int pk = 0; pk < 2; ++pk) {
    const TimeNs period = periods[pk];
    const double dt = static_cast<double>(period) * 1e-9;
    for (int i = 0; i < N; ++i) {
      for (const int dir : {1, -1}) {
        const typename Servo::Config cfg = near_limit_config<S, N, P>(t, i, dir, 0.25, period);
        static Servo servo(cfg);
        servo = Servo(cfg);
        LIEACT_CHECK(servo.config_error() == ConfigError::None);
        JointLimits<double, N> lim = md.limits;
        lim.lower = cfg.model.limits.lower.template cast<double>();
        lim.upper = cfg.model.limits.upper.template cast<double>();
        const JointVector<double, N> ready = cfg.model.ready.template cast<double>();
        JointVector<double, N> goal = ready;
        goal(i) += 0.9 * dir;
        ServoInput<S> in;
        in.target = md.chain.forward_tool(goal).template cast<S>();
        ServoOutput<S, N> out;
        History<N> h;
        h.restart(ready);
        Tally tally;
        bool ahead = false;
        double deep = -1e9;
        for (int k = 0; k < 20000; ++k) {
          servo.update(in, out);
          if (out.result == ServoResult::JointLimitAhead) ahead = true;
          const JointVector<double, N> q = out.q.template cast<double>();
          check_sample(md, h, q, dt, tally, lsb);
          for (int c = 0; c < N; ++c)
            deep = std::fmax(deep, std::fmax(q(c) - (lim.upper(c) - margin), (lim.lower(c) + margin) - q(c)));
          if (out.result == ServoResult::Stopped || out.result == ServoResult::Reached) break;
        }
        const bool ended = out.result == ServoResult::Stopped || out.result == ServoResult::Reached;
        const double ratio = std::fmax(tally.v, std::fmax(tally.a, tally.j));
        if (!ended || ratio > 1.0 + 1e-9 || deep > 0.0) {
          lieact::test::print("case: ");
          lieact::test::print_value("joint", i);
          lieact::test::print_value("dir", dir);
          lieact::test::print_value("dt", dt);
          lieact::test::print(to_string(out.result));
          lieact::test::print_value(" v", tally.v);
          lieact::test::print_value(" a", tally.a);
          lieact::test::print_value(" j", tally.j);
          lieact::test::print_value(" deep", deep);
          lieact::test::print_value(" ahead", ahead ? 1.0 : 0.0);
        }
        LIEACT_CHECK(ended);
        LIEACT_CHECK(tally.nan == 0 && tally.pos <= 0.0);
        worst_ratio = std::fmax(worst_ratio, std::fmax(tally.v, std::fmax(tally.a, tally.j)));
        ++runs;
        deepest = std::fmax(deepest, deep);
        if (ahead) {
          ++ahead_runs;
          const JointVector<double, N> q = out.q.template cast<double>();
          for (int c = 0; c < N; ++c)
            closest_rest = std::fmax(closest_rest, std::fmax(q(c) - lim.upper(c), lim.lower(c) - q(c)));
        }
      }
    }
  }
  lieact::test::print(md.name);
  lieact::test::print(scalar);
  lieact::test::print_u64("runs", static_cast<std::uint64_t>(runs));
  lieact::test::print_u64("stopped for a joint limit ahead", static_cast<std::uint64_t>(ahead_runs));
  lieact::test::print_value("deepest entry into a margin (rad)", deepest);
  lieact::test::print_value("closest rest to a limit after JointLimitAhead (rad, -margin = at the margin)",
                            closest_rest);
  lieact::test::print_value("worst rate ratio", worst_ratio);
  LIEACT_CHECK(worst_ratio <= 1.0 + 1e-9);
  LIEACT_CHECK(2 * ahead_runs >= runs);
  LIEACT_CHECK(deepest <= 0.0);
  LIEACT_CHECK(closest_rest <= -margin);
}

LIEACT_TEST(servo_joint_limit_ahead_fast_double) {
  joint_limit_ahead_fast<double>(models::ur5_table, "double");
  joint_limit_ahead_fast<double>(models::rv6s_table, "double");
  joint_limit_ahead_fast<double>(models::rv6sl_table, "double");
  joint_limit_ahead_fast<double>(models::panda_table, "double");
}
LIEACT_TEST(servo_joint_limit_ahead_fast_float) {
  joint_limit_ahead_fast<float>(models::ur5_table, "float");
  joint_limit_ahead_fast<float>(models::rv6s_table, "float");
  joint_limit_ahead_fast<float>(models::rv6sl_table, "float");
  joint_limit_ahead_fast<float>(models::panda_table, "float");
}
/// (The RV-6SL is outside the fixed envelope: servo_fuzz_joint_limits_fixed_rv6sl_refused.)
LIEACT_TEST(servo_joint_limit_ahead_fast_fixed) {
  joint_limit_ahead_fast<LieFixed, 6, PlanFixed>(models::ur5_table, "fixed point");
  joint_limit_ahead_fast<LieFixed, 6, PlanFixed>(models::rv6s_table, "fixed point");
  joint_limit_ahead_fast<LieFixed, 7, PlanFixed>(models::panda_table, "fixed point");
}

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

namespace {

/// The task's servo keeps the whole ControlConfig by value (the task's one copy of its
/// configuration): against a servo built from the same fields into its own ServoConfig (what
/// the task kept before), the same joints bit for bit, cycle after cycle; a copy made while
/// moving, whose original is destroyed and its bytes overwritten with 0xFF (NaN in every
/// scalar field, so a servo still reading the original's configuration would go wrong),
/// continues bit for bit too, through a protective stop and restart(); and so does a servo
/// copy-assigned from it over one of another configuration (no field of the old one left).
template <typename S, typename P>
void task_servo_config_by_value(const ControlConfig<S, 6, P>& c, const ControlConfig<S, 6, P>& other) noexcept {
  using Cfg = ControlConfig<S, 6, P>;
  using TaskServo = CartesianServo<S, 6, P, Cfg>;
  using Own = CartesianServo<S, 6, P>;
  static_assert(std::is_same_v<typename ControlTask<S, 6, 16, P>::Servo, TaskServo>);
  static_assert(std::is_copy_constructible_v<TaskServo> && std::is_copy_assignable_v<TaskServo>);
  alignas(TaskServo) static unsigned char buf_a[sizeof(TaskServo)];
  alignas(TaskServo) static unsigned char buf_b[sizeof(TaskServo)];
  alignas(TaskServo) static unsigned char buf_d[sizeof(TaskServo)];
  alignas(Own) static unsigned char buf_own[sizeof(Own)];
  TaskServo* a = ::new (static_cast<void*>(buf_a)) TaskServo(c);
  Own* own = ::new (static_cast<void*>(buf_own)) Own(c, typename Own::FromFields{});
  LIEACT_CHECK(a->config_error() == ConfigError::None && own->config_error() == ConfigError::None);
  LIEACT_CHECK(a->config().period_ns == c.period_ns && a->config().max_items_per_cycle == c.max_items_per_cycle);
  ServoInput<S> in;
  in.target = a->command_pose();
  const Vec3<S> step(::lieact::detail::lit<S>(0.05), ::lieact::detail::lit<S>(-0.03), ::lieact::detail::lit<S>(0.02));
  in.target = SE3<S>(in.target.rotation(), Vec3<S>(in.target.translation() + step));
  ServoOutput<S, 6> oa, oo;
  auto same = [](const ServoOutput<S, 6>& x, const ServoOutput<S, 6>& y) {
    for (int i = 0; i < 6; ++i)
      if (!(x.q(i) == y.q(i)) || !(x.qd(i) == y.qd(i))) return false;
    return x.result == y.result;
  };
  bool all_same = true;
  // The task's servo has no update(): its target is set as update() sets it, once and again
  // after each restart(); its copies carry the target in their generator.
  a->set_target(in.target);
  for (int k = 0; k < 60; ++k) {
    (void)a->step(in.guard, oa);
    (void)own->update(in, oo);
    all_same = all_same && same(oa, oo);
  }
  LIEACT_CHECK(all_same);
  LIEACT_CHECK(oa.result == ServoResult::Working);  // still moving when copied
  TaskServo* b = ::new (static_cast<void*>(buf_b)) TaskServo(*a);
  LIEACT_CHECK(reinterpret_cast<const unsigned char*>(&b->config()) >= buf_b &&
               reinterpret_cast<const unsigned char*>(&b->config()) < buf_b + sizeof buf_b);
  a->~TaskServo();
  std::memset(buf_a, 0xFF, sizeof buf_a);
  TaskServo* d = ::new (static_cast<void*>(buf_d)) TaskServo(other);
  *d = *b;
  LIEACT_CHECK(d->config().period_ns == c.period_ns && d->period_s() == b->period_s());
  bool stopped = false, restarted = false;
  ServoOutput<S, 6> ob, od;
  for (int k = 0; k < 2000; ++k) {
    if (k == 40) {
      b->protective_stop();
      d->protective_stop();
      own->protective_stop();
    }
    (void)b->step(in.guard, ob);
    (void)d->step(in.guard, od);
    (void)own->update(in, oo);
    all_same = all_same && same(ob, oo) && same(od, oo);
    if (!restarted && oo.result == ServoResult::Stopped) {
      stopped = true;
      restarted = true;
      b->restart();
      d->restart();
      own->restart();
      b->set_target(in.target);
      d->set_target(in.target);
    }
    if (restarted && oo.result == ServoResult::Reached) break;
  }
  LIEACT_CHECK(all_same);
  LIEACT_CHECK(stopped && oo.result == ServoResult::Reached);
  b->~TaskServo();
  d->~TaskServo();
  own->~Own();
}

}  // namespace

LIEACT_TEST(servo_task_config_by_value_copies_stand_alone) {
  const ControlConfig<double, 6> c = default_config<double, 6>(models::ur5<double>(), 4000000);
  const ControlConfig<double, 6> o = default_config<double, 6>(models::rv6s<double>(), 2000000);
  task_servo_config_by_value<double, double>(c, o);
  const ControlConfig<float, 6> cf = default_config<float, 6>(models::rv6s<float>(), 4000000);
  const ControlConfig<float, 6> of = default_config<float, 6>(models::ur5<float>(), 2000000);
  task_servo_config_by_value<float, float>(cf, of);
  FixedControlConfig<6> cq = fixed_config<6>(models::rv6s_table, 4000000);
  cq.joint_filter = true;  // as the M3 controller image
  const FixedControlConfig<6> oq = fixed_config<6>(models::ur5_table, 2000000);
  task_servo_config_by_value<LieFixed, PlanFixed>(cq, oq);
}

namespace {
template <class S>
concept HasUpdate = requires(S& s, const typename S::Input& in, typename S::Output& out) { s.update(in, out); };
}  // namespace

// The servo on its own is driven through update(), which keeps the target given last; the
// task's servo (set_target() and step()) has no update() and keeps no copy of a target.
LIEACT_TEST(servo_task_servo_has_no_update_target) {
  static_assert(HasUpdate<CartesianServo<double, 6>> && HasUpdate<CartesianServo<float, 6>> &&
                HasUpdate<CartesianServo<LieFixed, 6, PlanFixed>>);
  static_assert(!HasUpdate<CartesianServo<double, 6, double, ControlConfig<double, 6>>> &&
                !HasUpdate<CartesianServo<float, 6, float, ControlConfig<float, 6>>> &&
                !HasUpdate<CartesianServo<LieFixed, 6, PlanFixed, FixedControlConfig<6>>>);
  static_assert(kServoHasUpdate<ServoConfig<LieFixed, 6, PlanFixed>> && !kServoHasUpdate<FixedControlConfig<6>>);
  LIEACT_CHECK((CartesianServo<double, 6>::kHasUpdate && !ControlTask<double, 6>::Servo::kHasUpdate));
}
