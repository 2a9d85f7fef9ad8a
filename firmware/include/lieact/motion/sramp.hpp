#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/traits.hpp>

#include <type_traits>

/// Online jerk-limited 1-D law (the S-ramp of thesis 4.1.1/4.1.2 with eq. 4.29 corrected: docs/thesis-corrections.md).
///
/// Model. A 1-D axis is a triple integrator sampled at period T whose jerk is constant within
/// each period and chosen anew every cycle from the current state (p, v, a) and the goal g:
///   a' = a + j T,  v' = v + a T + j T^2/2,  p' = p + v T + a T^2/2 + j T^3/6     (exact).
/// Because the trajectory between samples is this exact polynomial, the finite differences of
/// the emitted samples are averages of the continuous derivatives: (p'-p)/T is the mean
/// velocity of the period, the second difference / T^2 a triangle-weighted mean of a(t), the
/// third difference / T^3 a weighted mean of j. Bounding |j| <= J, |a| at the samples <= A
/// (a(t) is piecewise linear) and the mean velocity of each period <= V therefore bounds the
/// finite differences of the emitted positions by the limits, which is what the tests check.
///
/// Choice of j each cycle (no memory of past plans, so the goal may move at every cycle):
///  1. Feasible interval [lo, hi] of jerks that keep the next state inside the envelope
///       |j| <= J,  |a'| <= A,  |mean velocity| <= V,  W(v', a') <= V,  W(-v', -a') <= V,
///     where W(v, a) = v + a|a|/(2J) + a T/2 is the velocity at which a ramp of a to zero
///     (jerk -J per full period, then one partial period) ends, plus the gap that makes the
///     envelope invariant under that ramp. The ramp is always feasible from inside the
///     envelope, so the interval is never empty there (proof sketch in docs/motion.md).
///  2. If the 3-step dead-beat jerks that land exactly on (g, 0, 0) are feasible, take the first
///     (this is what makes the axis stop exactly on the goal in discrete time).
///     With a moving goal the same steps run in the frame moving with the goal (choose_jerk).
///  3. Otherwise the stop surface: the stop position P(j) = p' + D(v', a') of the next state,
///     with D the distance of the time-optimal stop under (A, J) (eq. 4.29, corrected: it accounts for
///     the acceleration already built up), is increasing in j. Take j = hi if P(hi) <= g,
///     j = lo if P(lo) >= g, else the root of P(j) = g by a fixed number of Illinois steps.
/// Cost: a fixed maximum of evaluations (the root steps, kRootIterations by default, + 3),
/// no data-dependent loops.

