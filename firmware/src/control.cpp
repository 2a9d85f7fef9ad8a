/// The control module's scalar-free templates (the per-scalar ones: control_instances.inc).
#include <lieact/control/control.hpp>

namespace lieact::control {

template class TimingStats<>;

}  // namespace lieact::control
