// Explicit instantiations of the motion module for one pose scalar S; generator.hpp and
// profiles.hpp declare the float / double ones extern. Included by the three-line
// motion_<scalar>.cpp after `#define LIEACT_INSTANCE_SCALAR <scalar>`. The planning scalar Plan
// is S for float and double; on fixed point (LIEACT_INSTANCE_FIXED) it is PlanFixed =
// WideFixed<40> (int64, Q40) with poses in LieFixed = Fixed<28> (docs/motion.md "Fixed point").
#include <lieact/motion/motion.hpp>
#if defined(LIEACT_INSTANCE_FIXED)
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>
#endif

namespace lieact {

using S = LIEACT_INSTANCE_SCALAR;
#if defined(LIEACT_INSTANCE_FIXED)
using Plan = PlanFixed;
#else
using Plan = S;
#endif

template class MotionGenerator<Plan, S>;
template class JointMotionGenerator<Plan, 6>;

// The closed-form rest-to-rest profiles (profiles.hpp).
template struct motion::ConstantVelocityProfile<Plan>;
template struct motion::TrapezoidalProfile<Plan>;
template struct motion::MinimumJerkProfile<Plan>;
template struct motion::SRampProfile<Plan>;

}  // namespace lieact
