/// Explicit instantiation of the control task for float and the 6-joint arms of the shipped
/// models; task.hpp declares it extern.
#include <lieact/control/control.hpp>

namespace lieact::control {

template class ControlTask<float, 6>;
template class CartesianServo<float, 6>;

}  // namespace lieact::control
