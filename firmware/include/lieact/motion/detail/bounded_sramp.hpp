#pragma once
// (included by lieact/motion/sramp.hpp at its end: the declarations, types and float forms
// come from there)

/// The bounded-scalar (fixed-point, PlanFixed) forms of the steps of the 1-D law of
/// sramp.hpp. Each public step dispatches here once, at its top, for ScalarTraits<S>::bounded;
/// the float/double form stays in sramp.hpp. The differences, shared by all of them: no
/// product is formed whose intermediate leaves the range of the format (J^2 T^2, s^3, T^3 /
/// 6 = 183 LSB of Q40 times j), and with the reciprocal constants of
/// law_constants_reciprocal (k->reciprocal) the divisions by T, J and a_plan become
/// multiplications (a Q40 division is a 64-step long division, some 3000 instructions on the
/// Cortex-M3).

namespace lieact::motion::detail {

/// stop_displacement_closed reordered so that every intermediate stays in range (no s^3 or
/// J t1 formed: J t1 = a + s, s^3 / (6 J^2) = s (s / J)^2 / 6), iJ = 1/J and, with rc,
/// iA = 1/A (the plateau's division otherwise). The halvings are shifts (half_of) and the
/// mirror's sign a negation, the values of the products by 1/2 and by -1 they replace.
/// What the warm start's Newton step (newton_from_slope) needs of a stop evaluation: the
/// mirrored state (vm, am) and s of the plain branch (no plateau, a + s > 0), where the stop
/// displacement is D = (s^2 (s + am) - am^3 / 6) / J^2 and smooth in (v, a).
template <typename S>
struct StopSlope {
  S s;
  S am;
  S vm;
  S q;  ///< am / J as t1 - r = (a + s) / J - s / J (the stop's own quotients: no product)
  bool mirror = false;
  bool smooth = false;
};

template <typename S>
S stop_displacement_bounded(S v, S a, S A, S J, S iJ, S iA, bool rc, StopSlope<S>* info = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  const S sixth = lit<S>(1.0 / 6.0);
  // v + (a |a| / 2) / J < 0 (iJ > 0): known from the signs when v and a do not differ in
  // sign (the sum of two terms of one sign keeps it, also when it saturates); formed otherwise.
  const S z = lit<S>(0.0);
  const bool mirror = (v < z) == (a < z) || a == z ? v < z : v + half_of(a * ST::abs(a)) * iJ < z;
  if (mirror) {
    v = -v;
    a = -a;
  }
  const S ha = half_of(a);
  const S s = ST::sqrt(max_of(J * v + ha * a, lit<S>(0.0)));
  if (s <= A) {  // a -> -s at -J (J t1 = a + s >= 0 after the mirror), then the release from -s
    const S d = max_of(a + s, lit<S>(0.0));
    const S t1 = d * iJ;
    const S r = s * iJ;
    if (info != nullptr) *info = StopSlope<S>{s, a, v, t1 - r, mirror, a + s > z};
    const S x = t1 * (v + t1 * (ha - sixth * d)) + sixth * s * (r * r);
    return mirror ? -x : x;
  }
  // Plateau at -A: a -> -A at -J (a > -A) or +J (a <= -A), jj t1 = -(a + A) both ways.
  if (info != nullptr) info->smooth = false;
  const S d = a + A;
  const S t1 = ST::abs(d) * iJ;
  const S p1 = t1 * (v + t1 * (ha - sixth * d));
  const S v1 = v + t1 * (a - half_of(d));
  const S t3 = A * iJ;
  const S hA = half_of(A);
  const S dv = v1 - hA * t3;  // the plateau ends at the release velocity A^2 / (2J)
  const S t2 = max_of(rc ? dv * iA : dv / A, lit<S>(0.0));
  const S x = p1 + t2 * (v1 - hA * t2) + t3 * (v1 - A * t2 - lit<S>(1.0 / 3.0) * A * t3);
  return mirror ? -x : x;
}

/// stop_displacement: the closed form above (one square root and about 10 products; the
/// stepwise form of the stop, four constant-jerk steps, cost twice that), 1/J and 1/A from k
/// when it holds the reciprocals.
template <typename S>
S stop_displacement_bounded(S v, S a, S A, S J, const LawConstants<S>* k) noexcept {
  const bool rc = k != nullptr && k->reciprocal;
  return stop_displacement_bounded(v, a, A, J, rc ? k->iJ : lit<S>(1.0) / J, rc ? k->iA : lit<S>(0.0), rc);
}

/// jerk_bound_velocity: both branches as x = -2c sqrt(J) / (sqrt(J) T + sqrt(J T^2 + 2|c|))
/// (the roots multiplied out): no J^2 T^2 (out of range), no T^2 alone (few significant
/// bits), no difference of nearly equal roots; every intermediate is bounded by
/// max(J T, |c|, 1e2). sqrt(J), J T^2 and 1/T from k with the reciprocals.
template <typename S>
S jerk_bound_velocity_bounded(S v, S a, S vmax, S J, S T, const LawConstants<S>* k) noexcept {
  using ST = ScalarTraits<S>;
  const S c = v + half_of(a) * T - vmax;
  const bool rc = k != nullptr && k->reciprocal;
  const S sj = rc ? k->sJ : ST::sqrt(J);
  const S jt2 = rc ? k->jT2 : J * T * T;
  const S x = -(twice_of(c) * sj) / (sj * T + ST::sqrt(jt2 + twice_of(ST::abs(c))));
  return rc ? (x - a) * k->iT : (x - a) / T;
}

/// jerk_zero_release: x = -4c sqrt(J) / (sqrt(J) T + sqrt(J T^2 + 8|c|)), as above.
template <typename S>
S jerk_zero_release_bounded(S v, S a, S J, S T, const LawConstants<S>* k) noexcept {
  using ST = ScalarTraits<S>;
  const S c = v + half_of(a) * T;
  const bool rc = k != nullptr && k->reciprocal;
  const S sj = rc ? k->sJ : ST::sqrt(J);
  const S jt2 = rc ? k->jT2 : J * T * T;
  const S x = -(twice_of(twice_of(c)) * sj) / (sj * T + ST::sqrt(jt2 + twice_of(twice_of(twice_of(ST::abs(c))))));
  return rc ? (x - a) * k->iT : (x - a) / T;
}

/// feasible_jerks_rel: the same interval, 6 dv / T^2 without forming T^2, and with the
/// reciprocals the acceleration bounds (A -+ a) / T only where they can be below J (A -+ a
/// < J T, the cached product: a + T J <= A otherwise, to the rounding of J T, and safe_jerk
/// projects a' onto |a'| <= A whatever the law asks; an image built for size forms both, the
/// form before round (j)) and the test that the velocity bounds cannot bind (the float form's, with 1/J,
/// less a margin of 2^-20, 1e-6 in the unit of v, for the rounding of its few products).
template <typename S>
JerkInterval<S> feasible_jerks_rel_bounded(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T,
                                           const LawConstants<S>* k) noexcept {
  S lo = -J;
  S hi = J;
  const bool rc = has_reciprocals(k);
  if (rc) {
#if defined(LIEACT_SIZE_OVER_SPEED)  // (images built for size: both products, 168 B less flash at -Os)
    hi = min_of(hi, (A - x.a) * k->iT);
    lo = max_of(lo, (-A - x.a) * k->iT);
#else  // (A - a) / T binds only below J: A - a < J T (J T of these limits, add_reciprocals)
    if (A - x.a < k->pr.jT) hi = min_of(hi, (A - x.a) * k->iT);
    if (A + x.a < k->pr.jT) lo = max_of(lo, (-A - x.a) * k->iT);
#endif
  } else {
    hi = min_of(hi, (A - x.a) / T);
    lo = max_of(lo, (-A - x.a) / T);
  }
  if (hi < lo) {  // |a| > A on entry: reduce |a| at full jerk
    const S r = x.a > lit<S>(0.0) ? -J : J;
    return {r, r, false};
  }
  if (rc) {
    using ST = ScalarTraits<S>;
    const S na = ST::abs(x.a);
    const S am = na + k->pr.jT;  // (J T and (J/2) T of these limits, formed once: add_reciprocals)
    const S u = ST::abs(x.v) + mul_period(T, na + k->pr.hjT) + am * (half_of(am) * k->iJ + half_of(T));
    if (u <= min_of(vhi, vlo) - lit<S>(0.00000095367431640625)) return {lo, hi, true};
  }
  const S mean_base = x.v + half_of(x.a) * T;
  hi = min_of(hi, jerk_bound_velocity_bounded(x.v, x.a, vhi, J, T, k));
  lo = max_of(lo, -jerk_bound_velocity_bounded(-x.v, -x.a, vlo, J, T, k));
  if (rc) {
    hi = min_of(hi, (lit<S>(6.0) * (vhi - mean_base) * k->iT) * k->iT);
    lo = max_of(lo, (lit<S>(6.0) * (-vlo - mean_base) * k->iT) * k->iT);
  } else {
    hi = min_of(hi, (lit<S>(6.0) * (vhi - mean_base) / T) / T);
    lo = max_of(lo, (lit<S>(6.0) * (-vlo - mean_base) / T) / T);
  }
  if (hi < lo) {  // velocity outside the envelope: brake the side that is exceeded
    const S r = x.v > half_of(vhi - vlo) ? clamp_to(hi, -J, J) : clamp_to(lo, -J, J);
    const S ra = clamp_to(r, rc ? (-A - x.a) * k->iT : (-A - x.a) / T, rc ? (A - x.a) * k->iT : (A - x.a) / T);
    return {ra, ra, false};
  }
  return {lo, hi, true};
}

/// deadbeat_jerk_rel: j = u / T^3 in Horner form in 1/T, ((k0 e / T + k1 v) / T + k2 a) / T.
/// Each stage is rounded in its own unit (m/s, m/s^2, m/s^3) instead of T^3 = 1e-9 being 4
/// LSB of Q32; only the last division can saturate, so a saturated jerk keeps its sign. With
/// the reciprocals, times 1/T.
template <typename S>
bool deadbeat_jerk_rel_bounded(const AxisState<S>& x, S A, S J, S vhi, S vlo, S T, S lo, S hi, S& j_out,
                               const LawConstants<S>* kr) noexcept {
  const S e = x.p;
  S j1;
  S j2;
  S j3;
  if (has_reciprocals(kr)) {
    // j1 T^3 = -(e + 2 v T + (11/6) a T^2) from three products by T (operands below 2^32:
    // two partial products each) instead of the four by 1/T: beyond 2 J T^3 (+ 64 LSB for the
    // roundings of both forms, each a few LSB of this position or a relative 2^-50 of j1) the
    // Horner jerk below is beyond J, outside [lo, hi]: the same rejection, fewer instructions.
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (left out of images built for size: 350 B of flash at -Os)
    const S u1 = e + mul_period(T, twice_of(x.v) + lit<S>(11.0 / 6.0) * mul_period(T, x.a));
    if (!(ScalarTraits<S>::abs(u1) <= kr->pr.jT3)) return false;
#endif
    const S iT = kr->iT;
    const S eT = e * iT;  // (j1 and j3 form the same product)
    j1 = -(((eT + twice_of(x.v)) * iT + lit<S>(11.0 / 6.0) * x.a) * iT);
    if (!(j1 >= lo && j1 <= hi)) return false;
    j2 = ((twice_of(e) * iT + (twice_of(x.v) + x.v)) * iT + lit<S>(7.0 / 6.0) * x.a) * iT;  // (3 v exact or saturated)
    j3 = -(((eT + x.v) * iT + lit<S>(1.0 / 3.0) * x.a) * iT);
  } else {
    j1 = -(((e / T + lit<S>(2.0) * x.v) / T + lit<S>(11.0 / 6.0) * x.a) / T);
    if (!(j1 >= lo && j1 <= hi)) return false;
    j2 = ((lit<S>(2.0) * e / T + lit<S>(3.0) * x.v) / T + lit<S>(7.0 / 6.0) * x.a) / T;
    j3 = -(((e / T + x.v) / T + lit<S>(1.0 / 3.0) * x.a) / T);
  }
  if (!deadbeat_steps_inside(x, A, J, vhi, vlo, T, j1, j2, j3)) return false;
  j_out = j1;
  return true;
}

/// law_constants: the stop's acceleration bound only; iJ, cp, cv and far stay 0 (iJ and the
/// other reciprocals come from add_reciprocals, law_constants_reciprocal; cp, cv and far serve
/// the float/double law only).
template <typename S>
LawConstants<S> law_constants_bounded(const AxisLimits<S>& lim, S T) noexcept {
  const S z = lit<S>(0.0);
  LawConstants<S> k{stop_plan_acceleration(lim, T), z, z, z, z};
  return k;
}

/// law_constants_reciprocal: the reciprocals of the limits and the period (LawConstants).
template <typename S>
void add_reciprocals(LawConstants<S>& k, const AxisLimits<S>& lim, S T) noexcept {
  k.iJ = lit<S>(1.0) / lim.j;
  k.iT = lit<S>(1.0) / T;
  k.iA = lit<S>(1.0) / k.a_plan;
  k.sJ = ScalarTraits<S>::sqrt(lim.j);
  k.jT2 = lim.j * T * T;
  k.pr.jT = lim.j * T;
  k.pr.hjT = half_of(lim.j) * T;
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (the Newton step and the dead-beat test's early rejection: not in images built for size)
  k.pr.jT2s = lit<S>(1.0 / 6.0) * k.jT2;
  k.pr.jT3 = twice_of(k.jT2 * T) + lit<S>(0.0000000000582076609134674072265625);  // (+ 2^-34: 64 LSB of Q40)
#endif
  k.reciprocal = true;
}

/// secant_point on bounded scalars (issue 16, round (j)): the quotient of the secant, a Q40
/// division (Knuth D on 64-bit digits, about 300 instructions on the Cortex-M3, one per
/// secant of the stop-surface search), replaced by a ratio on 32-bit words. For
/// f(lo) < 0 < f(hi) the secant point is lo + (hi - lo) r with r = n / d in (0, 1),
/// n = -f(lo), d = f(hi) - f(lo) (exact in uint64: each term is below 2^63). Both are
/// normalised by the same shift so that d's top bit is bit 63 (n < d keeps n below 2^64), and
/// their top words n1 <= d1 (d1 >= 2^31) give q = floor(n1 2^31 / d1) <= 2^31 by one 64 / 32
/// division (udivrem64_32: n1 2^31 / 2^32 < d1). |n1 / d1 - r| <= 1 / d1 <= 2^-31 (the
/// dropped low words) and the floor 2^-31 more, so |q 2^-31 - r| <= 2^-30 and the point
/// lo + floor((hi - lo) q 2^-31) is within (hi - lo) 2^-30 + 1 LSB of the exact secant point,
/// and inside [lo, hi] (q <= 2^31). The root search keeps its bracket and its ends, so the
/// law's jerk stays in its feasible interval whatever the ratio's rounding; only where in the
/// bracket the secant lands moves, by at most 2^-30 of the bracket (J/8 at most on the warm
/// start: 1.2e-10 J). A bracket whose values do not have the signs above takes the midpoint,
/// as the general form does for den <= 0.
/// (secant_point_is_within_its_bound checks the bound against the exact quotient.)
template <typename S>
S secant_point_bounded(S lo, S hi, S flo, S fhi) noexcept {
  const S z = lit<S>(0.0);
  if (!(flo < z && fhi > z && lo <= hi)) [[unlikely]] {
    const S den = fhi - flo;
    return den > z ? (lo * fhi - hi * flo) / den : half_of(lo + hi);
  }
  const auto n0 = static_cast<std::uint64_t>(-static_cast<std::int64_t>(flo.raw()));  // (raw > INT64_MIN: 2^63 at most)
  const std::uint64_t d0 = n0 + static_cast<std::uint64_t>(static_cast<std::int64_t>(fhi.raw()));  // < 2^64
  const int sh = __builtin_clzll(d0);
  const auto n1 = static_cast<std::uint32_t>((n0 << sh) >> 32);
  const auto d1 = static_cast<std::uint32_t>((d0 << sh) >> 32);  // >= 2^31
  std::uint32_t rem = 0;
  const std::uint32_t q = ::lieact::detail::fixed::udivrem64_32(std::uint64_t{n1} << 31, d1, rem);  // <= 2^31
  const std::uint64_t w = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi.raw())) -
                          static_cast<std::uint64_t>(static_cast<std::int64_t>(lo.raw()));  // hi - lo < 2^64
  const std::uint64_t p0 = std::uint64_t{static_cast<std::uint32_t>(w)} * q;
  const std::uint64_t p1 = (w >> 32) * q;  // < 2^63
  const std::uint64_t dw = (p1 << 1) + (p0 >> 31);  // floor(w q 2^-31) <= w
  using Raw = decltype(lo.raw());
  return S::from_raw(static_cast<Raw>(static_cast<std::int64_t>(static_cast<std::uint64_t>(static_cast<std::int64_t>(lo.raw())) + dw)));
}

