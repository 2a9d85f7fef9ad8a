#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact/lie/detail/fused_products.hpp>

#include <Eigen/Core>

/// Scalar coefficient functions of the closed-form exp / log (thesis eq. 3.32, 3.37, 3.39),
/// evaluated in cancellation-free forms (eq. 3.27, 3.32, 3.39, corrected). Below
/// ScalarTraits<S>::series_threshold() each uses its Taylor series up to t^4, whose truncation
/// error is below epsilon there.

namespace lieact::detail {

/// Coefficients of the so(3)/se(3) exponential at angle t = |w|:
///   a = sin t / t, b = (1 - cos t) / t^2, c = (t - sin t) / t^3, cos = cos t,
/// so R = I + a W + b W^2 (eq. 3.37) and V = I + b W + c W^2 (eq. 3.39).
/// b uses 1 - cos t = 2 sin^2(t/2) (no cancellation); one sincos of t/2 gives everything.
template <typename S>
struct ExpCoefficients {
  S a;
  S b;
  S c;
  S cos;
  S theta;
};

template <typename S>
ExpCoefficients<S> exp_coefficients(S theta_sq) noexcept {
  using T = ScalarTraits<S>;
  constexpr S tau = T::series_threshold();
  ExpCoefficients<S> k;
  if (theta_sq < tau * tau) {
    const S t2 = theta_sq;
    k.a = S(1) - t2 * (detail::lit<S>(1.0 / 6.0) - t2 * detail::lit<S>(1.0 / 120.0));
    k.b = detail::lit<S>(0.5) - t2 * (detail::lit<S>(1.0 / 24.0) - t2 * detail::lit<S>(1.0 / 720.0));
    k.c = detail::lit<S>(1.0 / 6.0) - t2 * (detail::lit<S>(1.0 / 120.0) - t2 * detail::lit<S>(1.0 / 5040.0));
    k.cos = S(1) - t2 * k.b;
    k.theta = T::sqrt(theta_sq);
    return k;
  }
  const S t = T::sqrt(theta_sq);
  const S half = detail::lit<S>(0.5) * t;
  S sh;
  S ch;
  T::sincos(half, sh, ch);
  const S sinc_half = sh / half;
  const S sin_t = S(2) * sh * ch;
  k.a = sinc_half * ch;
  k.b = detail::lit<S>(0.5) * sinc_half * sinc_half;
  k.c = (t - sin_t) / (t * theta_sq);
  k.cos = (ch - sh) * (ch + sh);
  k.theta = t;
  return k;
}

/// SE(2) exp coefficients from one sincos of the half angle: s = sin t, c = cos t (from the
/// half angle, no cancellation in 1 - cos t), a = sin t / t, b = (1 - cos t) / t; t != 0.
template <typename S>
[[gnu::always_inline]] inline void se2_exp_half_angle(S theta, S& c, S& s, S& a, S& b) noexcept {
  using T = ScalarTraits<S>;
  const S half = detail::lit<S>(0.5) * theta;
  S sh;
  S ch;
  T::sincos(half, sh, ch);
  s = S(2) * sh * ch;
  c = (ch - sh) * (ch + sh);
  a = s / theta;
  b = S(2) * sh * sh / theta;
}

/// sqrt(x^2 + y^2 + z^2): for bounded scalars (Fixed) ScalarTraits::hypot3, which neither
/// overflows for |w| up to the range nor loses small vectors; otherwise sqrt(squaredNorm).
template <typename S>
S norm3(const Eigen::Matrix<S, 3, 1>& v) noexcept {
  using T = ScalarTraits<S>;
  if constexpr (T::bounded) {
    return T::hypot3(v(0), v(1), v(2));
  } else {
    return T::sqrt(v.squaredNorm());
  }
}

/// Bounded scalars (Fixed): the exp coefficients of the rotation vector w without t^2 or t^3
/// outside the series branch (Q28: t^2 > 8 for t > 2.83): t = norm3(w), c = ((t - sin t)/t)/t/t,
/// so every intermediate is at most max(t, 2); valid for any t in range (Q28: |w| < 8).
/// Absolute errors (Q28, t >= series threshold): a, b, cos a few LSB; c up to ~4 LSB / t^2,
/// which c multiplies by W^2 (size t^2) again, so V v keeps a few LSB of |v|.
template <typename S>
ExpCoefficients<S> exp_coefficients_bounded(const Eigen::Matrix<S, 3, 1>& w) noexcept {
  using T = ScalarTraits<S>;
  constexpr S tau = T::series_threshold();
  const S t = norm3(w);
  ExpCoefficients<S> k;
  k.theta = t;
  if (t < tau) {
    const S t2 = t * t;
    k.a = S(1) - t2 * (detail::lit<S>(1.0 / 6.0) - t2 * detail::lit<S>(1.0 / 120.0));
    k.b = detail::lit<S>(0.5) - t2 * (detail::lit<S>(1.0 / 24.0) - t2 * detail::lit<S>(1.0 / 720.0));
    k.c = detail::lit<S>(1.0 / 6.0) - t2 * (detail::lit<S>(1.0 / 120.0) - t2 * detail::lit<S>(1.0 / 5040.0));
    k.cos = S(1) - t2 * k.b;
    return k;
  }
  const S half = detail::lit<S>(0.5) * t;
  S sh;
  S ch;
  T::sincos(half, sh, ch);
  const S sinc_half = sh / half;
  const S sin_t = S(2) * sh * ch;
  k.a = sinc_half * ch;
  k.b = detail::lit<S>(0.5) * sinc_half * sinc_half;
  k.c = ((t - sin_t) / t) / t / t;
  k.cos = (ch - sh) * (ch + sh);
  return k;
}

/// The exp coefficients of the rotation vector w (angle t = |w|): exp_coefficients(|w|^2) for
/// float/double, exp_coefficients_bounded(w) for bounded scalars.
template <typename S>
ExpCoefficients<S> exp_coefficients_of(const Eigen::Matrix<S, 3, 1>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return exp_coefficients_bounded(w);
  } else {
    return exp_coefficients(w.squaredNorm());
  }
}

