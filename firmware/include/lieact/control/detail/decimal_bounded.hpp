#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>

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
  if (n == 0) return S::from_raw(0);
  const bool neg = n < 0;
  const std::uint64_t m = neg ? 0u - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  std::uint64_t q, r, frac;
  if (F <= 32 && (m >> 32) == 0) {
    // The same integers from 32-bit divisions (the M3 and M4F divide 32 by 32 in hardware;
    // the 64-bit ones are libgcc calls of about 100 instructions): frac < 2^F fits 32 bits,
    // so its 64 / 32 division is udivrem64_32's (issue 16: the status's gripper width, every
    // cycle).
    const auto m32 = static_cast<std::uint32_t>(m);
    const auto unit32 = static_cast<std::uint32_t>(unit);
    q = m32 / unit32;
    r = m32 % unit32;
    std::uint32_t rem = 0;
    frac = ::lieact::detail::fixed::udivrem64_32((r << (F - k)) + five / 2u, static_cast<std::uint32_t>(five), rem);
  } else {
    q = m / unit;
    r = m % unit;  // < 2^30
    frac = ((r << (F - k)) + five / 2u) / five;  // r 2^(F-k) < 2^61
  }
  std::uint64_t mag = kMax;
  if (q <= (kMax >> F)) {
    mag = (q << F) + frac;
    if (mag > kMax) mag = kMax;
  }
  const std::int64_t v = neg ? -static_cast<std::int64_t>(mag) : static_cast<std::int64_t>(mag);
  return S::from_raw(static_cast<Raw>(v));
}

/// n as float by the FPU's 32-bit conversions only (no libgcc int64 -> float, which brings the
/// soft float addition): exact below 2^24, correctly rounded below 2^31; above, the high and low
/// words converted and added, within 2 float ulp.
inline float float_of_int64(std::int64_t n) noexcept {
  if (n >= std::numeric_limits<std::int32_t>::min() && n <= std::numeric_limits<std::int32_t>::max())
    return static_cast<float>(static_cast<std::int32_t>(n));
  const auto hi = static_cast<std::int32_t>(n >> 32);  // arithmetic shift: n = hi 2^32 + lo
  const auto lo = static_cast<std::uint32_t>(n & 0xFFFFFFFF);
  return static_cast<float>(hi) * 4294967296.0f + static_cast<float>(lo);
}

/// n * 10^-k in float arithmetic only (0 <= k <= 10; the production MXT image, whose FPU is
/// single precision, with LIEACT_NO_SOFT_DOUBLE, docs/mxt.md): n converted to float
/// (float_of_int64), divided by 10^k (exact in float for k <= 10), so the correctly rounded
/// n / 10^k while |n| < 2^24 (periods below 16.7 ms, widths below 16.7 m) and within 1.5 float
/// ulp of it below 2^31, 2.5 above (the conversion's rounding). The double path
/// (float(double(n) 10^-k)) can differ from it by one ulp where n / 10^k lies within a double
/// rounding of a float midpoint.
inline float float_from_decimal(std::int64_t n, int k) noexcept {
  float scale = 1.0f;
  if (k == 9) scale = 1e9f;
  else if (k == 6) scale = 1e6f;
  else
    for (int i = 0; i < k; ++i) scale *= 10.0f;
  return float_of_int64(n) / scale;
}

}  // namespace lieact::control::detail