/// The warm start's step (stop_surface_jerk_warm), a fraction of J (1/32 costs as much at the
/// control bench's median and more at its p99).
inline constexpr double kWarmStep = 1.0 / 8.0;  // (scaled_pow2<3> in stop_surface_jerk_warm)

/// stop_surface_jerk started from jp, the axis' jerk of the last period (bounded scalars,
/// with the reciprocal constants k; the generator's per-axis law, which passes the law's own
/// last jerks). A tracking axis moves its root little from one period to the next (the
/// control bench's circle: by 3e-4 J at the median, 1.4e-3 J at p90), so f at jp clamped to
/// the interval and a step of kWarmStep J toward the root's side bracket it: the secant inside
/// that bracket, two evaluations instead of the cold search's five (the ends, the kink, two
/// Illinois steps), and closer to the root than the cold search's two steps on the whole
/// interval (up to 0.18 J from it). A start at an end of the interval (the last jerk
/// saturated, as for a far or jumping goal) is the cold search's own first evaluation: the
/// cold search continues from it. The ends are decided as the cold search decides them
/// (f(hi) <= 0: hi, f(lo) >= 0: lo). A root beyond the step (a target that jumps or reverses)
/// falls back to the cold search on the rest of the interval, its end on the step's side
/// already known (one evaluation more than cold): never a jerk outside the interval. (The
/// joint filter's law keeps the cold search: the rounding of its reference moves its roots
/// by about 0.1 J every period, beyond a step more often than not; measured on the control
/// bench a warm start cost it more than it saved, 151 080 / 171 120 instructions p50 / p99
/// against 149 120 / 158 560.)
template <typename S, class F>
LIEACT_HOT_INLINE S stop_surface_jerk_warm(F&& f, const AxisState<S>& xr, const JerkInterval<S>& iv, S J, S T,
                                           int iterations, S jp, const LawConstants<S>* k,
                                           const S* f_m0 = nullptr) noexcept {
  const S z = lit<S>(0.0);
  const S m0 = clamp_to(jp, iv.lo, iv.hi);
  const S f0 = f_m0 != nullptr ? *f_m0 : f(m0);  // (f_m0: f(m0) already formed, newton_from_slope)
  // A start at an end of the interval (the last jerk saturated: a far or jumping goal) is the
  // cold search's first evaluation: the cold search from there, the same jerk and count.
  if (!(m0 < iv.hi)) {
    if (f0 <= z) return iv.hi;
    const S flo = f(iv.lo);
    if (flo >= z) return iv.lo;
    return stop_surface_root(f, xr, iv.lo, iv.hi, flo, f0, J, T, iterations, k);
  }
  if (!(iv.lo < m0)) {
    if (f0 >= z) return iv.lo;
    const S fhi = f(iv.hi);
    if (fhi <= z) return iv.hi;
    return stop_surface_root(f, xr, iv.lo, iv.hi, f0, fhi, J, T, iterations, k);
  }
  if (f0 == z) return m0;
  const S step = scaled_pow2<3>(J);  // J kWarmStep
  if (f0 < z) {  // the root is above m0
    const S m1 = min_of(m0 + step, iv.hi);
    const S f1 = f(m1);
    if (f1 > z) return illinois_root(f, m0, m1, f0, f1, 0);
    if (f1 == z || !(m1 < iv.hi)) return m1;
    const S fhi = f(iv.hi);
    if (fhi <= z) return iv.hi;
    return stop_surface_root(f, xr, m1, iv.hi, f1, fhi, J, T, iterations, k);
  }
  const S m1 = max_of(m0 - step, iv.lo);  // the root is below m0
  const S f1 = f(m1);
  if (f1 < z) return illinois_root(f, m1, m0, f1, f0, 0);
  if (f1 == z || !(iv.lo < m1)) return m1;
  const S flo = f(iv.lo);
  if (flo >= z) return iv.lo;
  return stop_surface_root(f, xr, iv.lo, m1, flo, f1, J, T, iterations, k);
}

