#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/types.hpp>

/// Unit dual quaternion q = r + eps d for rigid transforms (thesis 5.4.3): r the unit
/// rotation quaternion, d = (1/2) t r with t the translation as a pure quaternion.
///
/// Invariants: |r| = 1 and r . d = 0 (r^* d is pure). q and -q are the same transform.
/// exp / log use the same (w, v) twist as SE3 (log(q) is the screw of the transform), so
/// ScLERP(a, b, t) = a exp(t log(a^-1 b)) is the SE3 geodesic.

namespace lieact {

namespace detail {

/// Hamilton product of raw (w, x, y, z) quaternions.
template <typename S>
Vec4<S> quat_mul(const Vec4<S>& a, const Vec4<S>& b) noexcept {
  return Vec4<S>(a(0) * b(0) - a(1) * b(1) - a(2) * b(2) - a(3) * b(3),
                 a(0) * b(1) + a(1) * b(0) + a(2) * b(3) - a(3) * b(2),
                 a(0) * b(2) - a(1) * b(3) + a(2) * b(0) + a(3) * b(1),
                 a(0) * b(3) + a(1) * b(2) - a(2) * b(1) + a(3) * b(0));
}

template <typename S>
Vec4<S> quat_conj(const Vec4<S>& a) noexcept {
  return Vec4<S>(a(0), -a(1), -a(2), -a(3));
}

}  // namespace detail

template <typename S>
class DualQuaternion {
 public:
  using Scalar = S;
  using Tangent = Twist<S>;
  static constexpr int DoF = 6;

  DualQuaternion() noexcept : r_(), d_(Vec4<S>::Zero()) {}

  static DualQuaternion identity() noexcept { return DualQuaternion(); }

  /// d = (1/2) (0, t) r.
  static DualQuaternion from_rotation_translation(const Quaternion<S>& r,
                                                  const Vec3<S>& t) noexcept {
    const Vec4<S> tq(S(0), t(0), t(1), t(2));
    return DualQuaternion(r, Vec4<S>(detail::lit<S>(0.5) * detail::quat_mul(tq, r.coeffs())));
  }
  static DualQuaternion from_se3(const SE3<S>& a_T_b) noexcept {
    return from_rotation_translation(a_T_b.rotation().quaternion(), a_T_b.translation());
  }
  /// Trusts the invariants (|real| = 1, real . dual = 0); coefficients (w, x, y, z).
  static DualQuaternion from_coeffs_unchecked(const Vec4<S>& real, const Vec4<S>& dual) noexcept {
    return DualQuaternion(Quaternion<S>::from_coeffs_unchecked(real(0), real(1), real(2), real(3)),
                          dual);
  }
  /// NonFinite, Zero (real part 0), NotUnit (||real| - 1| > tol or |real . dual| > tol).
  static Result<DualQuaternion, LieError> from_coeffs_checked(const Vec4<S>& real, const Vec4<S>& dual,
                                                     S tol) noexcept;

  /// exp of a twist (w, v): the dual quaternion of SE3::exp(x).
  static DualQuaternion exp(const Twist<S>& x) noexcept { return from_se3(SE3<S>::exp(x)); }
  /// The twist of the transform, |w| in [0, pi] (either sign of q).
  Twist<S> log() const noexcept { return to_se3().log(); }

  const Quaternion<S>& real() const noexcept { return r_; }
  /// (w, x, y, z) of the dual part.
  const Vec4<S>& dual() const noexcept { return d_; }
  /// t = 2 d r^* (vector part).
  Vec3<S> translation() const noexcept {
    const Vec4<S> t = S(2) * detail::quat_mul(d_, detail::quat_conj(r_.coeffs()));
    return Vec3<S>(t(1), t(2), t(3));
  }
  SE3<S> to_se3() const noexcept { return SE3<S>(SO3<S>::from_quaternion(r_), translation()); }
  Mat4<S> matrix() const noexcept { return to_se3().matrix(); }

  /// (r1 r2, r1 d2 + d1 r2).
  DualQuaternion operator*(const DualQuaternion& o) const noexcept {
    const Vec4<S> a = r_.coeffs();
    const Vec4<S> b = o.r_.coeffs();
    return DualQuaternion(r_ * o.r_,
                          Vec4<S>(detail::quat_mul(a, o.d_) + detail::quat_mul(d_, b)));
  }
  /// Quaternion conjugate of both parts (the inverse of a unit dual quaternion).
  DualQuaternion inverse() const noexcept {
    return DualQuaternion(r_.conjugate(), detail::quat_conj(d_));
  }
  DualQuaternion operator-() const noexcept { return DualQuaternion(-r_, Vec4<S>(-d_)); }
  Vec3<S> act(const Vec3<S>& p) const noexcept { return r_.act(p) + translation(); }
  /// Restores the invariants: r / |r|, and d with its component along r removed, / |r|.
  DualQuaternion normalized() const noexcept;

