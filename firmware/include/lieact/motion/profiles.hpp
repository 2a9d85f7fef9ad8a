#pragma once
#include <lieact/config.hpp>
#include <lieact/motion/sramp.hpp>

/// Closed-form rest-to-rest velocity profiles over a distance d >= 0 (thesis 4.1.1, fig. 4.2):
/// constant velocity, trapezoidal, minimum jerk (Flash-Hogan, eq. 4.32-4.41) and the
/// time-optimal jerk-limited 7-phase S-ramp. They are building blocks and references: the
/// online generator (sramp.hpp) reproduces the S-ramp for static targets and the tests compare
/// it against `SRampProfile::duration`. Each `sample(t)` returns (p, v, a) and the jerk.

namespace lieact::motion {

/// x^(1/3) for x >= 0 by a fixed number of Newton steps (no cbrt in ScalarTraits; motion-local
/// helper). Starts above the root (x^(1/4) for x < 1, x^(1/2) otherwise), where Newton on
/// r^3 - x converges monotonically; a handful of steps in the usual range.
template <typename S>
S cube_root(S x) noexcept {
  using ST = ScalarTraits<S>;
  if (!(x > lit<S>(0.0))) return lit<S>(0.0);
  S r = x < lit<S>(1.0) ? ST::sqrt(ST::sqrt(x)) : ST::sqrt(x);
  for (int it = 0; it < 64; ++it) {
    const S next = r - (r * r * r - x) / (lit<S>(3.0) * r * r);
    if (!(next < r)) break;
    r = next;
  }
  return r;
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
    const S tt = clamp_to(t, lit<S>(0.0), duration());
    const bool moving = t >= lit<S>(0.0) && t < duration();
    return {vmax * tt, moving ? vmax : lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};
  }
};

/// Trapezoidal velocity (eq. 4.23-4.30): accelerate at A, cruise at V, decelerate at A; the
/// cruise vanishes (a wedge) when d < V^2 / A.
template <typename S>
struct TrapezoidalProfile {
  S d;
  S ta;  ///< acceleration phase
  S tv;  ///< cruise phase
  S amax;
  static TrapezoidalProfile plan(S d, S vmax, S amax) noexcept {
    using ST = ScalarTraits<S>;
    if (d >= vmax * vmax / amax) return {d, vmax / amax, (d - vmax * vmax / amax) / vmax, amax};
    return {d, ST::sqrt(d / amax), lit<S>(0.0), amax};
  }
  S duration() const noexcept { return lit<S>(2.0) * ta + tv; }
  ProfileSample<S> sample(S t) const noexcept {
    const S h = lit<S>(0.5);
    const S vp = amax * ta;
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
/// |j| = 60 d/D^3.
template <typename S>
struct MinimumJerkProfile {
  S d;
  S dur;
  /// The shortest duration whose peaks respect (V, A, J).
  static MinimumJerkProfile plan(S d, const AxisLimits<S>& lim) noexcept {
    using ST = ScalarTraits<S>;
    const S tv = lit<S>(1.875) * d / lim.v;
    const S ta = ST::sqrt(lit<S>(5.773502691896258) * d / lim.a);
    const S tj = cube_root(lit<S>(60.0) * d / lim.j);
    return {d, max_of(tv, max_of(ta, tj))};
  }
  S duration() const noexcept { return dur; }
  ProfileSample<S> sample(S t) const noexcept {
    const S s = clamp_to(t / dur, lit<S>(0.0), lit<S>(1.0));
    const S s2 = s * s;
    const S p = d * s2 * s * (lit<S>(10.0) - lit<S>(15.0) * s + lit<S>(6.0) * s2);
    const S v = lit<S>(30.0) * d / dur * s2 * (lit<S>(1.0) - s) * (lit<S>(1.0) - s);
    const S a = lit<S>(60.0) * d / (dur * dur) * s * (lit<S>(1.0) - lit<S>(3.0) * s + lit<S>(2.0) * s2);
    const S j = lit<S>(60.0) * d / (dur * dur * dur) * (lit<S>(1.0) - lit<S>(6.0) * s + lit<S>(6.0) * s2);
    return {p, v, a, j};
  }
  /// Phase inference from the current velocity only (eq. 4.38-4.41): of the two times with
  /// this velocity, the acceleration-phase one t1 while more than half the distance remains,
  /// else t2. Velocities above the peak are clamped to it.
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
/// neither (pure jerk). tj, ta, tv are the jerk, constant-acceleration and cruise durations.
template <typename S>
struct SRampProfile {
  S d;
  S tj;
  S ta;
  S tv;
  S jmax;
  static SRampProfile plan(S d, const AxisLimits<S>& lim) noexcept {
    using ST = ScalarTraits<S>;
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
  S duration() const noexcept { return lit<S>(4.0) * tj + lit<S>(2.0) * ta + tv; }
  ProfileSample<S> sample(S t) const noexcept {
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

}  // namespace lieact::motion
