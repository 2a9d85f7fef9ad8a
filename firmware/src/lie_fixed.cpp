/// Explicit instantiation of the Lie-group core for the fixed-point scalar of the Lie core
/// (LieFixed = Fixed<28>, the `q` aliases); headers declare these extern. The members taking
/// a FixedStatus& instantiate the TracedFixed<28> twin here as well.
/// Every class and function template of lie/ is instantiated: SO2/SE2, SO3/SE3, Quaternion,
/// DualQuaternion, bch, the Jacobians, distance, mean / interpolate and the conversions
/// that compute (range-safe forms and envelopes: docs/fixed_point.md).

#include <lieact/lie/lie.hpp>

namespace lieact {

using S = LieFixed;

template class SO2<S>;
template class SE2<S>;
template class SO3<S>;
template class SE3<S>;
template class Quaternion<S>;
template class DualQuaternion<S>;

template Twist<S> bch<S>(const Twist<S>&, const Twist<S>&) noexcept;
template Twist<S> bch<S>(const Twist<S>&, const Twist<S>&, FixedStatus&) noexcept;
template Vec3<S> bch<S>(const Vec3<S>&, const Vec3<S>&) noexcept;

template Mat3<S> so3_left_jacobian<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_right_jacobian<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_left_jacobian_inverse<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_right_jacobian_inverse<S>(const Vec3<S>&) noexcept;
template Mat6<S> se3_left_jacobian<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_right_jacobian<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_left_jacobian_inverse<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_right_jacobian_inverse<S>(const Twist<S>&) noexcept;
template Mat3<S> so3_left_jacobian<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_right_jacobian<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_left_jacobian_inverse<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_right_jacobian_inverse<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_left_jacobian<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_right_jacobian<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_left_jacobian_inverse<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_right_jacobian_inverse<S>(const Twist<S>&, FixedStatus&) noexcept;

template S distance<S>(const SE3<S>&, const SE3<S>&, S) noexcept;
template S distance<S>(const SE3<S>&, const SE3<S>&, S, FixedStatus&) noexcept;
template S translation_distance<S>(const SE3<S>&, const SE3<S>&) noexcept;
template S translation_distance<S>(const SE3<S>&, const SE3<S>&, FixedStatus&) noexcept;
template S rotation_distance<S>(const SE3<S>&, const SE3<S>&) noexcept;
template S rotation_distance<S>(const SO3<S>&, const SO3<S>&) noexcept;
template S weighted_distance<S>(const SE3<S>&, const SE3<S>&, S, S) noexcept;

template SO2q interpolate<SO2q>(const SO2q&, const SO2q&, S) noexcept;
template SE2q interpolate<SE2q>(const SE2q&, const SE2q&, S) noexcept;
template SO3q interpolate<SO3q>(const SO3q&, const SO3q&, S) noexcept;
template SE3q interpolate<SE3q>(const SE3q&, const SE3q&, S) noexcept;
template DualQuaternionq interpolate<DualQuaternionq>(const DualQuaternionq&, const DualQuaternionq&, S) noexcept;
template SO2q average_first_order<SO2q>(const SO2q*, std::size_t) noexcept;
template SE2q average_first_order<SE2q>(const SE2q*, std::size_t) noexcept;
template SO3q average_first_order<SO3q>(const SO3q*, std::size_t) noexcept;
template SE3q average_first_order<SE3q>(const SE3q*, std::size_t) noexcept;
template SO2q mean<SO2q>(const SO2q*, std::size_t, int) noexcept;
template SE2q mean<SE2q>(const SE2q*, std::size_t, int) noexcept;
template SO3q mean<SO3q>(const SO3q*, std::size_t, int) noexcept;
template SE3q mean<SE3q>(const SE3q*, std::size_t, int) noexcept;
template DualQuaternionq mean<DualQuaternionq>(const DualQuaternionq*, std::size_t, int) noexcept;
template SO3q mean_weighted<SO3q>(const SO3q*, const S*, std::size_t, int) noexcept;
template SE3q mean_weighted<SE3q>(const SE3q*, const S*, std::size_t, int) noexcept;

template SO3<S> to_so3<S>(const SO2<S>&) noexcept;
template SE3<S> to_se3<S>(const SE2<S>&) noexcept;
template DualQuaternion<S> to_dual_quaternion<S>(const SE3<S>&) noexcept;
template SE3<S> to_se3<S>(const DualQuaternion<S>&) noexcept;
template Result<SO3<S>, LieError> from_axis_angle_checked<S>(const Vec3<S>&, S, S) noexcept;

}  // namespace lieact
