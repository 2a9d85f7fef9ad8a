#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>

#include <cstdint>

/// Deterministic-cost elementary functions of Fixed<F>: every loop has a fixed trip count,
/// no tables, no allocation, no floating point. Internally angles and polynomial values are
/// Q31 in int64 (|v| < 1.5, products < 2^63), results are rounded once to Q(F).
///
/// Maximum errors against the exact function of the (exact) fixed-point argument, in LSBs of
/// Q(F); bound asserted by tests/unit/scalar/fixed_math.cpp for F = 16, 24, 28 (measured maxima in
/// brackets, 200k seeded cases each on the host: Q28 / Q24 / Q16). The Q31 internals add
/// up to about 2^(F-31) * 1.5 LSB to the final rounding; the bound asserted is that plus
/// 2^(F-28) / 4:
///   sqrt            0.5   correctly rounded: integer sqrt of raw * 2^F, 32 fixed steps
///                         [0.49999 / 0.49999 / 0.49999]
///   rsqrt           1.0   [0.974 / 0.911 / 0.500]
///   sin, cos        0.5 + 2^(F-28)/4 over the whole range of Q(F), reduction by
///                   n * pi/2 with pi/2 in Q(F+31)  [sin 0.654 / 0.507 / 0.500]
///   atan2           0.5 + 2^(F-28)/4, octant + tan(pi/8) reduction, Taylor series to t^23
///                   [0.671 / 0.510 / 0.500]
///   asin, acos      1.0 + 2^(F-28)/4, atan2 of (x, sqrt((1-x)(1+x))), radicand exact in
///                   Q(2F)  [1.085 / 0.988 / 0.991]
/// Raising the internal precision (Q62 with 32x32 partial products) to reach 0.5 LSB at Q28
/// is open work.
/// Angles need pi in range: atan2/asin/acos require F <= 29.
/// Domain errors (sqrt/rsqrt of x < 0, rsqrt(0), asin/acos of |x| > 1) clamp the argument
/// and set FixedStatus::kDomain in the overloads taking a status.

