#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/detail/bounded_jacobians.hpp>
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
    return se3_left_jacobian_bounded(w, v);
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
    return se3_left_jacobian_inverse_bounded(w, v);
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
    return detail::so3_left_jacobian_bounded(w);
  }
  const detail::ExpCoefficients<S> k = detail::exp_coefficients(w.squaredNorm());
  return detail::so3_jacobian_from(w, k.b, k.c);
}

template <typename S>
Mat3<S> so3_right_jacobian(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::so3_right_jacobian_bounded(w);
  }
  const detail::ExpCoefficients<S> k = detail::exp_coefficients(w.squaredNorm());
  return detail::so3_jacobian_from(Vec3<S>(-w), k.b, k.c);
}

template <typename S>
Mat3<S> so3_left_jacobian_inverse(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::so3_left_jacobian_inverse_bounded(w);
  }
  return detail::so3_jacobian_inverse_from(w, S(-0.5));
}

template <typename S>
Mat3<S> so3_right_jacobian_inverse(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::so3_right_jacobian_inverse_bounded(w);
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
