#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>
#include <lieact/scalar/traits.hpp>

#include <Eigen/Core>

#include <cstdint>

/// lieact::WideFixed<F>: the planning scalar of the motion module on fixed point (issue 5).
/// value = raw * 2^-F, int64 storage, 128-bit intermediates. The motion module uses
/// WideFixed<40> (`PlanFixed`): range [-2^23, 2^23), 1 LSB = 2^-40 = 9.1e-13 - SI limits
/// (jerks up to 1e4 m/s^3), durations of hours and positions of metres in one format
/// (docs/motion.md, "Fixed point").
///
/// Arithmetic rules, the same as Fixed<F> (fixed.hpp):
///  - * and / round to nearest, ties to even; + and - are exact unless they saturate;
///  - a result outside the range saturates to max() / lowest(); -lowest() = max();
///  - x / 0 is max() for x > 0, lowest() for x < 0, 0 / 0 = 0;
///  - conversion from double rounds to nearest even, NaN -> 0, +-inf saturate (constexpr, so
///    literals fold at compile time: no floating point at run time).
/// The 128-bit products and quotients are formed from 32x32->64 partial products and a
/// schoolbook division with 32-bit digits (two 64/32 digit estimates, at most two corrections
/// each; no __int128 on 32-bit ARM, bounded cost); the host may use __int128 instead (`kUseInt128`), and the
/// tests check both paths against each other. sqrt is a correctly rounded integer square root
/// of a 128-bit radicand, also with a fixed step count.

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

template <int FracBits>
class WideFixed {
  static_assert(FracBits >= 8 && FracBits <= 40, "WideFixed<F>: 8 <= F <= 40");

 public:
  static constexpr int kFracBits = FracBits;
  static constexpr int kIntBits = 63 - FracBits;
  static constexpr std::int64_t kOneRaw = std::int64_t{1} << FracBits;
  /// true: the operators use __int128 where the compiler has it (host); false everywhere
  /// else. Both give identical results (tested: `wide_fixed_portable_matches_int128`).
  static constexpr bool kUseInt128 = detail::wide::kHaveInt128;

  constexpr WideFixed() noexcept = default;
  explicit constexpr WideFixed(double x) noexcept : raw_(raw_from_double(x)) {}
  explicit constexpr WideFixed(float x) noexcept : raw_(raw_from_double(static_cast<double>(x))) {}
  /// Exact when in range, saturating otherwise.
  explicit constexpr WideFixed(int x) noexcept : raw_(raw_from_int(x)) {}
  /// Exact widening of a Fixed<B> with B <= F.
  template <int B>
  explicit constexpr WideFixed(Fixed<B> x) noexcept
      : raw_(static_cast<std::int64_t>(x.raw()) * (std::int64_t{1} << (FracBits - B))) {
    static_assert(B <= FracBits, "WideFixed(Fixed<B>): B <= F");
  }

  static constexpr WideFixed from_raw(std::int64_t r) noexcept {
    WideFixed w;
    w.raw_ = r;
    return w;
  }
  static constexpr WideFixed max() noexcept { return from_raw(INT64_MAX); }
  static constexpr WideFixed lowest() noexcept { return from_raw(INT64_MIN); }
  static constexpr WideFixed lsb() noexcept { return from_raw(1); }
  static constexpr WideFixed one() noexcept { return from_raw(kOneRaw); }
  static constexpr WideFixed from_double(double x, FixedStatus& st) noexcept {
    std::uint8_t fl = 0;
    const WideFixed w = from_raw(raw_from_double(x, fl));
    st.set(fl);
    return w;
  }

  constexpr std::int64_t raw() const noexcept { return raw_; }
  /// Nearest double (tests and host tools; firmware paths never call it).
  constexpr double to_double() const noexcept {
    return static_cast<double>(raw_) / static_cast<double>(std::int64_t{1} << FracBits);
  }
  constexpr float to_float() const noexcept { return static_cast<float>(to_double()); }
  explicit constexpr operator double() const noexcept { return to_double(); }
  explicit constexpr operator float() const noexcept { return to_float(); }

