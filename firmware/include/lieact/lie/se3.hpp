#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_se3.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// SE(3) rigid transforms a_T_b, stored as (SO3 R, Vec3 t) (12 scalars): composition is one
/// 3x3 product plus a matrix-vector product, exp / log never form a 4x4 matrix.
///
/// Tangent vectors are Twist<S> in (w, v) order (thesis eq. 3.24, 3.35).

namespace lieact {

template <typename S>
class SE3 {
 public:
  using Scalar = S;
  using Tangent = Twist<S>;
  using MatrixType = Mat4<S>;
  static constexpr int DoF = 6;

  SE3() noexcept : r_(), t_(Vec3<S>::Zero()) {}
  SE3(const SO3<S>& r, const Vec3<S>& t) noexcept : r_(r), t_(t) {}

  static SE3 identity() noexcept { return SE3(); }

  /// exp of a twist (eq. 3.35-3.39): R = exp(hat(w)), t = V v with
  /// V = I + (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2 in cancellation-free form.
  /// Non-finite input gives the identity (exp_checked reports it).
  static SE3 exp(const Twist<S>& x) noexcept;
  static Result<SE3, LieError> exp_checked(const Twist<S>& x) noexcept;
  /// Fixed point: the same value as exp(x); ORs into st whether an intermediate that reached
  /// the result saturated (kOverflow) — outside the envelope of docs/fixed_point.md, e.g.
  /// Q28 |w| >= 8 or |v| near 8. Runs the TracedFixed twin (about 2x the cost of exp).
  static SE3 exp(const Twist<S>& x, FixedStatus& st) noexcept
    requires ScalarTraits<S>::bounded;

  /// Rotation = nearest rotation to the top-left 3x3 (det +1), translation = last column,
  /// bottom row ignored. Non-finite input gives the identity.
  static SE3 from_matrix(const Mat4<S>& m) noexcept;
  /// NonFinite, NotOrthonormal (see SO3::from_matrix_checked), NotRigid if the bottom row
  /// differs from (0, 0, 0, 1) by more than tol, BadArgument if tol < 0.
  static Result<SE3, LieError> from_matrix_checked(const Mat4<S>& m, S tol) noexcept;
  /// Trusts that r is a rotation matrix.
  static SE3 from_rotation_translation_unchecked(const Mat3<S>& r, const Vec3<S>& t) noexcept {
    return SE3(SO3<S>::from_matrix_unchecked(r), t);
  }

  /// Twist (w, v) with |w| in [0, pi] (eq. 3.31-3.33): v = V^-1 t,
  /// V^-1 = I - W/2 + (1 - (t/2) cot(t/2))/t^2 W^2 (eq. 3.32, corrected).
  Twist<S> log() const noexcept;
  /// Fixed point: log() and what saturated (Q28: |t| > 5 m can, |t| <= 5 m cannot).
  Twist<S> log(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded;

  Mat4<S> matrix() const noexcept;
  const SO3<S>& rotation() const noexcept { return r_; }
  const SO3<S>& so3() const noexcept { return r_; }
  const Mat3<S>& rotation_matrix() const noexcept { return r_.matrix(); }
  const Vec3<S>& translation() const noexcept { return t_; }

  /// b_T_a from a_T_b: (R^T, -R^T t).
  SE3 inverse() const noexcept {
    const Mat3<S> rt = detail::transpose3(r_.matrix());
    if constexpr (ScalarTraits<S>::bounded) {
      return SE3(SO3<S>::from_matrix_unchecked(rt), -detail::fused_mat3t_vec(r_.matrix(), t_));
    } else {
      return SE3(SO3<S>::from_matrix_unchecked(rt), -(rt * t_));
    }
  }
  /// a_T_c = a_T_b * b_T_c. Bounded scalars: R t' + t as one fused sum per entry.
  SE3 operator*(const SE3& o) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return SE3(r_ * o.r_, detail::fused_mat3_vec_add(r_.matrix(), o.t_, t_));
    } else {
      return SE3(r_ * o.r_, Vec3<S>(r_.matrix() * o.t_ + t_));
    }
  }
  SE3& operator*=(const SE3& o) noexcept {
    *this = *this * o;
    return *this;
  }
  /// Fixed point: inverse, composition, action and adjoint action with saturation reported
  /// (the translation part saturates when a result or R t + t' leaves the range).
  SE3 inverse(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(traced(*this).inverse(), st);
  }
  SE3 compose(const SE3& o, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(traced(*this) * traced(o), st);
  }
  Vec3<S> act(const Vec3<S>& p, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).act(detail::traced(p)), st);
  }
  Twist<S> adjoint_times(const Twist<S>& x, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).adjoint_times(detail::traced(x)), st);
  }
  /// a_p = a_T_b b_p.
  Vec3<S> act(const Vec3<S>& p) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return detail::fused_mat3_vec_add(r_.matrix(), p, t_);
    } else {
      return r_.matrix() * p + t_;
    }
  }
  Vec3<S> operator*(const Vec3<S>& p) const noexcept { return act(p); }
  /// Ad(T) = [[R, 0], [hat(t) R, R]] in (w, v) order: T hat(x) T^-1 = hat(Ad(T) x).
  Mat6<S> adjoint() const noexcept;
  /// Ad(T) x without forming the 6x6 matrix: (R w, R v + t x R w).
  Twist<S> adjoint_times(const Twist<S>& x) const noexcept;
  SE3 normalized() const noexcept { return SE3(r_.normalized(), t_); }
  /// Cheap drift correction of the rotation (SO3::reorthonormalized), translation kept.
  SE3 reorthonormalized() const noexcept { return SE3(r_.reorthonormalized(), t_); }

  template <typename T>
  SE3<T> cast() const noexcept {
    return SE3<T>(r_.template cast<T>(), t_.template cast<T>());
  }

 private:
  template <typename U>
  friend class SE3;
  using Tr = typename detail::Traced<S>::type;
  static SE3<Tr> traced(const SE3& a) noexcept {
    return SE3<Tr>::from_rotation_translation_unchecked(detail::traced(a.r_.matrix()), detail::traced(a.t_));
  }
  static SE3 untraced(const SE3<Tr>& a, FixedStatus& st) noexcept {
    return from_rotation_translation_unchecked(detail::untraced(a.rotation_matrix(), st),
                                               detail::untraced(a.translation(), st));
  }

  SO3<S> r_;
  Vec3<S> t_;
};

