#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fast_math.hpp>

/// ScalarTraits<S>: everything the Lie-group code needs to know about its scalar type.
///
/// Lie code never calls <cmath> directly; it goes through these functions so that the
/// fixed-point type can plug in with its own specialisation. A specialisation provides:
///   epsilon(), pi(), half_pi(), series_threshold(), sqrt_epsilon(),
///   sqrt, sin, cos, sincos, atan2, acos, asin, abs, isfinite, to_double, from_double.
///
/// Thresholds are values of type S derived from epsilon (never absolute literals), so a
/// fixed-point type can express them in LSBs:
///   series_threshold() = (5040 eps)^(1/6): below it the small-angle Taylor series used by the
///   exp/log coefficients (sinc, (1-cos t)/t^2, (t-sin t)/t^3, (1-(t/2)cot(t/2))/t^2, ...),
///   truncated after the t^4 term, has a truncation error below eps (the largest omitted term
///   is t^6/5040 relative). double: 1.01e-2, float: 0.291.
///
/// `bounded` is true for scalars with a small range that saturate instead of overflowing to
/// infinity (Fixed<F>: +-2^(31-F)). The Lie code then evaluates its formulas in an order whose
/// intermediates stay below the largest output (lie/detail/coefficients.hpp); float and double
/// keep the shorter forms. A bounded scalar also provides `hypot3(x, y, z)` = sqrt(x^2+y^2+z^2)
/// without forming the squares in S (exact where x^2 would underflow or overflow S).

namespace lieact {

namespace detail {

/// x^(1/n) for x > 0 by Newton's method, usable in constant expressions.
constexpr double constexpr_root(double x, int n) noexcept {
  double r = 1.0;
  for (int it = 0; it < 200; ++it) {
    double p = 1.0;
    for (int k = 0; k < n - 1; ++k) p *= r;
    const double next = r - (p * r - x) / (static_cast<double>(n) * p);
    if (next == r) break;
    r = next;
  }
  return r;
}

}  // namespace detail

template <typename S>
struct ScalarTraits;

template <>
struct ScalarTraits<double> {
  using Scalar = double;
  static constexpr bool bounded = false;
  static constexpr double epsilon() noexcept { return 0x1.0p-52; }
  static constexpr double pi() noexcept { return 3.141592653589793238462643383279502884; }
  static constexpr double half_pi() noexcept { return 1.570796326794896619231321691639751442; }
  static constexpr double sqrt_epsilon() noexcept { return 0x1.0p-26; }
  static constexpr double series_threshold() noexcept {
    return detail::constexpr_root(5040.0 * epsilon(), 6);
  }

  static double sqrt(double x) noexcept { return __builtin_sqrt(x); }
  static double sin(double x) noexcept { return __builtin_sin(x); }
  static double cos(double x) noexcept { return __builtin_cos(x); }
  /// s = sin x, c = cos x from one argument reduction (the compiler fuses to sincos).
  static void sincos(double x, double& s, double& c) noexcept {
    s = __builtin_sin(x);
    c = __builtin_cos(x);
  }
  /// Inline, <= 2.35 ulp (lieact/scalar/fast_math.hpp; atan2(+-inf, +-inf) is NaN).
  static double atan2(double y, double x) noexcept { return fast_math::atan2(y, x); }
  static double acos(double x) noexcept { return __builtin_acos(x); }
  static double asin(double x) noexcept { return __builtin_asin(x); }
  static double abs(double x) noexcept { return __builtin_fabs(x); }
  static bool isfinite(double x) noexcept { return __builtin_isfinite(x); }
  static constexpr double to_double(double x) noexcept { return x; }
  static constexpr double from_double(double x) noexcept { return x; }
};

template <>
struct ScalarTraits<float> {
  using Scalar = float;
  static constexpr bool bounded = false;
  static constexpr float epsilon() noexcept { return 0x1.0p-23f; }
  static constexpr float pi() noexcept { return 3.14159265358979323846f; }
  static constexpr float half_pi() noexcept { return 1.57079632679489661923f; }
  static constexpr float sqrt_epsilon() noexcept { return 0x1.6a09e6p-12f; }
  static constexpr float series_threshold() noexcept {
    return static_cast<float>(detail::constexpr_root(5040.0 * 0x1.0p-23, 6));
  }

  static float sqrt(float x) noexcept { return __builtin_sqrtf(x); }
#if defined(LIEACT_FAST_SINCOSF)
  /// Inline, |x| <= 2^21, within 2 ulp or 2^-24 absolute (lieact/scalar/fast_math.hpp).
  static float sin(float x) noexcept {
    float s, c;
    fast_math::sincos(x, s, c);
    return s;
  }
  static float cos(float x) noexcept {
    float s, c;
    fast_math::sincos(x, s, c);
    return c;
  }
  static void sincos(float x, float& s, float& c) noexcept { fast_math::sincos(x, s, c); }
#else
  static float sin(float x) noexcept { return __builtin_sinf(x); }
  static float cos(float x) noexcept { return __builtin_cosf(x); }
  static void sincos(float x, float& s, float& c) noexcept {
    s = __builtin_sinf(x);
    c = __builtin_cosf(x);
  }
#endif
  /// Inline, <= 2.1 ulp (lieact/scalar/fast_math.hpp; atan2(+-inf, +-inf) is NaN).
  static float atan2(float y, float x) noexcept { return fast_math::atan2(y, x); }
  static float acos(float x) noexcept { return __builtin_acosf(x); }
  static float asin(float x) noexcept { return __builtin_asinf(x); }
  static float abs(float x) noexcept { return __builtin_fabsf(x); }
  static bool isfinite(float x) noexcept { return __builtin_isfinite(x); }
  static constexpr double to_double(float x) noexcept { return static_cast<double>(x); }
  static constexpr float from_double(double x) noexcept { return static_cast<float>(x); }
};

}  // namespace lieact
