#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/literal.hpp>

/// The SO(3) / SE(3) Jacobians for bounded scalars (Fixed), reached from lieact/lie/jacobians.hpp
/// (which includes this header; its comment gives the scaled forms and the Q28 envelope): no
/// W^2, W^3 or t^5, the coefficients scaled by s = max(1, |w|).

namespace lieact::detail {

/// Bounded scalars: the scaled coefficients of the header comment, from one angle.
template <typename S>
struct ScaledJacobianCoefficients {
  Vec3<S> x;  // w / s, |x| <= 1
  S a;        // J:    diagonal
  S kb;       //       b s (skew part)
  S kc;       //       c s^2 (outer part)
  S h;        // J^-1: diagonal
  S half_s;   //       s / 2 (skew part)
  S kd;       //       d s^2 (outer part)
  S k1;       // Q:    c1 s
  S k1s;      //       c1 s^2
  S k2;       //       c2 s^2
  S k3;       //       c3 s^3
};

template <typename S>
ScaledJacobianCoefficients<S> scaled_jacobian_coefficients(const Vec3<S>& w) noexcept {
  using T = ScalarTraits<S>;
  const S t = norm3(w);
  ScaledJacobianCoefficients<S> k;
  if (t < S(1)) {
    // Horner in t^2 (<= 1); a = 1 - t^2 c1, b = 1/2 - t^2 c2, h = 1 - t^2 d.
    const S t2 = t * t;
    const S c1 = detail::lit<S>(1.0 / 6.0) -
                 t2 * (detail::lit<S>(1.0 / 120.0) -
                       t2 * (detail::lit<S>(1.0 / 5040.0) - t2 * (detail::lit<S>(1.0 / 362880.0) - t2 * detail::lit<S>(1.0 / 39916800.0))));
    const S c2 = detail::lit<S>(1.0 / 24.0) -
                 t2 * (detail::lit<S>(1.0 / 720.0) -
                       t2 * (detail::lit<S>(1.0 / 40320.0) - t2 * (detail::lit<S>(1.0 / 3628800.0) - t2 * detail::lit<S>(1.0 / 479001600.0))));
    const S c3 = detail::lit<S>(1.0 / 120.0) -
                 t2 * (detail::lit<S>(1.0 / 2520.0) -
                       t2 * (detail::lit<S>(1.0 / 120960.0) - t2 * (detail::lit<S>(1.0 / 9979200.0) - t2 * detail::lit<S>(1.0 / 1245404160.0))));
    const S d = detail::lit<S>(1.0 / 12.0) +
                t2 * (detail::lit<S>(1.0 / 720.0) +
                      t2 * (detail::lit<S>(1.0 / 30240.0) + t2 * (detail::lit<S>(1.0 / 1209600.0) + t2 * detail::lit<S>(1.0 / 47900160.0))));
    k.x = w;
    k.a = S(1) - t2 * c1;
    k.kb = detail::lit<S>(0.5) - t2 * c2;
    k.kc = c1;
    k.h = S(1) - t2 * d;
    k.half_s = detail::lit<S>(0.5);
    k.kd = d;
    k.k1 = c1;
    k.k1s = c1;
    k.k2 = c2;
    k.k3 = c3;
    return k;
  }
  const S half = detail::lit<S>(0.5) * t;
  S sh;
  S ch;
  T::sincos(half, sh, ch);
  const S sin_t = S(2) * sh * ch;
  const S cos_t = (ch - sh) * (ch + sh);
  const S one_minus_cos_over_t = sh * sh / half;  // (1 - cos t) / t = b t
  k.x = Vec3<S>(w(0) / t, w(1) / t, w(2) / t);
  k.a = sin_t / t;
  k.kb = one_minus_cos_over_t;
  k.kc = S(1) - k.a;
  k.h = half * ch / sh;
  k.half_s = half;
  k.kd = S(1) - k.h;
  k.k1 = (S(1) - k.a) / t;
  k.k1s = S(1) - k.a;
  k.k2 = detail::lit<S>(0.5) - one_minus_cos_over_t / t;
  k.k3 = (S(1) - detail::lit<S>(1.5) * k.a + detail::lit<S>(0.5) * cos_t) / t;
  return k;
}

/// diag I + skew hat(x) + outer x x^T.
template <typename S>
Mat3<S> diag_skew_outer(const Vec3<S>& x, S diag, S skew, S outer) noexcept {
  const Vec3<S> sx = skew * x;
  const Vec3<S> ox = outer * x;
  Mat3<S> m;
  m << diag + ox(0) * x(0), ox(0) * x(1) - sx(2), ox(0) * x(2) + sx(1),  //
      ox(1) * x(0) + sx(2), diag + ox(1) * x(1), ox(1) * x(2) - sx(0),   //
      ox(2) * x(0) - sx(1), ox(2) * x(1) + sx(0), diag + ox(2) * x(2);
  return m;
}

/// Q(v, w) from the scaled coefficients (bounded scalars; see the header comment).
template <typename S>
Mat3<S> se3_q_scaled(const ScaledJacobianCoefficients<S>& k, const Vec3<S>& v) noexcept {
  const Mat3<S> xh = hat(k.x);
  const Mat3<S> vh = hat(v);
  const Mat3<S> xv = xh * vh;
  const Mat3<S> vx = vh * xh;
  const Mat3<S> xvx = xv * xh;
  const Mat3<S> xxv = xh * xv;
  const Mat3<S> vxx = vx * xh;
  const Mat3<S> xvxx = xvx * xh;
  const Mat3<S> xxvx = xh * xvx;
  return Mat3<S>(detail::lit<S>(0.5) * vh + k.k1 * Mat3<S>(xv + vx) + (k.k1s - S(3) * k.k2) * xvx +
                 k.k2 * Mat3<S>(xxv + vxx) + k.k3 * Mat3<S>(xvxx + xxvx));
}

template <typename S>
Mat3<S> so3_left_jacobian_bounded(const Vec3<S>& w) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  return diag_skew_outer(k.x, k.a, k.kb, k.kc);
}

