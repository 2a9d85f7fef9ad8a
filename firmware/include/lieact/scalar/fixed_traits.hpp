#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>
#include <lieact/scalar/traits.hpp>

#include <Eigen/Core>

/// ScalarTraits<Fixed<F>> and Eigen::NumTraits<BasicFixed<Raw, F>>: plug Fixed<F> into the Lie
/// core and both raw types (Fixed, WideFixed) into fixed-size Eigen matrices; the part of the
/// scalar traits both raw types share is written once (detail::FixedScalarTraits). Thresholds follow the float/double derivation with
/// epsilon = 1 LSB = 2^-F (traits.hpp): series_threshold = (5040 LSB)^(1/6) (Q28: 0.163,
/// 43.8e6 LSB), sqrt_epsilon = 2^(-F/2). Angles need pi in range: F <= 29 (Q28 is the
/// default format of the Lie core, range +-8).

namespace lieact {

namespace detail {

/// The scalar traits every BasicFixed<Raw, F> shares: bounded (range +-2^(8 sizeof(Raw) - 1 - F),
/// saturating; the Lie and motion code order their intermediates to stay in range,
/// traits.hpp), epsilon 1 LSB, abs, every value finite, the double conversions.
template <typename S>
struct FixedScalarTraits {
  using Scalar = S;
  static constexpr bool bounded = true;
  static constexpr Scalar epsilon() noexcept { return Scalar::lsb(); }
  static constexpr Scalar abs(Scalar x) noexcept { return lieact::abs(x); }
  /// Every fixed-point value is finite (saturation is reported through FixedStatus instead).
  static constexpr bool isfinite(Scalar) noexcept { return true; }
  static constexpr double to_double(Scalar x) noexcept { return x.to_double(); }
  static constexpr Scalar from_double(double x) noexcept { return Scalar(x); }
};

}  // namespace detail

template <int F>
struct ScalarTraits<Fixed<F>> : detail::FixedScalarTraits<Fixed<F>> {
  static_assert(F <= 29, "ScalarTraits<Fixed<F>>: pi must be representable, F <= 29");
  using Scalar = Fixed<F>;
  using detail::FixedScalarTraits<Fixed<F>>::epsilon;
  static constexpr Scalar pi() noexcept { return Scalar(3.141592653589793238462643383279502884); }
  static constexpr Scalar half_pi() noexcept {
    return Scalar(1.570796326794896619231321691639751442);
  }
  static constexpr Scalar sqrt_epsilon() noexcept {
    return Scalar(detail::constexpr_root(epsilon().to_double(), 2));
  }
  static constexpr Scalar series_threshold() noexcept {
    return Scalar(detail::constexpr_root(5040.0 * epsilon().to_double(), 6));
  }

  /// Max errors in LSBs: lieact/scalar/fixed_math.hpp.
  static constexpr Scalar sqrt(Scalar x) noexcept { return lieact::sqrt(x); }
  static constexpr Scalar sin(Scalar x) noexcept { return lieact::sin(x); }
  static constexpr Scalar cos(Scalar x) noexcept { return lieact::cos(x); }
  static constexpr void sincos(Scalar x, Scalar& s, Scalar& c) noexcept { lieact::sincos(x, s, c); }
  static constexpr Scalar atan2(Scalar y, Scalar x) noexcept { return lieact::atan2(y, x); }
  static constexpr Scalar acos(Scalar x) noexcept { return lieact::acos(x); }
  static constexpr Scalar asin(Scalar x) noexcept { return lieact::asin(x); }
  /// sqrt(x^2 + y^2 + z^2) correctly rounded: the squares are summed exactly on the raw
  /// values (uint64, < 3 * 2^62) and the integer square root rounded once, so small vectors
  /// keep full precision (their squares would vanish in Q(F)) and large ones do not overflow
  /// before the root. Saturates (max()) only when the norm itself is out of range.
  static constexpr Scalar hypot3(Scalar x, Scalar y, Scalar z) noexcept {
    FixedStatus st;
    return hypot3(x, y, z, st);
  }
  static constexpr Scalar hypot3(Scalar x, Scalar y, Scalar z, FixedStatus& st) noexcept {
    const auto sq = [](Scalar a) {
      const std::int64_t r = a.raw();
      return static_cast<std::uint64_t>(r * r);  // r^2 <= 2^62
    };
    const std::uint64_t n = detail::fixed::isqrt64_round(sq(x) + sq(y) + sq(z));
    if (n > static_cast<std::uint64_t>(detail::fixed::kRawMax)) {
      st.set(FixedStatus::kOverflow);
      return Scalar::max();
    }
    return Scalar::from_raw(static_cast<std::int32_t>(n));
  }
  /// a0 b0 + a1 b1 + a2 b2 (+ a3 b3) with one rounding and one saturation (the exact sum in
  /// int64): what the bounded branches of the Lie core use for dot products, 3x3 products and
  /// matrix-vector products. More accurate than the chain of * and +, and about 3x cheaper.
  static constexpr Scalar dot3(Scalar a0, Scalar b0, Scalar a1, Scalar b1, Scalar a2, Scalar b2) noexcept {
    std::uint8_t fl = 0;
    return Scalar::dot3_raw(a0, b0, a1, b1, a2, b2, fl);
  }
  static constexpr Scalar dot4(Scalar a0, Scalar b0, Scalar a1, Scalar b1, Scalar a2, Scalar b2, Scalar a3,
                               Scalar b3) noexcept {
    std::uint8_t fl = 0;
    return Scalar::dot4_raw(a0, b0, a1, b1, a2, b2, a3, b3, fl);
  }
};

}  // namespace lieact

namespace Eigen {

/// Both raw types: the costs are those of one int32 operation (Fixed) or of the 128-bit
/// product (WideFixed: four partial products on 32-bit cores).
template <typename Raw, int F>
struct NumTraits<lieact::BasicFixed<Raw, F>> : GenericNumTraits<lieact::BasicFixed<Raw, F>> {
  using Real = lieact::BasicFixed<Raw, F>;
  using NonInteger = Real;
  using Literal = Real;
  using Nested = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = sizeof(Raw) == 4 ? 1 : 2,
    MulCost = sizeof(Raw) == 4 ? 4 : 16,  // 32x32->64 multiply, rounding, saturation; or 128-bit
  };
  static constexpr Real epsilon() noexcept { return Real::lsb(); }
  /// isApprox tolerance: 2^(-F/2) (Q28: 6.1e-5).
  static constexpr Real dummy_precision() noexcept { return Real::from_raw(Raw{1} << (F - F / 2)); }
  static constexpr Real highest() noexcept { return Real::max(); }
  static constexpr Real lowest() noexcept { return Real::lowest(); }
  static constexpr int digits() noexcept { return F; }
  static constexpr int digits10() noexcept { return (F * 30103) / 100000; }  // floor(F log10 2)
};

}  // namespace Eigen
