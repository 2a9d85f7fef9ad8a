#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/detail/bounded_se2.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/types.hpp>

/// SE(2), stored as (SO2, Vec2 t); tangent Twist2 = (w, vx, vy).
///
/// With J = [[0,-1],[1,0]]: exp gives t = V v, V = (sin t / t) I + ((1 - cos t) / t) J;
/// log uses V^-1 = (t/2) cot(t/2) I - (t/2) J, finite on the whole range [-pi, pi].

namespace lieact {

template <typename S>
class SE2 {
 public:
  using Scalar = S;
  using Tangent = Twist2<S>;
  using MatrixType = Mat3<S>;
  static constexpr int DoF = 3;

  SE2() noexcept : r_(), t_(Vec2<S>::Zero()) {}
  SE2(const SO2<S>& r, const Vec2<S>& t) noexcept : r_(r), t_(t) {}

  static SE2 identity() noexcept { return SE2(); }
  /// Non-finite input gives the identity.
  static SE2 exp(const Twist2<S>& x) noexcept;
  static Result<SE2, LieError> exp_checked(const Twist2<S>& x) noexcept {
    if (!detail::all_finite(x)) return {SE2(), LieError::NonFinite};
    return {exp(x), LieError::None};
  }
  /// Rotation = nearest rotation of the top-left 2x2, translation = last column, bottom row
  /// ignored; non-finite input gives the identity.
  static SE2 from_matrix(const Mat3<S>& m) noexcept {
    if (!detail::all_finite(m)) return SE2();
    return SE2(SO2<S>::from_matrix(m.template topLeftCorner<2, 2>()),
               Vec2<S>(m(0, 2), m(1, 2)));
  }
  static Result<SE2, LieError> from_matrix_checked(const Mat3<S>& m, S tol) noexcept {
    using T = ScalarTraits<S>;
    if (!detail::all_finite(m)) return {SE2(), LieError::NonFinite};
    if (!(tol >= S(0))) return {SE2(), LieError::BadArgument};
    const Result<SO2<S>, LieError> r = SO2<S>::from_matrix_checked(m.template topLeftCorner<2, 2>(), tol);
    if (!r) return {SE2(), r.error};
    if (T::abs(m(2, 0)) > tol || T::abs(m(2, 1)) > tol || T::abs(m(2, 2) - S(1)) > tol)
      return {SE2(), LieError::NotRigid};
    return {SE2(r.value, Vec2<S>(m(0, 2), m(1, 2))), LieError::None};
  }
  static SE2 from_rotation_translation_unchecked(S c, S s, const Vec2<S>& t) noexcept {
    return SE2(SO2<S>::from_complex_unchecked(c, s), t);
  }

  /// (w, v) with w in [-pi, pi].
  Twist2<S> log() const noexcept;

