// Explicit instantiations of the lie module for one scalar. Included by lie_<scalar>.cpp
// after `using S = <scalar>;` inside namespace lieact (headers declare these extern).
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
