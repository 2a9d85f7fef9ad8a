#pragma once
#include <lieact/config.hpp>
#include <lieact/motion/sramp.hpp>

/// Closed-form rest-to-rest velocity profiles over a distance d >= 0 (thesis 4.1.1, fig. 4.2):
/// constant velocity, trapezoidal, minimum jerk (Flash-Hogan, eq. 4.32-4.41) and the
/// time-optimal jerk-limited 7-phase S-ramp. They are building blocks and references: the
/// online generator (sramp.hpp) reproduces the S-ramp for static targets and the tests compare
/// it against `SRampProfile::duration`. Each `sample(t)` returns (p, v, a) and the jerk.

namespace lieact::motion {

namespace profile_detail {

/// Bounded scalars (PlanFixed): x^(1/3) for 1 <= x (or x < 1 after the caller's scaling ran
/// out), by Newton from the power of two above the root, in the form r - (r - x/r^2)/3
/// (r^3 is never formed: it saturates for x > 4e4 in Q40). From r <= 2 x^(1/3) Newton
/// converges monotonically from above; 7 steps reach 2^-40, the bound is 32.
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

}  // namespace profile_detail

/// x^(1/3) for x >= 0 by a fixed number of Newton steps (no cbrt in ScalarTraits; motion-local
/// helper). float/double: starts above the root (x^(1/4) for x < 1, x^(1/2) otherwise), where
/// Newton on r^3 - x converges monotonically; a handful of steps in the usual range. Bounded
/// scalars: x is first scaled by 8^k into [1, 8) (exact) and the root by 2^-k (one rounding),
/// so tiny arguments keep their bits; result within ~1 LSB.
template <typename S>
S cube_root(S x) noexcept {
  using ST = ScalarTraits<S>;
  if (!(x > lit<S>(0.0))) return lit<S>(0.0);
  if constexpr (ST::bounded) {
    S post = lit<S>(1.0);
    for (int k = 0; k < 16 && x < lit<S>(1.0); ++k) {  // 8^16 = 2^48 > 2^40: 1 LSB reaches 1
      x = x * lit<S>(8.0);
      post = post * lit<S>(0.5);
    }
    return profile_detail::cube_root_normalised(x) * post;
  } else {
    S r = x < lit<S>(1.0) ? ST::sqrt(ST::sqrt(x)) : ST::sqrt(x);
    for (int it = 0; it < 64; ++it) {
      const S next = r - (r * r * r - x) / (lit<S>(3.0) * r * r);
      if (!(next < r)) break;
      r = next;
    }
    return r;
  }
}

/// (n / m)^(1/3) for n >= 0, m > 0. float/double: cube_root(n / m). Bounded scalars: n is
/// scaled by 8^k (exact) until n >= m, the root by 2^-k, so a quotient below a few LSB (d / 2J
/// of a 1e-9 m move at J = 1e4 is 0.04 LSB of Q40) keeps ~40 significant bits.
/// Bounded precondition: m <= 2^20 (n 8^k stays in range).
template <typename S>
S cube_root_ratio(S n, S m) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    if (!(n > lit<S>(0.0)) || !(m > lit<S>(0.0))) return lit<S>(0.0);
    S post = lit<S>(1.0);
    for (int k = 0; k < 22 && n < m; ++k) {  // 1 LSB / 2^23 needs 8^21
      n = n * lit<S>(8.0);
      post = post * lit<S>(0.5);
    }
    return profile_detail::cube_root_normalised(n / m) * post;
  } else {
    return cube_root(n / m);
  }
}

/// sqrt(n / m) for n >= 0, m > 0. float/double: sqrt(n / m). Bounded scalars: n is scaled by
/// 4^k (exact) until n >= m, the root by 2^-k: sqrt(V / J) of V = 1e-3, J = 1.25e4 would
/// otherwise lose 880 LSB. Bounded precondition: m <= 2^20.
template <typename S>
S sqrt_ratio(S n, S m) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (ST::bounded) {
    if (!(n > lit<S>(0.0)) || !(m > lit<S>(0.0))) return lit<S>(0.0);
    S post = lit<S>(1.0);
    for (int k = 0; k < 32 && n < m; ++k) {  // 1 LSB / 2^23 needs 4^32
      n = n * lit<S>(4.0);
      post = post * lit<S>(0.5);
    }
    return ST::sqrt(n / m) * post;
  } else {
    return ST::sqrt(n / m);
  }
}

