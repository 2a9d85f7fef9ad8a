#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/traits.hpp>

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

/// Fused sums of products for bounded scalars: ScalarTraits<S>::dot3 / dot4 form the exact
/// sum in a wide accumulator and round and saturate once (Fixed: int64), so every entry of a
/// 3x3 product or a matrix-vector product costs one rounding instead of three roundings and
/// five saturations, and no partial sum can saturate. Only the bounded branches use them
/// (float and double keep Eigen's products, bit for bit).
template <typename S>
Eigen::Matrix<S, 3, 3> fused_mat3_mul(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 3>& b) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 3> m;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) m(i, j) = T::dot3(a(i, 0), b(0, j), a(i, 1), b(1, j), a(i, 2), b(2, j));
  return m;
}
/// a v.
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3_vec(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot3(a(i, 0), v(0), a(i, 1), v(1), a(i, 2), v(2));
  return r;
}
/// a^T v.
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3t_vec(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot3(a(0, i), v(0), a(1, i), v(1), a(2, i), v(2));
  return r;
}
/// a v + t, t entering the same exact sum (t_i * 1 is exact).
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3_vec_add(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v,
                                          const Eigen::Matrix<S, 3, 1>& t) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot4(a(i, 0), v(0), a(i, 1), v(1), a(i, 2), v(2), t(i), S(1));
  return r;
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

/// The exp coefficients of the rotation vector w (angle t = |w|).
/// float/double: exp_coefficients(|w|^2). Bounded scalars never form t^2 or t^3 outside the
/// series branch (Q28: t^2 > 8 for t > 2.83): t = norm3(w), c = ((t - sin t)/t)/t/t, so every
/// intermediate is at most max(t, 2); valid for any t in range (Q28: |w| < 8).
/// Absolute errors (Q28, t >= series threshold): a, b, cos a few LSB; c up to ~4 LSB / t^2,
/// which c multiplies by W^2 (size t^2) again, so V v keeps a few LSB of |v|.
template <typename S>
ExpCoefficients<S> exp_coefficients_of(const Eigen::Matrix<S, 3, 1>& w) noexcept {
  using T = ScalarTraits<S>;
  if constexpr (!T::bounded) {
    return exp_coefficients(w.squaredNorm());
  } else {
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
