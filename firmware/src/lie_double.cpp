/// Explicit instantiation of the Lie-group core for double; headers declare these extern so
/// other translation units link against this one instead of re-instantiating.

#include <lieact/lie/lie.hpp>

namespace lieact {

template class SO2<double>;
template class SE2<double>;
template class SO3<double>;
template class SE3<double>;
template class Quaternion<double>;
template class DualQuaternion<double>;

template Mat3<double> so3_left_jacobian<double>(const Vec3<double>&) noexcept;
template Mat3<double> so3_right_jacobian<double>(const Vec3<double>&) noexcept;
template Mat3<double> so3_left_jacobian_inverse<double>(const Vec3<double>&) noexcept;
template Mat3<double> so3_right_jacobian_inverse<double>(const Vec3<double>&) noexcept;
template Mat6<double> se3_left_jacobian<double>(const Twist<double>&) noexcept;
template Mat6<double> se3_right_jacobian<double>(const Twist<double>&) noexcept;
template Mat6<double> se3_left_jacobian_inverse<double>(const Twist<double>&) noexcept;
template Mat6<double> se3_right_jacobian_inverse<double>(const Twist<double>&) noexcept;

template Twist<double> bch<double>(const Twist<double>&, const Twist<double>&) noexcept;
template Vec3<double> bch<double>(const Vec3<double>&, const Vec3<double>&) noexcept;

template double distance<double>(const SE3<double>&, const SE3<double>&, double) noexcept;

}  // namespace lieact
