#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// Baker-Campbell-Hausdorff combination of activation (thesis eq. 3.13-3.15; eq. 4.53, corrected):
/// the exact form through the closed exp / log, and the truncated series for analysis.
/// The bracket in (w, v) order is declared in types.hpp (eq. 3.9/3.10, corrected).

namespace lieact {

/// z = log(exp(a) exp(b)) exactly (eq. 3.13), |w_z| in [0, pi].
template <typename S>
Twist<S> bch(const Twist<S>& a, const Twist<S>& b) noexcept {
  return (SE3<S>::exp(a) * SE3<S>::exp(b)).log();
}

/// Fixed point: bch(a, b) and whether anything saturated (exp, composition or log).
template <typename S>
Twist<S> bch(const Twist<S>& a, const Twist<S>& b, FixedStatus& st) noexcept
  requires ScalarTraits<S>::bounded
{
  return SE3<S>::exp(a, st).compose(SE3<S>::exp(b, st), st).log(st);
}

/// so(3) version: log(exp(a) exp(b)).
template <typename S>
Vec3<S> bch(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  return (SO3<S>::exp(a) * SO3<S>::exp(b)).log();
}

/// Truncated series (eq. 3.15, corrected bracket):
///   order 1: a + b; order 2: + [a, b]/2; order 3: + ([a, [a, b]] + [b, [b, a]])/12.
/// The truncation error is O(|(a, b)|^(order + 1)). Orders below 1 act as 1, above 3 as 3.
template <typename V>
V bch_series(const V& a, const V& b, int order) noexcept {
  using S = typename V::Scalar;
  V z = a + b;
  if (order < 2) return z;
  const V ab = bracket(a, b);
  z += detail::lit<S>(0.5) * ab;
  if (order < 3) return z;
  z += detail::lit<S>(1.0 / 12.0) * (bracket(a, ab) - bracket(b, ab));
  return z;
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template Twist<double> bch<double>(const Twist<double>&, const Twist<double>&) noexcept;
extern template Twist<float> bch<float>(const Twist<float>&, const Twist<float>&) noexcept;
extern template Vec3<double> bch<double>(const Vec3<double>&, const Vec3<double>&) noexcept;
extern template Vec3<float> bch<float>(const Vec3<float>&, const Vec3<float>&) noexcept;
extern template Twist<LieFixed> bch<LieFixed>(const Twist<LieFixed>&, const Twist<LieFixed>&) noexcept;
extern template Twist<LieFixed> bch<LieFixed>(const Twist<LieFixed>&, const Twist<LieFixed>&,
                                              FixedStatus&) noexcept;
extern template Vec3<LieFixed> bch<LieFixed>(const Vec3<LieFixed>&, const Vec3<LieFixed>&) noexcept;
#endif

}  // namespace lieact
