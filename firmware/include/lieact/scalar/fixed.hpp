#pragma once
#include <lieact/config.hpp>

#include <cstdint>
#include <limits>
#include <type_traits>

/// lieact::BasicFixed<Raw, F>: signed fixed point, value = raw * 2^-F, one template for both
/// raw types. Fixed<F> = BasicFixed<int32_t, F>: int32 storage, int64 intermediates, range
/// [-2^(31-F), 2^(31-F) - 2^-F], resolution 1 LSB = 2^-F (Q28: +-8, 3.7e-9). WideFixed<F> =
/// BasicFixed<int64_t, F> (wide_fixed.hpp): int64 storage, 128-bit intermediates.
///
/// Arithmetic rules (every operation, operators and status functions alike, both raw types):
///  - results are rounded to nearest, ties to even (unbiased) in *, /, conversions from
///    double/float and between formats; + and - are exact unless they saturate;
///  - a result outside the range saturates to max() or lowest();
///  - x / 0 saturates with the sign of x (max() for x > 0, lowest() for x < 0); 0 / 0 = 0;
///  - NaN converts to 0, +-inf and out-of-range doubles saturate.
///
/// Overflow reporting (ISR-safe, no global state): the operators saturate silently; the
/// free functions add/sub/mul/div/neg/convert taking a `FixedStatus&` compute the identical
/// value and additionally OR what happened into that status. FixedStatus is a plain value
/// the caller owns (typically on its own stack frame), so an ISR and the control loop never
/// share one unless the caller makes them; it is sticky: check it once after a sequence.

namespace lieact {

/// Sticky record of what a sequence of fixed-point operations did. Caller-owned.
struct FixedStatus {
  static constexpr std::uint8_t kOverflow = 1u;   ///< a result saturated to max()/lowest()
  static constexpr std::uint8_t kDivByZero = 2u;  ///< a division by zero (saturated or 0/0)
  static constexpr std::uint8_t kDomain = 4u;     ///< a math argument outside its domain
  std::uint8_t flags = 0;

