#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>

/// The checked axis-angle conversion for bounded scalars (Fixed), reached from
/// from_axis_angle_checked in lieact/lie/conversions.hpp (which includes this header).
/// float / double keep the plain form there.
/// always_inline: the body stays inside its public caller, as when it was written there.

namespace lieact::detail {

/// |axis| by hypot3: axis.squaredNorm() overflows Q28 for |axis| > 2.83. Zero for a zero
/// axis, NotUnit if ||axis| - 1| > tol; the axis is normalised.
template <typename S>
[[gnu::always_inline]] inline Result<SO3<S>, LieError> axis_angle_checked_bounded(const Vec3<S>& axis, S angle, S tol) noexcept {
  using T = ScalarTraits<S>;
  const S n = detail::norm3(axis);
  if (!(n > S(0))) return {SO3<S>(), LieError::Zero};
  if (T::abs(n - S(1)) > tol) return {SO3<S>(), LieError::NotUnit};
  return {SO3<S>::exp(Vec3<S>((angle / n) * axis)), LieError::None};
}

}  // namespace lieact::detail
