// Explicit instantiations of the control task for one pose scalar S and the 6-joint arms of the
// shipped models; task.hpp declares them extern. Included by the three-line control_<scalar>.cpp
// after `#define LIEACT_INSTANCE_SCALAR <scalar>`. The planning scalar Plan is S for float and
// double. On fixed point (LIEACT_INSTANCE_FIXED) poses and joints are LieFixed (Q28), planning is
// PlanFixed (WideFixed<40>), and the unit adds the integer-only configuration builder
// (fixed_config.hpp, declared extern there) and the wire codec the board application needs with
// it (feature / command decoders, status encoder on LieFixed); the cortex-m3 test
// fixed_objects_are_float_free checks that object for floating-point code.
#include <lieact/control/control.hpp>
#if defined(LIEACT_INSTANCE_FIXED)
#include <lieact/control/fixed_config.hpp>
#endif

namespace lieact::control {

using S = LIEACT_INSTANCE_SCALAR;
#if defined(LIEACT_INSTANCE_FIXED)
using Plan = PlanFixed;
#else
using Plan = S;
#endif

template class ControlTask<S, 6, 16, Plan>;
template class CartesianServo<S, 6, Plan>;
template class CartesianServo<S, 6, Plan, ControlConfig<S, 6, Plan>>;  // the task's servo

#if defined(LIEACT_INSTANCE_FIXED)
template FixedControlConfig<6> fixed_config<6>(const RobotModelTable<6>&, TimeNs) noexcept;
#endif

}  // namespace lieact::control

#if defined(LIEACT_INSTANCE_FIXED)
namespace lieact::wire {

template Decoded<FeatureMessage<LieFixed>> decode_feature<LieFixed>(const std::uint8_t*, std::size_t) noexcept;
template Decoded<Command<LieFixed>> decode_command<LieFixed>(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_status<LieFixed>(const Status<LieFixed>&, std::uint32_t, std::uint8_t*, std::size_t) noexcept;

}  // namespace lieact::wire
#endif