/// (t/2) cot(t/2) from s = sin t, c = cos t (any common positive scale), cancellation free on
/// [0, pi]: (t/2) (1 + c) / s for c > 0, (t/2) s / (1 - c) otherwise. Requires t > 0.
template <typename S>
S half_cot_half(S theta, S s, S c) noexcept {
  if (c > S(0)) return detail::lit<S>(0.5) * theta * (S(1) + c) / s;
  return detail::lit<S>(0.5) * theta * s / (S(1) - c);
}

/// Coefficient of W^2 in V^-1 = I - W/2 + d W^2 (eq. 3.32, corrected):
///   d = (1 - t sin t / (2 (1 - cos t))) / t^2 = (1 - (t/2) cot(t/2)) / t^2,
/// series 1/12 + t^2/720 + t^4/30240 near 0; finite (1/pi^2) at t = pi.
/// The same from h = (t/2) cot(t/2) already at hand (e.g. So3Log::half_cot).
/// Bounded scalars divide by t twice (t^2 > 8 in Q28 for t > 2.83).
template <typename S>
S log_v_inverse_coefficient_from_half_cot(S theta, S h) noexcept {
  constexpr S tau = ScalarTraits<S>::series_threshold();
  if (theta < tau) {
    const S t2 = theta * theta;
    return detail::lit<S>(1.0 / 12.0) + t2 * (detail::lit<S>(1.0 / 720.0) + t2 * detail::lit<S>(1.0 / 30240.0));
  }
  if constexpr (ScalarTraits<S>::bounded) {
    return ((S(1) - h) / theta) / theta;
  } else {
    return (S(1) - h) / (theta * theta);
  }
}

template <typename S>
S log_v_inverse_coefficient(S theta, S s, S c) noexcept {
  constexpr S tau = ScalarTraits<S>::series_threshold();
  if (theta < tau) return log_v_inverse_coefficient_from_half_cot(theta, S(1));
  return log_v_inverse_coefficient_from_half_cot(theta, half_cot_half(theta, s, c));
}

/// x / sin x with the series 1 + x^2/6 + 7x^4/360 + 31x^6/15120 below the threshold.
template <typename S>
S x_over_sin_x(S x, S sin_x) noexcept {
  constexpr S tau = ScalarTraits<S>::series_threshold();
  if (x < tau) {
    const S x2 = x * x;
    return S(1) + x2 * (detail::lit<S>(1.0 / 6.0) + x2 * (detail::lit<S>(7.0 / 360.0) + x2 * detail::lit<S>(31.0 / 15120.0)));
  }
  return x / sin_x;
}

}  // namespace lieact::detail
