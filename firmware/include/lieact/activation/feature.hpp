#pragma once
#include <lieact/config.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/lie/bch.hpp>
#include <lieact/lie/distance.hpp>
#include <lieact/lie/mean.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// Activation features F = {s, p, t} (thesis eq. 3.1) and their combination and distance
/// (thesis sections 3.2.2 and 3.2.3).
///
/// s is an element of a Lie algebra, p the spatial context (a pose in the common reference
/// space, of the group the algebra belongs to), t the temporal context (TimeSpan, controller
/// time). Supported algebras, selected by the type of s:
///   Twist<S> = se(3) in (w, v) order, context SE3<S>;
///   Vec3<S>  = so(3) rotation vector,  context SO3<S>.
/// The activation acts on its context from the left (eq. 3.2): T_p' = exp(s) T_p, so s is a
/// spatial increment expressed in the common frame (eq. 4.5, corrected).

namespace lieact {

/// What the activation layer needs to know about an algebra: its context group, the exact
/// combination z = log(exp(x) exp(y)) (eq. 3.13-3.14, never the plain sum of eq. 3.4) and the
/// distance of eq. 3.19-3.20.
template <typename S, typename Algebra>
struct AlgebraTraits;

template <typename S>
struct AlgebraTraits<S, Twist<S>> {
  using Context = SE3<S>;
  static Twist<S> zero() noexcept { return Twist<S>::Zero(); }
  static Twist<S> combine(const Twist<S>& x, const Twist<S>& y) noexcept { return bch(x, y); }
  /// |log(exp(y) exp(x)^-1)| = |BCH(y, -x)| with the translation part divided by
  /// length_scale (metres per radian; eq. 3.19-3.23, corrected). Precondition: length_scale > 0.
  static S distance(const Twist<S>& x, const Twist<S>& y, S length_scale) noexcept {
    return lieact::distance(SE3<S>::exp(x), SE3<S>::exp(y), length_scale);
  }
  static Context apply(const Twist<S>& s, const Context& p) noexcept { return SE3<S>::exp(s) * p; }
};

template <typename S>
struct AlgebraTraits<S, Vec3<S>> {
  using Context = SO3<S>;
  static Vec3<S> zero() noexcept { return Vec3<S>::Zero(); }
  static Vec3<S> combine(const Vec3<S>& x, const Vec3<S>& y) noexcept { return bch(x, y); }
  /// Rotation angle of exp(y) exp(x)^-1 in [0, pi]; length_scale is unused (no translation).
  static S distance(const Vec3<S>& x, const Vec3<S>& y, S /*length_scale*/) noexcept {
    return rotation_distance(SO3<S>::exp(x), SO3<S>::exp(y));
  }
  static Context apply(const Vec3<S>& s, const Context& p) noexcept { return SO3<S>::exp(s) * p; }
};

/// An activation feature {s, p, t} (eq. 3.1). A default-constructed feature carries zero
/// activation (the identity transformation, eq. 3.3) at the identity context at time 0.
template <typename S, typename Algebra = Twist<S>>
struct Feature {
  using Scalar = S;
  using Traits = AlgebraTraits<S, Algebra>;
  using Context = typename Traits::Context;

  Algebra s = Traits::zero();
  Context p{};
  TimeSpan t{};
};

template <typename S> using FeatureSE3 = Feature<S, Twist<S>>;
template <typename S> using FeatureSO3 = Feature<S, Vec3<S>>;

/// The context after the activation: T_p' = exp(s) T_p (eq. 3.2).
template <typename S, typename A>
typename Feature<S, A>::Context apply(const Feature<S, A>& f) noexcept {
  return Feature<S, A>::Traits::apply(f.s, f.p);
}

/// F_xy = F_x o F_y = {BCH(s_x, s_y), p-bar, t-bar} (eq. 3.17). BCH is evaluated in closed
/// form as log(exp(s_x) exp(s_y)); p-bar is the geodesic midpoint of the two contexts
/// (interpolate at 1/2, exact for two poses closer than pi in rotation) and t-bar the average
/// of the spans (time.hpp). The operation is not commutative: s_x acts after s_y.
template <typename S, typename A>
Feature<S, A> combine(const Feature<S, A>& fx, const Feature<S, A>& fy) noexcept {
  Feature<S, A> f;
  f.s = Feature<S, A>::Traits::combine(fx.s, fy.s);
  f.p = interpolate(fx.p, fy.p, S(0.5));
  f.t = average(fx.t, fy.t);
  return f;
}

/// Activation distance dF = d(T_x, T_y) = |BCH(s_y, -s_x)| (eq. 3.20, 3.22), with the
/// translation part scaled by 1 / length_scale (m per rad). Symmetric, zero iff the activations
/// are equal as transformations. Precondition: length_scale > 0.
template <typename S, typename A>
S feature_distance(const Feature<S, A>& fx, const Feature<S, A>& fy, S length_scale) noexcept {
  return Feature<S, A>::Traits::distance(fx.s, fy.s, length_scale);
}

/// dF_w = w_xy |BCH(s_y, -s_x)| (eq. 3.23), w_xy clamped to [0, 1] (NaN counts as 0).
template <typename S, typename A>
S weighted_feature_distance(const Feature<S, A>& fx, const Feature<S, A>& fy, S w_xy,
                            S length_scale) noexcept {
  S w = w_xy;
  if (!(w > S(0))) w = S(0);
  if (w > S(1)) w = S(1);
  return w * feature_distance(fx, fy, length_scale);
}

}  // namespace lieact
