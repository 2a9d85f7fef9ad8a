// Explicit instantiations of the lie module for one scalar (headers declare these extern so
// other translation units link against this one instead of re-instantiating). Included by the
// three-line lie_<scalar>.cpp after `#define LIEACT_INSTANCE_SCALAR <scalar>`; the fixed-point
// unit also defines LIEACT_INSTANCE_FIXED: the members taking a FixedStatus& (their
// TracedFixed<28> twin), the distances, interpolate / mean and the conversions that compute
// (range-safe forms and envelopes: docs/fixed_point.md) are instantiated for it as well.
#include <lieact/lie/lie.hpp>

namespace lieact {

using S = LIEACT_INSTANCE_SCALAR;

template class SO2<S>;
template class SE2<S>;
template class SO3<S>;
template class SE3<S>;
template class Quaternion<S>;
template class DualQuaternion<S>;

template Mat3<S> so3_left_jacobian<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_right_jacobian<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_left_jacobian_inverse<S>(const Vec3<S>&) noexcept;
template Mat3<S> so3_right_jacobian_inverse<S>(const Vec3<S>&) noexcept;
template Mat6<S> se3_left_jacobian<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_right_jacobian<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_left_jacobian_inverse<S>(const Twist<S>&) noexcept;
template Mat6<S> se3_right_jacobian_inverse<S>(const Twist<S>&) noexcept;

template Twist<S> bch<S>(const Twist<S>&, const Twist<S>&) noexcept;
template Vec3<S> bch<S>(const Vec3<S>&, const Vec3<S>&) noexcept;

template S distance<S>(const SE3<S>&, const SE3<S>&, S) noexcept;

#if defined(LIEACT_INSTANCE_FIXED)
template Twist<S> bch<S>(const Twist<S>&, const Twist<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_left_jacobian<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_right_jacobian<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_left_jacobian_inverse<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat3<S> so3_right_jacobian_inverse<S>(const Vec3<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_left_jacobian<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_right_jacobian<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_left_jacobian_inverse<S>(const Twist<S>&, FixedStatus&) noexcept;
template Mat6<S> se3_right_jacobian_inverse<S>(const Twist<S>&, FixedStatus&) noexcept;
template S distance<S>(const SE3<S>&, const SE3<S>&, S, FixedStatus&) noexcept;
template S translation_distance<S>(const SE3<S>&, const SE3<S>&) noexcept;
template S translation_distance<S>(const SE3<S>&, const SE3<S>&, FixedStatus&) noexcept;
template S rotation_distance<S>(const SE3<S>&, const SE3<S>&) noexcept;
template S rotation_distance<S>(const SO3<S>&, const SO3<S>&) noexcept;
template S weighted_distance<S>(const SE3<S>&, const SE3<S>&, S, S) noexcept;
template SO2<S> interpolate<SO2<S>>(const SO2<S>&, const SO2<S>&, S) noexcept;
template SE2<S> interpolate<SE2<S>>(const SE2<S>&, const SE2<S>&, S) noexcept;
template SO3<S> interpolate<SO3<S>>(const SO3<S>&, const SO3<S>&, S) noexcept;
template SE3<S> interpolate<SE3<S>>(const SE3<S>&, const SE3<S>&, S) noexcept;
template DualQuaternion<S> interpolate<DualQuaternion<S>>(const DualQuaternion<S>&, const DualQuaternion<S>&, S) noexcept;
template SO2<S> average_first_order<SO2<S>>(const SO2<S>*, std::size_t) noexcept;
template SE2<S> average_first_order<SE2<S>>(const SE2<S>*, std::size_t) noexcept;
template SO3<S> average_first_order<SO3<S>>(const SO3<S>*, std::size_t) noexcept;
template SE3<S> average_first_order<SE3<S>>(const SE3<S>*, std::size_t) noexcept;
template SO2<S> mean<SO2<S>>(const SO2<S>*, std::size_t, int) noexcept;
template SE2<S> mean<SE2<S>>(const SE2<S>*, std::size_t, int) noexcept;
template SO3<S> mean<SO3<S>>(const SO3<S>*, std::size_t, int) noexcept;
template SE3<S> mean<SE3<S>>(const SE3<S>*, std::size_t, int) noexcept;
template DualQuaternion<S> mean<DualQuaternion<S>>(const DualQuaternion<S>*, std::size_t, int) noexcept;
template SO3<S> mean_weighted<SO3<S>>(const SO3<S>*, const S*, std::size_t, int) noexcept;
template SE3<S> mean_weighted<SE3<S>>(const SE3<S>*, const S*, std::size_t, int) noexcept;
template SO3<S> to_so3<S>(const SO2<S>&) noexcept;
template SE3<S> to_se3<S>(const SE2<S>&) noexcept;
template DualQuaternion<S> to_dual_quaternion<S>(const SE3<S>&) noexcept;
template SE3<S> to_se3<S>(const DualQuaternion<S>&) noexcept;
template Result<SO3<S>, LieError> from_axis_angle_checked<S>(const Vec3<S>&, S, S) noexcept;
#endif

}  // namespace lieact
