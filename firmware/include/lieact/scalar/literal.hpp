#pragma once
#include <lieact/config.hpp>

namespace lieact::detail {

/// A literal of scalar S, converted at compile time. Fixed(double) is constexpr but GCC does
/// not always fold it at run time (-O2 on the M3 calls the out-of-line constructor, which
/// pulls soft-double code into FPU-less images); consteval forces the fold. For float and
/// double the value is S(x), as before.
template <typename S>
consteval S lit(double x) noexcept {
  return S(x);
}

}  // namespace lieact::detail