/// Largest synchronisation time scale s for bounded (fixed-point) scalars: the working jerk
/// J / s^3 must keep J T^3 / s^3 >= 2^8 LSB, else the law near the goal works with a jerk
/// step of a few LSB of position per period and creeps (seen in the fixed-point fuzz at
/// 4 LSB); also s <= 64. 1 when J T^3 itself is below 2^8 LSB (then no synchronisation).
/// docs/motion.md, "Fixed point". Not used for float/double (their scale is unbounded).
template <typename S>
S max_sync_scale(S J, S T) noexcept {
  const S r = ((J * T) * T) * T / (lit<S>(256.0) * ScalarTraits<S>::epsilon());
  return clamp_to(cube_root(r), lit<S>(1.0), lit<S>(64.0));
}

template <typename S>
struct ProfileSample {
  S p;
  S v;
  S a;
  S j;
};

/// Constant velocity V over d (eq. 4.9-4.21): infinite acceleration at both ends.
template <typename S>
struct ConstantVelocityProfile {
  S d;
  S vmax;
  S duration() const noexcept { return d / vmax; }
  ProfileSample<S> sample(S t) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {  // V (d / V) is d only up to V / 2 LSB
      if (!(t < duration())) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    }
    const S tt = clamp_to(t, lit<S>(0.0), duration());
    const bool moving = t >= lit<S>(0.0) && t < duration();
    return {vmax * tt, moving ? vmax : lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  }
};

