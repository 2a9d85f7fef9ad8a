#pragma once
/// Shared helpers of the Q28 Lie suites (fixed_lie.cpp, fixed_lie_ext.cpp): the LSB, case
/// counts scaled for host / board, random unit vectors, exact SE3 conversions both ways.
#include <lieact/lie/se3.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>

namespace lieact::fixed_lie_test {

constexpr double kLsb = 0x1.0p-28;
constexpr double kPi = 3.14159265358979323846;

inline std::uint32_t count(std::uint32_t host, std::uint32_t target) noexcept {
  return (lieact::test::on_target() ? target : host) * lieact::test::scale();
}

inline Vec3<double> unit(lieact::test::Rng& rng) {
  for (;;) {
    Vec3<double> u(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n = u.norm();
    if (n > 0.1 && n <= 1.0) return u / n;
  }
}

inline SE3d to_d(const SE3fx& a) {
  return SE3d::from_rotation_translation_unchecked(a.rotation_matrix().cast<double>(),
                                                   a.translation().cast<double>());
}
inline SE3fx to_fx(const SE3d& a) {
  return SE3fx::from_rotation_translation_unchecked(a.rotation_matrix().cast<LieFixed>(),
                                                   a.translation().cast<LieFixed>());
}

}  // namespace lieact::fixed_lie_test
