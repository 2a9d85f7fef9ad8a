#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// SE(3) exp, log and adjoint action for bounded scalars (Fixed), reached from SE3<S> in
/// lieact/lie/se3.hpp (which includes this header): each entry of a translation is one fused
/// sum of four products (ScalarTraits<S>::dot3 / dot4: one rounding, no partial sum
/// saturates). float / double keep the plain forms of se3.hpp.

namespace lieact {

template <typename S>
class SE3;

namespace detail {

/// exp of the twist (w, v): V v = v + b w x v + c w x (w x v) = a v + c w (w . v) + b w x v
/// (1 - c t^2 = a). a v + c w (w . v) = a v_perp + v_par and b w x v are bounded by |v| each,
/// and so are the terms a v and w (c w . v) (|c w| <= 0.32): nothing exceeds max(|v|, 2) (the
/// rotation part) except the final sum, |t| <= |v|. Q28: valid for |v| < 8 - rounding.
/// Each entry of t is one fused sum of four products (one rounding; no partial sum can
/// saturate). -bw is exact (|b w| <= 0.73).
template <typename S>
SE3<S> se3_exp_bounded(const Vec3<S>& w, const Vec3<S>& v) noexcept {
  using T = ScalarTraits<S>;
  const ExpCoefficients<S> k = exp_coefficients_of(w);
  const Vec3<S> cw = k.c * w;
  const Vec3<S> bw = k.b * w;
  const S cwv = T::dot3(cw(0), v(0), cw(1), v(1), cw(2), v(2));
  Vec3<S> t;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int l = (i + 2) % 3;
    t(i) = T::dot4(k.a, v(i), cwv, w(i), bw(j), v(l), -bw(l), v(j));
  }
  return SE3<S>(SO3<S>::from_matrix_unchecked(so3_exp_matrix(w, k)), t);
}

/// log of (R, t): V^-1 t = t - w x t / 2 + d w x (w x t) = h t + d w (w . t) - (w/2) x t,
/// h = 1 - d t^2 = (t/2) cot(t/2). h t + d w (w . t) = h t_perp + t_par is bounded by |t|, its
/// terms too (|d w| <= 1/pi), |(w/2) x t| <= (pi/2) |t|, and the result <= (pi/2) |t|:
/// Q28 valid for |t| <= 5 m (w x t itself would overflow for |t| > 2.5 m).
/// One fused sum of four products per entry; -(w/2) is exact (|w/2| <= pi/2).
template <typename S>
Twist<S> se3_log_bounded(const So3Log<S>& l, S d, const Vec3<S>& t) noexcept {
  using T = ScalarTraits<S>;
  const Vec3<S> dw = d * l.w;
  const Vec3<S> hw = detail::lit<S>(0.5) * l.w;
  const S dwt = T::dot3(dw(0), t(0), dw(1), t(1), dw(2), t(2));
  Twist<S> x;
  x.template head<3>() = l.w;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const int m = (i + 2) % 3;
    x(3 + i) = T::dot4(l.half_cot, t(i), dwt, l.w(i), -hw(j), t(m), hw(m), t(j));
  }
  return x;
}

/// Ad(T) x = (R w, R v + t x R w), the products fused.
template <typename S>
Twist<S> se3_adjoint_times_bounded(const Mat3<S>& r, const Vec3<S>& t, const Twist<S>& x) noexcept {
  Twist<S> y;
  const Vec3<S> rw = fused_mat3_vec(r, Vec3<S>(x.template head<3>()));
  y.template head<3>() = rw;
  y.template tail<3>() = fused_mat3_vec(r, Vec3<S>(x.template tail<3>())) + cross(t, rw);
  return y;
}

}  // namespace detail
}  // namespace lieact
