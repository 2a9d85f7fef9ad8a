/// Explicit instantiation of the control task on fixed point for the 6-joint arms of the
/// shipped models: poses and joints in LieFixed (Q28), planning in PlanFixed (WideFixed<40>),
/// the integer-only configuration builder (fixed_config.hpp) and the wire codec the board
/// application needs with it (feature / command decoders, status encoder on LieFixed). task.hpp
/// and fixed_config.hpp declare the task and the builder extern; the cortex-m3 test
/// fixed_objects_are_float_free checks this object for floating-point code.
#include <lieact/control/control.hpp>
#include <lieact/control/fixed_config.hpp>

namespace lieact::control {

template class ControlTask<LieFixed, 6, 16, PlanFixed>;
template class CartesianServo<LieFixed, 6, PlanFixed>;
template FixedControlConfig<6> fixed_config<6>(const RobotModelTable<6>&, TimeNs) noexcept;

}  // namespace lieact::control

namespace lieact::wire {

template Decoded<FeatureMessage<LieFixed>> decode_feature<LieFixed>(const std::uint8_t*, std::size_t) noexcept;
template Decoded<Command<LieFixed>> decode_command<LieFixed>(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_status<LieFixed>(const Status<LieFixed>&, std::uint32_t, std::uint8_t*, std::size_t) noexcept;

}  // namespace lieact::wire