  constexpr bool ok() const noexcept { return flags == 0; }
  constexpr bool overflow() const noexcept { return (flags & kOverflow) != 0; }
  constexpr bool div_by_zero() const noexcept { return (flags & kDivByZero) != 0; }
  constexpr bool domain() const noexcept { return (flags & kDomain) != 0; }
  constexpr void set(std::uint8_t f) noexcept { flags = static_cast<std::uint8_t>(flags | f); }
  constexpr void merge(FixedStatus other) noexcept { set(other.flags); }
  constexpr void clear() noexcept { flags = 0; }
};

namespace detail::fixed {

inline constexpr std::int64_t kRawMax = 2147483647;
inline constexpr std::int64_t kRawMin = -2147483647 - 1;

/// Saturates v to int32, recording kOverflow. v fits exactly when its high word is the sign
/// extension of its low word (one compare on a 32-bit machine instead of two 64-bit ones).
constexpr std::int32_t saturate(std::int64_t v, std::uint8_t& flags) noexcept {
  const auto lo = static_cast<std::int32_t>(v);  // modular (C++20)
  if (static_cast<std::int32_t>(v >> 32) != (lo >> 31)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(v < 0 ? kRawMin : kRawMax);
  }
  return lo;
}

/// a + b and a - b saturated, recording kOverflow (the raw type's overflow flag, no
/// widening): int32 for Fixed, int64 for WideFixed.
template <typename Raw>
constexpr Raw add_sat(Raw a, Raw b, std::uint8_t& flags) noexcept {
  constexpr std::int64_t kMin = std::numeric_limits<Raw>::min();
  constexpr std::int64_t kMax = std::numeric_limits<Raw>::max();
  Raw r = 0;
  if (__builtin_add_overflow(a, b, &r)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<Raw>(a < 0 ? kMin : kMax);
  }
  return r;
}
template <typename Raw>
constexpr Raw sub_sat(Raw a, Raw b, std::uint8_t& flags) noexcept {
  constexpr std::int64_t kMin = std::numeric_limits<Raw>::min();
  constexpr std::int64_t kMax = std::numeric_limits<Raw>::max();
  Raw r = 0;
  if (__builtin_sub_overflow(a, b, &r)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<Raw>(a < 0 ? kMin : kMax);
  }
  return r;
}

/// x / 0 for both raw types: records kDivByZero; 0 / 0 = 0, otherwise saturates with the sign
/// of x and records kOverflow.
template <typename Raw>
constexpr Raw div_by_zero(Raw a, std::uint8_t& flags) noexcept {
  flags = static_cast<std::uint8_t>(flags | FixedStatus::kDivByZero);
  constexpr Raw kMin = std::numeric_limits<Raw>::min();
  constexpr Raw kMax = std::numeric_limits<Raw>::max();
  if (a == 0) return 0;
  flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
  return a > 0 ? kMax : kMin;
}

/// round(v / 2^sh), ties to even, 0 < sh < 63. Arithmetic >> (C++20) is floor division.
/// Branch-free: adding half - 1 plus the parity of floor(v / 2^sh) rounds up exactly when
/// the remainder exceeds half, or equals it with an odd quotient. |v| < 2^62.
/// For sh < 32 the bias is formed in 32 bits (one 64-bit addition instead of two).
constexpr std::int64_t round_shift(std::int64_t v, int sh) noexcept {
  if (sh < 32) {
    const auto bias = static_cast<std::int32_t>(((std::int32_t{1} << (sh - 1)) - 1) +
                                                static_cast<std::int32_t>((static_cast<std::uint32_t>(v) >> sh) & 1u));
    return (v + bias) >> sh;
  }
  const std::int64_t half = std::int64_t{1} << (sh - 1);
  return (v + (half - 1) + ((v >> sh) & 1)) >> sh;
}

/// saturate(round_shift(v, F), flags) for a constant 0 < F < 32, fused (the same value and
/// flag; issue 16: two instructions fewer a Q28 product on the Cortex-M3): with
/// s = v + bias (round_shift's), round(v / 2^F) = s >> F fits int32 exactly when the high
/// word h of s is in [-2^(F-1), 2^(F-1)), one unsigned compare of h + 2^(F-1) with 2^F; the
/// result is then (low word >> F) | (h << (32 - F)), and out of range it saturates with s's
/// sign (the sign of round(v / 2^F)). v + bias must not wrap (round_shift's domain).
/// The same for a run-time shift: for 0 < sh < 32 the fused form, otherwise
/// saturate(round_shift(v, sh)).
[[gnu::always_inline]] constexpr std::int32_t round_shift_saturate(std::int64_t v, int sh, std::uint8_t& flags) noexcept {
  if (sh >= 32) [[unlikely]] return saturate(round_shift(v, sh), flags);
  const auto bias = static_cast<std::int32_t>(((std::int32_t{1} << (sh - 1)) - 1) +
                                              static_cast<std::int32_t>((static_cast<std::uint32_t>(v) >> sh) & 1u));
  const std::int64_t sum = v + bias;
  const auto h = static_cast<std::int32_t>(sum >> 32);
  if (static_cast<std::uint32_t>(h) + (std::uint32_t{1} << (sh - 1)) >= (std::uint32_t{1} << sh)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(h < 0 ? kRawMin : kRawMax);
  }
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(sum) >> sh) | (static_cast<std::uint32_t>(h) << (32 - sh)));
}
///
/// On ARMv7-M (Thumb-2) for 25 <= F <= 30 the rounded sum is formed by four instructions
/// (issue 16: two fewer per rounding than GCC's ubfx / add / sub / adds / adc / adc): LSLS
/// puts bit F of the low word (the parity of floor(v / 2^F)) into the carry, SBCS lo, lo,
/// #-(2^(F-1)) adds NOT(-(2^(F-1))) + C = 2^(F-1) - 1 + bit (the bias, a constant GCC cannot
/// encode as an immediate of an ADD) with its carry out, and two ADCs form h + 2^(F-1) (for
/// the range test) and h. The same sum, the same value and flag.
template <int F>
[[gnu::always_inline]] constexpr std::int32_t round_shift_saturate(std::int64_t v, std::uint8_t& flags) noexcept {
  static_assert(F >= 1 && F <= 31);
#if defined(__thumb2__) && (defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__))
  if constexpr (F >= 25 && F <= 30) {
    if (!std::is_constant_evaluated()) {
      auto lo = static_cast<std::uint32_t>(v);
      auto hi = static_cast<std::uint32_t>(static_cast<std::uint64_t>(v) >> 32);
      std::uint32_t hc;  // h + 2^(F-1)
      std::uint32_t t;   // scratch
      asm("lsls %[t], %[lo], %[n]\n\t"
          "sbcs %[lo], %[lo], %[nb]\n\t"
          "adc %[hc], %[hi], %[half]\n\t"
          "adc %[hi], %[hi], #0"
          : [t] "=&r"(t), [lo] "+r"(lo), [hc] "=&r"(hc), [hi] "+r"(hi)
          : [n] "i"(32 - F), [nb] "i"(-(std::int32_t{1} << (F - 1))), [half] "i"(std::int32_t{1} << (F - 1))
          : "cc");
      if (hc >= (std::uint32_t{1} << F)) [[unlikely]] {
        flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
        return static_cast<std::int32_t>(static_cast<std::int32_t>(hi) < 0 ? kRawMin : kRawMax);
      }
      return static_cast<std::int32_t>((lo >> F) | (hi << (32 - F)));
    }
  }
#endif
  const auto bias = static_cast<std::int32_t>(((std::int32_t{1} << (F - 1)) - 1) +
                                              static_cast<std::int32_t>((static_cast<std::uint32_t>(v) >> F) & 1u));
  const std::int64_t sum = v + bias;
  const auto h = static_cast<std::int32_t>(sum >> 32);
  if (static_cast<std::uint32_t>(h) + (std::uint32_t{1} << (F - 1)) >= (std::uint32_t{1} << F)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(h < 0 ? kRawMin : kRawMax);
  }
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(sum) >> F) | (static_cast<std::uint32_t>(h) << (32 - F)));
}

