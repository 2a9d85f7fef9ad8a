#pragma once
#include <lieact/config.hpp>

#include <bit>
#include <cstdint>

#include <lieact/wire/f32_fixed.hpp>

/// The fixed-point forms of the codec's field checks (wire/codec.hpp): integer code on the
/// binary32 bits, no soft float on an FPU-less board.

namespace lieact::wire::detail {

/// |f| < 2^(31-F), inside Fixed<F>'s range, on the bits: the decoders refuse a value outside
/// (OutOfRange) rather than saturate it, so a 20 N grip or a 9 m target never silently becomes
/// 8 in Q28.
template <typename S>
bool f32_in_fixed_range(float f) noexcept {
  constexpr std::uint32_t kLimit = static_cast<std::uint32_t>(127 + 31 - S::kFracBits) << 23;
  return (std::bit_cast<std::uint32_t>(f) & 0x7fffffffu) < kLimit;
}

/// (1 + sign tol)^2 in Q60: the bounds of near_unit_bits (integer template arguments, since
/// a floating-point one is not accepted by every compiler the project builds with, clang 14).
consteval std::uint64_t unit_square_bound_q60(double tol, double sign) noexcept {
  return static_cast<std::uint64_t>((1.0 + sign * tol) * (1.0 + sign * tol) * 1152921504606846976.0);
}

/// ||q| - 1| <= tol (the codec's kUnitTolerance; kLo, kHi = unit_square_bound_q60(tol, -+1)) for four finite binary32 values, by integer code (the decoders
/// of fixed-point scalars; no soft float on an FPU-less board): each |c| < 1.5 rounded to Q30,
/// the squares summed in Q60 (< 9 2^60) and compared with (1 -+ tol)^2. Agrees with the double
/// test except within ~2e-9 of the two edges (the Q30 rounding of the components).
template <std::uint64_t kLo, std::uint64_t kHi>
bool near_unit_bits(const float (&c)[4]) noexcept {
  std::uint64_t sum = 0;
  for (float x : c) {
    const std::uint32_t a = std::bit_cast<std::uint32_t>(x) & 0x7fffffffu;
    if (a >= 0x3fc00000u) return false;  // |c| >= 1.5: |q| > 1 + tol
    const std::uint64_t r = static_cast<std::uint64_t>(fixed_raw_from_f32_bits(a, 30));
    sum += r * r;
  }
  return sum >= kLo && sum <= kHi;
}

}  // namespace lieact::wire::detail
