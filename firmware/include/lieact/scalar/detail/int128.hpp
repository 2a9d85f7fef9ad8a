#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>

#include <cstdint>

/// The 128-bit helper of the int64-raw fixed point (WideFixed<F>, wide_fixed.hpp): unsigned
/// 128-bit magnitudes as two 64-bit words, their product, shifts, rounding and saturation,
/// the 128/64 division and the integer square root, from 32-bit operations only (no __int128
/// on 32-bit ARM; bounded cost). The host may use __int128 instead (`kHaveInt128`).

namespace lieact {

namespace detail::wide {

/// Unsigned 128-bit value as two 64-bit halves (portable: no __int128 needed).
struct U128 {
  std::uint64_t hi;
  std::uint64_t lo;
};

/// a b as 128 bits from four 32x32->64 partial products, summed in the order that lets a
/// 32-bit core keep every partial sum in 64 bits (each sum of a product and two 32-bit
/// carries is < 2^64: UMULL / UMLAL on ARMv7-M, no carry flags across words).
constexpr U128 mul_u64(std::uint64_t a, std::uint64_t b) noexcept {
  const auto a0 = static_cast<std::uint32_t>(a);
  const auto a1 = static_cast<std::uint32_t>(a >> 32);
  const auto b0 = static_cast<std::uint32_t>(b);
  const auto b1 = static_cast<std::uint32_t>(b >> 32);
  const std::uint64_t p00 = std::uint64_t{a0} * b0;
  const std::uint64_t m1 = (p00 >> 32) + std::uint64_t{a0} * b1;                         // < 2^64
  const std::uint64_t m2 = static_cast<std::uint32_t>(m1) + std::uint64_t{a1} * b0;      // < 2^64
  const std::uint64_t hi = (m1 >> 32) + (m2 >> 32) + std::uint64_t{a1} * b1;            // < 2^64
  return {hi, (m2 << 32) | static_cast<std::uint32_t>(p00)};
}

constexpr U128 add(U128 a, U128 b) noexcept {
  const std::uint64_t lo = a.lo + b.lo;
  return {a.hi + b.hi + (lo < a.lo ? 1u : 0u), lo};
}
constexpr U128 sub(U128 a, U128 b) noexcept {
  return {a.hi - b.hi - (a.lo < b.lo ? 1u : 0u), a.lo - b.lo};
}
constexpr bool less(U128 a, U128 b) noexcept { return a.hi < b.hi || (a.hi == b.hi && a.lo < b.lo); }
constexpr U128 shl(U128 a, int s) noexcept {  // 0 <= s < 128
  if (s == 0) return a;
  if (s >= 64) return {a.lo << (s - 64), 0};
  return {(a.hi << s) | (a.lo >> (64 - s)), a.lo << s};
}
constexpr U128 shr(U128 a, int s) noexcept {  // 0 <= s < 128
  if (s == 0) return a;
  if (s >= 64) return {0, a.hi >> (s - 64)};
  return {a.hi >> s, (a.lo >> s) | (a.hi << (64 - s))};
}

inline constexpr std::uint64_t kMagMax = 0x7fffffffffffffffull;  ///< |max()|
inline constexpr std::uint64_t kMagMin = 0x8000000000000000ull;  ///< |lowest()|

/// Signed result from magnitude m (already rounded) and sign; saturates, records kOverflow.
constexpr std::int64_t saturate(bool neg, U128 m, std::uint8_t& fl) noexcept {
  if (m.hi != 0 || m.lo > (neg ? kMagMin : kMagMax)) {
    fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
    return neg ? static_cast<std::int64_t>(-0x7fffffffffffffffll - 1) : static_cast<std::int64_t>(kMagMax);
  }
  return neg ? static_cast<std::int64_t>(0u - m.lo) : static_cast<std::int64_t>(m.lo);
}

/// round(m / 2^s) to nearest, ties to even, on a magnitude (0 < s < 128).
constexpr U128 round_shift(U128 m, int s) noexcept {
  const U128 q = shr(m, s);
  const U128 rem = sub(m, shl(q, s));
  const U128 half = shl(U128{0, 1}, s - 1);
  if (less(half, rem) || (rem.hi == half.hi && rem.lo == half.lo && (q.lo & 1u) != 0)) {
    return add(q, U128{0, 1});
  }
  return q;
}

/// round(m / 2^S) to nearest, ties to even, then signed and saturated as saturate() does;
/// S a constant, 0 < S < 64. The same value as saturate(neg, round_shift(m, S), fl) with
/// 64-bit word operations only: the quotient's bits are the two words shifted by
/// constants, the rounding reads the half bit and the bits below it (no 128-bit add,
/// compare or variable shift).
template <int S>
constexpr std::int64_t round_shift_sat(bool neg, U128 m, std::uint8_t& fl) noexcept {
  static_assert(S > 0 && S < 64);
  if ((m.hi >> (S - 1)) != 0) [[unlikely]] return saturate(neg, round_shift(m, S), fl);  // q >= 2^63
  const std::uint64_t q = (m.hi << (64 - S)) | (m.lo >> S);  // < 2^63
  constexpr std::uint64_t kHalf = std::uint64_t{1} << (S - 1);
  const bool up = (m.lo & kHalf) != 0 && ((m.lo & (kHalf - 1)) != 0 || (q & 1u) != 0);
  const std::uint64_t r = q + (up ? 1u : 0u);  // <= 2^63
  if (!neg && r > kMagMax) [[unlikely]] {
    fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
    return static_cast<std::int64_t>(kMagMax);
  }
  return neg ? static_cast<std::int64_t>(0u - r) : static_cast<std::int64_t>(r);
}

/// One base-2^32 digit of Knuth's algorithm D for a normalised 2-digit divisor v = v1:v0
/// (v1 >= 2^31): q = floor((top 2^32 + next) / v) for top < v, and the remainder
/// top 2^32 + next - q v (< v). The estimate floor(top / v1) comes from the 64/32 division
/// on the 32-bit divide (udivrem64_32; when top's high word equals v1 it is 2^32 - 1) and is
/// corrected at most twice against the full divisor; with a 2-digit divisor that test is
/// exact, so no add-back step is needed.
constexpr std::uint64_t div_digit(std::uint64_t top, std::uint32_t next, std::uint64_t v, std::uint32_t& q) noexcept {
  constexpr std::uint64_t kB = std::uint64_t{1} << 32;
  const auto v1 = static_cast<std::uint32_t>(v >> 32);
  const auto v0 = static_cast<std::uint32_t>(v);
  std::uint64_t qh = 0;
  std::uint64_t rh = 0;
  if (static_cast<std::uint32_t>(top >> 32) >= v1) {  // = v1: the estimate saturates at 2^32 - 1
    qh = kB - 1;
    rh = top - qh * v1;  // = low word of top + v1 (may be >= 2^32)
  } else {
    std::uint32_t r32 = 0;
    qh = detail::fixed::udivrem64_32(top, v1, r32);
    rh = r32;
  }
  for (int k = 0; k < 2; ++k) {
    if (rh < kB && qh * v0 > ((rh << 32) | next)) {
      --qh;
      rh += v1;
    }
  }
  q = static_cast<std::uint32_t>(qh);
  return ((top << 32) | next) - qh * v;  // mod 2^64: the exact remainder is < v < 2^64
}

/// n / d for d != 0 with n.hi < d (quotient < 2^64), remainder out: schoolbook division
/// with 32-bit digits (Knuth D): the divisor is normalised, each of the two quotient digits
/// comes from div_digit (a 64/32 estimate on the 32-bit divide, at most two corrections), so
/// the cost is bounded and no 64-bit library division runs. Divisors below 2^32 take the
/// same route after normalisation (v0 = 0).
constexpr std::uint64_t div_128_64(U128 n, std::uint64_t d, std::uint64_t& rem) noexcept {
  const int s = __builtin_clzll(d);
  const std::uint64_t v = d << s;
  const std::uint64_t un32 = s == 0 ? n.hi : (n.hi << s) | (n.lo >> (64 - s));  // < v
  const std::uint64_t un10 = n.lo << s;
  std::uint32_t q1 = 0;
  std::uint32_t q0 = 0;
  const std::uint64_t r1 = div_digit(un32, static_cast<std::uint32_t>(un10 >> 32), v, q1);
  const std::uint64_t r0 = div_digit(r1, static_cast<std::uint32_t>(un10), v, q0);
  rem = r0 >> s;
  return (std::uint64_t{q1} << 32) | q0;
}

/// Reference: 64 restoring steps (tests compare div_128_64 with it).
constexpr std::uint64_t div_128_64_bitwise(U128 n, std::uint64_t d, std::uint64_t& rem) noexcept {
  std::uint64_t r = n.hi;  // < d
  std::uint64_t lo = n.lo;
  std::uint64_t q = 0;
  for (int i = 0; i < 64; ++i) {
    const bool top = (r >> 63) != 0;  // r * 2 would exceed 64 bits: then it exceeds d too
    r = (r << 1) | (lo >> 63);
    lo <<= 1;
    q <<= 1;
    if (top || r >= d) {
      r -= d;
      q |= 1u;
    }
  }
  rem = r;
  return q;
}

/// round(sqrt(n)) for n < 2^126 (result < 2^63) by the bitwise method from the highest
/// power of 4 <= n, at most 64 steps: the reference isqrt_128_round is tested against.
constexpr std::uint64_t isqrt_128_round_bitwise(U128 n) noexcept {
  if (n.hi == 0 && n.lo == 0) return 0;
  const int msb = n.hi != 0 ? 127 - __builtin_clzll(n.hi) : 63 - __builtin_clzll(n.lo);
  U128 rem = n;
  U128 res{0, 0};
  U128 bit = shl(U128{0, 1}, msb & ~1);
  while (bit.hi != 0 || bit.lo != 0) {
    const U128 t = add(res, bit);
    res = shr(res, 1);
    if (!less(rem, t)) {
      rem = sub(rem, t);
      res = add(res, bit);
    }
    bit = shr(bit, 2);
  }
  // res = floor(sqrt(n)), rem = n - res^2; round up when rem > res ((res + 1/2)^2 = res^2 + res + 1/4).
  return res.lo + (less(res, rem) ? 1u : 0u);
}

/// round(sqrt(n)) for n < 2^126 (result < 2^63), bounded straight-line code (about 250
/// instructions on ARMv7-M against about 2000 for the bitwise loop). n < 2^64 is the 64-bit
/// root (isqrt64). Otherwise n is shifted by an even 2k to m in [2^124, 2^126); y =
/// floor(sqrt(m >> 64)) (isqrt64, in [2^30, 2^31)) gives the over-estimate x = (y + 1) 2^32
/// of sqrt(m) with x - sqrt(m) <= 2^32, and one integer Newton step s = floor((x +
/// floor(m / x)) / 2) lands in [floor(sqrt(m)), floor(sqrt(m)) + 2] (AM-GM below, (x -
/// sqrt(m))^2 / (2x) <= 2 above); floor(m / x) = floor((m >> 32) / (y + 1)) is two 64/32
/// divisions. At most two decrements make s exact, floor(sqrt(n)) = floor(s / 2^k), and the
/// rounding compares n - r^2 (< 2^64, taken modulo 2^64) with r.
constexpr std::uint64_t isqrt_128_round(U128 n) noexcept {
  if (n.hi == 0) return detail::fixed::isqrt64_round(n.lo);
  const int k = __builtin_clzll(n.hi) >> 1;  // m = n 4^k has its top word in [2^60, 2^62)
  const int k2 = 2 * k - 2;
  const U128 m = k2 > 0 ? shl(n, k2) : (k2 < 0 ? shr(n, 2) : n);
  const int back = k - 1;  // floor(sqrt(n)) = floor(sqrt(m) / 2^back); back = -1: sqrt(m) 2
  const std::uint64_t y = detail::fixed::isqrt64(m.hi);
  const auto z = static_cast<std::uint32_t>(y + 1);  // <= 2^31
  std::uint32_t r = 0;
  const std::uint32_t qh = detail::fixed::udivrem64_32(m.hi, z, r);  // (m.hi >> 32) < 2^30 < z
  const std::uint32_t ql =
      detail::fixed::udivrem64_32((std::uint64_t{r} << 32) | static_cast<std::uint32_t>(m.lo >> 32), z, r);
  std::uint64_t s = (std::uint64_t{z} << 31) + (((std::uint64_t{qh} << 32) | ql) >> 1);
  for (int i = 0; i < 2; ++i) {
    if (less(m, mul_u64(s, s))) --s;
  }
  std::uint64_t f = s;
  if (back > 0) {
    f = s >> back;
  } else if (back < 0) {  // m = n / 4, sqrt(n) = 2 sqrt(m) in [2 s, 2 s + 2)
    f = 2 * s;
    const U128 g = mul_u64(f + 1, f + 1);
    if (!less(n, g)) f += 1;
  }
  const std::uint64_t rem = n.lo - f * f;  // n - f^2 in [0, 2 f], exact modulo 2^64
  return f + (rem > f ? 1u : 0u);
}

constexpr std::uint64_t mag(std::int64_t x) noexcept {
  return x < 0 ? 0u - static_cast<std::uint64_t>(x) : static_cast<std::uint64_t>(x);
}

#if defined(__SIZEOF_INT128__)
inline constexpr bool kHaveInt128 = true;
__extension__ typedef __int128 int128;  // GNU extension (pedantic-clean through __extension__)
#else
inline constexpr bool kHaveInt128 = false;
#endif

}  // namespace detail::wide

}  // namespace lieact