/// round((p_1 + ... + p_N) / 2^F) for products p_k = a_k b_k of int32 raws, saturated,
/// recording kOverflow: the exact sum rounded once (ties to even). The products (|p| <= 2^62) are summed
/// modulo 2^64, which is the exact sum whenever that fits int64; whether it does comes from
/// H = sum of (high word >> 2) = floor-ish sum / 2^34, with sum / 2^34 in [H, H + N):
/// -2^27 - N <= H <= 2^27 means |sum| < 2^62 (exact, and round_shift's domain), otherwise
/// |sum| > 2^61 + 2^34, which is out of range for every F <= 30: saturate with H's sign.
template <int F, typename... P>
constexpr std::int32_t sum_products_sat(std::uint8_t& flags, P... p) noexcept {
  constexpr auto n = static_cast<std::int32_t>(sizeof...(P));
  static_assert(n >= 1 && n <= 8 && F <= 30);
  const std::uint64_t sum = (static_cast<std::uint64_t>(p) + ...);
  const std::int32_t h = ((static_cast<std::int32_t>(p >> 32) >> 2) + ...);
  if (h > (std::int32_t{1} << 27) || h < -(std::int32_t{1} << 27) - n) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(h < 0 ? kRawMin : kRawMax);
  }
  return round_shift_saturate<F>(static_cast<std::int64_t>(sum), flags);
}

/// The run-time form of sum_products_sat: products p = a b of int32 raws added one by one
/// (at most 8), then round(sum / 2^F) once (ties to even), saturated, recording kOverflow.
/// The same exactness argument: the sum modulo 2^64 with H = sum of (high word >> 2).
class ProductSum {
 public:
  constexpr void add(std::int32_t a, std::int32_t b) noexcept { add_product(std::int64_t{a} * b); }
  constexpr void sub(std::int32_t a, std::int32_t b) noexcept { add_product(-(std::int64_t{a} * b)); }
  /// + x 2^F (a value of the result's format entering the exact sum).
  template <int F>
  constexpr void add_value(std::int32_t x) noexcept {
    add_product(std::int64_t{x} * (std::int64_t{1} << F));
  }
  template <int F>
  constexpr std::int32_t result(std::uint8_t& flags) const noexcept {
    static_assert(F <= 30);
    if (h_ > (std::int32_t{1} << 27) || h_ < -(std::int32_t{1} << 27) - n_) [[unlikely]] {
      flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
      return static_cast<std::int32_t>(h_ < 0 ? kRawMin : kRawMax);
    }
    return round_shift_saturate<F>(static_cast<std::int64_t>(sum_), flags);
  }

 private:
  constexpr void add_product(std::int64_t p) noexcept {  // |p| <= 2^62
    sum_ += static_cast<std::uint64_t>(p);
    h_ += static_cast<std::int32_t>(p >> 32) >> 2;
    ++n_;
  }
  std::uint64_t sum_ = 0;
  std::int32_t h_ = 0;
  std::int32_t n_ = 0;
};

/// The range-promised dot kernel: round((x 2^F + Sign (a(0) b(0) + ... + a(n-1) b(n-1))) / 2^F)
/// (ties to even), saturated, recording kOverflow, for int32 raws x, a(k), b(k) (a and b are
/// accessors, n <= MaxN <= 8, Sign = +1 or -1). The caller promises
/// |x| 2^F + |a(0) b(0)| + ... + |a(n-1) b(n-1)| <= 2^63 - 2^F (e.g. at most 7 products of
/// |raw| <= 2^30 each, or one value of |raw| <= 2^31 and 5 products of 2^29 x 2^31): then no
/// partial sum leaves int64, the sum is exact, and the value is ProductSum's (or FusedSum's)
/// for the same terms, without their running overflow bookkeeping, so the products are
/// accumulated by multiply-accumulate instructions (SMLAL) and the value enters once.
/// The promise is the caller's; a broken one wraps silently (it is not checked here).
template <int F, int MaxN, int Sign = 1, typename A, typename B>
[[gnu::always_inline]] constexpr std::int32_t dot_promised(std::int32_t x, int n, A a, B b,
                                                           std::uint8_t& flags) noexcept {
  static_assert(F <= 30 && MaxN >= 1 && MaxN <= 8 && (Sign == 1 || Sign == -1));
  std::int64_t dot = 0;
#pragma GCC unroll 8
  for (int k = 0; k < MaxN; ++k)
    if (k < n) dot += std::int64_t{a(k)} * b(k);
  const std::int64_t base = std::int64_t{x} * (std::int64_t{1} << F);
  return round_shift_saturate<F>(Sign > 0 ? base + dot : base - dot, flags);  // + bias < 2^63: no wrap
}

