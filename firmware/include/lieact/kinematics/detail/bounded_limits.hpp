#pragma once
#include <lieact/kinematics/limits.hpp>

/// The bounded (fixed-point) form of the rate-limit search of lieact/kinematics/limits.hpp.

namespace lieact::detail {

/// least_violation for bounded scalars: the normalised violation can exceed the range
/// (|a s - b| >> c); it is multiplied by c_min (a positive constant: the same order, the same
/// minimiser) as (|a s - b| - c) (c_min / c), which stays below |a s - b|.
template <typename S, int N>
S least_violation_bounded(const JointVector<S, N>& a, const JointVector<S, N>& b, const JointVector<S, N>& c,
                          S lo, S hi, int& joint) noexcept {
  S c_min = c(0);
  for (int i = 1; i < N; ++i)
    if (c(i) < c_min) c_min = c(i);
  auto worst = [&](S s, int& arg) {
    S w = -c_min;
    for (int i = 0; i < N; ++i) {
      const S v = (ScalarTraits<S>::abs(a(i) * s - b(i)) - c(i)) * (c_min / c(i));
      if (v > w) {
        w = v;
        arg = i;
      }
    }
    return w;
  };
  return ternary_minimum(lo, hi, worst, joint);
}

}  // namespace lieact::detail