namespace lieact::motion {

/// Literals of the planning scalar, folded at compile time (lieact/scalar/literal.hpp).
using lieact::detail::lit;

template <typename S>
constexpr S min_of(S a, S b) noexcept {
  return b < a ? b : a;
}
template <typename S>
constexpr S max_of(S a, S b) noexcept {
  return a < b ? b : a;
}
template <typename S>
constexpr S clamp_to(S x, S lo, S hi) noexcept {
  return x < lo ? lo : (hi < x ? hi : x);
}

/// floor(x) for 0 <= x, saturated at 2^30 (motion-local: ScalarTraits has no floor; the
/// integer conversion truncates toward zero, which is floor for x >= 0).
template <typename S>
S floor_bounded(S x) noexcept {
  const S cap = lit<S>(1073741824.0);
  if (!(x > lit<S>(0.0))) return lit<S>(0.0);
  if (!(x < cap)) return cap;
  return static_cast<S>(static_cast<std::int32_t>(x));
}

/// Limits of one axis: |velocity| <= v, |acceleration| <= a, |jerk| <= j (all > 0).
template <typename S>
struct AxisLimits {
  S v;
  S a;
  S j;
};

/// Continuous state of one axis at a sample instant.
template <typename S>
struct AxisState {
  S p;
  S v;
  S a;
};

namespace detail {
using ::lieact::detail::scaled_pow2;  // (scalar/literal.hpp)
/// x / 2 as lit<S>(0.5) * x rounds it (scaled_pow2<1>).
template <typename S>
constexpr S half_of(S x) noexcept {
  return scaled_pow2<1>(x);
}
/// 2 x as lit<S>(2.0) * x gives it: exact, or saturated with the sign of x (x + x).
template <typename S>
constexpr S twice_of(S x) noexcept {
  return x + x;
}
/// t x, the value of t * x bit for bit, for the law's products by the period (bounded
/// scalars). On a 64-bit raw type with F > 32 fraction bits (PlanFixed) and 0 <= t < 2^(32-F)
/// (t's raw value one word: a period below 3.9 ms on Q40), the product's one-word path
/// (FixedRawOps::mul_small_first: the exact product |t| |x| < 2^95 from two 32x32 partial
/// products, rounded half to even; its quotient below 2^62 raw, never saturated) inlined at
/// the call site: no call, no sign or magnitude of t, no test of the top words. Otherwise, and
/// in images built for size, the operator.
template <typename S>
[[gnu::always_inline]] constexpr S mul_period(S t, S x) noexcept {  // (also for size: t * x there)
#if !defined(LIEACT_SIZE_OVER_SPEED)
  if constexpr (requires { S::kFracBits; x.raw(); }) {
    using Raw = decltype(x.raw());
    constexpr int F = S::kFracBits;
    if constexpr (sizeof(Raw) == 8 && F > 32 && F < 64) {
      const auto ut = static_cast<std::uint64_t>(t.raw());
      if ((ut >> 32) == 0) {
        const Raw xr = x.raw();
        const std::uint64_t ux = xr < 0 ? 0u - static_cast<std::uint64_t>(xr) : static_cast<std::uint64_t>(xr);
        const auto ts = static_cast<std::uint32_t>(ut);
        const std::uint64_t p0 = std::uint64_t{static_cast<std::uint32_t>(ux)} * ts;
        const std::uint64_t m = (p0 >> 32) + (ux >> 32) * ts;  // floor(|t x| 2^-32) < 2^63
        const auto w0 = static_cast<std::uint32_t>(p0);
        const std::uint64_t q = m >> (F - 32);
        constexpr std::uint64_t kHalf = std::uint64_t{1} << (F - 33);
        const bool up = (m & kHalf) != 0 && ((m & (kHalf - 1)) != 0 || w0 != 0 || (q & 1u) != 0);
        const std::uint64_t r = q + (up ? 1u : 0u);
        return S::from_raw(static_cast<Raw>(xr < 0 ? 0u - r : r));
      }
    }
  }
#endif
  return t * x;
}
}  // namespace detail

/// Exact constant-jerk step of length t.
template <typename S>
constexpr AxisState<S> advance(const AxisState<S>& x, S j, S t) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {  // the same values, the halvings as shifts
    using detail::mul_period;
    const S st = lit<S>(1.0 / 6.0) * t;
    return {x.p + mul_period(t, x.v + mul_period(t, detail::half_of(x.a) + mul_period(st, j))),
            x.v + mul_period(t, x.a + mul_period(detail::half_of(t), j)), x.a + mul_period(t, j)};
  }
  const S h = lit<S>(0.5);
  const S sixth = lit<S>(1.0 / 6.0);
  return {x.p + t * (x.v + t * (h * x.a + sixth * t * j)), x.v + t * (x.a + h * t * j), x.a + t * j};
}

/// The constants of the law that depend only on the limits and the period, computed once
/// for axes that share them (the three axes of the per-axis law for a static goal).
/// `reciprocal` (law_constants_reciprocal, bounded scalars): iT, iJ and iA hold 1/T, 1/J
/// and 1/a_plan and the law multiplies by them instead of dividing (a Q40 division is a
/// 64-step long division, some 3000 instructions on the Cortex-M3; x * (1/d) differs from
/// x / d by the rounding of 1/d, a relative 1e-12 at most for |1/d| <= 1e4), and
/// feasible_jerks_rel skips the velocity bounds where they cannot bind, as for float.
template <typename S>
struct LawConstants {
  S a_plan;  ///< stop_plan_acceleration(lim, T)
  S iJ;      ///< 1/J (float, double: the closed-form stop surface; reciprocal)
  S cp;      ///< T^3/6 (float, double)
  S cv;      ///< T^2/2 (float, double)
  S far;     ///< stop_distance_bound + T^3 J/6 (float, double: choose_jerk's far test, goal at rest)
  S iT = S(0);  ///< 1/T (reciprocal)
  S iA = S(0);  ///< 1/a_plan (reciprocal)
  S sJ = S(0);  ///< sqrt(J) (reciprocal)
  S jT2 = S(0);  ///< J T T (reciprocal; the product in the order the law forms it)
  bool reciprocal = false;
  /// Bounded scalars' further products (reciprocal): J T and (J/2) T, J/2 rounded as the law
  /// rounds it. Float and double: no storage.
  struct Products {
    S jT = S(0);
    S hjT = S(0);
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (not in images built for size: no Newton step, no early rejection in their dead-beat test)
    S jT2s = S(0);  ///< (J T T) / 6 (the warm start's Newton slope, detail::newton_from_slope)
    S jT3 = S(0);   ///< 2 (J T T) T + 2^-34 (the dead-beat test's rejection bound, deadbeat_jerk_rel_bounded)
#endif
  };
  struct NoProducts {};
  [[no_unique_address]] std::conditional_t<ScalarTraits<S>::bounded, Products, NoProducts> pr{};
};

/// k holds reciprocal constants (law_constants_reciprocal). Only bounded scalars have them:
/// for float and double this is false at compile time, so their law keeps no run-time test.
template <typename S>
constexpr bool has_reciprocals(const LawConstants<S>* k) noexcept {
  return ScalarTraits<S>::bounded && k != nullptr && k->reciprocal;
}