/// floor(n / d) and n mod d for a quotient that fits 32 bits ((n >> 32) < d, so d != 0),
/// from 32-bit divisions only (ARMv7-M has a 32 / 32 divide; a 64 / 64 one is a library call
/// of 100+ instructions): long division by the normalised divisor in two base-2^16 digits,
/// each estimated from the divisor's top half and corrected at most twice (Knuth, TAOCP
/// 4.3.1 algorithm D; the two corrections are written out, so the cost is bounded).
constexpr std::uint32_t udivrem64_32(std::uint64_t n, std::uint32_t d, std::uint32_t& rem) noexcept {
  const int s = __builtin_clz(d);
  const std::uint32_t v = d << s;  // top bit set
  const std::uint64_t un = n << s;  // exact: n < d 2^32
  const std::uint32_t vh = v >> 16;
  const std::uint32_t vl = v & 0xFFFFu;
  const auto u32 = static_cast<std::uint32_t>(un >> 32);  // < v
  const auto lo = static_cast<std::uint32_t>(un);
  const std::uint32_t u1 = lo >> 16;
  const std::uint32_t u0 = lo & 0xFFFFu;
  // One digit: q = floor((top 2^16 + next) / v) for top < v, from floor(top / vh).
  const auto digit = [vh, vl](std::uint32_t top, std::uint32_t next) {
    std::uint32_t q = top / vh;
    std::uint32_t r = top - q * vh;
    for (int k = 0; k < 2; ++k) {
      if (r <= 0xFFFFu && (q > 0xFFFFu || q * vl > ((r << 16) | next))) {
        --q;
        r += vh;
      }
    }
    return q;
  };
  const std::uint32_t q1 = digit(u32, u1);
  const std::uint32_t mid = ((u32 << 16) | u1) - q1 * v;  // the partial remainder, < v
  const std::uint32_t q0 = digit(mid, u0);
  rem = (((mid << 16) | u0) - q0 * v) >> s;
  return (q1 << 16) | q0;
}

/// round(n / d), ties to even, d != 0, |n| < 2^62, |d| <= 2^32. When |d| < 2^32 and the
/// quotient fits 32 bits (every division whose result does not saturate) it runs on
/// udivrem64_32; otherwise on the 64-bit library division. Both give the same value.
constexpr std::int64_t round_div(std::int64_t n, std::int64_t d) noexcept {
  const std::uint64_t un = static_cast<std::uint64_t>(n < 0 ? -n : n);
  const std::uint64_t ud = static_cast<std::uint64_t>(d < 0 ? -d : d);
  if ((ud >> 32) == 0 && (un >> 32) < ud) {
    std::uint32_t r = 0;
    const auto d32 = static_cast<std::uint32_t>(ud);
    std::uint64_t q = udivrem64_32(un, d32, r);
    const std::uint32_t other = d32 - r;  // > 0; r > d/2 iff r > d - r
    if (r > other || (r == other && (q & 1u) != 0)) ++q;
    const auto sq = static_cast<std::int64_t>(q);
    return ((n < 0) != (d < 0)) ? -sq : sq;
  }
  const std::int64_t q = n / d;  // truncates toward zero
  const std::int64_t r = n % d;
  const std::int64_t ar = r < 0 ? -r : r;
  const std::int64_t ad = d < 0 ? -d : d;
  if (2 * ar > ad || (2 * ar == ad && (q & 1) != 0)) return ((n < 0) != (d < 0)) ? q - 1 : q + 1;
  return q;
}

/// round(x * 2^frac), ties to even, saturated; NaN -> 0. Usable in constant expressions.
constexpr std::int32_t raw_from_double(double x, int frac, std::uint8_t& flags) noexcept {
  if (!(x == x)) {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kDomain);
    return 0;
  }
  const double s = x * static_cast<double>(std::int64_t{1} << frac);  // exact scaling
  if (s >= 2147483648.0) return saturate(kRawMax + 1, flags);
  if (s < -2147483648.5) return saturate(kRawMin - 1, flags);
  std::int64_t t = static_cast<std::int64_t>(s);  // truncates toward zero, exact below 2^53
  const double f = s - static_cast<double>(t);     // exact
  if (f > 0.5 || (f == 0.5 && (t & 1) != 0)) ++t;
  if (f < -0.5 || (f == -0.5 && (t & 1) != 0)) --t;
  return saturate(t, flags);
}

}  // namespace detail::fixed


namespace detail {

/// What BasicFixed<Raw, F> needs of its raw type: the format limits, the conversions into raw
/// values and the product and quotient with their widening (saturated, rounded to nearest
/// even, recording into fl). int32 here (int64 intermediates); int64 in wide_fixed.hpp
/// (128-bit intermediates from the helper in scalar/detail/int128.hpp).
template <typename Raw>
struct FixedRawOps;

template <>
struct FixedRawOps<std::int32_t> {
  using Raw = std::int32_t;
  static constexpr int kMinFrac = 1;
  static constexpr int kMaxFrac = 30;
  static constexpr bool kUseInt128 = false;

