#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/error.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>

#include <type_traits>

/// Joint limits (position, velocity, acceleration, jerk) and direction-keeping rescaling of a
/// joint increment (thesis 4.1.1: "the increment has to be rescaled according to the
/// exaggerated speed").
///
/// One control cycle of period dt applies dq' = s dq with s in [0, 1]. With the previous
/// cycle's joint velocity qd and acceleration qdd (finite differences of the applied
/// increments, see JointState::advance) each limit is linear in s:
///   position      lower <= q + s dq <= upper
///   velocity      |s dq / dt| <= v_max
///   acceleration  |s dq / dt^2 - qd / dt| <= a_max
///   jerk          |s dq / dt^3 - qd / dt^2 - qdd / dt| <= j_max
/// so each joint and limit gives an interval of s; their intersection with [0, 1] is taken and
/// its largest s returned. Position and velocity are hard: the returned s always satisfies them
/// (s = 0 does, for a state within limits). Acceleration and jerk are met whenever some s in
/// the hard interval meets them; otherwise (the direction itself would need a larger change
/// than one cycle allows) the report says which one cannot be met and s is the hard-feasible
/// value closest to meeting it. The caller learns s and the binding joint and limit, so the
/// motion generator upstream can slow down instead of being clipped every cycle.

namespace lieact {

template <typename S, int N>
struct JointLimits {
  JointVector<S, N> lower;
  JointVector<S, N> upper;
  JointVector<S, N> velocity;      ///< rad/s, > 0
  JointVector<S, N> acceleration;  ///< rad/s^2, > 0
  JointVector<S, N> jerk;          ///< rad/s^3, > 0

  /// NonFinite, or BadLimits if lower_i >= upper_i or a rate limit is <= 0.
  [[nodiscard]] KinError validate() const noexcept {
    if (!detail::all_finite(lower) || !detail::all_finite(upper) || !detail::all_finite(velocity) ||
        !detail::all_finite(acceleration) || !detail::all_finite(jerk))
      return KinError::NonFinite;
    for (int i = 0; i < N; ++i) {
      if (!(lower(i) < upper(i))) return KinError::BadLimits;
      if (!(velocity(i) > S(0) && acceleration(i) > S(0) && jerk(i) > S(0))) return KinError::BadLimits;
    }
    return KinError::None;
  }

  /// NonFinite if q has a NaN / infinite entry, OutsideLimits if some q_i is outside
  /// [lower_i, upper_i]; `joint` (if non-null) receives the first offending index.
  [[nodiscard]] KinError check_position(const JointVector<S, N>& q, int* joint = nullptr) const noexcept {
    for (int i = 0; i < N; ++i) {
      if (!ScalarTraits<S>::isfinite(q(i))) {
        if (joint != nullptr) *joint = i;
        return KinError::NonFinite;
      }
      if (q(i) < lower(i) || q(i) > upper(i)) {
        if (joint != nullptr) *joint = i;
        return KinError::OutsideLimits;
      }
    }
    return KinError::None;
  }
};

/// Joint state the rate limits refer to: position and the velocity / acceleration of the last
/// applied increments.
template <typename S, int N>
struct JointState {
  JointVector<S, N> q = zero_of<JointVector<S, N>>();
  JointVector<S, N> qd = zero_of<JointVector<S, N>>();
  JointVector<S, N> qdd = zero_of<JointVector<S, N>>();