template <typename S>
SE3<S> SE3<S>::exp(const Twist<S>& x) noexcept {
  const Vec3<S> w = x.template head<3>();
  const Vec3<S> v = x.template tail<3>();
  // Bounded scalars: the translation as fused sums (detail/bounded_se3.hpp).
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::se3_exp_bounded(w, v);
  }
  const S theta_sq = w.squaredNorm();
  if (!ScalarTraits<S>::isfinite(theta_sq + v.sum())) return SE3();
  const detail::ExpCoefficients<S> k = detail::exp_coefficients(theta_sq);
  const Vec3<S> wv = cross(w, v);
  const Vec3<S> t = v + k.b * wv + k.c * cross(w, wv);
  return SE3(SO3<S>::from_matrix_unchecked(detail::so3_exp_matrix(w, k)), t);
}

template <typename S>
SE3<S> SE3<S>::exp(const Twist<S>& x, FixedStatus& st) noexcept
  requires ScalarTraits<S>::bounded
{
  return untraced(SE3<Tr>::exp(detail::traced(x)), st);
}

template <typename S>
Twist<S> SE3<S>::log(FixedStatus& st) const noexcept
  requires ScalarTraits<S>::bounded
{
  return detail::untraced(traced(*this).log(), st);
}

template <typename S>
Result<SE3<S>, LieError> SE3<S>::exp_checked(const Twist<S>& x) noexcept {
  if (!detail::all_finite(x)) return {SE3(), LieError::NonFinite};
  return {exp(x), LieError::None};
}

template <typename S>
Twist<S> SE3<S>::log() const noexcept {
  const detail::So3Log<S> l = detail::so3_log(r_.matrix());
  const S d = detail::log_v_inverse_coefficient_from_half_cot(l.theta, l.half_cot);
  // Bounded scalars: one fused sum per entry (detail/bounded_se3.hpp).
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::se3_log_bounded(l, d, t_);
  }
  const Vec3<S> wt = cross(l.w, t_);
  Twist<S> x;
  x.template head<3>() = l.w;
  x.template tail<3>() = t_ - detail::lit<S>(0.5) * wt + d * cross(l.w, wt);
  return x;
}

template <typename S>
SE3<S> SE3<S>::from_matrix(const Mat4<S>& m) noexcept {
  const Mat3<S> top = m.template topLeftCorner<3, 3>();
  const Vec3<S> t = m.template topRightCorner<3, 1>();
  if (!detail::all_finite(top) || !detail::all_finite(t)) return SE3();
  return SE3(SO3<S>::from_matrix(top), t);
}

template <typename S>
Result<SE3<S>, LieError> SE3<S>::from_matrix_checked(const Mat4<S>& m, S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!detail::all_finite(m)) return {SE3(), LieError::NonFinite};
  if (!(tol >= S(0))) return {SE3(), LieError::BadArgument};
  const Result<SO3<S>, LieError> r = SO3<S>::from_matrix_checked(m.template topLeftCorner<3, 3>(), tol);
  if (!r) return {SE3(), r.error};
  if (T::abs(m(3, 0)) > tol || T::abs(m(3, 1)) > tol || T::abs(m(3, 2)) > tol ||
      T::abs(m(3, 3) - S(1)) > tol)
    return {SE3(), LieError::NotRigid};
  return {SE3(r.value, Vec3<S>(m.template topRightCorner<3, 1>())), LieError::None};
}

template <typename S>
Mat4<S> SE3<S>::matrix() const noexcept {
  Mat4<S> m = Mat4<S>::Identity();
  m.template topLeftCorner<3, 3>() = r_.matrix();
  m.template topRightCorner<3, 1>() = t_;
  return m;
}

template <typename S>
Mat6<S> SE3<S>::adjoint() const noexcept {
  Mat6<S> a;
  const Mat3<S>& r = r_.matrix();
  a.template topLeftCorner<3, 3>() = r;
  a.template topRightCorner<3, 3>().setZero();
  a.template bottomLeftCorner<3, 3>() = hat(t_) * r;
  a.template bottomRightCorner<3, 3>() = r;
  return a;
}

template <typename S>
Twist<S> SE3<S>::adjoint_times(const Twist<S>& x) const noexcept {
  Twist<S> y;
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::se3_adjoint_times_bounded(r_.matrix(), t_, x);
  }
  const Vec3<S> rw = r_.matrix() * x.template head<3>();
  y.template head<3>() = rw;
  y.template tail<3>() = r_.matrix() * x.template tail<3>() + cross(t_, rw);
  return y;
}

using SE3d = SE3<double>;
using SE3f = SE3<float>;
using SE3fx = SE3<LieFixed>;
using SE3q = SE3fx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class SE3<double>;
extern template class SE3<float>;
extern template class SE3<LieFixed>;
#endif

}  // namespace lieact
