#pragma once
#include <lieact/config.hpp>

#include <lieact/control/types.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/motion/joint.hpp>
#include <lieact/motion/sramp.hpp>
#include <lieact/scalar/literal.hpp>

/// The fixed-point forms of the Cartesian servo's look-ahead and joint filter
/// (control/servo.hpp): the servo of a LieFixed pose planning in PlanFixed (Plan != Pose)
/// replaces the divisions of the configuration's constants by products with their
/// reciprocals, rescales with per-cycle limits (CycleLimits) and first tries each check with
/// an upper bound made of products only, which decides every case far from a limit. The
/// float / double forms stay in servo.hpp.

namespace lieact::control::detail {

/// Reciprocals of the configuration's divisors in the look-ahead (fixed point: a Q40
/// division is a 64-step long division, about 10 multiplications; float and double divide,
/// so their results are unchanged). x * (1 / d) differs from x / d by the rounding of 1 / d
/// (1 LSB of Q40 on |1 / d| <= 1e4: a relative 1e-16 .. 1e-12).
template <typename Plan, int N>
struct ServoReciprocals {
  Plan period = Plan(1);
  Plan margin[4] = {Plan(1), Plan(1), Plan(1), Plan(1)};  ///< sigma, wrist, elbow, shoulder
  Plan a_lin = Plan(1), a_ang = Plan(1);
  Plan ramp_lin = Plan(0), ramp_ang = Plan(0);  ///< a / j (a quotient, not a reciprocal)
  JointArray<Plan, N> two_a{};                   ///< 1 / (2 a_i)
  /// An upper bound of stop_time(): 9/8 (v / a + a / j) at the Cartesian limits (the
  /// generator's speeds stay within them up to rounding; 1/8 of room).
  Plan stop_bound = Plan(0);
  Plan stop_bound_ramped = Plan(0);  ///< >= stop_times().total: V / A + 2.5 A / J, x 1.125
  Plan ramp_max = Plan(0);           ///< >= stop_times().ramp: the larger a / j
};

/// The stop time of the generator from its velocity and acceleration (the larger of the
/// linear and the angular part) and the larger ramp time of its acceleration.
template <typename Plan>
struct ServoStopTimes {
  Plan total = Plan(0);
  Plan ramp = Plan(0);  ///< the larger t_r
};

/// The reciprocals of a servo configuration c (ServoConfig<Pose, N, Plan>) at period dt.
template <typename Plan, int N, typename Config>
ServoReciprocals<Plan, N> servo_reciprocals_bounded(const Config& c, Plan dt) noexcept {
  ServoReciprocals<Plan, N> r;
  const auto& m = c.inverse.margins;
  const Plan ms[4] = {static_cast<Plan>(m.sigma), static_cast<Plan>(m.wrist), static_cast<Plan>(m.elbow),
                      static_cast<Plan>(m.shoulder)};
  if (dt > Plan(0)) r.period = Plan(1) / dt;
  for (int k = 0; k < 4; ++k) r.margin[k] = Plan(1) / ms[k];
  r.a_lin = Plan(1) / c.motion.a_lin;
  r.a_ang = Plan(1) / c.motion.a_ang;
  r.ramp_lin = c.motion.a_lin / c.motion.j_lin;
  r.ramp_ang = c.motion.a_ang / c.motion.j_ang;
  for (int i = 0; i < N; ++i) r.two_a[static_cast<std::size_t>(i)] = Plan(1) / (Plan(2) * c.acceleration_limit(i));
  const Plan tl = c.motion.v_lin * r.a_lin + r.ramp_lin;
  const Plan ta = c.motion.v_ang * r.a_ang + r.ramp_ang;
  r.stop_bound = (tl > ta ? tl : ta) * ::lieact::detail::lit<Plan>(1.125);
  const Plan k = ::lieact::detail::lit<Plan>(1.5);  // + the ramp a / j and a^2 / (2 j A)
  const Plan tl2 = tl + k * r.ramp_lin, ta2 = ta + k * r.ramp_ang;
  r.stop_bound_ramped = (tl2 > ta2 ? tl2 : ta2) * ::lieact::detail::lit<Plan>(1.125);
  r.ramp_max = r.ramp_lin > r.ramp_ang ? r.ramp_lin : r.ramp_ang;
  return r;
}

/// Whether a Fixed<F> pose is the identity, on the raw values.
template <typename S>
bool is_identity_fixed(const SE3<S>& t) noexcept {
  constexpr std::int32_t one = std::int32_t{1} << S::kFracBits;
  const Mat3<S>& r = t.rotation_matrix();
  for (int c = 0; c < 3; ++c) {
    if (t.translation()(c).raw() != 0) return false;
    for (int k = 0; k < 3; ++k)
      if (r(k, c).raw() != (k == c ? one : 0)) return false;
  }
  return true;
}

/// The fixed-point servo's constants of its configuration that the cycle would otherwise form
/// each period: the period's divisor (JointState::advance's 12 divisions by dt) and whether
/// the tool frame is the identity (issue 16). Float and double: empty.
template <typename Pose, bool Raw = ::lieact::detail::kRawFixed<Pose>>
struct ServoFixedConstants {
  ServoFixedConstants(Pose, const SE3<Pose>&) noexcept {}
};
template <typename Pose>
struct ServoFixedConstants<Pose, true> {
  ServoFixedConstants(Pose dt, const SE3<Pose>& flange_T_tool) noexcept
      : period(dt), identity_tool(is_identity_fixed(flange_T_tool)) {}
  FixedDivisor<Pose::kFracBits> period;
  bool identity_tool;
};

/// Per-cycle limits of the fixed-point rescaling (v dt, a dt^2, j dt^3 computed in Plan and
/// rounded to Pose); the rates that are off become max() (no increment of one cycle reaches it).
template <typename Pose, int N, typename Plan, typename Config>
CycleLimits<Pose, N> servo_cycle_limits_bounded(const Config& c, Plan dt) noexcept {
  CycleLimits<Pose, N> l;
  for (int i = 0; i < N; ++i) {
    l.lower(i) = c.model.limits.lower(i);
    l.upper(i) = c.model.limits.upper(i);
    l.step(i) = static_cast<Pose>(c.velocity_limit(i) * dt);
    l.step_change(i) = c.limit_joint_acceleration ? static_cast<Pose>(c.acceleration_limit(i) * dt * dt) : Pose::max();
    l.step_change2(i) = c.limit_joint_acceleration && c.limit_joint_jerk
                            ? static_cast<Pose>(c.jerk_limit(i) * dt * dt * dt)
                            : Pose::max();
  }
  return l;
}

/// The joint-limit rescale of CartesianServo::apply_increment, one dispatch for its two forms:
/// per cycle (Cycle, fixed point: the CycleLimits `cl` and their rate state `cs`, which
/// advances by the applied increment here) or in SI units (float / double: the JointLimits
/// `sl` and the rates of `js`, which the servo advances). With the joint filter (`q_filter`,
/// the filtered joints) the position limits first become [q_i - band(i), q_i + band(i)]
/// within the model's `model`. Returns s in [0, 1] (0 when the limits report an error) and
/// applied = s dq.
template <bool Cycle, typename Pose, int N, typename Band>
Pose servo_rescale(CycleLimits<Pose, N>& cl, JointLimits<Pose, N>& sl, CycleState<Pose, N>& cs,
                   const JointState<Pose, N>& js, const JointLimits<Pose, N>& model,
                   const JointVector<Pose, N>* q_filter, Band band, const JointVector<Pose, N>& dq, Pose dt,
                   JointVector<Pose, N>& applied) noexcept {
  if (q_filter != nullptr) {
    JointVector<Pose, N>& lower = Cycle ? cl.lower : sl.lower;
    JointVector<Pose, N>& upper = Cycle ? cl.upper : sl.upper;
    for (int i = 0; i < N; ++i) {
      const Pose b = band(i);
      const Pose lo = (*q_filter)(i) - b, hi = (*q_filter)(i) + b;
      lower(i) = lo > model.lower(i) ? lo : model.lower(i);
      upper(i) = hi < model.upper(i) ? hi : model.upper(i);
    }
  }
  LimitScale<Pose> ls;
  if constexpr (Cycle) ls = limit_scale_cycle(cl, cs, dq);
  else ls = limit_scale(sl, js, dq, dt);
  Pose s = ls.error == KinError::None ? ls.scale : Pose(0);
  if (s > Pose(1)) s = Pose(1);
  if (!(s >= Pose(0))) s = Pose(0);
  applied = s * dq;
  if constexpr (Cycle) cs.advance(applied);
  return s;
}

/// What the rounding of the joint filter's samples can add to their finite differences per
/// unit of the reserve (filter_limits): on fixed point one LSB of Pose (the Q40 plan rounded to
/// Q28 to nearest), divided by dt once, twice, three times ((ulp / dt) / dt / dt: no dt^3
/// alone, 1100 LSB of Q40 at 1 ms).
template <typename Plan>
struct SampleNoise {
  Plan u1, u2, u3;  ///< ulp / dt, ulp / dt^2, ulp / dt^3
};
template <typename Pose, typename Plan>
SampleNoise<Plan> sample_noise_bounded(Plan dt) noexcept {
  const Plan ulp = static_cast<Plan>(ScalarTraits<Pose>::epsilon());  // 1 LSB of Pose
  const Plan u1 = ulp / dt;
  const Plan u2 = u1 / dt;
  return SampleNoise<Plan>{u1, u2, u2 / dt};
}

/// An upper bound of the stop distance of the joint filter from y, by products only (the
/// exact one costs a square root and its divisions; fixed point): the speed never exceeds
/// vp = |v| + a^2 / J, the stop lasts at most 2|a| / J + vp / A + A / J (ramping |a| down,
/// the plateau, the release; 2 sqrt(v / J) <= v / A + A / J without one), so it covers at
/// most vp times that.
template <typename Plan>
Plan stop_reach_bound(const motion::AxisState<Plan>& y, Plan a_plan, const motion::LawConstants<Plan>& kc) noexcept {
  using T = ScalarTraits<Plan>;
  const Plan na = T::abs(y.a);
  const Plan vp = T::abs(y.v) + na * na * kc.iJ;
  return vp * ((Plan(2) * na + a_plan) * kc.iJ + vp * kc.iA);
}

/// The filter state y stops inside [lo, hi] even at stop_reach_bound: no closer look needed.
template <typename Plan>
bool stops_far_inside(const motion::AxisState<Plan>& y, Plan lo, Plan hi, Plan a_plan,
                      const motion::LawConstants<Plan>& kc) noexcept {
  const Plan far = stop_reach_bound(y, a_plan, kc);
  return y.p + far <= hi && y.p - far >= lo;
}

/// The joint filter's step at jerk j when the next state stops far inside [lo, hi]
/// (stop_reach_bound from it): x advances and no bisection is needed; else x stays.
template <typename Plan>
bool advance_if_far(motion::AxisState<Plan>& x, Plan j, Plan dt, Plan lo, Plan hi, Plan a_plan,
                    const motion::LawConstants<Plan>& kc) noexcept {
  const motion::AxisState<Plan> y = motion::advance(x, j, dt);
  if (!stops_far_inside(y, lo, hi, a_plan, kc)) return false;
  x = y;
  return true;
}

/// The joint at qn moving at v (accelerating by a_j) stays inside [lo, hi] even at the upper
/// bounds of the generator's stop (ServoReciprocals::stop_bound_ramped, ramp_max) and of its
/// own braking distance b_joint: the joint-limit look-ahead has nothing to check.
template <typename Plan, int N>
bool joint_far_inside(Plan qn, Plan v, Plan a_j, Plan b_joint, Plan lo, Plan hi,
                      const ServoReciprocals<Plan, N>& inv) noexcept {
  using T = ScalarTraits<Plan>;
  const Plan b_max = (T::abs(v) + ::lieact::motion::detail::half_of(T::abs(a_j)) * inv.ramp_max) * inv.stop_bound_ramped;
  const Plan far = b_joint > b_max ? b_joint : b_max;
  return qn + far <= hi && qn - far >= lo;
}

/// stop_time() with the reciprocals: v / A + A / J, the larger of the linear (vl) and the
/// angular (va) part.
template <typename Plan, int N>
Plan stop_time_bounded(Plan vl, Plan va, const ServoReciprocals<Plan, N>& inv) noexcept {
  const Plan tl = vl * inv.a_lin + inv.ramp_lin;
  const Plan ta = va * inv.a_ang + inv.ramp_ang;
  return tl > ta ? tl : ta;
}

/// stop_times() with the reciprocals, from the speeds vl, va and the accelerations along them
/// al, aa (linear, angular).
template <typename Plan, int N>
ServoStopTimes<Plan> stop_times_bounded(Plan vl, Plan va, Plan al, Plan aa,
                                        const ServoReciprocals<Plan, N>& inv) noexcept {
  using ::lieact::motion::detail::half_of;  // x / 2 as a rounded shift: the product by 0.5's value
  const Plan rl = al * inv.ramp_lin * inv.a_lin;  // a / J = a (A / J) / A
  const Plan ra = aa * inv.ramp_ang * inv.a_ang;
  const Plan tl = rl + (vl + half_of(al) * rl) * inv.a_lin + inv.ramp_lin;
  const Plan ta = ra + (va + half_of(aa) * ra) * inv.a_ang + inv.ramp_ang;
  return ServoStopTimes<Plan>{tl > ta ? tl : ta, rl > ra ? rl : ra};
}

}  // namespace lieact::control::detail
