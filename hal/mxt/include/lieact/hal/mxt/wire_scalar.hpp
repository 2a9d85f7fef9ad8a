#pragma once
// How MxtArm<S, N> turns its scalar S into the datagram's binary32 words and back
// (docs/mxt.md). float / double: the value's binary32 (the FPU's or the host's conversion).
// Fixed<F> (the Cortex-M3 task: Q28 radians): the exact value rounded to the nearest binary32
// and a received binary32 rounded to the nearest Q28, both in integers (binary32.hpp), so the
// fixed-point image links no floating-point code; a received value outside Q28's range is not
// representable, and MxtArm drops such a reply as implausible.
#include <bit>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <lieact/control/types.hpp>
#include <lieact/hal/mxt/binary32.hpp>
#include <lieact/scalar/fixed.hpp>

namespace lieact::hal::mxt {

template <typename S>
struct WireScalar {
  /// Every finite binary32 is a value of S (floating point).
  static constexpr bool kFloat = true;
  static std::uint32_t word(S v) noexcept { return std::bit_cast<std::uint32_t>(static_cast<float>(v)); }
  static S value(std::uint32_t w) noexcept { return static_cast<S>(std::bit_cast<float>(w)); }
  static constexpr bool representable(std::uint32_t) noexcept { return true; }
  /// ns in seconds, in the scalar's precision (float on the M4F: no soft double; with
  /// LIEACT_NO_SOFT_DOUBLE, the production image, float_from_decimal: no int64 conversion either).
  static S seconds(TimeNs ns) noexcept {
#ifdef LIEACT_NO_SOFT_DOUBLE
    if constexpr (std::is_same_v<S, float>) return control::detail::float_from_decimal(ns, 9);
#endif
    return static_cast<S>(ns) * S(1e-9);
  }
  /// `cycles` periods of `period_ns` in seconds.
  static S span(TimeNs period_ns, std::uint32_t cycles) noexcept { return seconds(period_ns) * static_cast<S>(cycles); }
};

template <int F>
struct WireScalar<Fixed<F>> {
  using S = Fixed<F>;
  static constexpr bool kFloat = false;
  static constexpr std::int32_t kLo = std::numeric_limits<std::int32_t>::min();
  static constexpr std::int32_t kHi = std::numeric_limits<std::int32_t>::max();
  static constexpr std::uint32_t word(S v) noexcept { return binary32::from_scaled(v.raw(), -F); }
  /// The nearest S (saturated beyond its range, 0 for NaN: see representable()).
  static constexpr S value(std::uint32_t w) noexcept { return S::from_raw(binary32::to_scaled(w, F, 1, kLo, kHi).value); }
  static constexpr bool representable(std::uint32_t w) noexcept { return binary32::to_scaled(w, F, 1, kLo, kHi).ok(); }
  static S seconds(TimeNs ns) noexcept { return control::scalar_from_decimal<S>(ns, 9); }
  /// In one rounding from the nanoseconds (a Fixed of the cycle count saturates at 2^(31-F)).
  static S span(TimeNs period_ns, std::uint32_t cycles) noexcept {
    return seconds(period_ns * static_cast<TimeNs>(cycles < 1000000u ? cycles : 1000000u));
  }
};

}  // namespace lieact::hal::mxt
