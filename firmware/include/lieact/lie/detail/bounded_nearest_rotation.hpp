#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/types.hpp>

/// The two steps of the Jacobi sweeps of nearest_rotation_quaternion
/// (lieact/lie/detail/nearest_rotation.hpp, which includes this header) that differ for
/// bounded scalars (Fixed); float / double keep the plain forms there.
/// always_inline: the body stays inside its public caller, as when it was written there.

namespace lieact::detail {

/// Squares of small off-diagonals vanish and |K|^2 overflows, so the sweeps stop on the
/// largest off-diagonal instead (2 LSB: eigenvector error ~LSB).
template <typename S>
[[gnu::always_inline]] inline bool jacobi_converged_bounded(const Mat4<S>& k) noexcept {
  using T = ScalarTraits<S>;
  const S eps = T::epsilon();
  S worst = S(0);
  for (int p = 0; p < 4; ++p)
    for (int r = p + 1; r < 4; ++r)
      if (T::abs(k(p, r)) > worst) worst = T::abs(k(p, r));
  return !(worst > S(2) * eps);
}

/// The tangent of the Jacobi rotation without |theta| > 1 (which saturates when apq is a
/// few LSB): t = u / (1 + sqrt(1 + u^2)) with u = 1/theta when |theta| >= 1.
template <typename S>
[[gnu::always_inline]] inline S jacobi_tangent_bounded(const Mat4<S>& k, int p, int r, S apq) noexcept {
  using T = ScalarTraits<S>;
  S t;
  const S diff = k(r, r) - k(p, p);
  const S two_apq = S(2) * apq;
  if (T::abs(diff) >= T::abs(two_apq)) {
    const S u = two_apq / diff;
    t = u / (S(1) + T::sqrt(S(1) + u * u));
  } else {
    const S theta = diff / two_apq;
    t = S(1) / (T::abs(theta) + T::sqrt(theta * theta + S(1)));
    if (theta < S(0)) t = -t;
  }
  return t;
}

}  // namespace lieact::detail
