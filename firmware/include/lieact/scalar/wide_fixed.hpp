#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/detail/int128.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/traits.hpp>

#include <Eigen/Core>

#include <cstdint>

/// lieact::WideFixed<F> = BasicFixed<int64_t, F>: the planning scalar of the motion module on
/// fixed point (issue 5). value = raw * 2^-F, int64 storage, 128-bit intermediates. The motion
/// module uses WideFixed<40> (`PlanFixed`): range [-2^23, 2^23), 1 LSB = 2^-40 = 9.1e-13 - SI
/// limits (jerks up to 1e4 m/s^3), durations of hours and positions of metres in one format
/// (docs/motion.md, "Fixed point").
///
/// Arithmetic rules, the same as Fixed<F> (one template, fixed.hpp):
///  - * and / round to nearest, ties to even; + and - are exact unless they saturate;
///  - a result outside the range saturates to max() / lowest(); -lowest() = max();
///  - x / 0 is max() for x > 0, lowest() for x < 0, 0 / 0 = 0;
///  - conversion from double rounds to nearest even, NaN -> 0, +-inf saturate (constexpr, so
///    literals fold at compile time: no floating point at run time).
/// The 128-bit products and quotients are formed from 32x32->64 partial products and a
/// schoolbook division with 32-bit digits (two 64/32 digit estimates, at most two corrections
/// each; no __int128 on 32-bit ARM, bounded cost: scalar/detail/int128.hpp); the host may use
/// __int128 instead (`kUseInt128`), and the tests check both paths against each other. sqrt is
/// a correctly rounded integer square root of a 128-bit radicand, also with a fixed step count.

namespace lieact {

namespace detail::wide {

/// round(sqrt(n)) for n < 2^126: the value of isqrt_128_round (int128.hpp) from one step of
/// Zimmermann's divide-and-conquer square root in base 2^32 on the root of the top word, so
/// one 64/32 division instead of two and no 128-bit squares (issue 16: the motion law's stop
/// takes one per evaluation). n is shifted by an even 2k to m with m.hi >= 2^62; s1 =
/// floor(sqrt(m.hi)) in [2^31, 2^32) with r1 = m.hi - s1^2 <= 2 s1; (q, u) = divmod(r1 2^32 +
/// a1, 2 s1) as floor((r1 2^32 + a1) / 2) / s1 (a1, a0 the words of m.lo); s = s1 2^32 + q is
/// floor(sqrt(m)) or one more, one more exactly when u 2^32 + a0 < q^2 (Zimmermann 1999,
/// "Karatsuba square root": the top word >= 2^62 is the normalisation that bounds the error
/// by one). q = 2^32 only for r1 = 2 s1 (then it is always one more). floor(sqrt(n)) =
/// floor(s / 2^k), rounded up when n - f^2 > f. Tested against isqrt_128_round_bitwise
/// (wide_fixed_isqrt_128_one_division_matches_bitwise).
constexpr std::uint64_t isqrt_128_round_one_division(U128 n) noexcept {
  if (n.hi == 0) return fixed::isqrt64_round(n.lo);
  const int k = __builtin_clzll(n.hi) >> 1;  // n.hi < 2^62: k >= 1
  const U128 m = shl(n, 2 * k);              // m.hi >= 2^62
  const std::uint64_t s1 = fixed::isqrt64(m.hi);
  const std::uint64_t r1 = m.hi - s1 * s1;  // <= 2 s1 < 2^33
  const auto a1 = static_cast<std::uint32_t>(m.lo >> 32);
  const auto a0 = static_cast<std::uint32_t>(m.lo);
  const std::uint64_t half = (r1 << 31) | (a1 >> 1);  // floor((r1 2^32 + a1) / 2) < 2^64
  const auto y = static_cast<std::uint32_t>(s1);
  std::uint64_t s = 0;
  if (static_cast<std::uint32_t>(half >> 32) >= y) {  // r1 = 2 s1: q = 2^32, u = a1, r < 0
    s = (s1 << 32) | 0xFFFFFFFFu;
  } else {
    std::uint32_t rem = 0;
    const std::uint32_t q = fixed::udivrem64_32(half, y, rem);
    const std::uint64_t u = (std::uint64_t{rem} << 1) | (a1 & 1u);  // < 2 s1
    s = (s1 << 32) + q;
    if ((u >> 32) == 0 && ((u << 32) | a0) < std::uint64_t{q} * q) --s;  // u 2^32 + a0 - q^2 < 0
  }
  const std::uint64_t f = s >> k;
  const std::uint64_t rem = n.lo - f * f;  // n - f^2 in [0, 2 f], exact modulo 2^64
  return f + (rem > f ? 1u : 0u);
}

}  // namespace detail::wide

namespace detail {

/// The int64 raw type of BasicFixed: products and quotients widened to 128 bits.
template <>
struct FixedRawOps<std::int64_t> {
  using Raw = std::int64_t;
  static constexpr int kMinFrac = 8;
  static constexpr int kMaxFrac = 40;
  static constexpr bool kUseInt128 = wide::kHaveInt128;

