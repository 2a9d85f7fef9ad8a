#pragma once
#include <lieact/config.hpp>

#include <cstdint>

/// lieact::Fixed<FracBits>: signed fixed point, value = raw * 2^-FracBits, int32 storage,
/// int64 intermediates. Range [-2^(31-F), 2^(31-F) - 2^-F], resolution 1 LSB = 2^-F
/// (Q28: +-8, 3.7e-9).
///
/// Arithmetic rules (every operation, operators and status functions alike):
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

/// a + b and a - b saturated, recording kOverflow (the 32-bit overflow flag, no widening).
constexpr std::int32_t add_sat(std::int32_t a, std::int32_t b, std::uint8_t& flags) noexcept {
  std::int32_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(a < 0 ? kRawMin : kRawMax);
  }
  return r;
}
constexpr std::int32_t sub_sat(std::int32_t a, std::int32_t b, std::uint8_t& flags) noexcept {
  std::int32_t r = 0;
  if (__builtin_sub_overflow(a, b, &r)) [[unlikely]] {
    flags = static_cast<std::uint8_t>(flags | FixedStatus::kOverflow);
    return static_cast<std::int32_t>(a < 0 ? kRawMin : kRawMax);
  }
  return r;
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
  return saturate(round_shift(static_cast<std::int64_t>(sum), F), flags);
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
    return saturate(round_shift(static_cast<std::int64_t>(sum_), F), flags);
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

template <int FracBits>
class Fixed {
  static_assert(FracBits >= 1 && FracBits <= 30, "Fixed<F>: 1 <= F <= 30");

 public:
  static constexpr int kFracBits = FracBits;
  static constexpr int kIntBits = 31 - FracBits;  ///< magnitude bits (sign excluded)
  static constexpr std::int32_t kOneRaw = std::int32_t{1} << FracBits;

  constexpr Fixed() noexcept = default;
  /// Round to nearest even, saturating; NaN -> 0.
  explicit constexpr Fixed(double x) noexcept : raw_(from_double_raw(x)) {}
  explicit constexpr Fixed(float x) noexcept : raw_(from_double_raw(static_cast<double>(x))) {}
  /// Exact when in range, saturating otherwise.
  explicit constexpr Fixed(int x) noexcept : raw_(from_int_raw(x)) {}

  static constexpr Fixed from_raw(std::int32_t r) noexcept {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  static constexpr Fixed from_double(double x, FixedStatus& st) noexcept {
    std::uint8_t fl = 0;
    const Fixed f = from_raw(detail::fixed::raw_from_double(x, FracBits, fl));
    st.set(fl);
    return f;
  }
  static constexpr Fixed max() noexcept { return from_raw(INT32_MAX); }
  static constexpr Fixed lowest() noexcept { return from_raw(INT32_MIN); }
  static constexpr Fixed lsb() noexcept { return from_raw(1); }
  static constexpr Fixed one() noexcept { return from_raw(kOneRaw); }

  constexpr std::int32_t raw() const noexcept { return raw_; }
  constexpr double to_double() const noexcept {
    return static_cast<double>(raw_) / static_cast<double>(std::int64_t{1} << FracBits);
  }
  /// Nearest float (the exact value through double, then one rounding to float).
  constexpr float to_float() const noexcept { return static_cast<float>(to_double()); }
  explicit constexpr operator double() const noexcept { return to_double(); }
  explicit constexpr operator float() const noexcept { return to_float(); }

  /// This value in format B: exact when B >= F and in range; otherwise rounded to nearest
  /// even; saturated when out of B's range.
  template <int B>
  constexpr Fixed<B> convert(FixedStatus& st) const noexcept {
    std::uint8_t fl = 0;
    std::int64_t v = raw_;
    if constexpr (B > FracBits) {
      v *= std::int64_t{1} << (B - FracBits);
    } else if constexpr (B < FracBits) {
      v = detail::fixed::round_shift(v, FracBits - B);
    }
    const std::int32_t r = detail::fixed::saturate(v, fl);
    st.set(fl);
    return Fixed<B>::from_raw(r);
  }
  template <int B>
  constexpr Fixed<B> convert() const noexcept {
    FixedStatus st;
    return convert<B>(st);
  }

  // Core operations on raw values, recording into fl.
  static constexpr Fixed add_raw(Fixed a, Fixed b, std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::add_sat(a.raw_, b.raw_, fl));
  }
  static constexpr Fixed sub_raw(Fixed a, Fixed b, std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::sub_sat(a.raw_, b.raw_, fl));
  }
  /// round((a0 b0 + a1 b1 + a2 b2) 2^-F): one rounding and one saturation for the sum.
  static constexpr Fixed dot3_raw(Fixed a0, Fixed b0, Fixed a1, Fixed b1, Fixed a2, Fixed b2,
                                  std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::sum_products_sat<FracBits>(
        fl, std::int64_t{a0.raw_} * b0.raw_, std::int64_t{a1.raw_} * b1.raw_, std::int64_t{a2.raw_} * b2.raw_));
  }
  /// The same for four products.
  static constexpr Fixed dot4_raw(Fixed a0, Fixed b0, Fixed a1, Fixed b1, Fixed a2, Fixed b2, Fixed a3,
                                  Fixed b3, std::uint8_t& fl) noexcept {
    return from_raw(detail::fixed::sum_products_sat<FracBits>(
        fl, std::int64_t{a0.raw_} * b0.raw_, std::int64_t{a1.raw_} * b1.raw_, std::int64_t{a2.raw_} * b2.raw_,
        std::int64_t{a3.raw_} * b3.raw_));
  }
  static constexpr Fixed mul_raw(Fixed a, Fixed b, std::uint8_t& fl) noexcept {
    const std::int64_t p = std::int64_t{a.raw_} * b.raw_;  // |p| <= 2^62
    return from_raw(detail::fixed::saturate(detail::fixed::round_shift(p, FracBits), fl));
  }
  static constexpr Fixed div_raw(Fixed a, Fixed b, std::uint8_t& fl) noexcept {
    if (b.raw_ == 0) {
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kDivByZero);
      if (a.raw_ == 0) return Fixed{};
      fl = static_cast<std::uint8_t>(fl | FixedStatus::kOverflow);
      return a.raw_ > 0 ? max() : lowest();
    }
    const std::int64_t n = std::int64_t{a.raw_} * (std::int64_t{1} << FracBits);  // < 2^61
    return from_raw(detail::fixed::saturate(detail::fixed::round_div(n, b.raw_), fl));
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) noexcept {
    std::uint8_t fl = 0;
    return add_raw(a, b, fl);
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) noexcept {
    std::uint8_t fl = 0;
    return sub_raw(a, b, fl);
  }
  friend constexpr Fixed operator*(Fixed a, Fixed b) noexcept {
    std::uint8_t fl = 0;
    return mul_raw(a, b, fl);
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) noexcept {
    std::uint8_t fl = 0;
    return div_raw(a, b, fl);
  }
  /// -lowest() saturates to max().
  friend constexpr Fixed operator-(Fixed a) noexcept {
    std::uint8_t fl = 0;
    return from_raw(detail::fixed::saturate(-std::int64_t{a.raw_}, fl));
  }
  friend constexpr Fixed operator+(Fixed a) noexcept { return a; }
  constexpr Fixed& operator+=(Fixed b) noexcept { return *this = *this + b; }
  constexpr Fixed& operator-=(Fixed b) noexcept { return *this = *this - b; }
  constexpr Fixed& operator*=(Fixed b) noexcept { return *this = *this * b; }
  constexpr Fixed& operator/=(Fixed b) noexcept { return *this = *this / b; }

  friend constexpr bool operator==(Fixed a, Fixed b) noexcept { return a.raw_ == b.raw_; }
  friend constexpr auto operator<=>(Fixed a, Fixed b) noexcept { return a.raw_ <=> b.raw_; }

 private:
  static constexpr std::int32_t from_double_raw(double x) noexcept {
    std::uint8_t fl = 0;
    return detail::fixed::raw_from_double(x, FracBits, fl);
  }
  static constexpr std::int32_t from_int_raw(int x) noexcept {
    std::uint8_t fl = 0;
    return detail::fixed::saturate(std::int64_t{x} * (std::int64_t{1} << FracBits), fl);
  }

  std::int32_t raw_ = 0;
};