  /// After applying dq over one period: q += dq, qd = dq / dt, qdd = (qd_new - qd_old) / dt.
  void advance(const JointVector<S, N>& dq, S period) noexcept {
    if constexpr (detail::kRawFixed<S>) {  // the 12 divisions by one divisor (same values)
      advance(dq, FixedDivisor<S::kFracBits>(period));
      return;
    }
    const JointVector<S, N> qd_new = dq / period;
    qdd = (qd_new - qd) / period;
    qd = qd_new;
    q += dq;
  }
  /// The same for Fixed<F> with the period's divisor formed by the caller (once for many
  /// periods of the same length: the servo's, built at its construction): the same values.
  template <int F>
  void advance(const JointVector<S, N>& dq, const FixedDivisor<F>& by) noexcept {
    static_assert(std::is_same_v<S, Fixed<F>>);
    JointVector<S, N> qd_new;
    for (int i = 0; i < N; ++i) qd_new(i) = by.divide(dq(i));
    for (int i = 0; i < N; ++i) qdd(i) = by.divide(qd_new(i) - qd(i));
    qd = qd_new;
    q += dq;
  }
};

enum class LimitKind : std::uint8_t { None = 0, Position, Velocity, Acceleration, Jerk };

template <typename S>
struct LimitScale {
  S scale;           ///< s in [0, 1]: the applied increment is s dq
  int joint;         ///< joint that bounds s (-1 if s = 1 without binding)
  LimitKind binding; ///< which limit bounds s
  bool feasible;     ///< false: acceleration or jerk cannot be met along dq (binding says which)
  KinError error;    ///< NonFinite (dq or state), BadArgument (period <= 0); then s = 0
};

namespace detail {

/// Interval of s with lo <= a s - b <= hi ... stored as [smin, smax]; empty when smin > smax.
template <typename S>
struct Interval {
  S lo;
  S hi;
  int lo_joint = -1;
  int hi_joint = -1;
  LimitKind hi_kind = LimitKind::None;
  LimitKind lo_kind = LimitKind::None;
};

/// Intersects iv with { s : lo <= a s <= hi }, recording which joint / kind moved a bound.
template <typename S>
void intersect(Interval<S>& iv, S a, S lo, S hi, int joint, LimitKind kind) noexcept {
  if (a == S(0)) {
    if (lo > S(0) || hi < S(0)) {  // the constraint fails for every s
      iv.lo = S(1);
      iv.hi = S(0);
      iv.hi_joint = joint;
      iv.hi_kind = kind;
    }
    return;
  }
  if constexpr (kRawFixed<S>) {
    // The quotients only matter where they move a bound. The rounded quotient is a
    // monotone function of the exact one and rounds a value of the format to itself, so an
    // exact quotient on the far side of a bound (decided on the raw values in int64: |x 2^F|
    // < 2^59, |a b| <= 2^62) leaves that bound as the division would: same bounds, same
    // joints and kinds, without the division (issue 16: 40 Q28 divisions a cycle).
    const std::int64_t ar = a.raw();
    const auto scaled = [](S x) { return std::int64_t{x.raw()} * (std::int64_t{1} << S::kFracBits); };
    // a > 0: lo / a <= iv.lo iff lo <= a iv.lo, hi / a >= iv.hi iff hi >= a iv.hi;
    // a < 0: the lower end is hi / a <= iv.lo iff hi >= a iv.lo, the upper lo / a >= iv.hi iff lo <= a iv.hi.
    const std::int64_t a_lo = ar * iv.lo.raw();
    const std::int64_t a_hi = ar * iv.hi.raw();
    const bool lo_stays = ar > 0 ? scaled(lo) <= a_lo : scaled(hi) >= a_lo;
    const bool hi_stays = ar > 0 ? scaled(hi) >= a_hi : scaled(lo) <= a_hi;
    if (!lo_stays) {
      const S l = (ar > 0 ? lo : hi) / a;
      if (l > iv.lo) {
        iv.lo = l;
        iv.lo_joint = joint;
        iv.lo_kind = kind;
      }
    }
    if (!hi_stays) {
      const S h = (ar > 0 ? hi : lo) / a;
      if (h < iv.hi) {
        iv.hi = h;
        iv.hi_joint = joint;
        iv.hi_kind = kind;
      }
    }
    return;
  }
  S l = lo / a;
  S h = hi / a;
  if (a < S(0)) {
    const S tmp = l;
    l = h;
    h = tmp;
  }
  if (l > iv.lo) {
    iv.lo = l;
    iv.lo_joint = joint;
    iv.lo_kind = kind;
  }
  if (h < iv.hi) {
    iv.hi = h;
    iv.hi_joint = joint;
    iv.hi_kind = kind;
  }
}

/// Ternary search for the s in [lo, hi] minimising a convex piecewise linear f (48 steps
/// shrink the interval by 3e-9 relative); f(s, arg) also names the joint that is worst at s,
/// and `joint` receives it at the returned s.
template <typename S, typename F>
[[gnu::always_inline]] inline S ternary_minimum(S lo, S hi, const F& worst, int& joint) noexcept {
  int arg = -1;
  for (int it = 0; it < 48; ++it) {
    const S m1 = lo + (hi - lo) / S(3);
    const S m2 = hi - (hi - lo) / S(3);
    if (worst(m1, arg) <= worst(m2, arg)) hi = m2;
    else lo = m1;
  }
  const S s = S(0.5) * (lo + hi);
  worst(s, joint);
  return s;
}

/// least_violation for bounded scalars (detail/bounded_limits.hpp).
template <typename S, int N>
S least_violation_bounded(const JointVector<S, N>& a, const JointVector<S, N>& b, const JointVector<S, N>& c,
                          S lo, S hi, int& joint) noexcept;

/// The s in [lo, hi] minimising f(s) = max_i (|a_i s - b_i| - c_i) / c_i, a convex piecewise
/// linear function, by ternary search; `joint` receives the joint that is worst there.
template <typename S, int N>
S least_violation(const JointVector<S, N>& a, const JointVector<S, N>& b, const JointVector<S, N>& c,
                  S lo, S hi, int& joint) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return least_violation_bounded<S, N>(a, b, c, lo, hi, joint);
  } else {
    auto worst = [&](S s, int& arg) {
      S w = S(-1);
      for (int i = 0; i < N; ++i) {
        const S v = (ScalarTraits<S>::abs(a(i) * s - b(i)) - c(i)) / c(i);
        if (v > w) {
          w = v;
          arg = i;
        }
      }
      return w;
    };
    return ternary_minimum(lo, hi, worst, joint);
  }
}