  // The operations BasicFixed's members used to hold inline are forced inline, so the
  // compiler sees the same call structure it did (the same inlining, the same code).
  template <int F>
  [[gnu::always_inline]] static constexpr Raw from_double(double x, std::uint8_t& fl) noexcept {
    return fixed::raw_from_double(x, F, fl);
  }
  /// Exact when in range, saturating otherwise.
  template <int F>
  static constexpr Raw from_int(int x) noexcept {
    std::uint8_t fl = 0;
    return fixed::saturate(std::int64_t{x} * (std::int64_t{1} << F), fl);
  }
  [[gnu::always_inline]] static constexpr Raw neg(Raw a, std::uint8_t& fl) noexcept {
    return fixed::saturate(-std::int64_t{a}, fl);
  }
  template <int F>
  [[gnu::always_inline]] static constexpr Raw mul(Raw a, Raw b, std::uint8_t& fl) noexcept {
    const std::int64_t p = std::int64_t{a} * b;  // |p| <= 2^62
    return fixed::round_shift_saturate<F>(p, fl);
  }
  template <int F>
  [[gnu::always_inline]] static constexpr Raw div(Raw a, Raw b, std::uint8_t& fl) noexcept {
    if (b == 0) return fixed::div_by_zero(a, fl);
    const std::int64_t n = std::int64_t{a} * (std::int64_t{1} << F);  // < 2^61
    // |n| >= |b| 2^32 means |n / b| >= 2^32: the result saturates whatever the rounding, so
    // it is taken here instead of from round_div's 64-bit library division (issue 16: about
    // 3 200 instructions a cycle on the M3 went there). Same value, same flag.
    const std::uint64_t un = static_cast<std::uint64_t>(n < 0 ? -n : n);
    const std::uint64_t ub = static_cast<std::uint64_t>(b < 0 ? -std::int64_t{b} : std::int64_t{b});
    if ((un >> 32) >= ub) [[unlikely]]
      return fixed::saturate((a < 0) != (b < 0) ? fixed::kRawMin - 1 : fixed::kRawMax + 1, fl);
    return fixed::saturate(fixed::round_div(n, b), fl);
  }
};

}  // namespace detail

/// Signed fixed point over the raw integer type Raw (int32 or int64): value = raw * 2^-F.
/// The arithmetic, comparisons and conversions are written once here; the widening of the
/// product and quotient comes from detail::FixedRawOps<Raw>. The formats in use go by
/// their aliases: Fixed<F> (int32 raw) and WideFixed<F> (int64 raw, wide_fixed.hpp).
template <typename Raw, int FracBits>
class BasicFixed {
  using Ops = detail::FixedRawOps<Raw>;
  static_assert(FracBits >= Ops::kMinFrac && FracBits <= Ops::kMaxFrac,
                "BasicFixed<Raw, F>: F outside the raw type's formats (int32: 1..30, int64: 8..40)");
  static constexpr bool kNarrow = sizeof(Raw) == 4;

 public:
  using RawType = Raw;
  static constexpr int kFracBits = FracBits;
  static constexpr int kIntBits = static_cast<int>(8 * sizeof(Raw)) - 1 - FracBits;  ///< magnitude bits (sign excluded)
  static constexpr Raw kOneRaw = Raw{1} << FracBits;
  static constexpr Raw kRawMax = std::numeric_limits<Raw>::max();
  static constexpr Raw kRawMin = std::numeric_limits<Raw>::min();
  /// true: the int64-raw operators use __int128 where the compiler has it (host); false
  /// everywhere else. Both give identical results (tested: `wide_fixed_portable_matches_int128`).
  static constexpr bool kUseInt128 = Ops::kUseInt128;

  /// Uninitialised, as an int or a float (trivial: Eigen matrices of Fixed are not zeroed on
  /// construction); BasicFixed{} and static storage are 0.
  constexpr BasicFixed() noexcept = default;
  /// Round to nearest even, saturating; NaN -> 0.
  explicit constexpr BasicFixed(double x) noexcept : raw_(from_double_raw(x)) {}
  explicit constexpr BasicFixed(float x) noexcept : raw_(from_double_raw(static_cast<double>(x))) {}
  /// Exact when in range, saturating otherwise.
  explicit constexpr BasicFixed(int x) noexcept : raw_(Ops::template from_int<FracBits>(x)) {}
  /// Exact widening of a Fixed<B> with B <= F (int64 raw only).
  template <int B>
    requires(!kNarrow)
  explicit constexpr BasicFixed(BasicFixed<std::int32_t, B> x) noexcept
      : raw_(static_cast<std::int64_t>(x.raw()) * (std::int64_t{1} << (FracBits - B))) {
    static_assert(B <= FracBits, "WideFixed(Fixed<B>): B <= F");
  }