/// The Newton step of the warm start (issue 16, round (j)): from m0 (the last jerk, inside
/// the interval) with f0 = f(m0) != 0 on the plain branch of the stop at m0 (sl: no plateau,
/// a + s > 0), the slope of the stop surface f(j) = p0 + T^3 j / 6 + D(v0 + T^2 j / 2,
/// a0 + T j) in closed form. With D = (s^2 (s + a) - a^3 / 6) / J^2, s^2 = J v + a^2 / 2
/// (the plain branch multiplied out; mirrored: D(v, a) = -D(-v, -a), the same partials of the
/// mirrored state):
///   dD/dv = (3 s + 2 a) / (2 J),  dD/da = a (3 s + 2 a) / (2 J^2) + v / J,
/// so f'(m0) = g T / J with g = J T^2 / 6 + T c / 4 + (a / J) c / 2 + v, c = 3 s + 2 a > 0
/// (a + s > 0; a / J = t1 - r of the stop, no product), and the Newton jerk is
/// m0 - f0 J / (g T): no square root and no second evaluation of the stop (the bracket
/// search's second evaluation and secant cost about 850 instructions a moving axis on the
/// Cortex-M3; this step about 300). Taken only when
///  - the step is at most J / 64 (|f0| <= g T / 64; the control bench's circle moves the root
///    by about 3e-4 J per period at the median),
///  - the point is more than J / 64 inside both ends of the interval (near an end the search
///    decides the end from f there, as the cold search does: a surface of one sign on the
///    whole interval is never decided by the step), and
///  - the step does not cross the kink of the surface (the release velocity W(next(j)) = 0,
///    where the stop's mirror changes: W is increasing in j, so only a step toward it can).
/// Otherwise false, and the warm start's bracket search runs from f0 (no evaluation repeated).
/// A step across the plateau onset is not excluded (the suites saw none rejected when it
/// was; it costs two products): it only moves the estimate within the step. The ratio
/// f0 / (g T) in [-1/64, 1/64] on 32-bit words as secant_point_bounded forms its ratio
/// (within 2^-30 of it). The jerk returned lies inside the interval, so every limit
/// guarantee is the interval's, as for the search; Newton's error is second order in the
/// step on one smooth piece (|f''| / (2 f') d^2), and the next period re-plans from its state.
template <typename S>
LIEACT_HOT_INLINE bool newton_from_slope(const AxisState<S>& xr, const JerkInterval<S>& iv, S J, S T, S v0, S m0,
                                         S f0, const StopSlope<S>& sl, const LawConstants<S>& k,
                                         S& j_out) noexcept {
  const S z = lit<S>(0.0);
  if (!sl.smooth) return false;
  const S hc = sl.s + half_of(sl.s) + sl.am;  // c / 2 = (3 s + 2 a) / 2 > 0
  const S gT = mul_period(T, k.pr.jT2s + mul_period(T, half_of(hc)) + sl.q * hc + sl.vm);  // f'(m0) J
  if (!(gT > z)) return false;
  const auto n0 = static_cast<std::uint64_t>(f0.raw() < 0 ? -static_cast<std::int64_t>(f0.raw()) : static_cast<std::int64_t>(f0.raw()));
  const auto d0 = static_cast<std::uint64_t>(static_cast<std::int64_t>(gT.raw()));
  if (n0 > (d0 >> 6)) return false;  // a step beyond J / 64
  const int sh = __builtin_clzll(d0);
  const auto n1 = static_cast<std::uint32_t>((n0 << sh) >> 32);
  const auto d1 = static_cast<std::uint32_t>((d0 << sh) >> 32);  // >= 2^31
  std::uint32_t rem = 0;
  const std::uint32_t q = ::lieact::detail::fixed::udivrem64_32(std::uint64_t{n1} << 31, d1, rem);  // <= 2^25
  const auto w = static_cast<std::uint64_t>(static_cast<std::int64_t>(J.raw()));
  const std::uint64_t dj = (((w >> 32) * q) << 1) + ((std::uint64_t{static_cast<std::uint32_t>(w)} * q) >> 31);  // J q 2^-31
  using Raw = decltype(m0.raw());
  const S step = S::from_raw(static_cast<Raw>(dj));
  const bool up = f0 < z;
  const S j = up ? m0 + step : m0 - step;
  // Within J / 64 of an end the end is decided as the search decides it (f there), so the
  // search runs: the surface may have one sign on the whole interval (the ends), which a
  // step of second-order error must not decide.
  const S margin = scaled_pow2<6>(J);
  if (!(j > iv.lo + margin && j < iv.hi - margin)) return false;
  // The release velocity W(next(j)) is increasing in j, so the mirror (W < 0) can change only
  // on a step toward the kink: up from a mirrored m0, down from one that is not.
  if (up == sl.mirror) {
    const S tj = mul_period(T, j);
    const S v = v0 + mul_period(T, half_of(tj));
    const S a = xr.a + tj;
    const bool mirror = (v < z) == (a < z) || a == z ? v < z : v + half_of(a * ScalarTraits<S>::abs(a)) * k.iJ < z;
    if (mirror != sl.mirror) return false;
  }
  j_out = j;
  return true;
}

