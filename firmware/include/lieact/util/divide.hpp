#pragma once
#include <cstdint>

/// 64-bit unsigned division without the C runtime's 64-bit divide. On a 32-bit Cortex-M a
/// `uint64_t / uint64_t` calls libgcc's `__aeabi_uldivmod` (and `__udivmoddi4`, 0.9 KB of
/// flash with its wrappers); the production images divide 64-bit values only in their clocks,
/// the loop's missed-deadline count, the report's quantile and number printing, so these exact
/// replacements keep libgcc's divide out of the M4F image (docs/mxt.md, "Production image").
/// Both give the quotient and remainder of `/` and `%`, bit for bit.

namespace lieact::util {

struct UDiv64 {
  std::uint64_t quot;
  std::uint64_t rem;
};

/// n / d and n % d for any d > 0, by restoring shift-and-subtract (64 steps): for paths that
/// are not hot (a missed deadline, a clock whose rate does not divide 10^9). Out of line (one
/// copy) as the functions below.
[[gnu::noinline]] constexpr UDiv64 udiv64(std::uint64_t n, std::uint64_t d) noexcept {
  std::uint64_t q = 0, r = 0;
  for (int i = 63; i >= 0; --i) {
    const bool carry = (r >> 63) != 0u;  // r << 1 is 2^64 + (r << 1) here, >= d
    r = (r << 1) | ((n >> i) & 1u);
    if (carry || r >= d) {
      r -= d;
      q |= std::uint64_t{1} << i;
    }
  }
  return {q, r};
}

/// n / d and n % d for 0 < d < 2^16, in four 16-bit limbs: each step divides a value below
/// d * 2^16 < 2^32, a 32-bit division (the Cortex-M3/M4 `udiv`, or a multiplication by a
/// constant d).
[[gnu::noinline]] constexpr UDiv64 udiv64_small(std::uint64_t n, std::uint32_t d) noexcept {
  std::uint64_t q = 0;
  std::uint32_t r = 0;
  for (int shift = 48; shift >= 0; shift -= 16) {
    const std::uint32_t cur = (r << 16) | static_cast<std::uint32_t>((n >> shift) & 0xFFFFu);
    q |= static_cast<std::uint64_t>(cur / d) << shift;
    r = cur % d;
  }
  return {q, r};
}

/// t ticks of a clock at hz (> 0) in ns, (t / hz) 10^9 + (t % hz) 10^9 / hz modulo 2^64 (the
/// clocks' conversion): t (10^9 / hz) when hz divides 10^9 (the MPS2's 25 MHz: t 40), a 32-bit
/// test; else by udiv64.
[[gnu::noinline]] constexpr std::uint64_t ticks_to_ns_general(std::uint64_t t, std::uint32_t hz) noexcept {
  constexpr std::uint32_t kNsPerS = 1'000'000'000u;
  const UDiv64 s = udiv64(t, hz);
  return s.quot * kNsPerS + udiv64(s.rem * kNsPerS, hz).quot;
}
constexpr std::uint64_t ticks_to_ns(std::uint64_t t, std::uint32_t hz) noexcept {
  constexpr std::uint32_t kNsPerS = 1'000'000'000u;
  if (kNsPerS % hz == 0u) return t * (kNsPerS / hz);
  return ticks_to_ns_general(t, hz);
}

}  // namespace lieact::util