  /// This value as Fixed<B> (B <= F): rounded to nearest even, saturated, reported.
  template <int B>
  constexpr Fixed<B> to_fixed(FixedStatus& st) const noexcept {
    static_assert(B <= FracBits, "to_fixed<B>: B <= F");
    const bool neg = raw_ < 0;
    const detail::wide::U128 m{0, detail::wide::mag(raw_)};
    std::uint8_t fl = 0;
    std::int64_t r = raw_;
    if constexpr (B < FracBits) r = detail::wide::round_shift_sat<FracBits - B>(neg, m, fl);
    if (r > detail::fixed::kRawMax || r < detail::fixed::kRawMin) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      r = r > 0 ? detail::fixed::kRawMax : detail::fixed::kRawMin;
    }
    st.set(fl);
    return Fixed<B>::from_raw(static_cast<std::int32_t>(r));
  }
  template <int B>
  constexpr Fixed<B> to_fixed() const noexcept {
    FixedStatus st;
    return to_fixed<B>(st);
  }
  /// static_cast / Eigen cast<Fixed<B>>(): to_fixed<B>() (rounded, saturated).
  template <int B>
  explicit constexpr operator Fixed<B>() const noexcept {
    return to_fixed<B>();
  }

  static constexpr WideFixed add_raw(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
    std::int64_t r = 0;
    if (__builtin_add_overflow(a.raw_, b.raw_, &r)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return a.raw_ < 0 ? lowest() : max();
    }
    return from_raw(r);
  }
  static constexpr WideFixed sub_raw(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
    std::int64_t r = 0;
    if (__builtin_sub_overflow(a.raw_, b.raw_, &r)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return a.raw_ < 0 ? lowest() : max();
    }
    return from_raw(r);
  }
  /// Portable product: 64x64 -> 128 magnitudes from 32x32 partial products.
  static constexpr WideFixed mul_portable(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
    using namespace detail::wide;
    const bool neg = (a.raw_ < 0) != (b.raw_ < 0);
    return from_raw(round_shift_sat<FracBits>(neg, mul_u64(mag(a.raw_), mag(b.raw_)), fl));
  }
  /// Portable quotient: round((|a| 2^F) / |b|) by a 128/64 schoolbook division.
  static constexpr WideFixed div_portable(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
    using namespace detail::wide;
    if (b.raw_ == 0) return div_by_zero(a, fl);
    const bool neg = (a.raw_ < 0) != (b.raw_ < 0);
    const U128 n = shl(U128{0, mag(a.raw_)}, FracBits);
    const std::uint64_t d = mag(b.raw_);
    if (n.hi >= d) return from_raw(saturate(neg, U128{1, 0}, fl));  // quotient >= 2^64
    std::uint64_t rem = 0;
    std::uint64_t q = div_128_64(n, d, rem);
    // round: 2 rem > d, or = d with q odd (2 rem may need 65 bits: compare rem > d - rem).
    const std::uint64_t other = d - rem;
    U128 qq{0, q};
    if (rem > other || (rem == other && (q & 1u) != 0)) qq = add(qq, U128{0, 1});
    return from_raw(saturate(neg, qq, fl));
  }
  static constexpr WideFixed mul_raw(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
#if defined(__SIZEOF_INT128__)
    if (!__builtin_is_constant_evaluated()) {
      const detail::wide::int128 p = static_cast<detail::wide::int128>(a.raw_) * b.raw_;
      const detail::wide::int128 half = static_cast<detail::wide::int128>(1) << (FracBits - 1);
      const detail::wide::int128 q = (p + (half - 1) + ((p >> FracBits) & 1)) >> FracBits;
      return from_raw(sat128(q, fl));
    }
#endif
    return mul_portable(a, b, fl);
  }
  static constexpr WideFixed div_raw(WideFixed a, WideFixed b, std::uint8_t& fl) noexcept {
#if defined(__SIZEOF_INT128__)
    if (!__builtin_is_constant_evaluated()) {
      if (b.raw_ == 0) return div_by_zero(a, fl);
      const detail::wide::int128 n = static_cast<detail::wide::int128>(a.raw_) * kOneRaw;
      const detail::wide::int128 d = b.raw_;
      detail::wide::int128 q = n / d;
      const detail::wide::int128 r = n % d;
      const detail::wide::int128 ar = r < 0 ? -r : r;
      const detail::wide::int128 ad = d < 0 ? -d : d;
      if (2 * ar > ad || (2 * ar == ad && (q & 1) != 0)) q += ((n < 0) != (d < 0)) ? -1 : 1;
      return from_raw(sat128(q, fl));
    }
#endif
    return div_portable(a, b, fl);
  }
  /// Correctly rounded square root; x < 0 gives 0 and records kDomain.
  static constexpr WideFixed sqrt_raw(WideFixed x, std::uint8_t& fl) noexcept {
    using namespace detail::wide;
    if (x.raw_ <= 0) {
      if (x.raw_ < 0) fl = static_cast<std::uint8_t>(fl | FixedStatus::kDomain);
      return WideFixed{};
    }
    // sqrt(raw 2^-F) 2^F = sqrt(raw 2^F): radicand < 2^(63+F) <= 2^103.
    const U128 n = shl(U128{0, static_cast<std::uint64_t>(x.raw_)}, FracBits);
    return from_raw(static_cast<std::int64_t>(isqrt_128_round(n)));
  }

  friend constexpr WideFixed operator+(WideFixed a, WideFixed b) noexcept {
    std::uint8_t fl = 0;
    return add_raw(a, b, fl);
  }
  friend constexpr WideFixed operator-(WideFixed a, WideFixed b) noexcept {
    std::uint8_t fl = 0;
    return sub_raw(a, b, fl);
  }
  friend constexpr WideFixed operator*(WideFixed a, WideFixed b) noexcept {
    std::uint8_t fl = 0;
    return mul_raw(a, b, fl);
  }
  friend constexpr WideFixed operator/(WideFixed a, WideFixed b) noexcept {
    std::uint8_t fl = 0;
    return div_raw(a, b, fl);
  }
  friend constexpr WideFixed operator-(WideFixed a) noexcept {
    return a.raw_ == INT64_MIN ? max() : from_raw(-a.raw_);
  }
  friend constexpr WideFixed operator+(WideFixed a) noexcept { return a; }
  constexpr WideFixed& operator+=(WideFixed b) noexcept { return *this = *this + b; }
  constexpr WideFixed& operator-=(WideFixed b) noexcept { return *this = *this - b; }
  constexpr WideFixed& operator*=(WideFixed b) noexcept { return *this = *this * b; }
  constexpr WideFixed& operator/=(WideFixed b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(WideFixed a, WideFixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr auto operator<=>(WideFixed a, WideFixed b) noexcept { return a.raw_ <=> b.raw_; }

 private:
  static constexpr WideFixed div_by_zero(WideFixed a, std::uint8_t& fl) noexcept {
    fl = static_cast<std::uint8_t>(fl | FixedStatus::kDivByZero);
    if (a.raw_ == 0) return WideFixed{};
    fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
    return a.raw_ > 0 ? max() : lowest();
  }
#if defined(__SIZEOF_INT128__)
  static constexpr std::int64_t sat128(detail::wide::int128 q, std::uint8_t& fl) noexcept {
    if (q > static_cast<detail::wide::int128>(INT64_MAX)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MAX;
    }
    if (q < static_cast<detail::wide::int128>(INT64_MIN)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MIN;
    }
    return static_cast<std::int64_t>(q);
  }
#endif
  /// round(x 2^F), ties to even, saturated; NaN -> 0 (kDomain). Constant-evaluable.
  static constexpr std::int64_t raw_from_double(double x, std::uint8_t& fl) noexcept {
    if (!(x == x)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kDomain);
      return 0;
    }
    const double s = x * static_cast<double>(std::int64_t{1} << FracBits);  // exact scaling
    if (s >= 9223372036854775808.0) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MAX;
    }
    if (s < -9223372036854775808.0) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MIN;
    }
    std::int64_t t = static_cast<std::int64_t>(s);  // truncates; exact above 2^52 (integers)
    const double f = s - static_cast<double>(t);     // exact
    if (f > 0.5 || (f == 0.5 && (t & 1) != 0)) ++t;
    if (f < -0.5 || (f == -0.5 && (t & 1) != 0)) --t;
    return t;
  }
  static constexpr std::int64_t raw_from_double(double x) noexcept {
    std::uint8_t fl = 0;
    return raw_from_double(x, fl);
  }
  static constexpr std::int64_t raw_from_int(int x) noexcept {
    std::int64_t r = 0;
    if (__builtin_mul_overflow(static_cast<std::int64_t>(x), kOneRaw, &r)) return x < 0 ? INT64_MIN : INT64_MAX;
    return r;
  }

  std::int64_t raw_ = 0;
};

