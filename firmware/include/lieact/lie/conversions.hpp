#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_conversions.hpp>
#include <lieact/lie/dual_quaternion.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// Conversions between the representations, and the named boundary conversions to the
/// (v, w) twist order used by KDL, ROS geometry_msgs/Twist and Sophus. Inside lieact every
/// twist is (w, v); other orders exist only through these functions.

namespace lieact {

/// A twist in (v, w) order (KDL, ROS, Sophus). Kept distinct in name only: convert at the
/// boundary, never store it inside lieact.
template <typename S> using TwistVW = Eigen::Matrix<S, 6, 1>;

/// (w, v) -> (v, w).
template <typename S>
TwistVW<S> to_vw_order(const Twist<S>& x) noexcept {
  TwistVW<S> y;
  y.template head<3>() = x.template tail<3>();
  y.template tail<3>() = x.template head<3>();
  return y;
}

/// (v, w) -> (w, v).
template <typename S>
Twist<S> from_vw_order(const TwistVW<S>& y) noexcept {
  Twist<S> x;
  x.template head<3>() = y.template tail<3>();
  x.template tail<3>() = y.template head<3>();
  return x;
}

/// A 6x6 operator on (w, v) twists (adjoint, Jacobian) re-expressed on (v, w) twists: P M P
/// with P the block swap.
template <typename S>
Mat6<S> to_vw_order(const Mat6<S>& m) noexcept {
  Mat6<S> y;
  y.template topLeftCorner<3, 3>() = m.template bottomRightCorner<3, 3>();
  y.template topRightCorner<3, 3>() = m.template bottomLeftCorner<3, 3>();
  y.template bottomLeftCorner<3, 3>() = m.template topRightCorner<3, 3>();
  y.template bottomRightCorner<3, 3>() = m.template topLeftCorner<3, 3>();
  return y;
}

template <typename S>
Mat6<S> from_vw_order(const Mat6<S>& m) noexcept {
  return to_vw_order(m);
}

template <typename S>
Quaternion<S> to_quaternion(const SO3<S>& r) noexcept {
  return r.quaternion();
}

template <typename S>
SO3<S> to_so3(const Quaternion<S>& q) noexcept {
  return SO3<S>::from_quaternion(q);
}

template <typename S>
DualQuaternion<S> to_dual_quaternion(const SE3<S>& a_T_b) noexcept {
  return DualQuaternion<S>::from_se3(a_T_b);
}

template <typename S>
SE3<S> to_se3(const DualQuaternion<S>& q) noexcept {
  return q.to_se3();
}

/// Rotation about z by the SO(2) angle.
template <typename S>
SO3<S> to_so3(const SO2<S>& r) noexcept {
  Mat3<S> m = Mat3<S>::Identity();
  m.template topLeftCorner<2, 2>() = r.matrix();
  return SO3<S>::from_matrix_unchecked(m);
}

/// Planar transform embedded in the z = 0 plane.
template <typename S>
SE3<S> to_se3(const SE2<S>& a_T_b) noexcept {
  return SE3<S>(to_so3(a_T_b.rotation()),
                Vec3<S>(a_T_b.translation()(0), a_T_b.translation()(1), S(0)));
}

/// se(2) twist (w, vx, vy) embedded as the se(3) twist (0, 0, w, vx, vy, 0).
template <typename S>
Twist<S> to_twist3(const Twist2<S>& x) noexcept {
  Twist<S> y;
  y << S(0), S(0), x(0), x(1), x(2), S(0);
  return y;
}

/// Rotation by `angle` about the unit `axis` (precondition |axis| = 1).
template <typename S>
SO3<S> from_axis_angle_unchecked(const Vec3<S>& axis, S angle) noexcept {
  return SO3<S>::exp(Vec3<S>(angle * axis));
}

/// Zero for a zero axis, NonFinite, NotUnit if ||axis| - 1| > tol. The axis is normalised.
template <typename S>
Result<SO3<S>, LieError> from_axis_angle_checked(const Vec3<S>& axis, S angle, S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!detail::all_finite(axis) || !T::isfinite(angle)) return {SO3<S>(), LieError::NonFinite};
  // Bounded scalars: |axis| by hypot3 (detail/bounded_conversions.hpp).
  if constexpr (T::bounded) return detail::axis_angle_checked_bounded(axis, angle, tol);
  const S n2 = axis.squaredNorm();
  if (!(n2 > S(0))) return {SO3<S>(), LieError::Zero};
  const S n = T::sqrt(n2);
  if (T::abs(n - S(1)) > tol) return {SO3<S>(), LieError::NotUnit};
  return {SO3<S>::exp(Vec3<S>((angle / n) * axis)), LieError::None};
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
// LieFixed (Q28) instances (firmware/src/lie_fixed.cpp); the rest are one-line reorderings.
extern template SO3<LieFixed> to_so3<LieFixed>(const SO2<LieFixed>&) noexcept;
extern template SE3<LieFixed> to_se3<LieFixed>(const SE2<LieFixed>&) noexcept;
extern template DualQuaternion<LieFixed> to_dual_quaternion<LieFixed>(const SE3<LieFixed>&) noexcept;
extern template SE3<LieFixed> to_se3<LieFixed>(const DualQuaternion<LieFixed>&) noexcept;
extern template Result<SO3<LieFixed>, LieError> from_axis_angle_checked<LieFixed>(const Vec3<LieFixed>&, LieFixed,
                                                                         LieFixed) noexcept;
#endif

}  // namespace lieact
