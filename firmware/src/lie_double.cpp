/// Explicit instantiation of the Lie-group core for double; headers declare these extern so
/// other translation units link against this one instead of re-instantiating.

#include <lieact/lie/lie.hpp>

namespace lieact {
using S = double;
#include "lie_instances.inc"
}  // namespace lieact
