#pragma once
#include <lieact/config.hpp>

#include <cstdint>
#include <limits>

/// The fixed-point form of control::scalar_from_decimal (control/types.hpp): n * 10^-k as a
/// Fixed / WideFixed scalar by integer arithmetic.

namespace lieact::control::detail {

/// round(n 2^F / 10^k) to nearest (int32 or int64 raw, 9 <= F <= 40, 0 <= k <= 9): n = q 10^k + r,
/// r 2^(F-k) / 5^k; 5^k is odd, so there are no ties. Saturated.
template <typename S>
S scalar_from_decimal_bounded(std::int64_t n, int k) noexcept {
  constexpr int F = S::kFracBits;
  using Raw = decltype(S{}.raw());
  constexpr std::uint64_t kMax = static_cast<std::uint64_t>(std::numeric_limits<Raw>::max());
  static_assert(F >= 9 && F <= 40, "scalar_from_decimal: 9 <= F <= 40");
  LIEACT_ASSERT(k >= 0 && k <= 9);
  std::uint64_t unit = 1;
  std::uint64_t five = 1;
  for (int i = 0; i < k; ++i) {
    unit *= 10u;
    five *= 5u;
  }
  const bool neg = n < 0;
  const std::uint64_t m = neg ? 0u - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  const std::uint64_t q = m / unit;
  const std::uint64_t r = m % unit;  // < 2^30
  const std::uint64_t frac = ((r << (F - k)) + five / 2u) / five;  // r 2^(F-k) < 2^61
  std::uint64_t mag = kMax;
  if (q <= (kMax >> F)) {
    mag = (q << F) + frac;
    if (mag > kMax) mag = kMax;
  }
  const std::int64_t v = neg ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
  return S::from_raw(static_cast<Raw>(v));
}

}  // namespace lieact::control::detail