/// The planning scalar of the fixed-point motion generator: Q40 in int64, range +-2^23
/// (8.4e6), 1 LSB = 2^-40 = 9.1e-13 (docs/motion.md, "Fixed point": J T^3 of a 1 m/s^3 jerk
/// at T = 1 ms is 1100 LSB; Q32 left it 4 LSB and small-jerk axes did not settle).
using PlanFixed = WideFixed<40>;

template <int F>
constexpr WideFixed<F> abs(WideFixed<F> a) noexcept {
  return a.raw() < 0 ? -a : a;
}
template <int F>
constexpr WideFixed<F> sqrt(WideFixed<F> x) noexcept {
  std::uint8_t fl = 0;
  return WideFixed<F>::sqrt_raw(x, fl);
}
/// Status forms: the same value, what happened ORed into st.
template <int F>
constexpr WideFixed<F> mul(WideFixed<F> a, WideFixed<F> b, FixedStatus& st) noexcept {
  return WideFixed<F>::mul_raw(a, b, st.flags);
}
template <int F>
constexpr WideFixed<F> div(WideFixed<F> a, WideFixed<F> b, FixedStatus& st) noexcept {
  return WideFixed<F>::div_raw(a, b, st.flags);
}
template <int F>
constexpr WideFixed<F> add(WideFixed<F> a, WideFixed<F> b, FixedStatus& st) noexcept {
  return WideFixed<F>::add_raw(a, b, st.flags);
}
template <int F>
constexpr WideFixed<F> sub(WideFixed<F> a, WideFixed<F> b, FixedStatus& st) noexcept {
  return WideFixed<F>::sub_raw(a, b, st.flags);
}