/// Number of root-finding steps of the stop-surface law (fixed: bounded cost per cycle).
inline constexpr int kRootIterations = 6;

/// What the law is asked to do.
enum class AxisMode : std::uint8_t {
  Track,  ///< reach the goal position and rest there
  Stop,   ///< come to rest as fast as the limits allow (protective stop)
};

/// The feasible jerk interval of step 1 (see file comment). `ok` is false when the state is
/// outside the envelope (after state injection or a lowered limit); the interval is then the
/// one-point set of the recovery jerk that returns to the envelope fastest.
template <typename S>
struct JerkInterval {
  S lo;
  S hi;
  bool ok;
};

/// The bounded-scalar (fixed-point) forms of the steps below, in detail/bounded_sramp.hpp
/// (included at the end of this header): each step dispatches to its form once, at its top.
namespace detail {
template <typename S>
S stop_displacement_bounded(S v, S a, S A, S J, const LawConstants<S>* k) noexcept;
template <typename S>
S jerk_bound_velocity_bounded(S v, S a, S vmax, S J, S T, const LawConstants<S>* k) noexcept;
template <typename S>
S jerk_zero_release_bounded(S v, S a, S J, S T, const LawConstants<S>* k) noexcept;
template <typename S>
JerkInterval<S> feasible_jerks_rel_bounded(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T,
                                           const LawConstants<S>* k) noexcept;
template <typename S>
bool deadbeat_jerk_rel_bounded(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T, S lo, S hi, S& j_out,
                               const LawConstants<S>* kr) noexcept;
template <typename S>
LawConstants<S> law_constants_bounded(const AxisLimits<S>& lim, S T) noexcept;
template <typename S>
void add_reciprocals(LawConstants<S>& k, const AxisLimits<S>& lim, S T) noexcept;
template <typename S>
S secant_point_bounded(S lo, S hi, S flo, S fhi) noexcept;
template <typename S>
LIEACT_HOT_INLINE S track_on_stop_surface_bounded(const AxisState<S>& xr, const JerkInterval<S>& iv, const AxisLimits<S>& lim, S T,
                                int iterations, const LawConstants<S>& k, const LawConstants<S>* rk,
                                const S* j_prev) noexcept;
}  // namespace detail

/// Displacement of the time-optimal stop (to v = 0, a = 0) from (v, a) under |a| <= A,
/// |j| <= J (thesis 4.29 as corrected: the built-up acceleration is part of the braking).
/// The stop first drives a to a1 (jerk -J, or +J when |a| > A on entry), holds a1 = -A if
/// needed, then releases with +J; a1^2 = J v + a^2/2 without a plateau. Mirrored when the
/// release velocity v + a|a|/(2J) is negative.
template <typename S>
inline S stop_displacement_closed(S v, S a, S A, S J, S iJ) noexcept;

/// k (optional, reciprocal constants with A = k->a_plan): multiplications instead of the
/// divisions by J and A (bounded scalars only: detail::stop_displacement_bounded).
template <typename S>
S stop_displacement(S v, S a, S A, S J, const LawConstants<S>* k = nullptr) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::stop_displacement_bounded(v, a, A, J, k);
  } else {
    return stop_displacement_closed(v, a, A, J, lit<S>(1.0) / J);
  }
}

/// Float and double: stop_displacement with its phases in closed form (iJ = 1/J): without a
/// plateau, a -> a1 = -s at -J for t1 = (a + s)/J, then the release from -s, s^3/(6 J^2)
/// (the velocity at a1 is s^2/(2J)); with one, a -> -A, the plateau until v = A^2/(2J),
/// the release A^3/(6 J^2). The same displacement as the stepwise form (fixed point keeps
/// that one, detail::stop_displacement_bounded: its intermediates stay in range) to a few
/// eps, at half the instructions.
template <typename S>
LIEACT_HOT_INLINE S stop_displacement_closed(S v, S a, S A, S J, S iJ) noexcept {
  using ST = ScalarTraits<S>;
  const S h = lit<S>(0.5);
  const S sixth = lit<S>(1.0 / 6.0);
  S sgn = lit<S>(1.0);
  if (v + a * ST::abs(a) * (h * iJ) < lit<S>(0.0)) {
    v = -v;
    a = -a;
    sgn = lit<S>(-1.0);
  }
  const S s = ST::sqrt(max_of(J * v + h * a * a, lit<S>(0.0)));
  if (s <= A) {
    const S t1 = max_of((a + s) * iJ, lit<S>(0.0));
    return sgn * (t1 * (v + t1 * (h * a - sixth * J * t1)) + sixth * s * s * s * iJ * iJ);
  }
  const S jj = a > -A ? -J : J;
  const S t1 = ST::abs(a + A) * iJ;
  const S p1 = t1 * (v + t1 * (h * a + sixth * jj * t1));
  const S v1 = v + t1 * (a + h * jj * t1);
  const S t3 = A * iJ;
  const S t2 = max_of((v1 - h * A * t3) / A, lit<S>(0.0));
  return sgn * (p1 + t2 * (v1 - h * A * t2) + t3 * (v1 - A * t2 - lit<S>(1.0 / 3.0) * A * t3));
}

