/// Explicit instantiation of the motion module on fixed point: the planning scalar is
/// PlanFixed = WideFixed<32> (int64, Q32; docs/motion.md "Fixed point").

#include <lieact/motion/motion.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

namespace lieact {

template class JointMotionGenerator<PlanFixed, 6>;
template class MotionGenerator<PlanFixed, LieFixed>;

}  // namespace lieact