  static constexpr BasicFixed from_raw(Raw r) noexcept {
    BasicFixed f;
    f.raw_ = r;
    return f;
  }
  static constexpr BasicFixed from_double(double x, FixedStatus& st) noexcept {
    std::uint8_t fl = 0;
    const BasicFixed f = from_raw(Ops::template from_double<FracBits>(x, fl));
    st.set(fl);
    return f;
  }
  static constexpr BasicFixed max() noexcept { return from_raw(kRawMax); }
  static constexpr BasicFixed lowest() noexcept { return from_raw(kRawMin); }
  static constexpr BasicFixed lsb() noexcept { return from_raw(1); }
  static constexpr BasicFixed one() noexcept { return from_raw(kOneRaw); }

  constexpr Raw raw() const noexcept { return raw_; }
  constexpr double to_double() const noexcept {
    return static_cast<double>(raw_) / static_cast<double>(std::int64_t{1} << FracBits);
  }
  /// Nearest float (the exact value through double, then one rounding to float).
  constexpr float to_float() const noexcept { return static_cast<float>(to_double()); }
  explicit constexpr operator double() const noexcept { return to_double(); }
  explicit constexpr operator float() const noexcept { return to_float(); }

  /// This value in format B of the same raw type (int32): exact when B >= F and in range;
  /// otherwise rounded to nearest even; saturated when out of B's range.
  template <int B>
    requires(kNarrow)
  constexpr BasicFixed<Raw, B> convert(FixedStatus& st) const noexcept {
    std::uint8_t fl = 0;
    std::int64_t v = raw_;
    if constexpr (B > FracBits) {
      v *= std::int64_t{1} << (B - FracBits);
    } else if constexpr (B < FracBits) {
      v = detail::fixed::round_shift(v, FracBits - B);
    }
    const std::int32_t r = detail::fixed::saturate(v, fl);
    st.set(fl);
    return BasicFixed<Raw, B>::from_raw(r);
  }
  template <int B>
    requires(kNarrow)
  constexpr BasicFixed<Raw, B> convert() const noexcept {
    FixedStatus st;
    return convert<B>(st);
  }
  /// This value as Fixed<B> (B <= F, int64 raw only): rounded to nearest even, saturated, reported.
  template <int B>
    requires(!kNarrow)
  constexpr BasicFixed<std::int32_t, B> to_fixed(FixedStatus& st) const noexcept {
    static_assert(B <= FracBits, "to_fixed<B>: B <= F");
    return BasicFixed<std::int32_t, B>::from_raw(Ops::template to_fixed_raw<FracBits - B>(raw_, st));
  }
  template <int B>
    requires(!kNarrow)
  constexpr BasicFixed<std::int32_t, B> to_fixed() const noexcept {
    FixedStatus st;
    return to_fixed<B>(st);
  }
  /// static_cast / Eigen cast<Fixed<B>>(): to_fixed<B>() (rounded, saturated).
  template <int B>
    requires(!kNarrow)
  explicit constexpr operator BasicFixed<std::int32_t, B>() const noexcept {
    return to_fixed<B>();
  }