/// Trapezoidal velocity (eq. 4.23-4.30): accelerate at A, cruise at V, decelerate at A; the
/// cruise vanishes (a wedge) when d < V^2 / A. `vp` is the cruise velocity: amax ta for
/// float/double; V itself for bounded scalars, where amax ta misses V by up to amax / 2 LSB
/// and that error, integrated over a cruise of up to 1e6 s, would end the cruise up to 5e-5 m
/// away from where the deceleration starts.
template <typename S>
struct TrapezoidalProfile {
  S d;
  S ta;  ///< acceleration phase
  S tv;  ///< cruise phase
  S amax;
  S vp;  ///< cruise (peak) velocity
  static TrapezoidalProfile plan(S d, S vmax, S amax) noexcept {
    using ST = ScalarTraits<S>;
    if constexpr (ST::bounded) {  // tv = d/V - V/A (no V^2), ta of a wedge by sqrt_ratio
      const S ta = vmax / amax;
      if (d >= vmax * ta) return {d, ta, max_of(d / vmax - ta, lit<S>(0.0)), amax, vmax};
      const S tw = sqrt_ratio(d, amax);
      return {d, tw, lit<S>(0.0), amax, amax * tw};
    } else {
      if (d >= vmax * vmax / amax) {
        const S ta = vmax / amax;
        return {d, ta, (d - vmax * vmax / amax) / vmax, amax, amax * ta};
      }
      const S tw = ST::sqrt(d / amax);
      return {d, tw, lit<S>(0.0), amax, amax * tw};
    }
  }
  S duration() const noexcept { return lit<S>(2.0) * ta + tv; }
  ProfileSample<S> sample(S t) const noexcept {
    const S h = lit<S>(0.5);
    if (t <= lit<S>(0.0)) return {lit<S>(0.0), lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    if (t < ta) return {h * amax * t * t, amax * t, amax, lit<S>(0.0)};
    if (t < ta + tv) return {h * vp * ta + vp * (t - ta), vp, lit<S>(0.0), lit<S>(0.0)};
    if (t < duration()) {
      const S r = duration() - t;
      return {d - h * amax * r * r, amax * r, -amax, lit<S>(0.0)};
    }
    return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  }
};

/// Minimum jerk (Flash & Hogan, eq. 4.32-4.33, sign as corrected: x = d (10 s^3 - 15 s^4 +
/// 6 s^5), s = t/D). Peak velocity 1.875 d/D (eq. 4.35), peak |a| = 10/sqrt(3) d/D^2, peak
/// |j| = 60 d/D^3. Bounded scalars: D^2 and D^3 are never formed (D reaches 2e6 s), the
/// acceleration and jerk times are sqrt(d/A) sqrt(10/sqrt 3) and (d/J)^(1/3) 60^(1/3) by the
/// normalising roots; sample(t >= D) is exactly (d, 0, 0, 0). Bounded envelope: d <= 1.4e5.
template <typename S>
struct MinimumJerkProfile {
  S d;
  S dur;
  /// The shortest duration whose peaks respect (V, A, J).
  static MinimumJerkProfile plan(S d, const AxisLimits<S>& lim) noexcept {
    using ST = ScalarTraits<S>;
    if constexpr (ST::bounded) {  // 1.875 d rounds by 1/2 LSB, which / V would amplify
      const S tv = lit<S>(1.875) * (d / lim.v);
      const S ta = sqrt_ratio(d, lim.a) * lit<S>(2.4028114141347543);  // sqrt(10 / sqrt(3))
      const S tj = cube_root_ratio(d, lim.j) * lit<S>(3.9148676411688634);  // 60^(1/3)
      return {d, max_of(tv, max_of(ta, tj))};
    } else {
      const S tv = lit<S>(1.875) * d / lim.v;
      const S ta = ST::sqrt(lit<S>(5.773502691896258) * d / lim.a);
      const S tj = cube_root(lit<S>(60.0) * d / lim.j);
      return {d, max_of(tv, max_of(ta, tj))};
    }
  }
  S duration() const noexcept { return dur; }
  ProfileSample<S> sample(S t) const noexcept {
    if (!(dur > lit<S>(0.0))) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};  // d = 0
    if constexpr (ScalarTraits<S>::bounded) {
      if (!(t < dur)) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    }
    const S s = clamp_to(t / dur, lit<S>(0.0), lit<S>(1.0));
    const S s2 = s * s;
    const S p = d * s2 * s * (lit<S>(10.0) - lit<S>(15.0) * s + lit<S>(6.0) * s2);
    const S v = lit<S>(30.0) * d / dur * s2 * (lit<S>(1.0) - s) * (lit<S>(1.0) - s);
    if constexpr (ScalarTraits<S>::bounded) {
      // 60 d / D^2 and the peak jerk 60 d / D^3 without D^2, D^3 (D reaches 2e6 s). D < 1: D is
      // scaled by 2^k into [1, 2) and 60 d by 8^k (exact; 60 d 8^k = jp (2^k D)^3 < 8 jp stays
      // in range), so the quotient chain never passes through a value of a few LSB (60 d / D
      // of a 1e-9 m move is 1e4 LSB); D >= 1: the chain 60 d / D / D loses nothing.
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
    } else {
      const S a = lit<S>(60.0) * d / (dur * dur) * s * (lit<S>(1.0) - lit<S>(3.0) * s + lit<S>(2.0) * s2);
      const S j = lit<S>(60.0) * d / (dur * dur * dur) * (lit<S>(1.0) - lit<S>(6.0) * s + lit<S>(6.0) * s2);
      return {p, v, a, j};
    }
  }
  /// Phase inference from the current velocity only (eq. 4.38-4.41): of the two times with
  /// this velocity, the acceleration-phase one t1 while more than half the distance remains,
  /// else t2. Velocities above the peak are clamped to it. With v = 30 (d/D) q^2, q = s(1 - s),
  /// the root sqrt(1 - 4q) = |1 - 2s|: the inferred time is off by (velocity error) / |a(t)|,
  /// ill-conditioned at the peak and at both ends, where a = 0.
  S infer_time(S v_now, S remaining) const noexcept {
    using ST = ScalarTraits<S>;
    const S v_av = d / dur;
    const S q = ST::sqrt(max_of(v_now, lit<S>(0.0)) / (lit<S>(30.0) * v_av));
    const S root = ST::sqrt(max_of(lit<S>(1.0) - lit<S>(4.0) * q, lit<S>(0.0)));
    const S h = lit<S>(0.5) * dur;
    return remaining > lit<S>(0.5) * d ? h - h * root : h + h * root;
  }
  /// The compositional increment of eq. 4.37/4.42: v(t + u) u with t inferred.
  S next_increment(S v_now, S remaining, S u) const noexcept {
    return sample(infer_time(v_now, remaining) + u).v * u;
  }
};

