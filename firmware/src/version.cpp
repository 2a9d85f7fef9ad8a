#include <lieact/version.hpp>

namespace lieact {
Version version() noexcept { return Version{0, 1, 0}; }
}  // namespace lieact