/// Step 3 of choose_jerk (track_on_stop_surface): rest_after with the j-free parts of the
/// step formed once (6 products per evaluation instead of the 9 of advance; the nesting keeps
/// T^3 j / 6 in its own unit, not T^3 / 6 = 183 LSB of Q40 times j), no far-goal shortcut
/// (its bound is not formed for bounded scalars).
template <typename S>
LIEACT_HOT_INLINE S track_on_stop_surface_bounded(const AxisState<S>& xr, const JerkInterval<S>& iv,
                                                              const AxisLimits<S>& lim, S T, int iterations,
                                                              const LawConstants<S>& k, const LawConstants<S>* rk,
                                                              const S* j_prev) noexcept {
  const S p0 = xr.p + mul_period(T, xr.v + mul_period(T, half_of(xr.a)));
  const S v0 = xr.v + mul_period(T, xr.a);
  const auto f = [&](S j) {
    const S tj = mul_period(T, j);
    return p0 + mul_period(T, mul_period(T, lit<S>(1.0 / 6.0) * tj)) +
           stop_displacement(v0 + mul_period(T, half_of(tj)), xr.a + tj, k.a_plan, lim.j, rk);
  };
  if (j_prev != nullptr && rk != nullptr) {
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (left out of images built for size: +2.2 KB of flash at -Os)
    // The warm start: f at the last jerk with the stop's slope data, a Newton step where it
    // is small and does not cross the kink (newton_from_slope), else the bracket search.
    const S m0 = clamp_to(*j_prev, iv.lo, iv.hi);
    if (iv.lo < m0 && m0 < iv.hi) {
      StopSlope<S> sl{};
      const S tj = mul_period(T, m0);
      const S f0 = p0 + mul_period(T, mul_period(T, lit<S>(1.0 / 6.0) * tj)) +
                   stop_displacement_bounded(v0 + mul_period(T, half_of(tj)), xr.a + tj, k.a_plan, lim.j, rk->iJ, rk->iA, true, &sl);
      S jn = f0;
      if (f0 != lit<S>(0.0) && newton_from_slope(xr, iv, lim.j, T, v0, m0, f0, sl, *rk, jn)) return jn;
      return stop_surface_jerk_warm(f, xr, iv, lim.j, T, iterations, *j_prev, rk, &f0);
    }
#endif
    return stop_surface_jerk_warm(f, xr, iv, lim.j, T, iterations, *j_prev, rk);
  }
  return stop_surface_jerk(f, xr, iv, lim.j, T, iterations, false, rk);
}

}  // namespace lieact::motion::detail
