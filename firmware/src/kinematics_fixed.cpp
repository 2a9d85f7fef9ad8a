/// Explicit instantiation of the kinematics room for the fixed-point scalar of the Lie core
/// (LieFixed = Fixed<28>) and the shipped sizes (6 and 7 joints); chain.hpp declares these
/// extern. The range-aware forms for bounded scalars (inverse.hpp solve_increment_bounded,
/// limits.hpp limit_scale_cycle, models.hpp table_value) are documented in docs/kinematics.md.
#include <lieact/kinematics/chain.hpp>

namespace lieact {
using S = LieFixed;
#include "kinematics_instances.inc"
}  // namespace lieact
