#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/detail/nearest_rotation.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/types.hpp>

/// SO(3), stored as the rotation matrix R (9 scalars): composition, action and the
/// exp / log coefficient formulas then need no conversion, which keeps SE3 exp / log cheap.
///
/// Invariant: R^T R = I, det R = +1 up to rounding. Constructors: `exp`, `from_matrix`
/// (projects onto SO(3)), `from_matrix_checked` (reports bad input), `from_matrix_unchecked`
/// (trusts the caller), `from_quaternion`.

namespace lieact {

namespace detail {

/// log of a rotation matrix and the by-products SE3::log reuses.
/// theta = atan2(|vee(R - R^T)|/2, (tr R - 1)/2) in [0, pi] (eq. 3.27/3.30, corrected: docs/thesis-corrections.md);
/// s = sin theta, c = cos theta as read from R; half_cot = (theta/2) cot(theta/2), which
/// SE3::log needs for V^-1 (see half_cot_half; from the theta / s this function forms anyway
/// when c > 0). Callers that ignore a field lose its cost: the function is always inlined.
template <typename S>
struct So3Log {
  Vec3<S> w;
  S theta;
  S s;
  S c;
  S half_cot;
};

/// For c > 0: w = theta / (2 sin theta) vee(R - R^T) (eq. 3.27, series near 0).
/// For c <= 0 (theta >= pi/2): R - R^T vanishes as theta -> pi, so the axis comes from the
/// symmetric part (R + R^T)/2 - c I = (1 - c) n n^T, taking its column with the largest
/// diagonal, with the sign of n fixed by vee(R - R^T). At theta = pi either sign is a valid
/// branch.
template <typename S>
[[gnu::always_inline]] inline So3Log<S> so3_log(const Mat3<S>& r) noexcept {
  using T = ScalarTraits<S>;
  const Vec3<S> d(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  So3Log<S> out;
  out.s = detail::lit<S>(0.5) * norm3(d);
  out.c = detail::lit<S>(0.5) * (r(0, 0) + r(1, 1) + r(2, 2) - S(1));
  out.theta = T::atan2(out.s, out.c);
  if (out.c > S(0)) {
    const S theta_over_s = x_over_sin_x(out.theta, out.s);
    out.w = (detail::lit<S>(0.5) * theta_over_s) * d;
    out.half_cot = detail::lit<S>(0.5) * (S(1) + out.c) * theta_over_s;
    return out;
  }
  out.half_cot = detail::lit<S>(0.5) * out.theta * out.s / (S(1) - out.c);
  int k = 0;
  if (r(1, 1) > r(k, k)) k = 1;
  if (r(2, 2) > r(k, k)) k = 2;
  Vec3<S> col;
  for (int i = 0; i < 3; ++i) col(i) = detail::lit<S>(0.5) * (r(i, k) + r(k, i));
  col(k) = r(k, k) - out.c;
  S scale = out.theta / norm3(col);
  if (col.dot(d) < S(0)) scale = -scale;
  out.w = scale * col;
  return out;
}

/// R = cos(t) I + a W + b w w^T (eq. 3.37 with W^2 = w w^T - t^2 I).
template <typename S>
Mat3<S> so3_exp_matrix(const Vec3<S>& w, const ExpCoefficients<S>& k) noexcept {
  const S bx = k.b * w(0);
  const S by = k.b * w(1);
  const S bz = k.b * w(2);
  const S ax = k.a * w(0);
  const S ay = k.a * w(1);
  const S az = k.a * w(2);
  const S bxy = bx * w(1);
  const S bxz = bx * w(2);
  const S byz = by * w(2);
  Mat3<S> m;
  m << k.cos + bx * w(0), bxy - az, bxz + ay,  //
      bxy + az, k.cos + by * w(1), byz - ax,   //
      bxz - ay, byz + ax, k.cos + bz * w(2);
  return m;
}

}  // namespace detail

template <typename S>
class SO3 {
 public:
  using Scalar = S;
  using Tangent = Vec3<S>;
  using MatrixType = Mat3<S>;
  static constexpr int DoF = 3;

