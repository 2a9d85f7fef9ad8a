#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// Distances between poses (thesis eq. 3.18-3.23, ERRATA 3.19-3.23).
///
/// The relative transform is dT = a_T_c a_T_b^-1 (eq. 3.18) with twist (w, v) = log(dT).
/// Radians and metres are never mixed silently: the combined distance divides the metric part
/// by an explicit length scale L > 0 (metres per radian of equal cost):
///   distance = sqrt(|w|^2 + (|v| / L)^2).
/// Because dT is a right quotient the distance is right-invariant:
/// d(a_T_b X, a_T_c X) = d(a_T_b, a_T_c); it is symmetric (log(dT^-1) = -log(dT)).
/// The rotation part is bi-invariant. |w| is in [0, pi].

namespace lieact {

/// Rotation angle of R_c R_b^T, in [0, pi] (radians).
template <typename S>
S rotation_distance(const SO3<S>& a_R_b, const SO3<S>& a_R_c) noexcept {
  return (a_R_c * a_R_b.inverse()).angle();
}

template <typename S>
S rotation_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c) noexcept {
  return rotation_distance(a_T_b.rotation(), a_T_c.rotation());
}

/// |v| of log(a_T_c a_T_b^-1), in metres.
template <typename S>
S translation_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c) noexcept {
  const Twist<S> x = (a_T_c * a_T_b.inverse()).log();
  return ScalarTraits<S>::sqrt(x.template tail<3>().squaredNorm());
}

/// sqrt(|w|^2 + (|v| / length_scale)^2) of log(a_T_c a_T_b^-1) (eq. 3.19 with units).
/// Precondition: length_scale > 0.
template <typename S>
S distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, S length_scale) noexcept {
  LIEACT_ASSERT(length_scale > S(0));
  const Twist<S> x = (a_T_c * a_T_b.inverse()).log();
  const S inv = S(1) / length_scale;
  return ScalarTraits<S>::sqrt(x.template head<3>().squaredNorm() +
                               inv * inv * x.template tail<3>().squaredNorm());
}

/// w_xy * distance (eq. 3.23), the weight clamped to [0, 1] (a NaN weight counts as 0).
template <typename S>
S weighted_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, S w_xy, S length_scale) noexcept {
  S w = w_xy;
  if (!(w > S(0))) w = S(0);
  if (w > S(1)) w = S(1);
  return w * distance(a_T_b, a_T_c, length_scale);
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template double distance<double>(const SE3<double>&, const SE3<double>&, double) noexcept;
extern template float distance<float>(const SE3<float>&, const SE3<float>&, float) noexcept;
#endif

}  // namespace lieact
