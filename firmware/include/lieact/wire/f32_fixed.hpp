#pragma once
#include <lieact/config.hpp>

#include <bit>
#include <cstdint>
#include <type_traits>

#include <lieact/scalar/fixed.hpp>

/// IEEE 754 binary32 <-> Fixed<F> by integer operations on the bits (no floating-point
/// instruction or soft-float call: the wire fields of a fixed-point task on an FPU-less board).
/// Both conversions give exactly the value of the double path of the codec,
///   from: Fixed<F>(static_cast<double>(f))   (round to nearest even, saturate, NaN -> 0),
///   to:   static_cast<float>(x.to_double())  (to_double is exact for int32 raw; one rounding
///                                             to nearest even),
/// tested bit for bit over a seeded fuzz with subnormals, huge values, +-0, NaN and Inf
/// (test_control_fixed). NaN / Inf never reach from_f32 in the codec: get_f32 reports them
/// (WireError::NonFinite) first, as for every scalar.

namespace lieact::wire::detail {

template <class S>
struct IsFixed : std::false_type {};
template <int F>
struct IsFixed<Fixed<F>> : std::true_type {};
template <class S>
inline constexpr bool kIsFixed = IsFixed<S>::value;

/// Finite binary32 (exponent field not all ones), on the bits.
constexpr bool f32_bits_finite(std::uint32_t u) noexcept { return (u & 0x7f800000u) != 0x7f800000u; }

/// round(f * 2^frac) to nearest even, saturated to int32, NaN -> 0, of the binary32 with bits u.
constexpr std::int32_t fixed_raw_from_f32_bits(std::uint32_t u, int frac) noexcept {
  constexpr std::int64_t kMax = 2147483647;
  const bool neg = (u >> 31) != 0;
  const int e = static_cast<int>((u >> 23) & 0xffu);
  const std::uint32_t man = u & 0x7fffffu;
  if (e == 0xff) {
    if (man != 0u) return 0;  // NaN
    return neg ? static_cast<std::int32_t>(-kMax - 1) : static_cast<std::int32_t>(kMax);
  }
  // value = m * 2^(e_eff - 150): subnormals have no implicit bit and the exponent of e = 1.
  const std::uint64_t m = e == 0 ? std::uint64_t{man} : std::uint64_t{man | 0x800000u};
  const int sh = (e == 0 ? 1 : e) - 150 + frac;  // raw = m * 2^sh
  std::int64_t mag = 0;
  if (m == 0u) {
    mag = 0;
  } else if (sh >= 0) {
    if (sh > 31) return neg ? static_cast<std::int32_t>(-kMax - 1) : static_cast<std::int32_t>(kMax);
    mag = static_cast<std::int64_t>(m << sh);  // m < 2^24: below 2^55
  } else {
    const int rs = -sh;
    if (rs > 25) {
      mag = 0;  // m < 2^24 < half of 2^rs
    } else {
      const std::uint64_t q = m >> rs;
      const std::uint64_t rem = m & ((std::uint64_t{1} << rs) - 1u);
      const std::uint64_t half = std::uint64_t{1} << (rs - 1);
      std::uint64_t r = q;
      if (rem > half || (rem == half && (q & 1u) != 0u)) ++r;
      mag = static_cast<std::int64_t>(r);
    }
  }
  const std::int64_t v = neg ? -mag : mag;
  if (v > kMax) return static_cast<std::int32_t>(kMax);
  if (v < -kMax - 1) return static_cast<std::int32_t>(-kMax - 1);
  return static_cast<std::int32_t>(v);
}

/// Bits of the binary32 nearest (ties to even) to raw * 2^-frac; 0 -> +0. Always a normal
/// number for 1 <= frac <= 30 (|value| in [2^-30, 2^31]).
constexpr std::uint32_t f32_bits_from_fixed_raw(std::int32_t raw, int frac) noexcept {
  if (raw == 0) return 0u;
  const bool neg = raw < 0;
  std::uint32_t mag = neg ? 0u - static_cast<std::uint32_t>(raw) : static_cast<std::uint32_t>(raw);
  int p = 31 - std::countl_zero(mag);  // value = mag * 2^-frac, 2^p <= mag < 2^(p+1)
  std::uint32_t q = 0;
  if (p <= 23) {
    q = mag << (23 - p);
  } else {
    const int rs = p - 23;
    q = mag >> rs;
    const std::uint32_t rem = mag & ((std::uint32_t{1} << rs) - 1u);
    const std::uint32_t half = std::uint32_t{1} << (rs - 1);
    if (rem > half || (rem == half && (q & 1u) != 0u)) ++q;
    if (q == (std::uint32_t{1} << 24)) {  // rounded up to the next power of two
      q >>= 1;
      ++p;
    }
  }
  const std::uint32_t exp = static_cast<std::uint32_t>(p - frac + 127);
  return (neg ? 0x80000000u : 0u) | (exp << 23) | (q & 0x7fffffu);
}

template <int F>
constexpr float f32_from_fixed(Fixed<F> x) noexcept {
  static_assert(F >= 1 && F <= 30, "binary32 conversion: 1 <= F <= 30");
  return std::bit_cast<float>(f32_bits_from_fixed_raw(x.raw(), F));
}

template <int F>
constexpr Fixed<F> fixed_from_f32(float f) noexcept {
  static_assert(F >= 1 && F <= 30, "binary32 conversion: 1 <= F <= 30");
  return Fixed<F>::from_raw(fixed_raw_from_f32_bits(std::bit_cast<std::uint32_t>(f), F));
}

}  // namespace lieact::wire::detail
