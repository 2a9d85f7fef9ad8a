#pragma once
/// Random inputs and reference formulas shared by the Lie-group property tests.
///
/// Angle zones (the accuracy targets of docs/lie.md): exact zero, tiny (1e-9 .. 1e-3,
/// log-uniform), small (1e-3 .. 1e-1), anywhere in [0, pi], near pi (pi - 1e-6 .. pi) and pi.

#include <lieact/lie/lie.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstdint>

namespace lieact::test_support {

using lieact::test::Rng;

enum class Zone : int { Zero, Tiny, Small, Any, NearPi, Pi, Count };

inline const char* zone_name(Zone z) noexcept {
  switch (z) {
    case Zone::Zero: return "zero";
    case Zone::Tiny: return "tiny[1e-9,1e-3]";
    case Zone::Small: return "small[1e-3,1e-1]";
    case Zone::Any: return "any[0,pi]";
    case Zone::NearPi: return "near_pi[pi-1e-6,pi]";
    case Zone::Pi: return "pi";
    default: return "?";
  }
}

constexpr double kPi = 3.141592653589793238462643383279502884;

using lieact::test::cases;

inline double angle_in(Zone z, Rng& rng) noexcept {
  switch (z) {
    case Zone::Zero: return 0.0;
    case Zone::Tiny: return std::exp(rng.uniform(std::log(1e-9), std::log(1e-3)));
    case Zone::Small: return std::exp(rng.uniform(std::log(1e-3), std::log(1e-1)));
    case Zone::Any: return rng.uniform(0.0, kPi);
    case Zone::NearPi: return kPi - 1e-6 * rng.uniform();
    case Zone::Pi: return kPi;
    default: return 0.0;
  }
}

inline Vec3<double> unit_vector(Rng& rng) noexcept {
  const double z = rng.uniform(-1.0, 1.0);
  const double phi = rng.uniform(0.0, 2.0 * kPi);
  const double r = std::sqrt(1.0 - z * z);
  return Vec3<double>(r * std::cos(phi), r * std::sin(phi), z);
}

/// Uniform in the ball of radius `radius`.
inline Vec3<double> ball(Rng& rng, double radius) noexcept {
  return unit_vector(rng) * (radius * std::cbrt(rng.uniform()));
}

inline Mat3<double> rodrigues(const Vec3<double>& n, double theta) noexcept {
  const Mat3<double> k = hat(n);
  return Mat3<double>::Identity() + std::sin(theta) * k + (1.0 - std::cos(theta)) * (k * k);
}

inline SO3<double> random_rotation(Rng& rng) noexcept {
  return SO3<double>::exp(Vec3<double>(unit_vector(rng) * rng.uniform(0.0, kPi)));
}

inline SE3<double> random_pose(Rng& rng, double max_translation = 2.0) noexcept {
  return SE3<double>(random_rotation(rng), ball(rng, max_translation));
}

inline Twist<double> random_twist(Rng& rng, double max_angle, double max_v) noexcept {
  Twist<double> x;
  x.head<3>() = unit_vector(rng) * rng.uniform(0.0, max_angle);
  x.tail<3>() = ball(rng, max_v);
  return x;
}

template <typename Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) noexcept {
  return m.cwiseAbs().maxCoeff();
}

/// Largest-error bookkeeping printed at the end of a test (the numbers of the final report).
struct MaxError {
  double value = 0.0;
  void add(double e) noexcept {
    if (!(e <= value)) value = e;  // NaN sticks
  }
};

}  // namespace lieact::test_support
