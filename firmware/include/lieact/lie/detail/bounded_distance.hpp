#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/types.hpp>

/// The combined pose distance of lieact/lie/distance.hpp for bounded scalars (Fixed).

namespace lieact::detail {

/// hypot3(|w|, |v| / L, 0) of the twist x = (w, v), |w| and |v| from hypot3: no squares
/// (|v|^2 overflows Q28 for |v| > 2.83 m).
template <typename S>
S twist_distance_bounded(const Twist<S>& x, S length_scale) noexcept {
  const S nw = norm3(Vec3<S>(x.template head<3>()));
  const S nv = norm3(Vec3<S>(x.template tail<3>())) / length_scale;
  return ScalarTraits<S>::hypot3(nw, nv, S(0));
}

}  // namespace lieact::detail
