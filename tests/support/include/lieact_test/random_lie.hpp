#pragma once
/// Seeded random Lie-algebra inputs shared by several unit suites.

#include <lieact/lie/types.hpp>
#include <lieact_test/test.hpp>

namespace lieact::test {

/// A twist (omega, v) with each rotation entry uniform in [-wmax, wmax] and each translation
/// entry uniform in [-vmax, vmax] (a box, not a ball), converted to S.
template <typename S>
Twist<S> random_twist(Rng& rng, double wmax, double vmax) {
  Twist<S> x;
  for (int i = 0; i < 3; ++i) x(i) = static_cast<S>(rng.uniform(-wmax, wmax));
  for (int i = 3; i < 6; ++i) x(i) = static_cast<S>(rng.uniform(-vmax, vmax));
  return x;
}

}  // namespace lieact::test