  /// round(x 2^F), ties to even, saturated; NaN -> 0 (kDomain). Constant-evaluable.
  template <int F>
  [[gnu::always_inline]] static constexpr Raw from_double(double x, std::uint8_t& fl) noexcept {
    if (!(x == x)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kDomain);
      return 0;
    }
    const double s = x * static_cast<double>(std::int64_t{1} << F);  // exact scaling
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
  /// Exact when in range, saturating otherwise.
  template <int F>
  static constexpr Raw from_int(int x) noexcept {
    std::int64_t r = 0;
    if (__builtin_mul_overflow(static_cast<std::int64_t>(x), std::int64_t{1} << F, &r)) {
      return x < 0 ? INT64_MIN : INT64_MAX;
    }
    return r;
  }
  [[gnu::always_inline]] static constexpr Raw neg(Raw a, std::uint8_t& fl) noexcept {
    if (a == INT64_MIN) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MAX;
    }
    return -a;
  }
  /// round(raw 2^-Shift) as an int32 raw (Fixed<F - Shift>), saturated, reported.
  template <int Shift>
  [[gnu::always_inline]] static constexpr std::int32_t to_fixed_raw(Raw raw, FixedStatus& st) noexcept {
    const bool neg = raw < 0;
    const wide::U128 m{0, wide::mag(raw)};
    std::uint8_t fl = 0;
    std::int64_t r = raw;
    if constexpr (Shift > 0) r = wide::round_shift_sat<Shift>(neg, m, fl);
    if (r > fixed::kRawMax || r < fixed::kRawMin) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      r = r > 0 ? fixed::kRawMax : fixed::kRawMin;
    }
    st.set(fl);
    return static_cast<std::int32_t>(r);
  }
  /// Portable product: 64x64 -> 128 magnitudes from 32x32 partial products, rounded to
  /// nearest (ties to even), signed and saturated: the value and the flag of
  /// round_shift_sat<F>(neg, mul_u64(|a|, |b|), fl), with the quotient >= 2^63 case decided
  /// here on the two words (round_shift_sat hands it to round_shift, whose 128-bit argument
  /// in memory made every product store its four words; issue 16).
  template <int F>
  static constexpr Raw mul_portable(Raw a, Raw b, std::uint8_t& fl) noexcept {
    return mul_rounded<F>(a, b, fl);
  }
  /// mul_portable's body (always inlined: also mul_checked's general case).
  template <int F>
  [[gnu::always_inline]] static constexpr Raw mul_rounded(Raw a, Raw b, std::uint8_t& fl) noexcept {
    using namespace wide;
    static_assert(F > 0 && F < 64);
    const bool neg = (a < 0) != (b < 0);
    const U128 m = mul_u64(mag(a), mag(b));
    constexpr std::uint64_t kHalf = std::uint64_t{1} << (F - 1);
    if ((m.hi >> (F - 1)) != 0) [[unlikely]] {  // floor(m 2^-F) >= 2^63: only -2^63 is in range
      if (neg && (m.hi >> F) == 0) {
        const std::uint64_t q = (m.hi << (64 - F)) | (m.lo >> F);
        const bool up = (m.lo & kHalf) != 0 && ((m.lo & (kHalf - 1)) != 0 || (q & 1u) != 0);
        if (q == kMagMin && !up) return INT64_MIN;
      }
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return neg ? INT64_MIN : INT64_MAX;
    }
    const std::uint64_t q = (m.hi << (64 - F)) | (m.lo >> F);  // < 2^63
    const bool up = (m.lo & kHalf) != 0 && ((m.lo & (kHalf - 1)) != 0 || (q & 1u) != 0);
    const std::uint64_t r = q + (up ? 1u : 0u);  // <= 2^63
    if (!neg && r > kMagMax) [[unlikely]] {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MAX;
    }
    return neg ? static_cast<std::int64_t>(0u - r) : static_cast<std::int64_t>(r);
  }
  /// mul_portable<F> as the operators run it off the host (mul; issue 16): the same value and
  /// flag, out of line, with a product of an operand below 2^32 (|x| < 2^(32-F): the period,
  /// T j, small errors and velocities) formed from two 32x32 partial products instead of
  /// four. For F > 32 that product is below 2^63 2^32, so its quotient is below 2^(95-F) <=
  /// 2^62 and cannot saturate; the rounding reads the same half and sticky bits. M3 control
  /// cycle 47 080 -> 46 080 instructions (with the joint filter 100 040 -> 95 920); checked
  /// against mul_portable by wide_fixed_mul_checked_matches_portable.
  template <int F>
  [[gnu::noinline]] static constexpr Raw mul_checked(Raw a, Raw b, std::uint8_t& fl) noexcept {
    return mul_small_first<F>(a, b, fl);
  }
  /// mul_checked's value without its flag (the operators off the host: no flag byte in memory
  /// and no pointer to it per product; mul recovers the flag from mul_flag where it can be set).
  template <int F>
  [[gnu::noinline]] static constexpr Raw mul_value(Raw a, Raw b) noexcept {
    std::uint8_t fl = 0;
    return mul_small_first<F>(a, b, fl);
  }
  /// The body of mul_checked and mul_value.
  template <int F>
  [[gnu::always_inline]] static constexpr Raw mul_small_first(Raw a, Raw b, std::uint8_t& fl) noexcept {
    using namespace wide;
    static_assert(F > 0 && F < 64);
    const bool neg = (a < 0) != (b < 0);
    const std::uint64_t ua = mag(a);
    const std::uint64_t ub = mag(b);
    if constexpr (F > 32) {
      const auto a1 = static_cast<std::uint32_t>(ua >> 32);
      const auto b1 = static_cast<std::uint32_t>(ub >> 32);
      if (a1 == 0 || b1 == 0) {  // m = big small = x 2^32 + w0 < 2^63 2^32
        const std::uint64_t big = b1 == 0 ? ua : ub;
        const std::uint32_t small = b1 == 0 ? static_cast<std::uint32_t>(ub) : static_cast<std::uint32_t>(ua);
        const std::uint64_t p0 = std::uint64_t{static_cast<std::uint32_t>(big)} * small;
        const std::uint64_t x = (p0 >> 32) + (big >> 32) * small;  // < 2^64
        const auto w0 = static_cast<std::uint32_t>(p0);
        const std::uint64_t q = x >> (F - 32);  // < 2^(95-F) <= 2^62
        constexpr std::uint64_t kHalf = std::uint64_t{1} << (F - 33);
        const bool up = (x & kHalf) != 0 && ((x & (kHalf - 1)) != 0 || w0 != 0 || (q & 1u) != 0);
        const std::uint64_t r = q + (up ? 1u : 0u);  // <= 2^62
        return neg ? static_cast<std::int64_t>(0u - r) : static_cast<std::int64_t>(r);
      }
    }
    return mul_rounded<F>(a, b, fl);
  }
  /// The flag mul_portable<F> records for a * b. The product records kOverflow only when it
  /// saturates, i.e. returns INT64_MAX or INT64_MIN, so mul asks for it only for those two
  /// results (and a product that is exactly one of them gets its true flag, 0).
  template <int F>
  [[gnu::noinline, gnu::const, gnu::cold]] static constexpr std::uint8_t mul_flag(Raw a, Raw b) noexcept {
    std::uint8_t fl = 0;
    (void)mul_portable<F>(a, b, fl);
    return fl;
  }
  /// Portable quotient: round((|a| 2^F) / |b|) by a 128/64 schoolbook division.
  template <int F>
  static constexpr Raw div_portable(Raw a, Raw b, std::uint8_t& fl) noexcept {
    using namespace wide;
    if (b == 0) return fixed::div_by_zero(a, fl);
    const bool neg = (a < 0) != (b < 0);
    const U128 n = shl(U128{0, mag(a)}, F);
    const std::uint64_t d = mag(b);
    if (n.hi >= d) return saturate(neg, U128{1, 0}, fl);  // quotient >= 2^64
    std::uint64_t rem = 0;
    std::uint64_t q = div_128_64(n, d, rem);
    // round: 2 rem > d, or = d with q odd (2 rem may need 65 bits: compare rem > d - rem).
    const std::uint64_t other = d - rem;
    U128 qq{0, q};
    if (rem > other || (rem == other && (q & 1u) != 0)) qq = add(qq, U128{0, 1});
    return saturate(neg, qq, fl);
  }
  /// The product and quotient the operators use: on __int128 where the compiler has it
  /// (kUseInt128) outside constant evaluation, otherwise the portable forms (the same value;
  /// the product at run time through mul_checked).
  template <int F>
  [[gnu::always_inline]] static constexpr Raw mul(Raw a, Raw b, std::uint8_t& fl) noexcept {
#if defined(__SIZEOF_INT128__)
    if (!__builtin_is_constant_evaluated()) {
      const wide::int128 p = static_cast<wide::int128>(a) * b;
      const wide::int128 half = static_cast<wide::int128>(1) << (F - 1);
      const wide::int128 q = (p + (half - 1) + ((p >> F) & 1)) >> F;
      return sat128(q, fl);
    }
#elif !defined(LIEACT_SIZE_OVER_SPEED)  // (an image built for size: mul_portable, 500 B less)
    if (!__builtin_is_constant_evaluated()) {
      const Raw r = mul_value<F>(a, b);
      if (r == INT64_MAX || r == INT64_MIN) [[unlikely]] fl = static_cast<std::uint8_t>(fl | mul_flag<F>(a, b));
      return r;
    }
#endif
    return mul_portable<F>(a, b, fl);
  }
  template <int F>
  static constexpr Raw div(Raw a, Raw b, std::uint8_t& fl) noexcept {
    if (b == 0) return fixed::div_by_zero(a, fl);
#if defined(__SIZEOF_INT128__)
    if (!__builtin_is_constant_evaluated()) {
      const wide::int128 n = static_cast<wide::int128>(a) * (std::int64_t{1} << F);
      const wide::int128 d = b;
      wide::int128 q = n / d;
      const wide::int128 r = n % d;
      const wide::int128 ar = r < 0 ? -r : r;
      const wide::int128 ad = d < 0 ? -d : d;
      if (2 * ar > ad || (2 * ar == ad && (q & 1) != 0)) q += ((n < 0) != (d < 0)) ? -1 : 1;
      return sat128(q, fl);
    }
#endif
    return div_portable<F>(a, b, fl);
  }
  /// round(sqrt(x 2^-F)) 2^F = round(sqrt(x 2^F)) for x > 0: radicand < 2^(63+F) <= 2^103.
  template <int F>
  [[gnu::always_inline]] static constexpr Raw sqrt(Raw x) noexcept {
    const wide::U128 n = wide::shl(wide::U128{0, static_cast<std::uint64_t>(x)}, F);
    return static_cast<std::int64_t>(wide::isqrt_128_round_one_division(n));
  }

