#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/types.hpp>

/// Left and right Jacobians of SO(3) and SE(3) and their inverses, (w, v) order.
///
/// Left Jacobian: exp(x + dx) = exp(J_l(x) dx) exp(x) + O(dx^2);
/// right Jacobian: exp(x + dx) = exp(x) exp(J_r(x) dx) + O(dx^2); J_r(x) = J_l(-x).
/// SO(3): J_l(w) = I + b W + c W^2 (the V of eq. 3.39), J_l^-1 = I - W/2 + d W^2 (eq. 3.32).
/// SE(3) in (w, v) order: J_l = [[J, 0], [Q, J]], J_l^-1 = [[J^-1, 0], [-J^-1 Q J^-1, J^-1]],
/// with Q(v, w) = V/2 + c1 (WV + VW + WVW) + c2 (WWV + VWW - 3WVW) + c3 (WVWW + WWVW),
/// V = hat(v), c1 = (t - sin t)/t^3, c2 = (t^2/2 + cos t - 1)/t^4,
/// c3 = (2t - 3 sin t + t cos t)/(2 t^5) (Barfoot, State Estimation for Robotics, eq. 7.86).
/// The inverses are valid for |w| < 2 pi.
///
/// Bounded scalars (Fixed; ScalarTraits<S>::bounded) never form W^2, W^3 or t^5: with
/// s = 1 below t = |w| = 1 and s = t above, x = w / s, X = hat(x) (|x| <= 1), they evaluate
///   J_l    = a I + (b s) X + (c s^2) x x^T                 (c t^2 = 1 - a),
///   J_l^-1 = h I - (s/2) X + (d s^2) x x^T                 (d t^2 = 1 - h, h = (t/2) cot(t/2)),
///   Q      = V/2 + c1 s (XV + VX) + (c1 s^2 - 3 c2 s^2) XVX + c2 s^2 (XXV + VXX)
///            + c3 s^3 (XVXX + XXVX),
/// with c1 t^2 = 1 - a, c2 t^2 = 1/2 - b, c3 t^3 = (1 - 3a/2 + cos(t)/2) / t; below t = 1 the
/// coefficients come from their Taylor series to t^8 (truncation < 0.2 LSB of Q28 at t = 1),
/// above it from one sincos(t/2) (absolute errors ~1-2 LSB / t^2 <= 2 LSB). Q28 envelope
/// (docs/fixed_point.md): J_l any |w| < 8; J_l^-1 |w| <= 5 (h -> -inf at 2 pi); the SE3
/// blocks |w| <= pi and |v| < 4 m (X V + V X reaches 2 |v|; measured |Q| <= 0.5 |v|,
/// |J^-1 Q J^-1| <= 0.79 |v| entry-wise, 2.1 |v| for |w| up to 4.5). The overloads
/// taking a FixedStatus& report saturation outside it.

namespace lieact {

namespace detail {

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
Mat3<S> so3_jacobian_from(const Vec3<S>& w, S b, S c) noexcept {
  const Mat3<S> wh = hat(w);
  return Mat3<S>(Mat3<S>::Identity() + b * wh + c * (wh * wh));
}

template <typename S>
Mat3<S> so3_jacobian_inverse_from(const Vec3<S>& w, S half) noexcept {
  using T = ScalarTraits<S>;
  const S theta_sq = w.squaredNorm();
  const ExpCoefficients<S> k = exp_coefficients(theta_sq);
  const S theta = T::sqrt(theta_sq);
  const S d = log_v_inverse_coefficient(theta, k.a * theta, k.cos);
  const Mat3<S> wh = hat(w);
  return Mat3<S>(Mat3<S>::Identity() + half * wh + d * (wh * wh));
}

template <typename S>
Mat3<S> se3_q(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  using T = ScalarTraits<S>;
  constexpr S tau = T::series_threshold();
  const S t2 = w.squaredNorm();
  const ExpCoefficients<S> k = exp_coefficients(t2);
  S c2;
  S c3;
  if (t2 < tau * tau) {
    c2 = detail::lit<S>(1.0 / 24.0) - t2 * (detail::lit<S>(1.0 / 720.0) - t2 * detail::lit<S>(1.0 / 40320.0));
    c3 = detail::lit<S>(1.0 / 120.0) - t2 * (detail::lit<S>(1.0 / 2520.0) - t2 * detail::lit<S>(1.0 / 120960.0));
  } else {
    const S t = k.theta;
    const S sin_t = k.a * t;
    c2 = (detail::lit<S>(0.5) - k.b) / t2;
    c3 = (S(2) * t - S(3) * sin_t + t * k.cos) / (S(2) * t2 * t2 * t);
  }
  const Mat3<S> wh = hat(w);
  const Mat3<S> vh = hat(v);
  const Mat3<S> wv = wh * vh;
  const Mat3<S> vw = vh * wh;
  const Mat3<S> wvw = wv * wh;
  const Mat3<S> wwv = wh * wv;
  const Mat3<S> vww = vw * wh;
  return Mat3<S>(detail::lit<S>(0.5) * vh + k.c * (wv + vw + wvw) + c2 * (wwv + vww - S(3) * wvw) +
                 c3 * (Mat3<S>(wvw * wh) + Mat3<S>(wh * wvw)));
}

template <typename S>
Mat6<S> se3_left_jacobian_of(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const ScaledJacobianCoefficients<S> k = scaled_jacobian_coefficients(w);
    const Mat3<S> j = diag_skew_outer(k.x, k.a, k.kb, k.kc);
    Mat6<S> out;
    out.template topLeftCorner<3, 3>() = j;
    out.template topRightCorner<3, 3>().setZero();
    out.template bottomLeftCorner<3, 3>() = se3_q_scaled(k, v);
    out.template bottomRightCorner<3, 3>() = j;
    return out;
  }
  const ExpCoefficients<S> k = exp_coefficients(w.squaredNorm());
  const Mat3<S> j = so3_jacobian_from(w, k.b, k.c);
  Mat6<S> out;
  out.template topLeftCorner<3, 3>() = j;
  out.template topRightCorner<3, 3>().setZero();
  out.template bottomLeftCorner<3, 3>() = se3_q(w, v);
  out.template bottomRightCorner<3, 3>() = j;
  return out;
}

template <typename S>
Mat6<S> se3_left_jacobian_inverse_of(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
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
  const Mat3<S> ji = so3_jacobian_inverse_from(w, S(-0.5));
  Mat6<S> out;
  out.template topLeftCorner<3, 3>() = ji;
  out.template topRightCorner<3, 3>().setZero();
  out.template bottomLeftCorner<3, 3>() = -(ji * se3_q(w, v) * ji);
  out.template bottomRightCorner<3, 3>() = ji;
  return out;
}

}  // namespace detail

