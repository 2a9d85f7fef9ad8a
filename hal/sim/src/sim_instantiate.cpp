// Explicit instantiations: compile every simulated backend under the strict warning set for
// both scalars, so nothing rots unseen, and give users pre-built common sizes.
#include <lieact/hal/sim/sim.hpp>

namespace lieact::hal {
template class SimArm<float, 6>;
template class SimArm<double, 6>;
template class SimArm<float, 7>;
template class SimArm<double, 7>;
template struct SimArmConfig<float, 6>;
template struct SimArmConfig<double, 6>;
template class SimCanNetwork<4, 16>;
template class SimCanEndpoint<4, 16>;
template class SimSerialLink<256, 256>;
template class SimSerialEnd<256, 256>;
template class SimDatagramNetwork<2, 4>;
template class SimDatagramSocket<2, 4>;
}  // namespace lieact::hal
