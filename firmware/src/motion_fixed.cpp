/// Explicit instantiation of the motion module on fixed point: the planning scalar is
/// PlanFixed = WideFixed<40> (int64, Q40), poses LieFixed = Fixed<28> (docs/motion.md "Fixed point").

#include <lieact/motion/motion.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

namespace lieact {

template class JointMotionGenerator<PlanFixed, 6>;
template class MotionGenerator<PlanFixed, LieFixed>;

// The closed-form rest-to-rest profiles (profiles.hpp).
template struct motion::ConstantVelocityProfile<PlanFixed>;
template struct motion::TrapezoidalProfile<PlanFixed>;
template struct motion::MinimumJerkProfile<PlanFixed>;
template struct motion::SRampProfile<PlanFixed>;

}  // namespace lieact