template <typename S>
Mat3<S> so3_left_jacobian(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const detail::ScaledJacobianCoefficients<S> k = detail::scaled_jacobian_coefficients(w);
    return detail::diag_skew_outer(k.x, k.a, k.kb, k.kc);
  }
  const detail::ExpCoefficients<S> k = detail::exp_coefficients(w.squaredNorm());
  return detail::so3_jacobian_from(w, k.b, k.c);
}

template <typename S>
Mat3<S> so3_right_jacobian(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const detail::ScaledJacobianCoefficients<S> k = detail::scaled_jacobian_coefficients(w);
    return detail::diag_skew_outer(k.x, k.a, S(-k.kb), k.kc);
  }
  const detail::ExpCoefficients<S> k = detail::exp_coefficients(w.squaredNorm());
  return detail::so3_jacobian_from(Vec3<S>(-w), k.b, k.c);
}

template <typename S>
Mat3<S> so3_left_jacobian_inverse(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const detail::ScaledJacobianCoefficients<S> k = detail::scaled_jacobian_coefficients(w);
    return detail::diag_skew_outer(k.x, k.h, S(-k.half_s), k.kd);
  }
  return detail::so3_jacobian_inverse_from(w, S(-0.5));
}

template <typename S>
Mat3<S> so3_right_jacobian_inverse(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const detail::ScaledJacobianCoefficients<S> k = detail::scaled_jacobian_coefficients(w);
    return detail::diag_skew_outer(k.x, k.h, k.half_s, k.kd);
  }
  return detail::so3_jacobian_inverse_from(w, detail::lit<S>(0.5));
}

/// Fixed point: the same values as the plain forms, and OR into st whether an intermediate
/// that reached the result saturated (the TracedFixed twin, ~2x the cost).
template <typename S>
  requires ScalarTraits<S>::bounded