template <typename S>
Mat3<S> so3_right_jacobian_bounded(const Vec3<S>& w) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  return diag_skew_outer(k.x, k.a, S(-k.kb), k.kc);
}

template <typename S>
Mat3<S> so3_left_jacobian_inverse_bounded(const Vec3<S>& w) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  return diag_skew_outer(k.x, k.h, S(-k.half_s), k.kd);
}

template <typename S>
Mat3<S> so3_right_jacobian_inverse_bounded(const Vec3<S>& w) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  return diag_skew_outer(k.x, k.h, k.half_s, k.kd);
}

/// [[J, 0], [Q, J]] in (w, v) order.
template <typename S>
Mat6<S> se3_left_jacobian_bounded(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  const Mat3<S> j = diag_skew_outer(k.x, k.a, k.kb, k.kc);
  Mat6<S> out;
  out.template topLeftCorner<3, 3>() = j;
  out.template topRightCorner<3, 3>().setZero();
  out.template bottomLeftCorner<3, 3>() = se3_q_scaled(k, v);
  out.template bottomRightCorner<3, 3>() = j;
  return out;
}

/// [[J^-1, 0], [-J^-1 Q J^-1, J^-1]] in (w, v) order.
template <typename S>
Mat6<S> se3_left_jacobian_inverse_bounded(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
  const Mat3<S> ji = diag_skew_outer(k.x, k.h, S(-k.half_s), k.kd);
  const Mat3<S> jq = ji * se3_q_scaled(k, v);
  Mat6<S> out;
  out.template topLeftCorner<3, 3>() = ji;
  out.template topRightCorner<3, 3>().setZero();
  out.template bottomLeftCorner<3, 3>() = -(jq * ji);
  out.template bottomRightCorner<3, 3>() = ji;
  return out;
}

}  // namespace lieact::detail
