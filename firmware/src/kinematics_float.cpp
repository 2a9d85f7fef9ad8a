/// Explicit instantiation of the kinematics room for float and the shipped sizes (6 and 7
/// joints); chain.hpp declares these extern.
#include <lieact/kinematics/chain.hpp>

namespace lieact {
using S = float;
#include "kinematics_instances.inc"
}  // namespace lieact