  /// Fixed point: the same values as exp / log / inverse / * / act, and OR into st whether
  /// an intermediate that reached the result saturated (SE2<TracedFixed> twin, ~2x the cost).
  /// Q28 envelope: exp |v| < 8 (|t| <= |v|), log |t| <= 5 m (|v| <= (pi/2) |t|), compose and
  /// act while R t' + t, R p + t stay in range.
  static SE2 exp(const Twist2<S>& x, FixedStatus& st) noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(SE2<Tr>::exp(detail::traced(x)), st);
  }
  Twist2<S> log(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).log(), st);
  }
  SE2 inverse(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    // The operations of inverse() in the traced scalar, written out: the SE2<TracedFixed>
    // round trip (as compose uses) is miscompiled here by GCC 12 -O2 (x86-64: translation 0
    // when the whole lie_fixed.cpp is instantiated in one TU; clang and -O1 are right).
    const Tr c(r_.cos());
    const Tr ms = -Tr(r_.sin());
    const Tr x(t_(0));
    const Tr y(t_(1));
    const Tr ix = -(c * x - ms * y);
    const Tr iy = -(ms * x + c * y);
    return from_rotation_translation_unchecked(
        detail::untraced_scalar(c, st), detail::untraced_scalar(ms, st),
        Vec2<S>(detail::untraced_scalar(ix, st), detail::untraced_scalar(iy, st)));
  }
  SE2 compose(const SE2& o, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(traced(*this) * traced(o), st);
  }
  Vec2<S> act(const Vec2<S>& p, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).act(detail::traced(p)), st);
  }

  Mat3<S> matrix() const noexcept {
    Mat3<S> m = Mat3<S>::Identity();
    m.template topLeftCorner<2, 2>() = r_.matrix();
    m(0, 2) = t_(0);
    m(1, 2) = t_(1);
    return m;
  }
  const SO2<S>& rotation() const noexcept { return r_; }
  const SO2<S>& so2() const noexcept { return r_; }
  const Vec2<S>& translation() const noexcept { return t_; }

  SE2 inverse() const noexcept {
    const SO2<S> ri = r_.inverse();
    return SE2(ri, Vec2<S>(-ri.act(t_)));
  }
  SE2 operator*(const SE2& o) const noexcept { return SE2(r_ * o.r_, Vec2<S>(r_.act(o.t_) + t_)); }
  Vec2<S> act(const Vec2<S>& p) const noexcept { return r_.act(p) + t_; }
  Vec2<S> operator*(const Vec2<S>& p) const noexcept { return act(p); }
  /// Ad(T) for (w, vx, vy): [[1, 0, 0], [t_y, R], [-t_x, R]] (first column = -J t).
  Mat3<S> adjoint() const noexcept {
    Mat3<S> a = Mat3<S>::Zero();
    a(0, 0) = S(1);
    a(1, 0) = t_(1);
    a(2, 0) = -t_(0);
    a.template bottomRightCorner<2, 2>() = r_.matrix();
    return a;
  }
  SE2 normalized() const noexcept { return SE2(r_.normalized(), t_); }

  template <typename T>
  SE2<T> cast() const noexcept {
    return SE2<T>(r_.template cast<T>(), t_.template cast<T>());
  }

 private:
  template <typename U>
  friend class SE2;
  using Tr = typename detail::Traced<S>::type;
  static SE2<Tr> traced(const SE2& a) noexcept {
    return SE2<Tr>::from_rotation_translation_unchecked(Tr(a.r_.cos()), Tr(a.r_.sin()),
                                                        detail::traced(a.t_));
  }
  static SE2 untraced(const SE2<Tr>& a, FixedStatus& st) noexcept {
    const S c = detail::untraced_scalar(a.rotation().cos(), st);
    const S s = detail::untraced_scalar(a.rotation().sin(), st);
    return from_rotation_translation_unchecked(c, s, detail::untraced(a.translation(), st));
  }

  SO2<S> r_;
  Vec2<S> t_;
};

template <typename S>
SE2<S> SE2<S>::exp(const Twist2<S>& x) noexcept {
  using T = ScalarTraits<S>;
  // Bounded scalars: |theta| decides, series to t^10 below 1 (detail/bounded_se2.hpp).
  if constexpr (T::bounded) return detail::se2_exp_bounded(x);
  const S theta = x(0);
  constexpr S tau = T::series_threshold();
  S c;
  S s;
  S a;  // sin t / t
  S b;  // (1 - cos t) / t
  if (!T::isfinite(x(0) + x(1) + x(2))) return SE2();
  if (theta * theta < tau * tau) {
    const S t2 = theta * theta;
    a = S(1) - t2 * (detail::lit<S>(1.0 / 6.0) - t2 * detail::lit<S>(1.0 / 120.0));
    b = theta * (detail::lit<S>(0.5) - t2 * (detail::lit<S>(1.0 / 24.0) - t2 * detail::lit<S>(1.0 / 720.0)));
    c = S(1) - theta * b;
    s = theta * a;
  } else {
    detail::se2_exp_half_angle(theta, c, s, a, b);
  }
  const Vec2<S> t(a * x(1) - b * x(2), b * x(1) + a * x(2));
  return SE2(SO2<S>::from_complex_unchecked(c, s), t);
}

template <typename S>
Twist2<S> SE2<S>::log() const noexcept {
  using T = ScalarTraits<S>;
  const S theta = r_.angle();
  const S at = T::abs(theta);
  constexpr S tau = T::series_threshold();
  S alpha;  // (t/2) cot(t/2), even in t
  if (at < tau) {
    const S t2 = theta * theta;
    alpha = S(1) - t2 * (detail::lit<S>(1.0 / 12.0) + t2 * detail::lit<S>(1.0 / 720.0));
  } else {
    alpha = detail::half_cot_half(at, T::abs(r_.sin()), r_.cos());
  }
  const S h = detail::lit<S>(0.5) * theta;
  return Twist2<S>(theta, alpha * t_(0) + h * t_(1), -h * t_(0) + alpha * t_(1));
}

using SE2d = SE2<double>;
using SE2f = SE2<float>;
using SE2fx = SE2<LieFixed>;
using SE2q = SE2fx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class SE2<double>;
extern template class SE2<float>;
extern template class SE2<LieFixed>;
#endif

}  // namespace lieact
