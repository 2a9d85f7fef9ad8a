#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_distance.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// Distances between poses (thesis eq. 3.18-3.23; 3.19-3.23 corrected: docs/thesis-corrections.md).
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
/// Bounded scalars: |v| by ScalarTraits::hypot3 (|v|^2 overflows Q28 for |v| > 2.83 m).
template <typename S>
S translation_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c) noexcept {
  const Twist<S> x = (a_T_c * a_T_b.inverse()).log();
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::norm3(Vec3<S>(x.template tail<3>()));
  } else {
    return ScalarTraits<S>::sqrt(x.template tail<3>().squaredNorm());
  }
}

/// sqrt(|w|^2 + (|v| / length_scale)^2) of log(a_T_c a_T_b^-1) (eq. 3.19 with units).
/// Precondition: length_scale > 0.
/// Bounded scalars: hypot3(|w|, |v| / L, 0) with |w|, |v| from hypot3, no squares.
/// Q28 envelope: the relative translation |t| <= 5 m (SE3fx::log) and the result < 8
/// (|w|^2 + (|v|/L)^2 < 64, e.g. any pose pair within 4.5 m for L >= 1 m); outside it the
/// value saturates and the overload taking a FixedStatus& reports kOverflow.
template <typename S>
S distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, S length_scale) noexcept {
  LIEACT_ASSERT(length_scale > S(0));
  const Twist<S> x = (a_T_c * a_T_b.inverse()).log();
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::twist_distance_bounded(x, length_scale);
  } else {
    const S inv = S(1) / length_scale;
    return ScalarTraits<S>::sqrt(x.template head<3>().squaredNorm() +
                                 inv * inv * x.template tail<3>().squaredNorm());
  }
}

/// w_xy * distance (eq. 3.23), the weight clamped to [0, 1] (a NaN weight counts as 0).
template <typename S>
S weighted_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, S w_xy, S length_scale) noexcept {
  S w = w_xy;
  if (!(w > S(0))) w = S(0);
  if (w > S(1)) w = S(1);
  return w * distance(a_T_b, a_T_c, length_scale);
}

namespace detail {
template <typename S>
SE3<typename Traced<S>::type> traced_pose(const SE3<S>& a) noexcept {
  return SE3<typename Traced<S>::type>::from_rotation_translation_unchecked(
      traced(a.rotation_matrix()), traced(a.translation()));
}
}  // namespace detail

/// Fixed point: the same values as the plain forms, and OR into st whether anything that
/// reached the result saturated (outside the envelope above; TracedFixed twin).
template <typename S>
  requires ScalarTraits<S>::bounded
S translation_distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, FixedStatus& st) noexcept {
  const auto r = translation_distance(detail::traced_pose(a_T_b), detail::traced_pose(a_T_c));
  st.set(r.flags());
  return r.value();
}

template <typename S>
  requires ScalarTraits<S>::bounded
S distance(const SE3<S>& a_T_b, const SE3<S>& a_T_c, S length_scale, FixedStatus& st) noexcept {
  using Tr = typename detail::Traced<S>::type;
  const Tr r = distance(detail::traced_pose(a_T_b), detail::traced_pose(a_T_c), Tr(length_scale));
  st.set(r.flags());
  return r.value();
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template double distance<double>(const SE3<double>&, const SE3<double>&, double) noexcept;
extern template float distance<float>(const SE3<float>&, const SE3<float>&, float) noexcept;
extern template LieFixed distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&, LieFixed) noexcept;
extern template LieFixed distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&, LieFixed,
                                            FixedStatus&) noexcept;
extern template LieFixed translation_distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&) noexcept;
extern template LieFixed translation_distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&,
                                                        FixedStatus&) noexcept;
extern template LieFixed rotation_distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&) noexcept;
extern template LieFixed rotation_distance<LieFixed>(const SO3<LieFixed>&, const SO3<LieFixed>&) noexcept;
extern template LieFixed weighted_distance<LieFixed>(const SE3<LieFixed>&, const SE3<LieFixed>&, LieFixed,
                                                     LieFixed) noexcept;
#endif

}  // namespace lieact