/// Largest jerk j with W(v', a') <= vmax for the next state (W as in the file comment);
/// W(next(j)) is increasing in j, solved in closed form in the unknown x = a'.
/// k (optional, bounded scalars, reciprocal constants of these J and T): sqrt(J), J T^2 and
/// 1/T from k instead of a square root and a division per call.
template <typename S>
S jerk_bound_velocity(S v, S a, S vmax, S J, S T, const LawConstants<S>* k = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (ST::bounded) {
    return detail::jerk_bound_velocity_bounded(v, a, vmax, J, T, k);
  } else {
    const S c = v + lit<S>(0.5) * a * T - vmax;
    S x;
    if (c <= lit<S>(0.0)) {  // root with a' >= 0: x^2/(2J) + x T + c = 0
      x = J * (-T + ST::sqrt(T * T - lit<S>(2.0) * c / J));
    } else {  // root with a' < 0: -x^2/(2J) + x T + c = 0
      x = J * T - ST::sqrt(J * J * T * T + lit<S>(2.0) * J * c);
    }
    return (x - a) / T;
  }
}

/// The jerk j for which the next state's release velocity v' + a'|a'|/(2J) is zero
/// (closed form in x = a', as jerk_bound_velocity but without the envelope gap).
template <typename S>
S jerk_zero_release(S v, S a, S J, S T, const LawConstants<S>* k = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (ST::bounded) {
    return detail::jerk_zero_release_bounded(v, a, J, T, k);
  } else {
    const S c = v + lit<S>(0.5) * a * T;
    S x;
    if (c <= lit<S>(0.0)) {
      x = J * (lit<S>(-0.5) * T + ST::sqrt(lit<S>(0.25) * T * T - lit<S>(2.0) * c / J));
    } else {
      x = lit<S>(0.5) * (J * T - ST::sqrt(J * J * T * T + lit<S>(8.0) * J * c));
    }
    return (x - a) / T;
  }
}

/// The interval of step 1 in the frame moving with the target velocity u (see choose_jerk):
/// x is the relative state (p - g, v - u, a) and the absolute bound |v| <= V becomes the
/// asymmetric relative bound -vlo <= v - u <= vhi with vhi = V - u, vlo = V + u (both >= 0
/// for |u| <= V). The W conditions are the 1-D envelope of the absolute velocity, unchanged
/// by the shift because u is constant (a and j are the same in both frames).
template <typename S>
LIEACT_HOT_INLINE JerkInterval<S> feasible_jerks_rel_inline(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T,
                                   const LawConstants<S>* k = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (ST::bounded) {
    return detail::feasible_jerks_rel_bounded(x, A, J, vhi, vlo, T, k);
  } else {
    S lo = -J;
    S hi = J;
    hi = min_of(hi, (A - x.a) / T);
    lo = max_of(lo, (-A - x.a) / T);
    if (hi < lo) {  // |a| > A on entry: reduce |a| at full jerk
      const S r = x.a > lit<S>(0.0) ? -J : J;
      return {r, r, false};
    }
    // The velocity bounds below cannot bind when the largest |W(v', a')| and |mean velocity|
    // any |j| <= J can reach, U = |v'|max + a'max^2/(2J) + a'max T/2 with
    // |v'| <= |v| + |a| T + J T^2/2, |a'| <= |a| + J T, is inside both bounds: the common case
    // away from the velocity limit, two square roots saved.
    const S h = lit<S>(0.5);
    const S na = ST::abs(x.a);
    const S am = na + J * T;
    const S u = ST::abs(x.v) + T * (na + h * J * T) + am * (h * am / J + h * T);
    if (u <= min_of(vhi, vlo)) return {lo, hi, true};
    const S mean_base = x.v + lit<S>(0.5) * x.a * T;
    hi = min_of(hi, jerk_bound_velocity(x.v, x.a, vhi, J, T));
    lo = max_of(lo, -jerk_bound_velocity(-x.v, -x.a, vlo, J, T));
    const S six_over_t2 = lit<S>(6.0) / (T * T);
    hi = min_of(hi, (vhi - mean_base) * six_over_t2);
    lo = max_of(lo, (-vlo - mean_base) * six_over_t2);
    if (hi < lo) {  // velocity outside the envelope: brake the side that is exceeded
      // Absolute velocity v = x.v + u > 0  <=>  x.v > (vhi - vlo) / 2.
      const S r = x.v > lit<S>(0.5) * (vhi - vlo) ? clamp_to(hi, -J, J) : clamp_to(lo, -J, J);
      const S ra = clamp_to(r, (-A - x.a) / T, (A - x.a) / T);
      return {ra, ra, false};
    }
    return {lo, hi, true};
  }
}