namespace lieact {

namespace detail::fixed {

inline constexpr std::int64_t kQ31One = std::int64_t{1} << 31;

/// round(a * b / 2^31) (ties up; intermediate precision only), |a * b| < 2^63.
constexpr std::int64_t mul31(std::int64_t a, std::int64_t b) noexcept {
  return (a * b + (std::int64_t{1} << 30)) >> 31;
}

/// mul31 for operands that fit int32 (|a|, |b| < 2^31): the same value from one 32x32->64
/// multiply (the int64 form costs a 64x64 multiply on a 32-bit machine). The polynomial
/// variables of sincos31 / atan31_small all fit (|z|, |t| < 0.8, coefficients < 1).
constexpr std::int32_t mul31_32(std::int32_t a, std::int32_t b) noexcept {
  return static_cast<std::int32_t>((std::int64_t{a} * b + (std::int64_t{1} << 30)) >> 31);
}

/// v in Q31 from a double, for compile-time coefficients.
constexpr std::int64_t q31(double v) noexcept {
  const double s = v * 2147483648.0;
  return static_cast<std::int64_t>(s < 0 ? s - 0.5 : s + 0.5);
}

/// q31 of a coefficient below 1 in magnitude, as int32.
constexpr std::int32_t q31_32(double v) noexcept { return static_cast<std::int32_t>(q31(v)); }

/// floor(sqrt(n)) for n < 2^64 by the bit-by-bit method (32 fixed steps): the reference
/// isqrt64 is tested against, kept for that only.
constexpr std::uint64_t isqrt64_bitwise(std::uint64_t n) noexcept {
  std::uint64_t rem = n;
  std::uint64_t root = 0;
  std::uint64_t bit = std::uint64_t{1} << 62;
  for (int i = 0; i < 32; ++i) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return root;
}

/// floor(sqrt(n)), n < 2^64, straight-line code on 32-bit operations (about 60 instructions
/// on ARMv7-M against about 500 for the bit-by-bit loop). n is shifted by an even amount so
/// that m = n 2^(2k) >= 2^62; the 16-bit root y of the top word (>= 2^30) comes from two
/// integer Newton steps from a tangent-line over-estimate (y0 >= sqrt, 6% high at most; the
/// steps keep y >= floor(sqrt) and leave floor or floor + 1: checked for every top word, two
/// steps as three were, issue 16),
/// one correction makes it exact; then one step of Zimmermann's divide-and-conquer square
/// root with base 2^16 (one 32-bit division by y, the result exact or one too large,
/// decided by the sign of the remainder) gives floor(sqrt(m)); floor(sqrt(n)) is that
/// shifted back by k (floor(floor(x) / 2^k) = floor(x / 2^k)).
constexpr std::uint64_t isqrt64(std::uint64_t n) noexcept {
  if (n == 0) return 0;
  const int sh = __builtin_clzll(n) & ~1;
  const std::uint64_t m = n << sh;
  const auto hi = static_cast<std::uint32_t>(m >> 32);  // [2^30, 2^32)
  // Tangent of sqrt at 2^31, rounded up: y0 = 23170.5 + hi / (2 sqrt(2^31)).
  std::uint32_t y = 23171u + static_cast<std::uint32_t>((std::uint64_t{hi} * 46341u) >> 32);
  y = (y + hi / y) >> 1;
  y = (y + hi / y) >> 1;
  if (std::uint64_t{y} * y > hi) --y;
  const std::uint32_t r1 = hi - y * y;  // <= 2 y < 2^17
  const auto a1 = static_cast<std::uint32_t>(m >> 16) & 0xFFFFu;
  const auto a0 = static_cast<std::uint32_t>(m) & 0xFFFFu;
  // q = floor((r1 2^16 + a1) / (2 y)) = floor(floor((r1 2^16 + a1) / 2) / y), dividend < 2^32.
  const std::uint32_t half = (r1 << 15) | (a1 >> 1);
  const std::uint32_t q = half / y;
  const std::uint32_t u = ((half - q * y) << 1) | (a1 & 1u);  // remainder, < 2 y
  std::uint64_t s = (std::uint64_t{y} << 16) + q;
  const std::int64_t rem =
      std::int64_t{u} * 65536 + std::int64_t{a0} - static_cast<std::int64_t>(std::uint64_t{q} * q);
  if (rem < 0) --s;
  return s >> (sh >> 1);
}

/// round(sqrt(n)) (never a tie for integer n).
constexpr std::uint64_t isqrt64_round(std::uint64_t n) noexcept {
  const std::uint64_t r = isqrt64(n);
  return (n - r * r > r) ? r + 1 : r;
}

/// round(sqrt(x 2^F)) for 0 < x < 2^31 and an even F (2 <= F <= 30), on 32-bit words
/// (issue 16: about 30 instructions fewer than isqrt64_round(x << F) on ARMv7-M, the same
/// value). round(sqrt(n)) = (floor(sqrt(4 n)) + 1) >> 1 for an integer n (sqrt(n) is never
/// a half-integer), and isqrt64's normalised radicand of 4 n = x 2^(F+2) is
/// m = x 2^(32 + e), e = clz(x) rounded down to even (F even): its top word is hi = x << e
/// and its low word is 0. So isqrt64's steps run on hi alone (the same 16-bit root y, and
/// Zimmermann's step with a1 = a0 = 0), s = floor(sqrt(m)) < 2^32 (formed modulo 2^32: a
/// one-too-large s that wraps is corrected back), and floor(sqrt(4 n)) = s >> (e / 2 +
/// (30 - F) / 2). Tested against isqrt64_round (`fixed_sqrt_even_matches_isqrt64`; every
/// x < 2^31 for F = 28 in a one-off run).
template <int F>
constexpr std::uint32_t sqrt_raw_even(std::uint32_t x) noexcept {
  static_assert(F % 2 == 0 && F >= 2 && F <= 30);
  const int e = __builtin_clz(x) & ~1;
  const std::uint32_t hi = x << e;  // [2^30, 2^32)
  std::uint32_t y = 23171u + static_cast<std::uint32_t>((std::uint64_t{hi} * 46341u) >> 32);
  y = (y + hi / y) >> 1;
  y = (y + hi / y) >> 1;
  if (std::uint64_t{y} * y > hi) --y;
  const std::uint32_t half = (hi - y * y) << 15;  // r1 2^15, r1 <= 2 y < 2^17
  const std::uint32_t q = half / y;
  const std::uint32_t u = (half - q * y) << 1;  // remainder, < 2 y
  std::uint32_t s = (y << 16) + q;
  if ((std::uint64_t{u} << 16) < std::uint64_t{q} * q) --s;
  const std::uint32_t t = s >> (e / 2 + (30 - F) / 2);  // floor(sqrt(4 x 2^F))
  return (t + 1) >> 1;
}

/// sin z and cos z in Q31 for |z| <= pi/4 + small (Q31): Taylor to z^13 / z^14, whose
/// truncation error is below 2^-37.
constexpr void sincos31(std::int64_t z64, std::int64_t& s, std::int64_t& c) noexcept {
  const auto z = static_cast<std::int32_t>(z64);  // |z| <= pi/4 + 2^-30 < 2^31
  const std::int32_t u = mul31_32(z, z);
  // sin z = z + z u (-1/3! + u (1/5! - ...)), cos z = 1 + u (-1/2! + u (1/4! - ...)).
  // Coefficients are integer constants (no floating point at run time).
  constexpr std::int32_t kSin[] = {q31_32(-1.0 / 39916800.0), q31_32(1.0 / 362880.0),
                                   q31_32(-1.0 / 5040.0), q31_32(1.0 / 120.0), q31_32(-1.0 / 6.0)};
  constexpr std::int32_t kCos[] = {q31_32(1.0 / 479001600.0), q31_32(-1.0 / 3628800.0),
                                   q31_32(1.0 / 40320.0),     q31_32(-1.0 / 720.0),
                                   q31_32(1.0 / 24.0),        q31_32(-0.5)};
  constexpr std::int32_t kSin13 = q31_32(1.0 / 6227020800.0);
  constexpr std::int32_t kCos14 = q31_32(-1.0 / 87178291200.0);
  std::int32_t ps = kSin13;
  for (std::int32_t k : kSin) ps = k + mul31_32(u, ps);
  s = std::int64_t{z} + mul31_32(z, mul31_32(u, ps));
  std::int32_t pc = kCos14;
  for (std::int32_t k : kCos) pc = k + mul31_32(u, pc);
  c = kQ31One + mul31_32(u, pc);
}

/// atan(t) in Q31 for |t| <= tan(pi/8) + small (Q31): Taylor to t^23 (error < 2^-36).
constexpr std::int64_t atan31_small(std::int64_t t64) noexcept {
  const auto t = static_cast<std::int32_t>(t64);  // |t| <= tan(pi/8) + 2^-31 < 2^31
  const std::int32_t u = mul31_32(t, t);
  constexpr std::int32_t kInv[] = {q31_32(1.0 / 21.0), q31_32(-1.0 / 19.0), q31_32(1.0 / 17.0),
                                   q31_32(-1.0 / 15.0), q31_32(1.0 / 13.0), q31_32(-1.0 / 11.0),
                                   q31_32(1.0 / 9.0),   q31_32(-1.0 / 7.0), q31_32(1.0 / 5.0),
                                   q31_32(-1.0 / 3.0)};
  constexpr std::int32_t kInv23 = q31_32(-1.0 / 23.0);
  std::int32_t p = kInv23;
  for (std::int32_t k : kInv) p = k + mul31_32(u, p);
  return std::int64_t{t} + mul31_32(t, mul31_32(u, p));
}

/// atan2(y, x) in Q31 for integers with |y|, |x| < 2^31 (any common scale); 0 for (0, 0).
constexpr std::int64_t atan2_31(std::int64_t y, std::int64_t x) noexcept {
  const std::int64_t ay = y < 0 ? -y : y;
  const std::int64_t ax = x < 0 ? -x : x;
  if (ay == 0 && ax == 0) return 0;
  const bool swap = ay > ax;
  const std::int64_t num = swap ? ax : ay;
  const std::int64_t den = swap ? ay : ax;
  std::int64_t t = round_div(num * kQ31One, den);  // [0, 1] in Q31
  std::int64_t a;
  constexpr std::int64_t kTanPi8 = q31(0.41421356237309504880);
  constexpr std::int64_t kQuarterPi = q31(0.78539816339744830962);
  constexpr std::int64_t kHalfPi31 = q31(1.57079632679489661923);
  constexpr std::int64_t kPi31 = q31(3.14159265358979323846);
  if (t > kTanPi8) {
    // atan t = pi/4 + atan((t - 1) / (t + 1)).
    const std::int64_t t2 = round_div((t - kQ31One) * kQ31One, t + kQ31One);
    a = kQuarterPi + atan31_small(t2);
  } else {
    a = atan31_small(t);
  }
  if (swap) a = kHalfPi31 - a;
  if (x < 0) a = kPi31 - a;
  return y < 0 ? -a : a;
}

template <int F>
constexpr Fixed<F> from_q31(std::int64_t v, std::uint8_t& fl) noexcept {
  return Fixed<F>::from_raw(round_shift_saturate<31 - F>(v, fl));
}

template <int F>
constexpr void sincos_raw(Fixed<F> x, Fixed<F>& s, Fixed<F>& c) noexcept {
  // n = nearest integer to x / (pi/2) (coarse: 32-bit 2/pi; |r| may exceed pi/4 by ~2^-30).
  constexpr std::int64_t kTwoOverPi32 = 2734261102;  // round(2/pi * 2^32)
  const std::int64_t p = std::int64_t{x.raw()} * kTwoOverPi32;
  const std::int64_t n = round_shift(p, F + 32);
  // r = x - n pi/2 in Q(F+31): |x| 2^(F+31) < 2^62; pi/2 to 2^-(F+31).
  constexpr std::int64_t kHalfPi = [] {
    // hi + lo = pi/2 (double-double); hi * 2^(F+31) split into integer and exact fraction.
    constexpr double hi = 1.5707963267948966;
    constexpr double lo = 6.123233995736766036e-17;
    const double scale = static_cast<double>(std::int64_t{1} << (F + 31));
    const double hs = hi * scale;
    const std::int64_t hi_int = static_cast<std::int64_t>(hs);
    const double rest = (hs - static_cast<double>(hi_int)) + lo * scale;
    return hi_int + static_cast<std::int64_t>(rest + 0.5);
  }();

  const std::int64_t r = std::int64_t{x.raw()} * kQ31One - n * kHalfPi;
  const std::int64_t z = round_shift(r, F);  // Q31
  std::int64_t sz = 0;
  std::int64_t cz = 0;
  sincos31(z, sz, cz);
  std::int64_t so = sz;
  std::int64_t co = cz;
  switch (n & 3) {
    case 1: so = cz; co = -sz; break;
    case 2: so = -sz; co = -cz; break;
    case 3: so = -cz; co = sz; break;
    default: break;
  }
  std::uint8_t fl = 0;
  s = from_q31<F>(so, fl);
  c = from_q31<F>(co, fl);
}

}  // namespace detail::fixed

/// Correctly rounded sqrt; x < 0 -> 0 (kDomain).
template <int F>
constexpr Fixed<F> sqrt(Fixed<F> x, FixedStatus& st) noexcept {
  if (x.raw() < 0) {
    st.set(FixedStatus::kDomain);
    return Fixed<F>{};
  }
  if constexpr (F % 2 == 0 && F >= 2) {
    if (x.raw() == 0) return x;
    return Fixed<F>::from_raw(static_cast<std::int32_t>(detail::fixed::sqrt_raw_even<F>(static_cast<std::uint32_t>(x.raw()))));
  }
  const std::uint64_t n = static_cast<std::uint64_t>(x.raw()) << F;
  return Fixed<F>::from_raw(static_cast<std::int32_t>(detail::fixed::isqrt64_round(n)));
}
template <int F>
constexpr Fixed<F> sqrt(Fixed<F> x) noexcept {
  FixedStatus st;
  return sqrt(x, st);
}

/// 1/sqrt(x); x <= 0 -> max() (kDomain), results above max() saturate (kOverflow).
template <int F>
constexpr Fixed<F> rsqrt(Fixed<F> x, FixedStatus& st) noexcept {
  if (x.raw() <= 0) {
    st.set(FixedStatus::kDomain);
    return Fixed<F>::max();
  }
  // m = raw * 2^e in [2^61, 2^63) with e = F (mod 2); 1/sqrt(x) * 2^F = 2^((3F+e)/2) / sqrt(m).
  const std::uint64_t raw = static_cast<std::uint64_t>(x.raw());
  // Top bit of m at 62, or at 61 when that is needed for the parity of e.
  int e = 62 - (63 - __builtin_clzll(raw));
  if ((e & 1) != (F & 1)) --e;
  const std::uint64_t m = raw << e;
  const std::uint64_t s = detail::fixed::isqrt64_round(m);  // ~2^31
  const int k = (3 * F + e) / 2;
  std::uint8_t fl = 0;
  std::int64_t q = 0;
  if (k >= 63) {
    fl = FixedStatus::kOverflow;
    q = detail::fixed::kRawMax + 1;
  } else {
    const std::uint64_t num = std::uint64_t{1} << k;
    const std::uint64_t qq = (num + s / 2) / s;
    q = qq > static_cast<std::uint64_t>(detail::fixed::kRawMax) ? detail::fixed::kRawMax + 1
                                                                 : static_cast<std::int64_t>(qq);
  }
  const Fixed<F> r = Fixed<F>::from_raw(detail::fixed::saturate(q, fl));
  st.set(fl);
  return r;
}
template <int F>
constexpr Fixed<F> rsqrt(Fixed<F> x) noexcept {
  FixedStatus st;
  return rsqrt(x, st);
}

template <int F>
constexpr void sincos(Fixed<F> x, Fixed<F>& s, Fixed<F>& c) noexcept {
  detail::fixed::sincos_raw(x, s, c);
}
template <int F>
constexpr Fixed<F> sin(Fixed<F> x) noexcept {
  Fixed<F> s;
  Fixed<F> c;
  detail::fixed::sincos_raw(x, s, c);
  return s;
}
template <int F>
constexpr Fixed<F> cos(Fixed<F> x) noexcept {
  Fixed<F> s;
  Fixed<F> c;
  detail::fixed::sincos_raw(x, s, c);
  return c;
}

/// atan2 in (-pi, pi]; atan2(0, 0) = 0, atan2(0, x < 0) = pi.
template <int F>
constexpr Fixed<F> atan2(Fixed<F> y, Fixed<F> x) noexcept {
  static_assert(F <= 29, "atan2 needs pi in range: F <= 29");
  std::uint8_t fl = 0;
  return detail::fixed::from_q31<F>(detail::fixed::atan2_31(y.raw(), x.raw()), fl);
}

/// asin on [-1, 1]; arguments outside are clamped (kDomain).
template <int F>
constexpr Fixed<F> asin(Fixed<F> x, FixedStatus& st) noexcept {
  static_assert(F <= 29, "asin needs pi in range: F <= 29");
  std::int64_t r = x.raw();
  const std::int64_t one = std::int64_t{1} << F;
  if (r > one || r < -one) {
    st.set(FixedStatus::kDomain);
    r = r > 0 ? one : -one;
  }
  // sqrt((1 - x)(1 + x)) in Q(F): the radicand is exact in Q(2F).
  const std::uint64_t rad = static_cast<std::uint64_t>((one - r) * (one + r));
  const std::int64_t c = static_cast<std::int64_t>(detail::fixed::isqrt64_round(rad));
  std::uint8_t fl = 0;
  return detail::fixed::from_q31<F>(detail::fixed::atan2_31(r, c), fl);
}
template <int F>
constexpr Fixed<F> asin(Fixed<F> x) noexcept {
  FixedStatus st;
  return asin(x, st);
}
/// acos on [-1, 1]; arguments outside are clamped (kDomain).
template <int F>
constexpr Fixed<F> acos(Fixed<F> x, FixedStatus& st) noexcept {
  static_assert(F <= 29, "acos needs pi in range: F <= 29");
  std::int64_t r = x.raw();
  const std::int64_t one = std::int64_t{1} << F;
  if (r > one || r < -one) {
    st.set(FixedStatus::kDomain);
    r = r > 0 ? one : -one;
  }
  const std::uint64_t rad = static_cast<std::uint64_t>((one - r) * (one + r));
  const std::int64_t s = static_cast<std::int64_t>(detail::fixed::isqrt64_round(rad));
  std::uint8_t fl = 0;
  return detail::fixed::from_q31<F>(detail::fixed::atan2_31(s, r), fl);
}
template <int F>
constexpr Fixed<F> acos(Fixed<F> x) noexcept {
  FixedStatus st;
  return acos(x, st);
}

}  // namespace lieact