Mat3<S> so3_left_jacobian(const Vec3<S>& w, FixedStatus& st) noexcept {
  return detail::untraced(so3_left_jacobian(detail::traced(w)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat3<S> so3_right_jacobian(const Vec3<S>& w, FixedStatus& st) noexcept {
  return detail::untraced(so3_right_jacobian(detail::traced(w)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat3<S> so3_left_jacobian_inverse(const Vec3<S>& w, FixedStatus& st) noexcept {
  return detail::untraced(so3_left_jacobian_inverse(detail::traced(w)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat3<S> so3_right_jacobian_inverse(const Vec3<S>& w, FixedStatus& st) noexcept {
  return detail::untraced(so3_right_jacobian_inverse(detail::traced(w)), st);
}

template <typename S>
Mat6<S> se3_left_jacobian(const Twist<S>& x) noexcept {
  return detail::se3_left_jacobian_of(Vec3<S>(x.template head<3>()), Vec3<S>(x.template tail<3>()));
}

template <typename S>
Mat6<S> se3_right_jacobian(const Twist<S>& x) noexcept {
  return detail::se3_left_jacobian_of(Vec3<S>(-x.template head<3>()),
                                      Vec3<S>(-x.template tail<3>()));
}

template <typename S>
Mat6<S> se3_left_jacobian_inverse(const Twist<S>& x) noexcept {
  return detail::se3_left_jacobian_inverse_of(Vec3<S>(x.template head<3>()),
                                              Vec3<S>(x.template tail<3>()));
}

template <typename S>
Mat6<S> se3_right_jacobian_inverse(const Twist<S>& x) noexcept {
  return detail::se3_left_jacobian_inverse_of(Vec3<S>(-x.template head<3>()),
                                              Vec3<S>(-x.template tail<3>()));
}

template <typename S>
  requires ScalarTraits<S>::bounded
Mat6<S> se3_left_jacobian(const Twist<S>& x, FixedStatus& st) noexcept {
  return detail::untraced(se3_left_jacobian(detail::traced(x)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat6<S> se3_right_jacobian(const Twist<S>& x, FixedStatus& st) noexcept {
  return detail::untraced(se3_right_jacobian(detail::traced(x)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat6<S> se3_left_jacobian_inverse(const Twist<S>& x, FixedStatus& st) noexcept {
  return detail::untraced(se3_left_jacobian_inverse(detail::traced(x)), st);
}
template <typename S>
  requires ScalarTraits<S>::bounded
Mat6<S> se3_right_jacobian_inverse(const Twist<S>& x, FixedStatus& st) noexcept {
  return detail::untraced(se3_right_jacobian_inverse(detail::traced(x)), st);
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template Mat3<double> so3_left_jacobian<double>(const Vec3<double>&) noexcept;
extern template Mat3<float> so3_left_jacobian<float>(const Vec3<float>&) noexcept;
extern template Mat3<double> so3_right_jacobian<double>(const Vec3<double>&) noexcept;
extern template Mat3<float> so3_right_jacobian<float>(const Vec3<float>&) noexcept;
extern template Mat3<double> so3_left_jacobian_inverse<double>(const Vec3<double>&) noexcept;
extern template Mat3<float> so3_left_jacobian_inverse<float>(const Vec3<float>&) noexcept;
extern template Mat3<double> so3_right_jacobian_inverse<double>(const Vec3<double>&) noexcept;
extern template Mat3<float> so3_right_jacobian_inverse<float>(const Vec3<float>&) noexcept;
extern template Mat6<double> se3_left_jacobian<double>(const Twist<double>&) noexcept;
extern template Mat6<float> se3_left_jacobian<float>(const Twist<float>&) noexcept;
extern template Mat6<double> se3_right_jacobian<double>(const Twist<double>&) noexcept;
extern template Mat6<float> se3_right_jacobian<float>(const Twist<float>&) noexcept;
extern template Mat6<double> se3_left_jacobian_inverse<double>(const Twist<double>&) noexcept;
extern template Mat6<float> se3_left_jacobian_inverse<float>(const Twist<float>&) noexcept;
extern template Mat6<double> se3_right_jacobian_inverse<double>(const Twist<double>&) noexcept;
extern template Mat6<float> se3_right_jacobian_inverse<float>(const Twist<float>&) noexcept;
// LieFixed (Q28): the plain forms and the status-reporting overloads.
extern template Mat3<LieFixed> so3_left_jacobian<LieFixed>(const Vec3<LieFixed>&) noexcept;
extern template Mat3<LieFixed> so3_right_jacobian<LieFixed>(const Vec3<LieFixed>&) noexcept;
extern template Mat3<LieFixed> so3_left_jacobian_inverse<LieFixed>(const Vec3<LieFixed>&) noexcept;
extern template Mat3<LieFixed> so3_right_jacobian_inverse<LieFixed>(const Vec3<LieFixed>&) noexcept;
extern template Mat6<LieFixed> se3_left_jacobian<LieFixed>(const Twist<LieFixed>&) noexcept;
extern template Mat6<LieFixed> se3_right_jacobian<LieFixed>(const Twist<LieFixed>&) noexcept;
extern template Mat6<LieFixed> se3_left_jacobian_inverse<LieFixed>(const Twist<LieFixed>&) noexcept;
extern template Mat6<LieFixed> se3_right_jacobian_inverse<LieFixed>(const Twist<LieFixed>&) noexcept;
extern template Mat3<LieFixed> so3_left_jacobian<LieFixed>(const Vec3<LieFixed>&, FixedStatus&) noexcept;
extern template Mat3<LieFixed> so3_right_jacobian<LieFixed>(const Vec3<LieFixed>&, FixedStatus&) noexcept;
extern template Mat3<LieFixed> so3_left_jacobian_inverse<LieFixed>(const Vec3<LieFixed>&, FixedStatus&) noexcept;
extern template Mat3<LieFixed> so3_right_jacobian_inverse<LieFixed>(const Vec3<LieFixed>&, FixedStatus&) noexcept;
extern template Mat6<LieFixed> se3_left_jacobian<LieFixed>(const Twist<LieFixed>&, FixedStatus&) noexcept;
extern template Mat6<LieFixed> se3_right_jacobian<LieFixed>(const Twist<LieFixed>&, FixedStatus&) noexcept;
extern template Mat6<LieFixed> se3_left_jacobian_inverse<LieFixed>(const Twist<LieFixed>&, FixedStatus&) noexcept;
extern template Mat6<LieFixed> se3_right_jacobian_inverse<LieFixed>(const Twist<LieFixed>&, FixedStatus&) noexcept;
#endif

}  // namespace lieact