/// (The _inline forms are the bodies; the law inlines them, where GCC's size heuristics
/// otherwise kept one or the other out of line in float; their bounded forms stay calls, and
/// other callers take these calls.)
template <typename S>
JerkInterval<S> feasible_jerks_rel(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T,
                                   const LawConstants<S>* k = nullptr) noexcept {
  return feasible_jerks_rel_inline(x, A, J, vhi, vlo, T, k);
}

template <typename S>
JerkInterval<S> feasible_jerks(const AxisState<S>& x, const AxisLimits<S>& lim, S T) noexcept {
  return feasible_jerks_rel(x, lim.a, lim.j, lim.v, lim.v, T);
}

/// The dead-beat jerks j1, j2, j3 from the relative state x meet |j| <= J and keep every
/// step's state and mean velocity inside the envelope of the absolute limits (step 2 of the law).
template <typename S>
LIEACT_HOT_INLINE bool deadbeat_steps_inside(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T, S j1, S j2,
                                                         S j3) noexcept {
  using ST = ScalarTraits<S>;
  if (!(ST::abs(j2) <= J && ST::abs(j3) <= J)) return false;
  if constexpr (ST::bounded) {
    // The same tests on the same values: the positions are not tested (not formed), the mean
    // velocity is the inner sum of the next position (y.p + T mean, so one product serves
    // both), T/6 and T/2 formed once, the halvings as shifts.
    using detail::mul_period;
    const S st = lit<S>(1.0 / 6.0) * T;
    const S ht = detail::half_of(T);
    S yv = x.v + mul_period(T, x.a + mul_period(ht, j1));
    S ya = x.a + mul_period(T, j1);
    const S js[2] = {j2, j3};
    for (int k = 0; k < 2; ++k) {
      const S mean = yv + mul_period(T, detail::half_of(ya) + mul_period(st, js[k]));
      yv = yv + mul_period(T, ya + mul_period(ht, js[k]));
      ya = ya + mul_period(T, js[k]);
      if (!(ST::abs(ya) <= A && yv <= vhi && -yv <= vlo && mean <= vhi && -mean <= vlo)) return false;
    }
    return true;
  }
  AxisState<S> y = advance(x, j1, T);
  const S js[2] = {j2, j3};
  for (int k = 0; k < 2; ++k) {
    const S mean = y.v + T * (lit<S>(0.5) * y.a + lit<S>(1.0 / 6.0) * T * js[k]);
    y = advance(y, js[k], T);
    if (!(ST::abs(y.a) <= A && y.v <= vhi && -y.v <= vlo && mean <= vhi && -mean <= vlo)) return false;
  }
  return true;
}

/// 3-step dead-beat jerks to the relative rest (0, 0, 0): with x~ = (p_rel, v_rel T, a T^2)
/// and u = j T^3, u = -K x~, K = [[1, 2, 11/6], [-2, -3, -7/6], [1, 1, 1/3]] (inverse of the
/// 3-step reachability matrix times Phi^3). x is relative (see feasible_jerks_rel); returns
/// false if any step leaves the envelope of the absolute limits.
template <typename S>
LIEACT_HOT_INLINE bool deadbeat_jerk_rel_inline(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T, S lo, S hi,
                       S& j_out, const LawConstants<S>* kr = nullptr) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::deadbeat_jerk_rel_bounded(x, A, J, vhi, vlo, T, lo, hi, j_out, kr);
  } else {
    const S e = x.p;
    const S vt = x.v * T;
    const S at = x.a * T * T;
    const S t3 = T * T * T;
    const S u1 = -(e + lit<S>(2.0) * vt + lit<S>(11.0 / 6.0) * at);
    const S j1 = u1 / t3;
    if (!(j1 >= lo && j1 <= hi)) return false;
    const S u2 = -(lit<S>(-2.0) * e - lit<S>(3.0) * vt - lit<S>(7.0 / 6.0) * at);
    const S u3 = -(e + vt + lit<S>(1.0 / 3.0) * at);
    const S j2 = u2 / t3;
    const S j3 = u3 / t3;
    if (!deadbeat_steps_inside(x, A, J, vhi, vlo, T, j1, j2, j3)) return false;
    j_out = j1;
    return true;
  }
}

template <typename S>
bool deadbeat_jerk_rel(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T, S lo, S hi, S& j_out,
                       const LawConstants<S>* kr = nullptr) noexcept {
  return deadbeat_jerk_rel_inline(x, A, J, vhi, vlo, T, lo, hi, j_out, kr);
}

