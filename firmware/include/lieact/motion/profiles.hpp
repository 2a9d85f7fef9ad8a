#pragma once
#include <lieact/config.hpp>
#include <lieact/motion/sramp.hpp>

/// Closed-form rest-to-rest velocity profiles over a distance d >= 0 (thesis 4.1.1, fig. 4.2):
/// constant velocity, trapezoidal, minimum jerk (Flash-Hogan, eq. 4.32-4.41) and the
/// time-optimal jerk-limited 7-phase S-ramp. They are building blocks and references: the
/// online generator (sramp.hpp) reproduces the S-ramp for static targets and the tests compare
/// it against `SRampProfile::duration`. Each `sample(t)` returns (p, v, a) and the jerk.

namespace lieact::motion {

template <typename S>
struct ProfileSample {
  S p;
  S v;
  S a;
  S j;
};

template <typename S>
struct ConstantVelocityProfile;
template <typename S>
struct TrapezoidalProfile;
template <typename S>
struct MinimumJerkProfile;
template <typename S>
struct SRampProfile;

/// The bounded-scalar (fixed-point) forms of the roots and plans below, in
/// detail/bounded_profiles.hpp (included at the end of this header): each dispatches to its
/// form once, at its top.
namespace detail {
template <typename S>
S cube_root_bounded(S x) noexcept;
template <typename S>
S cube_root_ratio_bounded(S n, S m) noexcept;
template <typename S>
S sqrt_ratio_bounded(S n, S m) noexcept;
template <typename S>
S max_sync_scale(S J, S T) noexcept;
template <typename S>
ProfileSample<S> constant_velocity_sample_bounded(const ConstantVelocityProfile<S>& c, S t) noexcept;
template <typename S>
TrapezoidalProfile<S> trapezoidal_plan_bounded(S d, S vmax, S amax) noexcept;
template <typename S>
MinimumJerkProfile<S> minimum_jerk_plan_bounded(S d, const AxisLimits<S>& lim) noexcept;
template <typename S>
ProfileSample<S> minimum_jerk_sample_bounded(const MinimumJerkProfile<S>& m, S t) noexcept;
template <typename S>
SRampProfile<S> sramp_plan_bounded(S d, const AxisLimits<S>& lim) noexcept;
template <typename S>
ProfileSample<S> sramp_sample_bounded(const SRampProfile<S>& p, S t) noexcept;
}  // namespace detail

/// x^(1/3) for x >= 0 by a fixed number of Newton steps (no cbrt in ScalarTraits; motion-local
/// helper). float/double: starts above the root (x^(1/4) for x < 1, x^(1/2) otherwise), where
/// Newton on r^3 - x converges monotonically; a handful of steps in the usual range. Bounded
/// scalars: x is first scaled by 8^k into [1, 8) (exact) and the root by 2^-k (one rounding),
/// so tiny arguments keep their bits; result within ~1 LSB.
template <typename S>
S cube_root(S x) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (ST::bounded) {
    return detail::cube_root_bounded(x);
  } else {
    if (!(x > lit<S>(0.0))) return lit<S>(0.0);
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
    return detail::cube_root_ratio_bounded(n, m);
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
    return detail::sqrt_ratio_bounded(n, m);
  } else {
    return ST::sqrt(n / m);
  }
}

/// The synchronisation time scale s (>= 1) of a part with jerk limit J at period T, as far
/// as the scalar allows: float and double, s itself (their scale is unbounded); bounded
/// scalars, at most detail::max_sync_scale(J, T) (the working jerk keeps its resolution).
template <typename S>
S limit_sync_scale(S s, S J, S T) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return min_of(s, detail::max_sync_scale(J, T));
  } else {
    (void)J;
    (void)T;
    return s;
  }
}

/// Constant velocity V over d (eq. 4.9-4.21): infinite acceleration at both ends. Bounded
/// scalars: sample(t >= duration) is exactly (d, 0, 0, 0) (detail::constant_velocity_sample_bounded).
template <typename S>
struct ConstantVelocityProfile {
  S d;
  S vmax;
  S duration() const noexcept { return d / vmax; }
  ProfileSample<S> sample(S t) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return detail::constant_velocity_sample_bounded(*this, t);
    } else {
      const S tt = clamp_to(t, lit<S>(0.0), duration());
      const bool moving = t >= lit<S>(0.0) && t < duration();
      return {vmax * tt, moving ? vmax : lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
    }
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
    if constexpr (ST::bounded) {
      return detail::trapezoidal_plan_bounded(d, vmax, amax);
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
    if constexpr (ST::bounded) {
      return detail::minimum_jerk_plan_bounded(d, lim);
    } else {
      const S tv = lit<S>(1.875) * d / lim.v;
      const S ta = ST::sqrt(lit<S>(5.773502691896258) * d / lim.a);
      const S tj = cube_root(lit<S>(60.0) * d / lim.j);
      return {d, max_of(tv, max_of(ta, tj))};
    }
  }
  S duration() const noexcept { return dur; }
  ProfileSample<S> sample(S t) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return detail::minimum_jerk_sample_bounded(*this, t);
    } else {
      if (!(dur > lit<S>(0.0))) return {d, lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};  // d = 0
      const S s = clamp_to(t / dur, lit<S>(0.0), lit<S>(1.0));
      const S s2 = s * s;
      const S p = d * s2 * s * (lit<S>(10.0) - lit<S>(15.0) * s + lit<S>(6.0) * s2);
      const S v = lit<S>(30.0) * d / dur * s2 * (lit<S>(1.0) - s) * (lit<S>(1.0) - s);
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
/// Bounded scalars (detail::sramp_plan_bounded): the phase durations are those of float/double rounded to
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
      return detail::sramp_plan_bounded(d, lim);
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
      return detail::sramp_sample_bounded(*this, t);
    } else {
      return sample_phases(t);
    }
  }
  /// The seven phases walked from rest up to t (t < 0: rest; past the end: (d, 0, 0, 0)), the
  /// sample of float and double.
  ProfileSample<S> sample_phases(S t) const noexcept {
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
};

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template struct ConstantVelocityProfile<double>;
extern template struct ConstantVelocityProfile<float>;
extern template struct TrapezoidalProfile<double>;
extern template struct TrapezoidalProfile<float>;
extern template struct MinimumJerkProfile<double>;
extern template struct MinimumJerkProfile<float>;
extern template struct SRampProfile<double>;
extern template struct SRampProfile<float>;
#endif

}  // namespace lieact::motion

#include <lieact/motion/detail/bounded_profiles.hpp>
