/// Explicit instantiation of the control task on fixed point for the 6-joint arms of the
/// shipped models: poses and joints in LieFixed (Q28), planning in PlanFixed (WideFixed<40>),
/// and the integer-only configuration builder (fixed_config.hpp). task.hpp and
/// fixed_config.hpp declare them extern; the cortex-m3 test fixed_objects_are_float_free
/// checks this object for floating-point code.
#include <lieact/control/control.hpp>
#include <lieact/control/fixed_config.hpp>

namespace lieact::control {

template class ControlTask<LieFixed, 6, 16, PlanFixed>;
template FixedControlConfig<6> fixed_config<6>(const RobotModelTable<6>&, TimeNs) noexcept;

}  // namespace lieact::control
