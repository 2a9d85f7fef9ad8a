#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_quaternion.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/types.hpp>

/// Unit quaternion q = w + x i + y j + z k representing a rotation (thesis appendix A).
///
/// Invariant: |q| = 1 (the unchecked constructor trusts the caller; the checked one verifies).
/// q and -q are the same rotation; log / angle / pow use the hemisphere w >= 0, with
/// theta = 2 atan2(|q_vec|, w) (eq. 4.17, corrected) so that small angles keep full precision.

namespace lieact {

template <typename S>
class Quaternion {
 public:
  using Scalar = S;
  using Tangent = Vec3<S>;
  static constexpr int DoF = 3;

  Quaternion() noexcept : w_(S(1)), v_(Vec3<S>::Zero()) {}

  static Quaternion identity() noexcept { return Quaternion(); }

  /// Trusts that (w, x, y, z) has unit norm.
  static Quaternion from_coeffs_unchecked(S w, S x, S y, S z) noexcept {
    return Quaternion(w, Vec3<S>(x, y, z));
  }
  /// Divides by the norm; zero or non-finite input gives the identity.
  static Quaternion from_coeffs_normalized(S w, S x, S y, S z) noexcept;
  /// Reports NonFinite, Zero, or NotUnit when ||q| - 1| > tol; the value is normalised.
  static Result<Quaternion, LieError> from_coeffs_checked(S w, S x, S y, S z, S tol) noexcept;

  /// exp of a rotation vector (angle |r| about r/|r|): (cos(|r|/2), sin(|r|/2) r/|r|).
  /// Non-finite input gives the identity.
  static Quaternion exp(const Vec3<S>& r) noexcept;
  /// Rotation vector with angle in [0, pi] (w >= 0 hemisphere).
  Vec3<S> log() const noexcept;
  /// Rotation angle 2 atan2(|q_vec|, |w|) in [0, pi].
  S angle() const noexcept;

  /// Shepperd's method for a rotation matrix (assumed orthonormal; see SO3::from_matrix
  /// for the projecting form). Result has w >= 0.
  static Quaternion from_rotation_matrix(const Mat3<S>& r) noexcept;
  Mat3<S> rotation_matrix() const noexcept;

  S w() const noexcept { return w_; }
  S x() const noexcept { return v_(0); }
  S y() const noexcept { return v_(1); }
  S z() const noexcept { return v_(2); }
  const Vec3<S>& vec() const noexcept { return v_; }
  /// (w, x, y, z).
  Vec4<S> coeffs() const noexcept { return Vec4<S>(w_, v_(0), v_(1), v_(2)); }

  Quaternion conjugate() const noexcept { return Quaternion(w_, -v_); }
  Quaternion inverse() const noexcept { return conjugate(); }
  /// The same rotation with w >= 0.
  Quaternion canonical() const noexcept { return w_ < S(0) ? Quaternion(-w_, -v_) : *this; }
  Quaternion operator-() const noexcept { return Quaternion(-w_, -v_); }

  /// Hamilton product: rotation this * other.
  Quaternion operator*(const Quaternion& o) const noexcept {
    return Quaternion(w_ * o.w_ - v_.dot(o.v_), w_ * o.v_ + o.w_ * v_ + cross(v_, o.v_));
  }
  /// Rotates p: q p q^* = p + 2 w (v x p) + 2 v x (v x p).
  Vec3<S> act(const Vec3<S>& p) const noexcept {
    const Vec3<S> t = S(2) * cross(v_, p);
    return p + w_ * t + cross(v_, t);
  }
  S dot(const Quaternion& o) const noexcept { return w_ * o.w_ + v_.dot(o.v_); }
  S squared_norm() const noexcept { return w_ * w_ + v_.squaredNorm(); }
  /// Re-projects onto the unit sphere (drift after many products).
  Quaternion normalized() const noexcept;

