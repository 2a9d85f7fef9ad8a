/// Explicit instantiation of the Lie-group core for the fixed-point scalar of the Lie core
/// (LieFixed = Fixed<28>, the `q` aliases); headers declare these extern. The members taking
/// a FixedStatus& instantiate the TracedFixed<28> twin here as well.
/// Not yet instantiated for Fixed: SO2/SE2, DualQuaternion, the Jacobians, distance and mean
/// (their formulas still form t^2 / t^5 out of range; see docs/fixed_point.md).

#include <lieact/lie/lie.hpp>

namespace lieact {

template class SO3<LieFixed>;
template class SE3<LieFixed>;
template class Quaternion<LieFixed>;

template Twist<LieFixed> bch<LieFixed>(const Twist<LieFixed>&, const Twist<LieFixed>&) noexcept;
template Twist<LieFixed> bch<LieFixed>(const Twist<LieFixed>&, const Twist<LieFixed>&, FixedStatus&) noexcept;
template Vec3<LieFixed> bch<LieFixed>(const Vec3<LieFixed>&, const Vec3<LieFixed>&) noexcept;

}  // namespace lieact