  SO3() noexcept : r_(Mat3<S>::Identity()) {}

  static SO3 identity() noexcept { return SO3(); }

  /// exp(hat(w)) by Rodrigues (eq. 3.37); any |w| (the angle wraps). Non-finite w gives the
  /// identity (use exp_checked to learn why).
  static SO3 exp(const Vec3<S>& w) noexcept;
  static Result<SO3, LieError> exp_checked(const Vec3<S>& w) noexcept;
  /// Fixed point: the same value as exp(w); ORs into st what saturated on the way (only
  /// |w| out of range can: Q28 |w| >= 8). Runs the TracedFixed twin (about 2x the cost).
  static SO3 exp(const Vec3<S>& w, FixedStatus& st) noexcept
    requires ScalarTraits<S>::bounded;

  /// Nearest rotation (Frobenius norm, det +1) to an arbitrary finite matrix; non-finite
  /// input gives the identity.
  static SO3 from_matrix(const Mat3<S>& m) noexcept;
  /// NonFinite; NotOrthonormal if max |M^T M - I| > tol or det M <= 0; BadArgument if
  /// tol < 0. On success the value is the projection of M (so exactly a rotation).
  static Result<SO3, LieError> from_matrix_checked(const Mat3<S>& m, S tol) noexcept;
  /// Trusts that m is a rotation matrix.
  static SO3 from_matrix_unchecked(const Mat3<S>& m) noexcept { return SO3(m); }
  /// Preconditions: q has unit norm.
  static SO3 from_quaternion(const Quaternion<S>& q) noexcept { return SO3(q.rotation_matrix()); }

  /// Rotation vector with angle in [0, pi], accurate to machine precision over the whole range.
  Vec3<S> log() const noexcept { return detail::so3_log(r_).w; }
  /// Fixed point: log() and what saturated (nothing can for a rotation matrix; entries of a
  /// non-rotation beyond +-2 can).
  Vec3<S> log(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded;
  /// Rotation angle in [0, pi].
  S angle() const noexcept;

  const Mat3<S>& matrix() const noexcept { return r_; }
  Quaternion<S> quaternion() const noexcept { return Quaternion<S>::from_rotation_matrix(r_); }

  SO3 inverse() const noexcept { return SO3(detail::transpose3(r_)); }
  /// Bounded scalars: each entry one fused dot product (one rounding; detail::fused_mat3_mul).
  SO3 operator*(const SO3& o) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return SO3(detail::fused_mat3_mul(r_, o.r_));
    } else {
      return SO3(Mat3<S>(r_ * o.r_));
    }
  }
  SO3& operator*=(const SO3& o) noexcept {
    *this = *this * o;
    return *this;
  }
  Vec3<S> act(const Vec3<S>& p) const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return detail::fused_mat3_vec(r_, p);
    } else {
      return r_ * p;
    }
  }
  Vec3<S> operator*(const Vec3<S>& p) const noexcept { return act(p); }
  /// Ad(R) = R: R hat(w) R^T = hat(R w).
  Mat3<S> adjoint() const noexcept { return r_; }
  /// Re-projects onto SO(3) (drift after long products).
  SO3 normalized() const noexcept { return from_matrix(r_); }
  /// Cheap re-orthonormalisation for the drift of long products (composing increments in a
  /// control loop): one Newton-Schulz step of the polar decomposition,
  /// R' = R (3 I - R^T R) / 2, which maps |R^T R - I| = e to about 3 e^2 / 4 (quadratic
  /// convergence; first-order it is the polar factor, i.e. the nearest rotation, which
  /// normalized() computes exactly). For e < 0.1; two 3x3 products, no square root,
  /// no branch. Call every N compositions (N = 100 keeps e at a few LSB in Q28).
  SO3 reorthonormalized() const noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      return SO3(detail::reorthonormalized_bounded(r_));
    } else {
      const Mat3<S> e = Mat3<S>::Identity() - Mat3<S>(detail::transpose3(r_) * r_);
      return SO3(Mat3<S>(r_ + detail::lit<S>(0.5) * Mat3<S>(r_ * e)));
    }
  }

  template <typename T>
  SO3<T> cast() const noexcept {
    return SO3<T>::from_matrix_unchecked(r_.template cast<T>());
  }

 private:
  explicit SO3(const Mat3<S>& m) noexcept : r_(m) {}

  Mat3<S> r_;
};

