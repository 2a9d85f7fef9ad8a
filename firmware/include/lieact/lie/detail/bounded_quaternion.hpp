#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/types.hpp>

/// Quaternion exp for bounded scalars (Fixed), reached from Quaternion<S>::exp in
/// lieact/lie/quaternion.hpp (which includes this header). float / double keep the plain
/// form there.
/// always_inline: the body stays inside its public caller, as when it was written there.

namespace lieact {

template <typename S>
class Quaternion;

namespace detail {
template <typename S>
Quaternion<S> quaternion_exp_bounded(const Vec3<S>& r) noexcept;

/// |r|^2 overflows Q28 for |r| > 2.83: the half angle x = |r| / 2 from the exact norm
/// (norm3, hypot3) instead; series below the threshold, else one sincos of x. A friend of
/// Quaternion (its (w, v) constructor).
template <typename S>
[[gnu::always_inline]] inline Quaternion<S> quaternion_exp_bounded(const Vec3<S>& r) noexcept {
  using T = ScalarTraits<S>;
  constexpr S tau = T::series_threshold();
  const S x = detail::lit<S>(0.5) * detail::norm3(r);
  if (x < tau) {
    const S x2 = x * x;
    const S w = S(1) - x2 * (detail::lit<S>(0.5) - x2 * (detail::lit<S>(1.0 / 24.0) - x2 * detail::lit<S>(1.0 / 720.0)));
    const S sinc = S(1) - x2 * (detail::lit<S>(1.0 / 6.0) - x2 * detail::lit<S>(1.0 / 120.0));
    return Quaternion<S>(w, (detail::lit<S>(0.5) * sinc) * r);
  }
  S s;
  S c;
  T::sincos(x, s, c);
  return Quaternion<S>(c, (detail::lit<S>(0.5) * s / x) * r);
}

}  // namespace detail
}  // namespace lieact
