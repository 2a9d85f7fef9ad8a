/// Explicit instantiation of the control task for double and the 6-joint arms of the shipped
/// models; task.hpp declares it extern.
#include <lieact/control/control.hpp>

namespace lieact::control {

template class ControlTask<double, 6>;
template class CartesianServo<double, 6>;
template class TimingStats<>;

}  // namespace lieact::control
