#pragma once
// (included by lieact/motion/profiles.hpp at its end: the declarations, types and float forms
// come from there)

/// The bounded-scalar (fixed-point, PlanFixed) forms of the roots and plans of profiles.hpp.
/// Their common concern: a quotient or root of a few LSB keeps few significant bits, and
/// products of two limits or squares of durations leave the range, so arguments are
/// normalised by exact powers of two first and no V J, A^2, J^2, D^2 or D^3 is formed.

namespace lieact::motion::detail {

/// x^(1/3) for 1 <= x (or x < 1 after the caller's scaling ran out), by Newton from the power
/// of two above the root, in the form r - (r - x/r^2)/3 (r^3 is never formed: it saturates
/// for x > 4e4 in Q40). From r <= 2 x^(1/3) Newton converges monotonically from above; 7
/// steps reach 2^-40, the bound is 32.
template <typename S>
S cube_root_normalised(S x) noexcept {
  S r = lit<S>(1.0);
  for (int k = 0; k < 8 && r * r * r < x; ++k) r = r * lit<S>(2.0);  // r^3 saturates upward: stops
  for (int it = 0; it < 32; ++it) {
    const S next = r - (r - x / (r * r)) * lit<S>(1.0 / 3.0);
    if (!(next < r)) break;
    r = next;
  }
  return r;
}

/// cube_root: x is first scaled by 8^k into [1, 8) (exact) and the root by 2^-k (one
/// rounding), so tiny arguments keep their bits; result within ~1 LSB.
template <typename S>
S cube_root_bounded(S x) noexcept {
  if (!(x > lit<S>(0.0))) return lit<S>(0.0);
  S post = lit<S>(1.0);
  for (int k = 0; k < 16 && x < lit<S>(1.0); ++k) {  // 8^16 = 2^48 > 2^40: 1 LSB reaches 1
    x = x * lit<S>(8.0);
    post = post * lit<S>(0.5);
  }
  return cube_root_normalised(x) * post;
}

/// cube_root_ratio: n is scaled by 8^k (exact) until n >= m, the root by 2^-k, so a quotient
/// below a few LSB (d / 2J of a 1e-9 m move at J = 1e4 is 0.04 LSB of Q40) keeps ~40
/// significant bits. Precondition: m <= 2^20 (n 8^k stays in range).
template <typename S>
S cube_root_ratio_bounded(S n, S m) noexcept {
  if (!(n > lit<S>(0.0)) || !(m > lit<S>(0.0))) return lit<S>(0.0);
  S post = lit<S>(1.0);
  for (int k = 0; k < 22 && n < m; ++k) {  // 1 LSB / 2^23 needs 8^21
    n = n * lit<S>(8.0);
    post = post * lit<S>(0.5);
  }
  return cube_root_normalised(n / m) * post;
}

/// sqrt_ratio: n is scaled by 4^k (exact) until n >= m, the root by 2^-k: sqrt(V / J) of
/// V = 1e-3, J = 1.25e4 would otherwise lose 880 LSB. Precondition: m <= 2^20.
template <typename S>
S sqrt_ratio_bounded(S n, S m) noexcept {
  if (!(n > lit<S>(0.0)) || !(m > lit<S>(0.0))) return lit<S>(0.0);
  S post = lit<S>(1.0);
  for (int k = 0; k < 32 && n < m; ++k) {  // 1 LSB / 2^23 needs 4^32
    n = n * lit<S>(4.0);
    post = post * lit<S>(0.5);
  }
  return ScalarTraits<S>::sqrt(n / m) * post;
}

/// Largest synchronisation time scale s: the working jerk J / s^3 must keep J T^3 / s^3 >=
/// 2^8 LSB, else the law near the goal works with a jerk step of a few LSB of position per
/// period and creeps (seen in the fixed-point fuzz at 4 LSB); also s <= 64. 1 when J T^3
/// itself is below 2^8 LSB (then no synchronisation). docs/motion.md, "Fixed point".
template <typename S>
S max_sync_scale(S J, S T) noexcept {
  const S r = ((J * T) * T) * T / (lit<S>(256.0) * ScalarTraits<S>::epsilon());
  return clamp_to(cube_root(r), lit<S>(1.0), lit<S>(64.0));
}

/// TrapezoidalProfile::plan: tv = d/V - V/A (no V^2), ta of a wedge by sqrt_ratio.
/// ConstantVelocityProfile::sample: t >= duration() samples (d, 0, 0, 0) exactly, as
/// V (d / V) is d only up to V / 2 LSB; before, as float and double.
template <typename S>
ProfileSample<S> constant_velocity_sample_bounded(const ConstantVelocityProfile<S>& c, S t) noexcept {
  if (!(t < c.duration())) return {c.d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  const S tt = clamp_to(t, lit<S>(0.0), c.duration());
  const bool moving = t >= lit<S>(0.0) && t < c.duration();
  return {c.vmax * tt, moving ? c.vmax : lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
}

template <typename S>
TrapezoidalProfile<S> trapezoidal_plan_bounded(S d, S vmax, S amax) noexcept {
  const S ta = vmax / amax;
  if (d >= vmax * ta) return {d, ta, max_of(d / vmax - ta, lit<S>(0.0)), amax, vmax};
  const S tw = sqrt_ratio(d, amax);
  return {d, tw, lit<S>(0.0), amax, amax * tw};
}

/// MinimumJerkProfile::plan: 1.875 (d / V) (1.875 d rounds by 1/2 LSB, which / V would
/// amplify), the acceleration and jerk times by the normalising roots.
template <typename S>
MinimumJerkProfile<S> minimum_jerk_plan_bounded(S d, const AxisLimits<S>& lim) noexcept {
  const S tv = lit<S>(1.875) * (d / lim.v);
  const S ta = sqrt_ratio(d, lim.a) * lit<S>(2.4028114141347543);  // sqrt(10 / sqrt(3))
  const S tj = cube_root_ratio(d, lim.j) * lit<S>(3.9148676411688634);  // 60^(1/3)
  return {d, max_of(tv, max_of(ta, tj))};
}

/// MinimumJerkProfile::sample: exactly (d, 0, 0, 0) from t = D on; 60 d / D^2 and the peak
/// jerk 60 d / D^3 without D^2, D^3 (D reaches 2e6 s). D < 1: D is scaled by 2^k into [1, 2)
/// and 60 d by 8^k (exact; 60 d 8^k = jp (2^k D)^3 < 8 jp stays in range), so the quotient
/// chain never passes through a value of a few LSB (60 d / D of a 1e-9 m move is 1e4 LSB);
/// D >= 1: the chain 60 d / D / D loses nothing.
template <typename S>
ProfileSample<S> minimum_jerk_sample_bounded(const MinimumJerkProfile<S>& m, S t) noexcept {
  const S d = m.d;
  const S dur = m.dur;
  if (!(dur > lit<S>(0.0))) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};  // d = 0
  if (!(t < dur)) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  const S s = clamp_to(t / dur, lit<S>(0.0), lit<S>(1.0));
  const S s2 = s * s;
  const S p = d * s2 * s * (lit<S>(10.0) - lit<S>(15.0) * s + lit<S>(6.0) * s2);
  const S v = lit<S>(30.0) * d / dur * s2 * (lit<S>(1.0) - s) * (lit<S>(1.0) - s);
  S a2 = lit<S>(60.0) * d;
  S jp = a2;
  if (dur < lit<S>(1.0)) {
    S dn = dur;
    for (int k = 0; k < 40 && dn < lit<S>(1.0); ++k) {
      dn = dn * lit<S>(2.0);
      jp = jp * lit<S>(8.0);
    }
    jp = jp / dn / dn / dn;
    a2 = jp * dur;
  } else {
    a2 = a2 / dur / dur;
    jp = a2 / dur;
  }
  const S a = a2 * s * (lit<S>(1.0) - lit<S>(3.0) * s + lit<S>(2.0) * s2);
  const S j = jp * (lit<S>(1.0) - lit<S>(6.0) * s + lit<S>(6.0) * s2);
  return {p, v, a, j};
}

/// SRampProfile with its cruise from the sampled acceleration phases: v_c (tv + 2 tj + ta) =
/// d, so the end of the sampled profile is d up to the rounding of the phases, not off by
/// (v_c - V) tv.
template <typename S>
SRampProfile<S> sramp_with_cruise(S d, S V, S tj, S ta, S jmax) noexcept {
  AxisState<S> x{lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  x = advance(advance(advance(x, jmax, tj), lit<S>(0.0), ta), -jmax, tj);
  const S vc = x.v > lit<S>(0.0) ? x.v : V;
  return {d, tj, ta, max_of(d / vc - (lit<S>(2.0) * tj + ta), lit<S>(0.0)), jmax};
}

/// SRampProfile::plan (its struct comment): the same cases and branch tests as float/double,
/// with V J >= A^2 as V / A >= A / J and 2 A^3 / J^2 as 2 r (r A), r = A / J.
template <typename S>
SRampProfile<S> sramp_plan_bounded(S d, const AxisLimits<S>& lim) noexcept {
  using ST = ScalarTraits<S>;
  const S V = lim.v;
  const S A = lim.a;
  const S J = lim.j;
  const S zero = lit<S>(0.0);
  const S lsb = ST::epsilon();
  if (!(d > zero)) return {zero, zero, zero, zero, J};
  if (V / A >= A / J) {
    S r = A / J;
    if (J * r < A) r += lsb;  // round up: jmax = A / r <= J
    if (d >= V * (V / A + r)) {
      S ta = max_of(V / A - r, zero);
      if (V / (r + ta) > A) ta += lsb;  // round up: plateau V / (r + ta) <= A
      return sramp_with_cruise(d, V, r, ta, V / (r + ta) / r);
    }
    if (d >= lit<S>(2.0) * r * (r * A)) {
      // ta = (sqrt(r^2 + 4 d / A) - 3 r) / 2 (float/double: vp / A - r); the root as an exact
      // hypot of r and 2 sqrt(d / A), no r^2 (1 LSB at r = 1e-6).
      const S hyp = ST::hypot3(r, lit<S>(2.0) * sqrt_ratio(d, A), zero);
      return {d, r, max_of(lit<S>(0.5) * (hyp - lit<S>(3.0) * r), zero), zero, A / r};
    }
  } else {
    S t = sqrt_ratio(V, J);
    if (J * t * t < V) t += lsb;  // round up: jmax = V / t^2 <= J
    if (d >= lit<S>(2.0) * V * t) return sramp_with_cruise(d, V, t, zero, V / t / t);
  }
  return {d, cube_root_ratio(d, lit<S>(2.0) * J), zero, zero, J};
}

/// SRampProfile::sample: t >= duration() samples (d, 0, 0, 0) exactly, as the phases walked
/// in the format end within a few LSB of d; before, the seven phases as float and double.
template <typename S>
ProfileSample<S> sramp_sample_bounded(const SRampProfile<S>& p, S t) noexcept {
  if (!(t < p.duration())) return {p.d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  return p.sample_phases(t);
}

}  // namespace lieact::motion::detail