/// Status-reporting arithmetic: same value as the operator, what happened ORed into st.
template <int F>
constexpr Fixed<F> add(Fixed<F> a, Fixed<F> b, FixedStatus& st) noexcept {
  const Fixed<F> r = Fixed<F>::add_raw(a, b, st.flags);
  return r;
}
template <int F>
constexpr Fixed<F> sub(Fixed<F> a, Fixed<F> b, FixedStatus& st) noexcept {
  return Fixed<F>::sub_raw(a, b, st.flags);
}
template <int F>
constexpr Fixed<F> mul(Fixed<F> a, Fixed<F> b, FixedStatus& st) noexcept {
  return Fixed<F>::mul_raw(a, b, st.flags);
}
template <int F>
constexpr Fixed<F> div(Fixed<F> a, Fixed<F> b, FixedStatus& st) noexcept {
  return Fixed<F>::div_raw(a, b, st.flags);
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
template <int F>
constexpr Fixed<F> neg(Fixed<F> a, FixedStatus& st) noexcept {
  return Fixed<F>::from_raw(detail::fixed::saturate(-std::int64_t{a.raw()}, st.flags));
}
/// |a|; abs(lowest()) saturates to max().
template <int F>
constexpr Fixed<F> abs(Fixed<F> a) noexcept {
  return a.raw() < 0 ? -a : a;
}

}  // namespace lieact