/// Acceleration then jerk within the hard interval (shared by limit_scale and
/// limit_scale_cycle): |aa s - ab| <= ac, |ja s - jb| <= jc.
template <typename S, int N>
LimitScale<S> rate_scale(const Interval<S>& hard, const JointVector<S, N>& aa, const JointVector<S, N>& ab,
                         const JointVector<S, N>& ac, const JointVector<S, N>& ja, const JointVector<S, N>& jb,
                         const JointVector<S, N>& jc) noexcept {
  Interval<S> acc = hard;
  for (int i = 0; i < N; ++i) intersect(acc, aa(i), ab(i) - ac(i), ab(i) + ac(i), i, LimitKind::Acceleration);
  if (acc.lo > acc.hi) {
    int joint = -1;
    const S s = least_violation(aa, ab, ac, hard.lo, hard.hi, joint);
    return {s, joint, LimitKind::Acceleration, false, KinError::None};
  }
  Interval<S> jrk = acc;
  for (int i = 0; i < N; ++i) intersect(jrk, ja(i), jb(i) - jc(i), jb(i) + jc(i), i, LimitKind::Jerk);
  if (jrk.lo > jrk.hi) {
    int joint = -1;
    const S s = least_violation(ja, jb, jc, acc.lo, acc.hi, joint);
    return {s, joint, LimitKind::Jerk, false, KinError::None};
  }
  const bool bound = jrk.hi < S(1);
  return {jrk.hi, bound ? jrk.hi_joint : -1, bound ? jrk.hi_kind : LimitKind::None, true, KinError::None};
}

}  // namespace detail

/// The largest s in [0, 1] for which s dq respects the limits from `state` (see file comment).
template <typename S, int N>
LimitScale<S> limit_scale(const JointLimits<S, N>& lim, const JointState<S, N>& state,
                          const JointVector<S, N>& dq, S period) noexcept {
  if (!(period > S(0)) || !ScalarTraits<S>::isfinite(period))
    return {S(0), -1, LimitKind::None, false, KinError::BadArgument};
  if (!detail::all_finite(dq) || !detail::all_finite(state.q) || !detail::all_finite(state.qd) ||
      !detail::all_finite(state.qdd))
    return {S(0), -1, LimitKind::None, false, KinError::NonFinite};
  const S inv_dt = S(1) / period;
  detail::Interval<S> hard{S(0), S(1)};
  for (int i = 0; i < N; ++i) {
    // Clamp the position room at 0 so a state marginally outside (rounding) may still stop.
    S room_lo = lim.lower(i) - state.q(i);
    S room_hi = lim.upper(i) - state.q(i);
    if (room_lo > S(0)) room_lo = S(0);
    if (room_hi < S(0)) room_hi = S(0);
    detail::intersect(hard, dq(i), room_lo, room_hi, i, LimitKind::Position);
    const S v = dq(i) * inv_dt;
    detail::intersect(hard, v, -lim.velocity(i), lim.velocity(i), i, LimitKind::Velocity);
  }
  LIEACT_ASSERT(hard.lo <= hard.hi);  // s = 0 always satisfies position and velocity
  // Acceleration: |a_i s - b_i| <= c_i with a_i = dq_i / dt^2, b_i = qd_i / dt.
  JointVector<S, N> aa, ab, ac, ja, jb, jc;
  for (int i = 0; i < N; ++i) {
    aa(i) = dq(i) * inv_dt * inv_dt;
    ab(i) = state.qd(i) * inv_dt;
    ac(i) = lim.acceleration(i);
    ja(i) = aa(i) * inv_dt;
    jb(i) = (state.qd(i) * inv_dt + state.qdd(i)) * inv_dt;
    jc(i) = lim.jerk(i);
  }
  return detail::rate_scale(hard, aa, ab, ac, ja, jb, jc);
}