 private:
#if defined(__SIZEOF_INT128__)
  static constexpr std::int64_t sat128(wide::int128 q, std::uint8_t& fl) noexcept {
    if (q > static_cast<wide::int128>(INT64_MAX)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MAX;
    }
    if (q < static_cast<wide::int128>(INT64_MIN)) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return INT64_MIN;
    }
    return static_cast<std::int64_t>(q);
  }
#endif
};

}  // namespace detail

/// int64 storage, 128-bit intermediates: range [-2^(63-F), 2^(63-F)), 1 LSB = 2^-F.
template <int F>
using WideFixed = BasicFixed<std::int64_t, F>;

/// The planning scalar of the fixed-point motion generator: Q40 in int64, range +-2^23
/// (8.4e6), 1 LSB = 2^-40 = 9.1e-13 (docs/motion.md, "Fixed point": J T^3 of a 1 m/s^3 jerk
/// at T = 1 ms is 1100 LSB; Q32 left it 4 LSB and small-jerk axes did not settle).
using PlanFixed = WideFixed<40>;

template <int F>
constexpr WideFixed<F> sqrt(WideFixed<F> x) noexcept {
  std::uint8_t fl = 0;
  return WideFixed<F>::sqrt_raw(x, fl);
}

/// ScalarTraits for the planning scalar: what the motion module needs (sqrt, abs, epsilon,
/// isfinite, from/to_double, hypot3); the common part is written once for both raw types
/// (detail::FixedScalarTraits, fixed_traits.hpp). No trigonometry: the Lie core does not run
/// on it (poses stay SE3fx, Q28).
template <int F>
struct ScalarTraits<WideFixed<F>> : detail::FixedScalarTraits<WideFixed<F>> {
  using Scalar = WideFixed<F>;
  static constexpr Scalar sqrt_epsilon() noexcept { return Scalar::from_raw(std::int64_t{1} << (F - F / 2)); }
  static constexpr Scalar sqrt(Scalar x) noexcept { return lieact::sqrt(x); }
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
    const std::uint64_t r = isqrt_128_round_one_division(s);  // < 2^62 * sqrt(3) < 2^63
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
    // The same decision from bounds of the norm where they settle it (max |x_i| <= |x| <=
    // sum |x_i|): no squares for a vector far outside or inside the ball.
    const std::uint64_t rr = static_cast<std::uint64_t>(r.raw());
    if (m[0] > rr || m[1] > rr || m[2] > rr) return false;
    const std::uint64_t m01 = m[0] + m[1];  // <= 2 r < 2^64
    if (m01 <= rr && m[2] <= rr - m01) return true;
    const U128 s = add(add(mul_u64(m[0], m[0]), mul_u64(m[1], m[1])), mul_u64(m[2], m[2]));
    return !less(mul_u64(rr, rr), s);
  }
};

}  // namespace lieact