/// Absolute-frame form (goal g at rest), kept for callers of the static law.
template <typename S>
bool deadbeat_jerk(const AxisState<S>& x, S goal, const AxisLimits<S>& lim, S T, S lo, S hi,
                   S& j_out) noexcept {
  return deadbeat_jerk_rel(AxisState<S>{x.p - goal, x.v, x.a}, lim.a, lim.j, lim.v, lim.v, T, lo,
                           hi, j_out);
}

/// The secant point (lo f(hi) - hi f(lo)) / (f(hi) - f(lo)) of a bracket (bounded scalars:
/// lo + (hi - lo) r with the ratio r = -f(lo) / (f(hi) - f(lo)) on 32-bit words,
/// detail::secant_point_bounded, within (hi - lo) 2^-30 + 1 LSB of it and inside [lo, hi]).
template <typename S>
LIEACT_HOT_INLINE S secant_point(S lo, S hi, S flo, S fhi) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::secant_point_bounded(lo, hi, flo, fhi);
  } else {
    const S den = fhi - flo;
    return den > lit<S>(0.0) ? (lo * fhi - hi * flo) / den : lit<S>(0.5) * (lo + hi);
  }
}

/// Root of the increasing function f on [lo, hi] with f(lo) < 0 < f(hi): `iterations`
/// Illinois steps, then the secant estimate inside the final bracket.
template <typename S, class F>
S illinois_root(F&& f, S lo, S hi, S flo, S fhi, int iterations) noexcept {
  int side = 0;
  for (int it = 0; it < iterations; ++it) {
    S m = secant_point(lo, hi, flo, fhi);
    if (!(m > lo && m < hi)) m = lit<S>(0.5) * (lo + hi);
    const S fm = f(m);
    if (fm == lit<S>(0.0)) return m;
    if (fm < lit<S>(0.0)) {
      lo = m;
      flo = fm;
      if (side == -1) fhi = fhi * lit<S>(0.5);
      side = -1;
    } else {
      hi = m;
      fhi = fm;
      if (side == 1) flo = flo * lit<S>(0.5);
      side = 1;
    }
  }
  // Final secant estimate inside the bracket (closer than either end).
  return clamp_to(secant_point(lo, hi, flo, fhi), lo, hi);
}

/// The acceleration bound a stop is planned with: A lowered by min(J T/8, A/4). The ramp into
/// the braking plateau generally ends inside a period, where a constant jerk lags the
/// continuous plan by up to J T^2/8 in velocity; the reserve lets the next periods catch up,
/// so the state stays on the stop surface instead of overshooting.
template <typename S>
S stop_plan_acceleration(const AxisLimits<S>& lim, S T) noexcept {
  return lim.a - min_of(lim.j * T * lit<S>(0.125), lim.a * lit<S>(0.25));
}

/// Where the time-optimal stop (acceleration bound a_plan, jerk bound J) from the state after
/// one period at jerk j comes to rest.
template <typename S>
S rest_after(const AxisState<S>& x, S j, S a_plan, S J, S T, const LawConstants<S>* k = nullptr) noexcept {
  const AxisState<S> y = advance(x, j, T);
  return y.p + stop_displacement(y.v, y.a, a_plan, J, k);
}

/// Float and double: a bound on |D(v', a')|, the stop displacement (A_plan, J) of any next
/// state the feasible interval allows for a goal at rest (|a'| <= A, |W(v', a')| <= V,
/// |v'| <= vm = V + T (A + J T) since |a| <= A + J T whenever the interval is not empty),
/// with the margin 17/16 for rounding. Along the stop (mirrored if its release velocity is
/// negative) the speed stays within vm: it rises only while a > 0, to the release velocity
/// W0 <= W <= V, then falls to 0. The ramp to -A_plan lasts at most (|a'| + A_plan)/J, the
/// plateau covers at most vm^2/(2 A_plan) (it ends at the speed A_plan^2/(2J)), the release
/// starts at that speed and lasts A_plan/J (no plateau: both smaller). So
///   |D| <= vm (A + A_plan)/J + vm^2/(2 A_plan) + A_plan^3/(2 J^2).
template <typename S>
S stop_distance_bound(const AxisLimits<S>& lim, S a_plan, S iJ, S T) noexcept {
  const S h = lit<S>(0.5);
  const S vm = lim.v + T * (lim.a + lim.j * T);
  const S ap_j = a_plan * iJ;
  return lit<S>(17.0 / 16.0) * (vm * ((lim.a + a_plan) * iJ + vm * (h / a_plan)) + h * a_plan * ap_j * ap_j);
}

