/// Explicit instantiation of the kinematics room for double and the shipped sizes (6 and 7
/// joints); chain.hpp declares these extern.
#include <lieact/kinematics/chain.hpp>

namespace lieact {
using S = double;
#include "kinematics_instances.inc"
}  // namespace lieact