/// Joint limits per control cycle, for scalars whose range does not hold SI rate limits
/// (Fixed<28>: +-8, while jerk limits are 1e2..1e4 rad/s^3): position limits (rad) and the
/// largest joint step v dt, change of step a dt^2 and change of that change j dt^3 (rad),
/// all well inside +-8 for periods of a few ms. Built from a model table by
/// cycle_limit_table / make_cycle_limits (models.hpp) or from SI limits by from_si.
template <typename S, int N>
struct CycleLimits {
  JointVector<S, N> lower;
  JointVector<S, N> upper;
  JointVector<S, N> step;          ///< v_max dt
  JointVector<S, N> step_change;   ///< a_max dt^2
  JointVector<S, N> step_change2;  ///< j_max dt^3

  /// From SI limits (host / tests; runs double arithmetic when S is not double).
  static CycleLimits from_si(const JointLimits<double, N>& l, double period) noexcept {
    CycleLimits c;
    for (int i = 0; i < N; ++i) {
      c.lower(i) = ScalarTraits<S>::from_double(l.lower(i));
      c.upper(i) = ScalarTraits<S>::from_double(l.upper(i));
      c.step(i) = ScalarTraits<S>::from_double(l.velocity(i) * period);
      c.step_change(i) = ScalarTraits<S>::from_double(l.acceleration(i) * period * period);
      c.step_change2(i) = ScalarTraits<S>::from_double(l.jerk(i) * period * period * period);
    }
    return c;
  }
};

/// The rate state of CycleLimits: position, the last applied step and the change of step
/// (dq_prev = qd dt, ddq_prev = qdd dt^2 of JointState).
template <typename S, int N>
struct CycleState {
  JointVector<S, N> q = zero_of<JointVector<S, N>>();
  JointVector<S, N> dq_prev = zero_of<JointVector<S, N>>();
  JointVector<S, N> ddq_prev = zero_of<JointVector<S, N>>();

  void advance(const JointVector<S, N>& dq) noexcept {
    ddq_prev = dq - dq_prev;
    dq_prev = dq;
    q += dq;
  }
};

/// limit_scale in per-cycle units: the same constraints multiplied by dt, dt^2, dt^3
///   lower <= q + s dq <= upper,  |s dq| <= step,  |s dq - dq_prev| <= step_change,
///   |s dq - dq_prev - ddq_prev| <= step_change2,
/// the same s, binding joint and kind (up to rounding). No division by the period, so every
/// intermediate of a fixed-point scalar stays in range (interval ends beyond [0, 1] may
/// saturate, which keeps their order against 0 and 1). Errors: NonFinite (then s = 0).
template <typename S, int N>
LimitScale<S> limit_scale_cycle(const CycleLimits<S, N>& lim, const CycleState<S, N>& state,
                                const JointVector<S, N>& dq) noexcept {
  if (!detail::all_finite(dq) || !detail::all_finite(state.q) || !detail::all_finite(state.dq_prev) ||
      !detail::all_finite(state.ddq_prev))
    return {S(0), -1, LimitKind::None, false, KinError::NonFinite};
  detail::Interval<S> hard{S(0), S(1)};
  for (int i = 0; i < N; ++i) {
    S room_lo = lim.lower(i) - state.q(i);
    S room_hi = lim.upper(i) - state.q(i);
    if (room_lo > S(0)) room_lo = S(0);
    if (room_hi < S(0)) room_hi = S(0);
    detail::intersect(hard, dq(i), room_lo, room_hi, i, LimitKind::Position);
    detail::intersect(hard, dq(i), -lim.step(i), lim.step(i), i, LimitKind::Velocity);
  }
  LIEACT_ASSERT(hard.lo <= hard.hi);
  const JointVector<S, N> jb = state.dq_prev + state.ddq_prev;
  return detail::rate_scale(hard, dq, state.dq_prev, lim.step_change, dq, jb, lim.step_change2);
}

}  // namespace lieact

// The bounded (fixed-point) form declared above.
#include <lieact/kinematics/detail/bounded_limits.hpp>