/// The constants of the 1-D law for limits lim at period T (LawConstants; bounded scalars:
/// detail::law_constants_bounded).
template <typename S>
LawConstants<S> law_constants(const AxisLimits<S>& lim, S T) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::law_constants_bounded(lim, T);
  }
  const S z = lit<S>(0.0);
  LawConstants<S> k{stop_plan_acceleration(lim, T), z, z, z, z};
  k.iJ = lit<S>(1.0) / lim.j;
  k.cp = lit<S>(1.0 / 6.0) * T * T * T;
  k.cv = lit<S>(0.5) * T * T;
  k.far = stop_distance_bound(lim, k.a_plan, k.iJ, T) + k.cp * lim.j;
  return k;
}

/// law_constants with the reciprocals (bounded scalars: the law then divides by nothing in
/// its common paths; float and double: law_constants).
template <typename S>
LawConstants<S> law_constants_reciprocal(const AxisLimits<S>& lim, S T) noexcept {
  LawConstants<S> k = law_constants(lim, T);
  if constexpr (ScalarTraits<S>::bounded) detail::add_reciprocals(k, lim, T);
  return k;
}

/// The root of the stop surface f (increasing) on the bracket [lo, hi] with f(lo) < 0 < f(hi)
/// (stop_surface_jerk, and the warm start's fallback in detail::stop_surface_jerk_warm).
template <typename S, class F>
LIEACT_HOT_INLINE S stop_surface_root(F&& f, const AxisState<S>& xr, S lo, S hi, S f_lo, S f_hi, S J, S T,
                                      int iterations, const LawConstants<S>* k) noexcept {
  // D has a kink where the release velocity of the next state is zero (the stop is then
  // the bare release ramp, exactly the last phase of a time-optimal stop, so roots sit on it):
  // split the bracket there and search the smooth piece.
  const S jk = jerk_zero_release(xr.v, xr.a, J, T, k);
  if (jk > lo && jk < hi) {
    const S fk = f(jk);
    if (fk == lit<S>(0.0)) return jk;
    if (fk < lit<S>(0.0)) {
      lo = jk;
      f_lo = fk;
    } else {
      hi = jk;
      f_hi = fk;
    }
  }
  return illinois_root(f, lo, hi, f_lo, f_hi, iterations);
}

/// Step 3 of the law on the stop surface f(j) = rest position after one period at j (relative
/// to the goal; increasing in j) over the feasible interval iv of the relative state xr.
/// lo_first only orders the evaluations of the ends (lo first for an axis whose last jerk was
/// in the lower half: one evaluation instead of two when it stays at lo); f increasing, the
/// result is the same.
template <typename S, class F>
LIEACT_HOT_INLINE S stop_surface_jerk(F&& f, const AxisState<S>& xr, const JerkInterval<S>& iv, S J, S T,
                    int iterations, bool lo_first, const LawConstants<S>* k = nullptr) noexcept {
  S fhi;
  S flo;
  if (lo_first) {
    flo = f(iv.lo);
    if (flo > lit<S>(0.0)) return iv.lo;
    fhi = f(iv.hi);
    if (fhi <= lit<S>(0.0)) return iv.hi;
    if (flo >= lit<S>(0.0)) return iv.lo;
  } else {
    fhi = f(iv.hi);
    if (fhi <= lit<S>(0.0)) return iv.hi;
    flo = f(iv.lo);
    if (flo >= lit<S>(0.0)) return iv.lo;
  }
  return stop_surface_root(f, xr, iv.lo, iv.hi, flo, fhi, J, T, iterations, k);
}

/// Step 3 of the law (file comment) for the relative state xr with the feasible interval iv,
/// goal velocity uu and the law constants k: rest_after with the j-free parts of the step
/// computed once, searched on the stop surface (stop_surface_jerk).
template <typename S>
LIEACT_HOT_INLINE S track_on_stop_surface(const AxisState<S>& xr, const JerkInterval<S>& iv,
                                                      const AxisLimits<S>& lim, S T, int iterations, S uu,
                                                      const LawConstants<S>& k, const LawConstants<S>* rk,
                                                      const S* j_prev) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::track_on_stop_surface_bounded(xr, iv, lim, T, iterations, k, rk, j_prev);
  } else {
    (void)rk;
    const S p0 = xr.p + T * (xr.v + T * (lit<S>(0.5) * xr.a));
    const S v0 = xr.v + T * xr.a;
    // A goal at rest far away: f(j) = p0 + T^3 j/6 + D with |D| <= b (stop_distance_bound)
    // and |j| <= J, so f > 0 on the whole interval when p0 > b + T^3 J/6 (k.far) and f < 0
    // when p0 < -k.far: the end the stop surface would choose (lo, hi), known without
    // evaluating it. The same jerk as the search below, at none of its cost.
    if (uu == lit<S>(0.0)) {
      if (p0 > k.far) return iv.lo;
      if (p0 < -k.far) return iv.hi;
    }
    const bool lo_first = j_prev != nullptr && *j_prev < lit<S>(0.5) * (iv.lo + iv.hi);
    return stop_surface_jerk(
        [&](S j) {
          return p0 + k.cp * j +
                 stop_displacement_closed(v0 + k.cv * j, xr.a + T * j, k.a_plan, lim.j, k.iJ);
        },
        xr, iv, lim.j, T, iterations, lo_first);
  }
}

