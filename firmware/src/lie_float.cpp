/// Explicit instantiation of the Lie-group core for float; headers declare these extern so
/// other translation units link against this one instead of re-instantiating.

#include <lieact/lie/lie.hpp>

namespace lieact {

template class SO2<float>;
template class SE2<float>;
template class SO3<float>;
template class SE3<float>;
template class Quaternion<float>;
template class DualQuaternion<float>;

template Mat3<float> so3_left_jacobian<float>(const Vec3<float>&) noexcept;
template Mat3<float> so3_right_jacobian<float>(const Vec3<float>&) noexcept;
template Mat3<float> so3_left_jacobian_inverse<float>(const Vec3<float>&) noexcept;
template Mat3<float> so3_right_jacobian_inverse<float>(const Vec3<float>&) noexcept;
template Mat6<float> se3_left_jacobian<float>(const Twist<float>&) noexcept;
template Mat6<float> se3_right_jacobian<float>(const Twist<float>&) noexcept;
template Mat6<float> se3_left_jacobian_inverse<float>(const Twist<float>&) noexcept;
template Mat6<float> se3_right_jacobian_inverse<float>(const Twist<float>&) noexcept;

template Twist<float> bch<float>(const Twist<float>&, const Twist<float>&) noexcept;
template Vec3<float> bch<float>(const Vec3<float>&, const Vec3<float>&) noexcept;

template float distance<float>(const SE3<float>&, const SE3<float>&, float) noexcept;

}  // namespace lieact
