#pragma once
#include <lieact/config.hpp>
#include <lieact/result.hpp>

#include <bit>
#include <cstdint>

#include <lieact/control/task.hpp>
#include <lieact/control/types.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

/// The control task on fixed point (docs/fixed_point.md, "The control task on fixed point"):
/// poses, joints, inbox and status in LieFixed (Q28), the motion generators in PlanFixed (Q40),
/// the joint increment rescaled with per-cycle limits. Its configuration is built
///   - on the board from a model table with integer code only: fixed_config(table, period_ns)
///     (make_model's integer conversion for the Q28 values, plan_value for the Q40 ones);
///   - on the host from a double configuration: to_fixed_config(c), which refuses what does
///     not fit with the ConfigError of the field (and validate()'s reasons otherwise).

namespace lieact::control {

template <int N>
using FixedControlConfig = ControlConfig<LieFixed, N, PlanFixed>;
using FixedControlTask = ControlTask<LieFixed, 6, 16, PlanFixed>;

namespace detail {

/// round(x * 2^frac) to nearest even, saturated to int64, NaN -> 0: the raw value of
/// WideFixed<frac>(x) from the bits of x by integer operations only (the Q40 twin of
/// lieact::detail::fixed_raw_from_double_bits).
constexpr std::int64_t wide_raw_from_double_bits(double x, int frac) noexcept {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(x);
  const bool neg = (u >> 63) != 0;
  const int e = static_cast<int>((u >> 52) & 0x7ffu);
  const std::uint64_t man = u & ((std::uint64_t{1} << 52) - 1);
  constexpr std::int64_t kMax = INT64_MAX;
  if (e == 0x7ff) {
    if (man != 0) return 0;  // NaN
    return neg ? INT64_MIN : kMax;
  }
  if (e == 0) return 0;  // zero and subnormals round to 0
  const std::uint64_t m = man | (std::uint64_t{1} << 52);
  const int sh = e - 1075 + frac;  // raw = m * 2^sh
  std::uint64_t mag = 0;
  if (sh >= 0) {
    if (sh > 10) return neg ? INT64_MIN : kMax;  // m < 2^53: m 2^10 < 2^63
    mag = m << sh;
  } else {
    const int rs = -sh;
    if (rs > 54) return 0;
    const std::uint64_t q = m >> rs;
    const std::uint64_t rem = m & ((std::uint64_t{1} << rs) - 1);
    const std::uint64_t half = std::uint64_t{1} << (rs - 1);
    mag = q;
    if (rem > half || (rem == half && (q & 1u) != 0)) ++mag;
  }
  return neg ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
}

/// A table value as PlanFixed (= PlanFixed(x), by integer code).
constexpr PlanFixed plan_value(double x) noexcept {
  return PlanFixed::from_raw(wide_raw_from_double_bits(x, PlanFixed::kFracBits));
}

}  // namespace detail

namespace detail {

/// A table's Q40 values of the fixed configuration (the Cartesian limits, the joint rates).
template <int N>
struct FixedPlanTable {
  PlanFixed cartesian[6];
  PlanFixed velocity[lieact::detail::ix(N)];
  PlanFixed acceleration[lieact::detail::ix(N)];
  PlanFixed jerk[lieact::detail::ix(N)];
};

template <int N>
constexpr FixedPlanTable<N> fixed_plan_table(const RobotModelTable<N>& t) noexcept {
  FixedPlanTable<N> p{};
  for (int k = 0; k < 6; ++k) p.cartesian[k] = plan_value(t.cartesian[k]);
  for (int i = 0; i < N; ++i) {
    p.velocity[i] = plan_value(t.velocity[i]);
    p.acceleration[i] = plan_value(t.acceleration[i]);
    p.jerk[i] = plan_value(t.jerk[i]);
  }
  return p;
}

/// fixed_config's fields after the model (built in place in c).
template <int N>
void fixed_config_rest(FixedControlConfig<N>& c, const FixedPlanTable<N>& p, TimeNs period_ns) noexcept {
  c.motion = MotionLimits<PlanFixed>{p.cartesian[0], p.cartesian[1], p.cartesian[2],
                                     p.cartesian[3], p.cartesian[4], p.cartesian[5]};
  for (int i = 0; i < N; ++i) {
    c.rates.velocity(i) = p.velocity[i];
    c.rates.acceleration(i) = p.acceleration[i];
    c.rates.jerk(i) = p.jerk[i];
  }
  c.inverse.geometry = c.model.geometry;
  c.period_ns = period_ns;
  c.cycle_budget_ns = period_ns;
  c.watchdog_ns = 5 * period_ns;
}

}  // namespace detail

/// The configuration default_config(make_model(t), period_ns) would give, for the fixed task:
/// the model in Q28 (make_model's integer conversion; its SI accelerations and jerks saturate
/// and are not used), the Cartesian limits and the joint rates of the table in Q40. No
/// floating-point operation at run time (fixed_objects_are_float_free checks the instance).
template <int N>
FixedControlConfig<N> fixed_config(const RobotModelTable<N>& t, TimeNs period_ns = 4000000) noexcept {
  FixedControlConfig<N> c{make_model<LieFixed, N>(t), MotionLimits<PlanFixed>{}, InverseConfig<LieFixed, N>{}};
  detail::fixed_config_rest(c, detail::fixed_plan_table<N>(t), period_ns);
  return c;
}

/// The same configuration of a generated table, its Q28 and Q40 values converted at compile
/// time (the model from scalar_table_of, the rates from a constant FixedPlanTable): the same
/// values bit for bit, no conversion code at run time.
template <int N, const RobotModelTable<N>& Table>
FixedControlConfig<N> fixed_config(TimeNs period_ns = 4000000) noexcept {
  static constexpr detail::FixedPlanTable<N> kPlan = detail::fixed_plan_table<N>(Table);
  FixedControlConfig<N> c{make_model<LieFixed, N, Table>(), MotionLimits<PlanFixed>{}, InverseConfig<LieFixed, N>{}};
  detail::fixed_config_rest(c, kPlan, period_ns);
  return c;
}

/// Host-side conversion of a double configuration (runs double arithmetic: not for the FPU-less
/// board). The error is validate(c) when c is refused; otherwise the field group of the first
/// value outside its fixed-point range (Q28 +-8 for lengths, angles, bounds and the inverse;
/// Q40 +-8.4e6 for the Cartesian limits and joint rates); otherwise validate() of the result
/// (e.g. a bound that rounds to 0).
template <int N>
Result<FixedControlConfig<N>, ConfigError> to_fixed_config(const ControlConfig<double, N>& d) noexcept {
  using Q = LieFixed;
  using P = PlanFixed;
  ConfigError err = validate(d);
  auto note = [&err](ConfigError e) {
    if (err == ConfigError::None) err = e;
  };
  const double q_lim = Q::max().to_double();
  const double p_lim = P::max().to_double();
  auto q_of = [&](double x, ConfigError e) {
    if (!(x > -q_lim && x < q_lim)) note(e);
    return Q(x);
  };
  auto p_of = [&](double x, ConfigError e) {
    if (!(x > -p_lim && x < p_lim)) note(e);
    return P(x);
  };

  FixedControlConfig<N> c{RobotModel<Q, N>{}, MotionLimits<P>{}, InverseConfig<Q, N>{}};
  RobotModel<Q, N>& m = c.model;
  m.name = d.model.name;
  m.chain = d.model.chain.template cast<Q>();
  for (int i = 0; i < N; ++i) {
    m.limits.lower(i) = q_of(d.model.limits.lower(i), ConfigError::BadJointLimits);
    m.limits.upper(i) = q_of(d.model.limits.upper(i), ConfigError::BadJointLimits);
    m.limits.velocity(i) = q_of(d.model.limits.velocity(i), ConfigError::BadJointLimits);
    // Saturate in Q28 (not used by the fixed task): kept positive for JointLimits::validate.
    m.limits.acceleration(i) = Q(d.model.limits.acceleration(i));
    m.limits.jerk(i) = Q(d.model.limits.jerk(i));
    m.ready(i) = q_of(d.model.ready(i), ConfigError::BadReady);
    c.rates.velocity(i) = p_of(d.model.limits.velocity(i), ConfigError::BadJointLimits);
    c.rates.acceleration(i) = p_of(d.model.limits.acceleration(i), ConfigError::BadJointLimits);
    c.rates.jerk(i) = p_of(d.model.limits.jerk(i), ConfigError::BadJointLimits);
  }
  const CartesianLimits<double>& cl = d.model.cartesian;
  m.cartesian = CartesianLimits<Q>{Q(cl.v_lin), Q(cl.a_lin), Q(cl.j_lin), Q(cl.v_ang), Q(cl.a_ang), Q(cl.j_ang)};
  const Workspace<double>& w = d.model.workspace;
  const ConfigError bw = ConfigError::BadWorkspace;
  m.workspace = Workspace<Q>{q_of(w.r_min, bw), q_of(w.r_max, bw), q_of(w.z_min, bw), q_of(w.z_max, bw),
                             q_of(w.reach, bw),
                             Vec3<Q>(q_of(w.center(0), bw), q_of(w.center(1), bw), q_of(w.center(2), bw))};
  m.geometry = d.model.geometry;

  const MotionLimits<double>& ml = d.motion;
  const ConfigError bm = ConfigError::BadMotionLimits;
  c.motion = MotionLimits<P>{p_of(ml.v_lin, bm), p_of(ml.a_lin, bm), p_of(ml.j_lin, bm),
                             p_of(ml.v_ang, bm), p_of(ml.a_ang, bm), p_of(ml.j_ang, bm)};

  const InverseConfig<double, N>& iv = d.inverse;
  const ConfigError bi = ConfigError::BadInverse;
  c.inverse.method = iv.method;
  c.inverse.length_scale = q_of(iv.length_scale, bi);
  c.inverse.sigma_0 = q_of(iv.sigma_0, bi);
  c.inverse.lambda_max = q_of(iv.lambda_max, bi);
  for (int i = 0; i < N; ++i) c.inverse.weights(i) = q_of(iv.weights(i), bi);
  c.inverse.sigma_iterations = iv.sigma_iterations;
  c.inverse.sigma_warm_iterations = iv.sigma_warm_iterations;
  c.inverse.margins.sigma = q_of(iv.margins.sigma, bi);
  c.inverse.margins.wrist = q_of(iv.margins.wrist, bi);
  c.inverse.margins.elbow = q_of(iv.margins.elbow, bi);
  c.inverse.margins.shoulder = q_of(iv.margins.shoulder, bi);
  c.inverse.geometry = iv.geometry;

  c.period_ns = d.period_ns;
  c.freshness = d.freshness;
  c.watchdog_ns = d.watchdog_ns;
  c.max_span_ns = d.max_span_ns;
  c.command_timeout_ns = d.command_timeout_ns;
  c.following_error = q_of(d.following_error, ConfigError::BadLink);
  c.late_tolerance_ns = d.late_tolerance_ns;
  c.cycle_budget_ns = d.cycle_budget_ns;
  c.overrun_stop_count = d.overrun_stop_count;
  c.max_feature_rotation = q_of(d.max_feature_rotation, ConfigError::BadMagnitude);
  c.max_feature_translation = q_of(d.max_feature_translation, ConfigError::BadMagnitude);
  c.joint_margin = q_of(d.joint_margin, ConfigError::BadMargin);
  c.max_jog_ns = d.max_jog_ns;
  c.max_items_per_cycle = d.max_items_per_cycle;
  c.override_recovery_per_s = q_of(d.override_recovery_per_s, ConfigError::BadRecovery);
  c.limit_joint_acceleration = d.limit_joint_acceleration;
  c.limit_joint_jerk = d.limit_joint_jerk;
  c.gripper = d.gripper;
  if (err == ConfigError::None) err = validate(c);
  return {c, err};
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template FixedControlConfig<6> fixed_config<6>(const RobotModelTable<6>&, TimeNs) noexcept;
#endif

}  // namespace lieact::control