/// The time-optimal jerk-limited rest-to-rest profile (7 phases: +J, 0, -J, cruise, -J, 0,
/// +J) in its three cases: V reached with an acceleration plateau, A reached without V, and
/// neither (pure jerk). tj, ta, tv are the jerk, constant-acceleration and cruise durations,
/// jmax the jerk of the jerk phases.
///
/// Bounded scalars (plan_bounded): the phase durations are those of float/double rounded to
/// the LSB, and the rounding is absorbed by the jerk instead of the velocity: tj is rounded
/// up with jmax = A / tj <= J (plateau A), and with a cruise ta is rounded up with
/// jmax = V / (tj + ta) / tj (plateau V / (tj + ta) <= A, cruise velocity V up to a few LSB).
/// tj of a Franka-like J = 1.25e4 with A = 0.01 is 8.8e5 LSB: a plateau J tj would miss A by
/// up to 1e-6 relative, the cruise velocity V by as much, and a long cruise d by millimetres.
/// The cruise length is then taken from the sampled acceleration phases (the end is
/// continuous to a few LSB), and sample(t >= duration()) is exactly (d, 0, 0, 0). No product
/// of two limits is formed (V J, A^2, J^2), no square of a duration.
template <typename S>
struct SRampProfile {
  S d;
  S tj;
  S ta;
  S tv;
  S jmax;
  static SRampProfile plan(S d, const AxisLimits<S>& lim) noexcept {
    using ST = ScalarTraits<S>;
    if constexpr (ST::bounded) {
      return plan_bounded(d, lim);
    } else {
      const S V = lim.v;
      const S A = lim.a;
      const S J = lim.j;
      const S zero = lit<S>(0.0);
      if (!(d > zero)) return {zero, zero, zero, zero, J};
      if (V * J >= A * A) {
        const S d_full = V * (V / A + A / J);
        if (d >= d_full) return {d, A / J, V / A - A / J, (d - d_full) / V, J};
        if (d >= lit<S>(2.0) * A * A * A / (J * J)) {
          const S r = A / J;
          const S vp = lit<S>(0.5) * A * (-r + ST::sqrt(r * r + lit<S>(4.0) * d / A));
          return {d, r, max_of(vp / A - r, zero), zero, J};
        }
      } else {
        const S t = ST::sqrt(V / J);
        const S d_full = lit<S>(2.0) * V * t;
        if (d >= d_full) return {d, t, zero, (d - d_full) / V, J};
      }
      return {d, cube_root(d / (lit<S>(2.0) * J)), zero, zero, J};
    }
  }
  S duration() const noexcept { return lit<S>(4.0) * tj + lit<S>(2.0) * ta + tv; }
  ProfileSample<S> sample(S t) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      if (!(t < duration())) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    }
    const S dt[7] = {tj, ta, tj, tv, tj, ta, tj};
    const S js[7] = {jmax, lit<S>(0.0), -jmax, lit<S>(0.0), -jmax, lit<S>(0.0), jmax};
    AxisState<S> x{lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    S rest = max_of(t, lit<S>(0.0));
    for (int k = 0; k < 7; ++k) {
      if (rest <= dt[k]) {
        const AxisState<S> y = advance(x, js[k], rest);
        return {y.p, y.v, y.a, js[k]};
      }
      x = advance(x, js[k], dt[k]);
      rest -= dt[k];
    }
    return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  }

 private:
  /// The bounded-scalar plan (struct comment). Same cases and branch tests as float/double,
  /// with V J >= A^2 as V / A >= A / J and 2 A^3 / J^2 as 2 r (r A), r = A / J.
  /// A member template, so that the explicit float/double instantiations do not instantiate it.
  template <typename T = S>
  static SRampProfile plan_bounded(T d, const AxisLimits<T>& lim) noexcept {
    using ST = ScalarTraits<T>;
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
        return with_cruise(d, V, r, ta, V / (r + ta) / r);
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
      if (d >= lit<S>(2.0) * V * t) return with_cruise(d, V, t, zero, V / t / t);
    }
    return {d, cube_root_ratio(d, lit<S>(2.0) * J), zero, zero, J};
  }
  /// Cruise from the sampled acceleration phases: v_c (tv + 2 tj + ta) = d, so the end of the
  /// sampled profile is d up to the rounding of the phases, not off by (v_c - V) tv.
  static SRampProfile with_cruise(S d, S V, S tj, S ta, S jmax) noexcept {
    AxisState<S> x{lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    x = advance(advance(advance(x, jmax, tj), lit<S>(0.0), ta), -jmax, tj);
    const S vc = x.v > lit<S>(0.0) ? x.v : V;
    return {d, tj, ta, max_of(d / vc - (lit<S>(2.0) * tj + ta), lit<S>(0.0)), jmax};
  }
};

extern template struct ConstantVelocityProfile<double>;
extern template struct ConstantVelocityProfile<float>;
extern template struct TrapezoidalProfile<double>;
extern template struct TrapezoidalProfile<float>;
extern template struct MinimumJerkProfile<double>;
extern template struct MinimumJerkProfile<float>;
extern template struct SRampProfile<double>;
extern template struct SRampProfile<float>;

}  // namespace lieact::motion