/// ScalarTraits for the planning scalar: what the motion module needs (sqrt, abs, epsilon,
/// isfinite, from/to_double, hypot3). No trigonometry: the Lie core does not run on it (poses
/// stay SE3q, Q28).
template <int F>
struct ScalarTraits<WideFixed<F>> {
  using Scalar = WideFixed<F>;
  static constexpr bool bounded = true;
  static constexpr Scalar epsilon() noexcept { return Scalar::lsb(); }
  static constexpr Scalar sqrt_epsilon() noexcept { return Scalar::from_raw(std::int64_t{1} << (F - F / 2)); }
  static constexpr Scalar sqrt(Scalar x) noexcept { return lieact::sqrt(x); }
  static constexpr Scalar abs(Scalar x) noexcept { return lieact::abs(x); }
  /// sqrt(x^2 + y^2 + z^2), correctly rounded: exact 128-bit sum of the squared raw values
  /// (pre-shifted by 2 bits when an entry is >= 2^62 raw), one integer square root. Small
  /// vectors keep full precision (their squares would vanish in Q(F)).
  static constexpr Scalar hypot3(Scalar x, Scalar y, Scalar z) noexcept {
    using namespace detail::wide;
    std::uint64_t m[3] = {mag(x.raw()), mag(y.raw()), mag(z.raw())};
    int sh = 0;
    if (((m[0] | m[1] | m[2]) >> 62) != 0) {
      sh = 2;
      for (std::uint64_t& v : m) v >>= 2;
    }
    const U128 s = add(add(mul_u64(m[0], m[0]), mul_u64(m[1], m[1])), mul_u64(m[2], m[2]));
    const std::uint64_t r = isqrt_128_round(s);  // < 2^62 * sqrt(3) < 2^63
    if (sh != 0 && (r >> 61) != 0) return Scalar::max();
    return Scalar::from_raw(static_cast<std::int64_t>(r << sh));
  }
  /// sqrt(x^2 + y^2 + z^2) <= r decided exactly on the 128-bit sum of squares (no square
  /// root: the motion envelope tests compare norms with limits several times per cycle).
  static constexpr bool hypot3_le(Scalar x, Scalar y, Scalar z, Scalar r) noexcept {
    using namespace detail::wide;
    if (r.raw() < 0) return false;
    const std::uint64_t m[3] = {mag(x.raw()), mag(y.raw()), mag(z.raw())};
    if (((m[0] | m[1] | m[2]) >> 62) != 0) return hypot3(x, y, z) <= r;
    const U128 s = add(add(mul_u64(m[0], m[0]), mul_u64(m[1], m[1])), mul_u64(m[2], m[2]));
    const std::uint64_t rr = static_cast<std::uint64_t>(r.raw());
    return !less(mul_u64(rr, rr), s);
  }
  static constexpr bool isfinite(Scalar) noexcept { return true; }
  static constexpr double to_double(Scalar x) noexcept { return x.to_double(); }
  static constexpr Scalar from_double(double x) noexcept { return Scalar(x); }
};

}  // namespace lieact

namespace Eigen {

template <int F>
struct NumTraits<lieact::WideFixed<F>> : GenericNumTraits<lieact::WideFixed<F>> {
  using Real = lieact::WideFixed<F>;
  using NonInteger = Real;
  using Literal = Real;
  using Nested = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 2,
    MulCost = 16,  // 128-bit product (four partial products on 32-bit cores)
  };
  static constexpr Real epsilon() noexcept { return Real::lsb(); }
  static constexpr Real dummy_precision() noexcept { return Real::from_raw(std::int64_t{1} << (F - F / 2)); }
  static constexpr Real highest() noexcept { return Real::max(); }
  static constexpr Real lowest() noexcept { return Real::lowest(); }
  static constexpr int digits() noexcept { return F; }
  static constexpr int digits10() noexcept { return (F * 30103) / 100000; }
};

}  // namespace Eigen