  /// q^t (eq. 4.20, corrected): cos(t theta/2) + sin(t theta/2) unit(q_vec), theta from the w >= 0
  /// hemisphere; q_vec = 0 gives the identity. Equal to exp(t log q).
  Quaternion pow(S t) const noexcept { return exp(t * log()); }

  template <typename T>
  Quaternion<T> cast() const noexcept {
    return Quaternion<T>::from_coeffs_unchecked(T(w_), T(v_(0)), T(v_(1)), T(v_(2)));
  }

 private:
  friend Quaternion detail::quaternion_exp_bounded<S>(const Vec3<S>& r) noexcept;
  Quaternion(S w, const Vec3<S>& v) noexcept : w_(w), v_(v) {}

  S w_;
  Vec3<S> v_;
};

/// Spherical linear interpolation along the shorter arc: a (a^-1 b')^t with b' = +-b chosen
/// so that a . b' >= 0 (hemisphere handling). t = 0 gives a, t = 1 gives b (as a rotation).
template <typename S>
Quaternion<S> slerp(const Quaternion<S>& a, const Quaternion<S>& b, S t) noexcept {
  const Quaternion<S> bb = a.dot(b) < S(0) ? -b : b;
  return a * (a.conjugate() * bb).pow(t);
}

template <typename S>
Quaternion<S> Quaternion<S>::from_coeffs_normalized(S w, S x, S y, S z) noexcept {
  using T = ScalarTraits<S>;
  const S n2 = w * w + x * x + y * y + z * z;
  if (!T::isfinite(n2) || !(n2 > S(0))) return Quaternion();
  const S inv = S(1) / T::sqrt(n2);
  return Quaternion(w * inv, Vec3<S>(x * inv, y * inv, z * inv));
}

template <typename S>
Result<Quaternion<S>, LieError> Quaternion<S>::from_coeffs_checked(S w, S x, S y, S z, S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!(T::isfinite(w) && T::isfinite(x) && T::isfinite(y) && T::isfinite(z)))
    return {Quaternion(), LieError::NonFinite};
  if (!(tol >= S(0))) return {Quaternion(), LieError::BadArgument};
  const S n2 = w * w + x * x + y * y + z * z;
  if (!(n2 > S(0))) return {Quaternion(), LieError::Zero};
  const S n = T::sqrt(n2);
  if (T::abs(n - S(1)) > tol) return {Quaternion(), LieError::NotUnit};
  return {from_coeffs_normalized(w, x, y, z), LieError::None};
}

template <typename S>
Quaternion<S> Quaternion<S>::exp(const Vec3<S>& r) noexcept {
  using T = ScalarTraits<S>;
  constexpr S tau = T::series_threshold();
  // Bounded scalars: the half angle from the exact norm (detail/bounded_quaternion.hpp).
  if constexpr (T::bounded) return detail::quaternion_exp_bounded(r);
  const S theta_sq = r.squaredNorm();
  if (!T::isfinite(theta_sq)) return Quaternion();
  // Half-angle x = |r|/2: w = cos x, q_vec = (sin x / x) r / 2.
  const S x2 = detail::lit<S>(0.25) * theta_sq;
  if (x2 < tau * tau) {
    const S w = S(1) - x2 * (detail::lit<S>(0.5) - x2 * (detail::lit<S>(1.0 / 24.0) - x2 * detail::lit<S>(1.0 / 720.0)));
    const S sinc = S(1) - x2 * (detail::lit<S>(1.0 / 6.0) - x2 * detail::lit<S>(1.0 / 120.0));
    return Quaternion(w, (detail::lit<S>(0.5) * sinc) * r);
  }
  const S x = T::sqrt(x2);
  S s;
  S c;
  T::sincos(x, s, c);
  return Quaternion(c, (detail::lit<S>(0.5) * s / x) * r);
}

template <typename S>
Vec3<S> Quaternion<S>::log() const noexcept {
  using T = ScalarTraits<S>;
  const S n = T::sqrt(v_.squaredNorm());
  const S aw = T::abs(w_);
  const S half = T::atan2(n, aw);
  const S k = S(2) * detail::x_over_sin_x(half, n);
  return (w_ < S(0) ? -k : k) * v_;
}