  // Core operations on raw values, recording into fl.
  static constexpr BasicFixed add_raw(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::add_sat(a.raw_, b.raw_, fl));
  }
  static constexpr BasicFixed sub_raw(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::sub_sat(a.raw_, b.raw_, fl));
  }
  /// (Always inlined: out of line GCC returned the product through memory and kept the flag
  /// byte's address live; inlined, a flag nobody reads is dropped. Issue 16, M3 cycle -440.)
  [[gnu::always_inline]] static constexpr BasicFixed mul_raw(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept {
    return from_raw(Ops::template mul<FracBits>(a.raw_, b.raw_, fl));
  }
  /// x / 0 saturates with the sign of x and records kDivByZero (and kOverflow); 0 / 0 = 0.
  static constexpr BasicFixed div_raw(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept {
    return from_raw(Ops::template div<FracBits>(a.raw_, b.raw_, fl));
  }
  /// round((a0 b0 + a1 b1 + a2 b2) 2^-F): one rounding and one saturation for the sum (int32 raw).
  static constexpr BasicFixed dot3_raw(BasicFixed a0, BasicFixed b0, BasicFixed a1, BasicFixed b1, BasicFixed a2,
                                       BasicFixed b2, std::uint8_t& fl) noexcept
    requires(kNarrow)
  {
    return from_raw(detail::fixed::sum_products_sat<FracBits>(
        fl, std::int64_t{a0.raw_} * b0.raw_, std::int64_t{a1.raw_} * b1.raw_, std::int64_t{a2.raw_} * b2.raw_));
  }
  /// The same for four products.
  static constexpr BasicFixed dot4_raw(BasicFixed a0, BasicFixed b0, BasicFixed a1, BasicFixed b1, BasicFixed a2,
                                       BasicFixed b2, BasicFixed a3, BasicFixed b3, std::uint8_t& fl) noexcept
    requires(kNarrow)
  {
    return from_raw(detail::fixed::sum_products_sat<FracBits>(
        fl, std::int64_t{a0.raw_} * b0.raw_, std::int64_t{a1.raw_} * b1.raw_, std::int64_t{a2.raw_} * b2.raw_,
        std::int64_t{a3.raw_} * b3.raw_));
  }
  /// Portable product and quotient (int64 raw): 64x64 -> 128 magnitudes from 32x32 partial
  /// products, a 128/64 schoolbook division; the operators take them off the host.
  static constexpr BasicFixed mul_portable(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept
    requires(!kNarrow)
  {
    return from_raw(Ops::template mul_portable<FracBits>(a.raw_, b.raw_, fl));
  }
  static constexpr BasicFixed div_portable(BasicFixed a, BasicFixed b, std::uint8_t& fl) noexcept
    requires(!kNarrow)
  {
    return from_raw(Ops::template div_portable<FracBits>(a.raw_, b.raw_, fl));
  }
  /// Correctly rounded square root (int64 raw; Fixed's is lieact::sqrt in fixed_math.hpp);
  /// x < 0 gives 0 and records kDomain.
  static constexpr BasicFixed sqrt_raw(BasicFixed x, std::uint8_t& fl) noexcept
    requires(!kNarrow)
  {
    if (x.raw_ <= 0) {
      if (x.raw_ < 0) fl = static_cast<std::uint8_t>(fl | FixedStatus::kDomain);
      return BasicFixed{};
    }
    return from_raw(Ops::template sqrt<FracBits>(x.raw_));
  }

  friend constexpr BasicFixed operator+(BasicFixed a, BasicFixed b) noexcept {
    std::uint8_t fl = 0;
    return add_raw(a, b, fl);
  }
  friend constexpr BasicFixed operator-(BasicFixed a, BasicFixed b) noexcept {
    std::uint8_t fl = 0;
    return sub_raw(a, b, fl);
  }
  friend constexpr BasicFixed operator*(BasicFixed a, BasicFixed b) noexcept {
    std::uint8_t fl = 0;
    return mul_raw(a, b, fl);
  }
  friend constexpr BasicFixed operator/(BasicFixed a, BasicFixed b) noexcept {
    std::uint8_t fl = 0;
    return div_raw(a, b, fl);
  }
  /// -lowest() saturates to max().
  friend constexpr BasicFixed operator-(BasicFixed a) noexcept {
    std::uint8_t fl = 0;
    return from_raw(Ops::neg(a.raw_, fl));
  }
  friend constexpr BasicFixed operator+(BasicFixed a) noexcept { return a; }
  constexpr BasicFixed& operator+=(BasicFixed b) noexcept { return *this = *this + b; }
  constexpr BasicFixed& operator-=(BasicFixed b) noexcept { return *this = *this - b; }
  constexpr BasicFixed& operator*=(BasicFixed b) noexcept { return *this = *this * b; }
  constexpr BasicFixed& operator/=(BasicFixed b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(BasicFixed a, BasicFixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr auto operator<=>(BasicFixed a, BasicFixed b) noexcept { return a.raw_ <=> b.raw_; }

 private:
  static constexpr Raw from_double_raw(double x) noexcept {
    std::uint8_t fl = 0;
    return Ops::template from_double<FracBits>(x, fl);
  }

  Raw raw_;  // no default member initialiser: see the default constructor
};

/// The fixed-point scalar of the Lie core and kinematics: int32 storage, int64 intermediates.
/// Range [-2^(31-F), 2^(31-F) - 2^-F], resolution 1 LSB = 2^-F (Q28: +-8, 3.7e-9).
template <int F>
using Fixed = BasicFixed<std::int32_t, F>;

namespace detail {
/// Fixed<F> itself (the raw-value kernels of kinematics/ use it); not TracedFixed, which
/// keeps its status, nor WideFixed.
template <typename S>
inline constexpr bool kRawFixed = false;
template <int F>
inline constexpr bool kRawFixed<Fixed<F>> = true;
}  // namespace detail

/// x / d for many x and one divisor d != 0 of Fixed<F>: the value of operator/ (rounded to
/// nearest even, saturated) with the 64 / 32 division of its quotient by the normalised
/// divisor's precomputed reciprocal v = floor((2^64 - 1) / d') - 2^32 (Moeller and Granlund,
/// "Improved division by invariant integers", IEEE TC 2011, algorithm 4: one 32 x 32 -> 64
/// product, a sum and at most two corrections) instead of udivrem64_32's two digits of
/// 32-bit divisions. d = 0 divides as operator/ does. Tested against operator/ bit for bit
/// (`fixed_divisor_matches_division`).
template <int F>
class FixedDivisor {
 public:
  explicit constexpr FixedDivisor(Fixed<F> d) noexcept : d_(d) {
    const std::int64_t sd = d.raw();
    ud_ = static_cast<std::uint32_t>(sd < 0 ? -sd : sd);
    if (ud_ == 0) return;
    s_ = __builtin_clz(ud_);
    dn_ = ud_ << s_;
    std::uint32_t rem = 0;
    v_ = detail::fixed::udivrem64_32((std::uint64_t{~dn_} << 32) | 0xFFFFFFFFu, dn_, rem);
  }
  constexpr Fixed<F> divide(Fixed<F> a) const noexcept {
    if (ud_ == 0) [[unlikely]] return a / d_;
    std::uint8_t fl = 0;
    const std::int64_t n = std::int64_t{a.raw()} * (std::int64_t{1} << F);
    const bool negative = (a.raw() < 0) != (d_.raw() < 0);
    const std::uint64_t un = static_cast<std::uint64_t>(n < 0 ? -n : n);
    if ((un >> 32) >= ud_) [[unlikely]]  // |quotient| >= 2^32: saturates, as operator/
      return Fixed<F>::from_raw(detail::fixed::saturate(negative ? detail::fixed::kRawMin - 1 : detail::fixed::kRawMax + 1, fl));
    const std::uint64_t u = un << s_;  // < d' 2^32
    const auto u1 = static_cast<std::uint32_t>(u >> 32);
    const auto u0 = static_cast<std::uint32_t>(u);
    const std::uint64_t qq = std::uint64_t{v_} * u1 + u;  // fits: u1 < d'
    std::uint32_t q1 = static_cast<std::uint32_t>(qq >> 32) + 1u;
    const auto q0 = static_cast<std::uint32_t>(qq);
    std::uint32_t r = u0 - q1 * dn_;
    if (r > q0) {
      --q1;
      r += dn_;
    }
    if (r >= dn_) [[unlikely]] {
      ++q1;
      r -= dn_;
    }
    r >>= s_;  // the remainder of un / |d|
    std::uint64_t q = q1;
    const std::uint32_t other = ud_ - r;  // > 0; r > |d|/2 iff r > |d| - r
    if (r > other || (r == other && (q & 1u) != 0)) ++q;
    const auto sq = static_cast<std::int64_t>(q);
    return Fixed<F>::from_raw(detail::fixed::saturate(negative ? -sq : sq, fl));
  }

 private:
  Fixed<F> d_;
  std::uint32_t ud_ = 0;  ///< |d|
  int s_ = 0;             ///< leading zeros of |d|
  std::uint32_t dn_ = 0;  ///< |d| << s_
  std::uint32_t v_ = 0;   ///< the reciprocal of dn_
};

/// Status-reporting arithmetic (both raw types): same value as the operator, what happened
/// ORed into st.
template <typename R, int F>
constexpr BasicFixed<R, F> add(BasicFixed<R, F> a, BasicFixed<R, F> b, FixedStatus& st) noexcept {
  return BasicFixed<R, F>::add_raw(a, b, st.flags);
}
template <typename R, int F>
constexpr BasicFixed<R, F> sub(BasicFixed<R, F> a, BasicFixed<R, F> b, FixedStatus& st) noexcept {
  return BasicFixed<R, F>::sub_raw(a, b, st.flags);
}
template <typename R, int F>
constexpr BasicFixed<R, F> mul(BasicFixed<R, F> a, BasicFixed<R, F> b, FixedStatus& st) noexcept {
  return BasicFixed<R, F>::mul_raw(a, b, st.flags);
}
template <typename R, int F>
constexpr BasicFixed<R, F> div(BasicFixed<R, F> a, BasicFixed<R, F> b, FixedStatus& st) noexcept {
  return BasicFixed<R, F>::div_raw(a, b, st.flags);
}
/// round((a0 b0 + a1 b1 + a2 b2) 2^-F) saturated: the exact sum rounded once (more accurate
/// than a0 * b0 + a1 * b1 + a2 * b2, which rounds three times and saturates five times).
template <int F>
constexpr Fixed<F> dot3(Fixed<F> a0, Fixed<F> b0, Fixed<F> a1, Fixed<F> b1, Fixed<F> a2, Fixed<F> b2,
                        FixedStatus& st) noexcept {
  return Fixed<F>::dot3_raw(a0, b0, a1, b1, a2, b2, st.flags);
}
template <int F>
constexpr Fixed<F> dot3(Fixed<F> a0, Fixed<F> b0, Fixed<F> a1, Fixed<F> b1, Fixed<F> a2, Fixed<F> b2) noexcept {
  std::uint8_t fl = 0;
  return Fixed<F>::dot3_raw(a0, b0, a1, b1, a2, b2, fl);
}
template <int F>
constexpr Fixed<F> dot4(Fixed<F> a0, Fixed<F> b0, Fixed<F> a1, Fixed<F> b1, Fixed<F> a2, Fixed<F> b2,
                        Fixed<F> a3, Fixed<F> b3, FixedStatus& st) noexcept {
  return Fixed<F>::dot4_raw(a0, b0, a1, b1, a2, b2, a3, b3, st.flags);
}
template <typename R, int F>
constexpr BasicFixed<R, F> neg(BasicFixed<R, F> a, FixedStatus& st) noexcept {
  return BasicFixed<R, F>::from_raw(detail::FixedRawOps<R>::neg(a.raw(), st.flags));
}
/// |a|; abs(lowest()) saturates to max().
template <typename R, int F>
constexpr BasicFixed<R, F> abs(BasicFixed<R, F> a) noexcept {
  return a.raw() < 0 ? -a : a;
}

}  // namespace lieact
