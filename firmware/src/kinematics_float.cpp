/// Explicit instantiation of the kinematics room for float and the shipped sizes (6 and 7
/// joints); chain.hpp declares these extern.
#include <lieact/kinematics/chain.hpp>

namespace lieact {

template class Chain<float, 6>;
template class Chain<float, 7>;

}  // namespace lieact