template <typename S>
S Quaternion<S>::angle() const noexcept {
  using T = ScalarTraits<S>;
  // |v| by detail::norm3: on Fixed the hypot form, not sqrt(|v|^2), whose rounding of |v|^2
  // to 1 LSB read small angles up to ~1e-4 rad off in Q28 (the same on float and double).
  return S(2) * T::atan2(detail::norm3(v_), T::abs(w_));
}

template <typename S>
Quaternion<S> Quaternion<S>::from_rotation_matrix(const Mat3<S>& r) noexcept {
  using T = ScalarTraits<S>;
  const S tr = r(0, 0) + r(1, 1) + r(2, 2);
  S w;
  S x;
  S y;
  S z;
  // Divide by the largest of 4w^2, 4x^2, 4y^2, 4z^2 (Shepperd 1978).
  if (tr >= r(0, 0) && tr >= r(1, 1) && tr >= r(2, 2)) {
    const S s = T::sqrt(S(1) + tr) * S(2);
    w = detail::lit<S>(0.25) * s;
    x = (r(2, 1) - r(1, 2)) / s;
    y = (r(0, 2) - r(2, 0)) / s;
    z = (r(1, 0) - r(0, 1)) / s;
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const S s = T::sqrt(S(1) + r(0, 0) - r(1, 1) - r(2, 2)) * S(2);
    w = (r(2, 1) - r(1, 2)) / s;
    x = detail::lit<S>(0.25) * s;
    y = (r(0, 1) + r(1, 0)) / s;
    z = (r(0, 2) + r(2, 0)) / s;
  } else if (r(1, 1) >= r(2, 2)) {
    const S s = T::sqrt(S(1) + r(1, 1) - r(0, 0) - r(2, 2)) * S(2);
    w = (r(0, 2) - r(2, 0)) / s;
    x = (r(0, 1) + r(1, 0)) / s;
    y = detail::lit<S>(0.25) * s;
    z = (r(1, 2) + r(2, 1)) / s;
  } else {
    const S s = T::sqrt(S(1) + r(2, 2) - r(0, 0) - r(1, 1)) * S(2);
    w = (r(1, 0) - r(0, 1)) / s;
    x = (r(0, 2) + r(2, 0)) / s;
    y = (r(1, 2) + r(2, 1)) / s;
    z = detail::lit<S>(0.25) * s;
  }
  return from_coeffs_normalized(w, x, y, z).canonical();
}

template <typename S>
Mat3<S> Quaternion<S>::rotation_matrix() const noexcept {
  const S x = v_(0);
  const S y = v_(1);
  const S z = v_(2);
  const S tx = S(2) * x;
  const S ty = S(2) * y;
  const S tz = S(2) * z;
  const S twx = tx * w_;
  const S twy = ty * w_;
  const S twz = tz * w_;
  const S txx = tx * x;
  const S txy = ty * x;
  const S txz = tz * x;
  const S tyy = ty * y;
  const S tyz = tz * y;
  const S tzz = tz * z;
  Mat3<S> m;
  m << S(1) - (tyy + tzz), txy - twz, txz + twy,  //
      txy + twz, S(1) - (txx + tzz), tyz - twx,   //
      txz - twy, tyz + twx, S(1) - (txx + tyy);
  return m;
}

template <typename S>
Quaternion<S> Quaternion<S>::normalized() const noexcept {
  return from_coeffs_normalized(w_, v_(0), v_(1), v_(2));
}

using Quaterniond = Quaternion<double>;
using Quaternionf = Quaternion<float>;
using Quaternionfx = Quaternion<LieFixed>;
using Quaternionq = Quaternionfx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class Quaternion<double>;
extern template class Quaternion<float>;
extern template class Quaternion<LieFixed>;
#endif

}  // namespace lieact
