#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_so2.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/types.hpp>

/// SO(2), stored as the unit complex number (cos theta, sin theta). Counter-clockwise
/// convention R = [[cos, -sin], [sin, cos]] (eq. 2.22/3.26, corrected, appendix A.14/A.39).

namespace lieact {

template <typename S>
class SO2 {
 public:
  using Scalar = S;
  using Tangent = Eigen::Matrix<S, 1, 1>;
  using MatrixType = Mat2<S>;
  static constexpr int DoF = 1;

  SO2() noexcept : c_(S(1)), s_(S(0)) {}

  static SO2 identity() noexcept { return SO2(); }
  /// exp(hat2(theta)); non-finite theta gives the identity.
  static SO2 exp(S theta) noexcept {
    using T = ScalarTraits<S>;
    if (!T::isfinite(theta)) return SO2();
    S s;
    S c;
    T::sincos(theta, s, c);
    return SO2(c, s);
  }
  static SO2 exp(const Tangent& x) noexcept { return exp(x(0)); }
  static Result<SO2, LieError> exp_checked(S theta) noexcept {
    if (!ScalarTraits<S>::isfinite(theta)) return {SO2(), LieError::NonFinite};
    return {exp(theta), LieError::None};
  }
  /// Nearest rotation: normalises (m00 + m11, m10 - m01); a zero or non-finite result gives
  /// the identity.
  static SO2 from_matrix(const Mat2<S>& m) noexcept {
    return from_complex_normalized(m(0, 0) + m(1, 1), m(1, 0) - m(0, 1));
  }
  /// NonFinite; NotOrthonormal if max |M^T M - I| > tol or det M <= 0.
  static Result<SO2, LieError> from_matrix_checked(const Mat2<S>& m, S tol) noexcept {
    using T = ScalarTraits<S>;
    if (!detail::all_finite(m)) return {SO2(), LieError::NonFinite};
    if (!(tol >= S(0))) return {SO2(), LieError::BadArgument};
    const Mat2<S> e = m.transpose() * m - Mat2<S>::Identity();
    const bool bad = T::abs(e(0, 0)) > tol || T::abs(e(0, 1)) > tol || T::abs(e(1, 1)) > tol ||
                     !(m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) > S(0));
    if (bad) return {SO2(), LieError::NotOrthonormal};
    return {from_matrix(m), LieError::None};
  }
  /// Divides by |(c, s)|; a zero or non-finite (c, s) gives the identity. Bounded scalars
  /// (Fixed): |(c, s)| by hypot3, any representable (c, s) != 0 (detail/bounded_so2.hpp).
  static SO2 from_complex_normalized(S c, S s) noexcept {
    using T = ScalarTraits<S>;
    if constexpr (T::bounded) return detail::so2_normalized_bounded(c, s);
    const S n2 = c * c + s * s;
    if (!T::isfinite(n2) || !(n2 > S(0))) return SO2();
    const S inv = S(1) / T::sqrt(n2);
    return SO2(c * inv, s * inv);
  }
  /// Trusts c^2 + s^2 = 1.
  static SO2 from_complex_unchecked(S c, S s) noexcept { return SO2(c, s); }

  /// Angle in [-pi, pi].
  S angle() const noexcept { return ScalarTraits<S>::atan2(s_, c_); }
  Tangent log() const noexcept { return Tangent(angle()); }
  S cos() const noexcept { return c_; }
  S sin() const noexcept { return s_; }

  Mat2<S> matrix() const noexcept {
    Mat2<S> m;
    m << c_, -s_, s_, c_;
    return m;
  }
  SO2 inverse() const noexcept { return SO2(c_, -s_); }
  SO2 operator*(const SO2& o) const noexcept {
    return SO2(c_ * o.c_ - s_ * o.s_, s_ * o.c_ + c_ * o.s_);
  }
  Vec2<S> act(const Vec2<S>& p) const noexcept {
    return Vec2<S>(c_ * p(0) - s_ * p(1), s_ * p(0) + c_ * p(1));
  }
  Vec2<S> operator*(const Vec2<S>& p) const noexcept { return act(p); }
  /// Ad = 1 (SO(2) is commutative).
  Eigen::Matrix<S, 1, 1> adjoint() const noexcept { return Eigen::Matrix<S, 1, 1>(S(1)); }
  SO2 normalized() const noexcept { return from_complex_normalized(c_, s_); }

  template <typename T>
  SO2<T> cast() const noexcept {
    return SO2<T>::from_complex_unchecked(T(c_), T(s_));
  }

 private:
  SO2(S c, S s) noexcept : c_(c), s_(s) {}

  S c_;
  S s_;
};

using SO2d = SO2<double>;
using SO2f = SO2<float>;
/// Fixed point (Q28): every member is range safe for a unit complex number; act(p) for
/// |p| < 8 (docs/fixed_point.md, "The rest of the Lie room").
using SO2fx = SO2<LieFixed>;
using SO2q = SO2fx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class SO2<double>;
extern template class SO2<float>;
extern template class SO2<LieFixed>;
#endif

}  // namespace lieact