template <typename S>
SO3<S> SO3<S>::exp(const Vec3<S>& w) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return SO3(detail::so3_exp_matrix(w, detail::exp_coefficients_of(w)));
  } else {
    const S theta_sq = w.squaredNorm();
    if (!ScalarTraits<S>::isfinite(theta_sq)) return SO3();
    return SO3(detail::so3_exp_matrix(w, detail::exp_coefficients(theta_sq)));
  }
}

template <typename S>
SO3<S> SO3<S>::exp(const Vec3<S>& w, FixedStatus& st) noexcept
  requires ScalarTraits<S>::bounded
{
  using Tr = typename detail::Traced<S>::type;
  const SO3<Tr> r = SO3<Tr>::exp(detail::traced(w));
  return SO3(detail::untraced(r.matrix(), st));
}

template <typename S>
Vec3<S> SO3<S>::log(FixedStatus& st) const noexcept
  requires ScalarTraits<S>::bounded
{
  using Tr = typename detail::Traced<S>::type;
  return detail::untraced(SO3<Tr>::from_matrix_unchecked(detail::traced(r_)).log(), st);
}

template <typename S>
Result<SO3<S>, LieError> SO3<S>::exp_checked(const Vec3<S>& w) noexcept {
  if (!detail::all_finite(w)) return {SO3(), LieError::NonFinite};
  return {exp(w), LieError::None};
}

template <typename S>
SO3<S> SO3<S>::from_matrix(const Mat3<S>& m) noexcept {
  if (!detail::all_finite(m)) return SO3();
  const Vec4<S> q = detail::nearest_rotation_quaternion(m);
  return SO3(Quaternion<S>::from_coeffs_unchecked(q(0), q(1), q(2), q(3)).rotation_matrix());
}

template <typename S>
Result<SO3<S>, LieError> SO3<S>::from_matrix_checked(const Mat3<S>& m, S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!detail::all_finite(m)) return {SO3(), LieError::NonFinite};
  if (!(tol >= S(0))) return {SO3(), LieError::BadArgument};
  const Mat3<S> e = detail::transpose3(m) * m - Mat3<S>::Identity();
  S worst = S(0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r)
      if (T::abs(e(r, c)) > worst) worst = T::abs(e(r, c));
  if (worst > tol || !(det3(m) > S(0))) return {SO3(), LieError::NotOrthonormal};
  return {from_matrix(m), LieError::None};
}

template <typename S>
S SO3<S>::angle() const noexcept {
  using T = ScalarTraits<S>;
  const Vec3<S> d(r_(2, 1) - r_(1, 2), r_(0, 2) - r_(2, 0), r_(1, 0) - r_(0, 1));
  return T::atan2(detail::lit<S>(0.5) * detail::norm3(d),
                  detail::lit<S>(0.5) * (r_(0, 0) + r_(1, 1) + r_(2, 2) - S(1)));
}

using SO3d = SO3<double>;
using SO3f = SO3<float>;
using SO3fx = SO3<LieFixed>;
using SO3q = SO3fx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class SO3<double>;
extern template class SO3<float>;
extern template class SO3<LieFixed>;
#endif

}  // namespace lieact
