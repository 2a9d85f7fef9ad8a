/// Explicit instantiation of the activation layer for double, compiled under the strict warning
/// set so every template of activation/ is checked on each preset.

#include <lieact/activation/clock64.hpp>
#include <lieact/activation/correspondence.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/priority_queue.hpp>
#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>

namespace lieact {
using S = double;
#include "activation_instances.inc"
}  // namespace lieact