  /// Fixed point: the same values as exp / log / * / act, and OR into st whether an
  /// intermediate that reached the result saturated (DualQuaternion<TracedFixed> twin).
  /// Q28 envelope: exp and log as SE3fx (|v| < 8; log |t| <= 5 m); act while R p + t stays
  /// in range. The dual part holds t / 2, so a composition may carry translations up to 16 m
  /// without saturating; it is where t is formed (translation(), to_se3, act, log) that
  /// entries beyond 8 m saturate, and act(p, st) / log(st) report it.
  static DualQuaternion exp(const Twist<S>& x, FixedStatus& st) noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(DualQuaternion<Tr>::exp(detail::traced(x)), st);
  }
  Twist<S> log(FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).log(), st);
  }
  DualQuaternion compose(const DualQuaternion& o, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return untraced(traced(*this) * traced(o), st);
  }
  Vec3<S> act(const Vec3<S>& p, FixedStatus& st) const noexcept
    requires ScalarTraits<S>::bounded
  {
    return detail::untraced(traced(*this).act(detail::traced(p)), st);
  }

  template <typename T>
  DualQuaternion<T> cast() const noexcept {
    return DualQuaternion<T>::from_coeffs_unchecked(r_.coeffs().template cast<T>(),
                                                    d_.template cast<T>());
  }

 private:
  DualQuaternion(const Quaternion<S>& r, const Vec4<S>& d) noexcept : r_(r), d_(d) {}

  using Tr = typename detail::Traced<S>::type;
  static DualQuaternion<Tr> traced(const DualQuaternion& a) noexcept {
    return DualQuaternion<Tr>::from_coeffs_unchecked(detail::traced(a.r_.coeffs()),
                                                     detail::traced(a.d_));
  }
  static DualQuaternion untraced(const DualQuaternion<Tr>& a, FixedStatus& st) noexcept {
    return from_coeffs_unchecked(detail::untraced(a.real().coeffs(), st),
                                 detail::untraced(a.dual(), st));
  }

  Quaternion<S> r_;
  Vec4<S> d_;
};

/// Screw linear interpolation: a exp(t log(a^-1 b)); t = 0 gives a, t = 1 gives b.
template <typename S>
DualQuaternion<S> sclerp(const DualQuaternion<S>& a, const DualQuaternion<S>& b, S t) noexcept {
  return a * DualQuaternion<S>::exp(t * (a.inverse() * b).log());
}

template <typename S>
Result<DualQuaternion<S>, LieError> DualQuaternion<S>::from_coeffs_checked(const Vec4<S>& real,
                                                                  const Vec4<S>& dual,
                                                                  S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!detail::all_finite(real) || !detail::all_finite(dual))
    return {DualQuaternion(), LieError::NonFinite};
  if (!(tol >= S(0))) return {DualQuaternion(), LieError::BadArgument};
  const S n2 = real.squaredNorm();
  if (!(n2 > S(0))) return {DualQuaternion(), LieError::Zero};
  if (T::abs(T::sqrt(n2) - S(1)) > tol || T::abs(real.dot(dual)) > tol)
    return {DualQuaternion(), LieError::NotUnit};
  return {from_coeffs_unchecked(real, dual).normalized(), LieError::None};
}

template <typename S>
DualQuaternion<S> DualQuaternion<S>::normalized() const noexcept {
  using T = ScalarTraits<S>;
  const Vec4<S> a = r_.coeffs();
  const S n2 = a.squaredNorm();
  if (!T::isfinite(n2) || !(n2 > S(0))) return DualQuaternion();
  const S inv = S(1) / T::sqrt(n2);
  const Vec4<S> d = (d_ - (a.dot(d_) / n2) * a) * inv;
  return DualQuaternion(Quaternion<S>::from_coeffs_unchecked(a(0) * inv, a(1) * inv, a(2) * inv,
                                                             a(3) * inv),
                        d);
}

using DualQuaterniond = DualQuaternion<double>;
using DualQuaternionf = DualQuaternion<float>;
using DualQuaternionfx = DualQuaternion<LieFixed>;
using DualQuaternionq = DualQuaternionfx;  ///< the vocabulary's name (suffix q), kept for code written against it

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class DualQuaternion<double>;
extern template class DualQuaternion<float>;
extern template class DualQuaternion<LieFixed>;
#endif

}  // namespace lieact
