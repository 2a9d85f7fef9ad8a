#pragma once
/// Shared helpers of the kinematics suites: the four shipped models, random configurations
/// within limits, max-abs errors.
#include <lieact/kinematics/kinematics.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

namespace lieact::kin_test {

using lieact::test::Rng;

/// Uniform in [lower, upper] per joint (shrunk by `margin` rad at both ends).
template <typename S, int N>
JointVector<double, N> random_q(const RobotModel<S, N>& m, Rng& rng, double margin = 0.0) noexcept {
  JointVector<double, N> q;
  for (int i = 0; i < N; ++i)
    q(i) = rng.uniform(static_cast<double>(m.limits.lower(i)) + margin, static_cast<double>(m.limits.upper(i)) - margin);
  return q;
}

template <typename Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) noexcept {
  double w = 0.0;
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      const double v = static_cast<double>(m.coeff(r, c));
      const double a = v < 0 ? -v : v;
      if (!(a <= w)) w = a;  // NaN propagates as the maximum
    }
  return w;
}

using lieact::test::cases;

}  // namespace lieact::kin_test
