/// Explicit instantiation of the motion module on fixed point: the planning scalar is
/// PlanFixed = WideFixed<32> (int64, Q32; docs/motion.md "Fixed point").

#include <lieact/motion/motion.hpp>
#include <lieact/scalar/wide_fixed.hpp>

namespace lieact {

template class JointMotionGenerator<PlanFixed, 6>;

}  // namespace lieact