/// Jerk toward the goal under `lim` (the law of the file comment). Precondition: lim > 0,
/// T > 0, finite state.
///
/// Moving goal (feed-forward): `u` is the goal's velocity, assumed constant over the plan
/// (the goal is at g + u t). The law runs in the frame moving with the goal: relative state
/// (p - g, v - u, a), relative goal (0, 0, 0) = absolute (g, u, 0), so the plan is the
/// time-optimal jerk-limited rendezvous with the moving goal; the velocity bound applies to
/// the absolute velocity (relative bounds [-(V + u), V - u]). u is clamped to [-V, V]: a goal
/// faster than V is followed at V. Because p_rel evolves by the same exact integrator
/// (the goal moves by u T per period), the law's relative state is exact and a goal at
/// constant u is tracked with zero steady-state error. Stop mode brings the *relative*
/// velocity to zero (u = 0 for a protective stop).
/// (choose_jerk_inline: the body, inlined into choose_jerk and into the per-axis law's loop
/// over three axes, choose_jerk_axes in vector_axis.hpp.)
template <typename S>
LIEACT_HOT_INLINE S choose_jerk_inline(const AxisState<S>& x, S goal, const AxisLimits<S>& lim, S T,
                                                   AxisMode mode, S u, int iterations,
                                                   const LawConstants<S>* kp, const S* j_prev) noexcept {
  const S uu = clamp_to(u, -lim.v, lim.v);
  const AxisState<S> xr{x.p - goal, x.v - uu, x.a};
  const S vhi = lim.v - uu;
  const S vlo = lim.v + uu;
  S j0 = lit<S>(0.0);
  if (mode == AxisMode::Stop) {
    // Relative velocity target 0: j0 = the root of W(next(j)) = 0. W is odd and increasing in
    // j, so j0 lies between the two W bounds of the interval (W(next) = -vlo <= 0 <= vhi):
    // if j0 also meets |j| <= J, |a'| <= A and the mean-velocity bounds it is the clipped
    // result itself, and the W bounds (two square roots) need not be computed.
    j0 = jerk_bound_velocity(xr.v, xr.a, lit<S>(0.0), lim.j, T, kp);
    const S mean = xr.v + T * (lit<S>(0.5) * xr.a + lit<S>(1.0 / 6.0) * T * j0);
    const S a1 = xr.a + T * j0;
    if (j0 >= -lim.j && j0 <= lim.j && a1 >= -lim.a && a1 <= lim.a && mean <= vhi && -mean <= vlo)
      return j0;
  }
  // Reciprocal constants (law_constants_reciprocal, bounded scalars) are used throughout;
  // others only in step 3.
  const LawConstants<S>* rk = has_reciprocals(kp) ? kp : nullptr;
  const JerkInterval<S> iv = feasible_jerks_rel_inline(xr, lim.a, lim.j, vhi, vlo, T, rk);
  if (!iv.ok) return iv.lo;
  if (mode == AxisMode::Stop) return clamp_to(j0, iv.lo, iv.hi);
  S jd;
  if (deadbeat_jerk_rel_inline(xr, lim.a, lim.j, vhi, vlo, T, iv.lo, iv.hi, jd, rk)) return jd;
  if constexpr (ScalarTraits<S>::bounded) {  // (bounded: the given constants by reference, no copy)
    if (kp != nullptr) return track_on_stop_surface(xr, iv, lim, T, iterations, uu, *kp, rk, j_prev);
  }
  const LawConstants<S> k = kp != nullptr ? *kp : law_constants(lim, T);  // (only on this path)
  return track_on_stop_surface(xr, iv, lim, T, iterations, uu, k, rk, j_prev);
}

template <typename S>
S choose_jerk(const AxisState<S>& x, S goal, const AxisLimits<S>& lim, S T, AxisMode mode,
              S u, int iterations, const LawConstants<S>* kp, const S* j_prev) noexcept {
  return choose_jerk_inline(x, goal, lim, T, mode, u, iterations, kp, j_prev);
}

/// The law (its constants computed where the Track path needs them); j_prev (optional) is the
/// axis' jerk of the last period, which only orders the stop-surface evaluations (stop_surface_jerk).
template <typename S>
S choose_jerk(const AxisState<S>& x, S goal, const AxisLimits<S>& lim, S T,
              AxisMode mode = AxisMode::Track, S u = lit<S>(0.0),
              int iterations = kRootIterations, const S* j_prev = nullptr) noexcept {
  return choose_jerk(x, goal, lim, T, mode, u, iterations, static_cast<const LawConstants<S>*>(nullptr),
                     j_prev);
}

}  // namespace lieact::motion

#include <lieact/motion/detail/bounded_sramp.hpp>
