#pragma once
/// Shared by the typed Lie test sets (lie_*_scalars.cpp): the per-scalar bounds
/// test::Tolerance<S> for double, float and LieFixed (Q28), and the small helpers of the
/// sets (unit vectors, the worst error of a check, the case count of a scalar).

#include <lieact/scalar/traits.hpp>
#include <lieact/lie/types.hpp>
#include <lieact_test/test.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace lieact::test {

/// Per-scalar bounds of the generic sets (absolute, in the units of the compared entries):
/// SE3 (lie_se3_scalars.cpp), SE2 / SO2 (lie_se2_scalars.cpp), SO3 (lie_so3_scalars.cpp),
/// Quaternion (lie_quaternion_scalars.cpp).
template <typename S>
struct Tolerance;

template <>
struct Tolerance<double> {
  static constexpr std::uint32_t host_cases = 2000;
  static constexpr std::uint32_t target_cases = 100;
  static constexpr double compose = 1e-14;      // a * b, a.act(p), inverse vs closed forms
  static constexpr double identity_rot = 1e-14;    // T T^-1 - I, R^T R - I, exp(-x) exp(x)
  static constexpr double identity_trans = 1e-14;
  static constexpr double orthonormal = 1e-14;     // R^T R - I of a * b
  static constexpr double exp_inverse = 1e-14;     // exp(-x) exp(x) - I
  static constexpr double adjoint = 1e-14;         // adjoint_times vs vee(T hat(x) T^-1)
  static constexpr double adjoint_matrix = 1e-14;  // adjoint() vs its blocks
  static constexpr double exp_rot = 1e-14;      // exp vs Rodrigues / V series
  static constexpr double exp_trans = 1e-14;
  static constexpr double round_trip_rot = 1e-13;  // exp(log T) - T (pi: the log's branch)
  static constexpr double round_trip_trans = 1e-13;
  static constexpr double conjugation = 1e-13;  // exp(Ad x) - T exp(x) T^-1
  // SE2 / SO2 (lie_se2_scalars.cpp).
  static constexpr double se2_exp_rot = 1e-13;      // exp vs (cos, sin) and V v closed forms
  static constexpr double se2_exp_trans = 1e-13;
  static constexpr double se2_embedding = 1e-13;    // to_se3(exp x) vs SE3 exp(to_twist3 x)
  static constexpr double se2_log_rot = 1e-13;      // double exp(log T) vs T
  static constexpr double se2_log_trans = 1e-13;
  static constexpr double se2_log_twist = 1e-13;    // log T vs the closed form, angle < pi - 1e-3
  static constexpr double se2_round_trip = 1e-13;   // exp(log T) vs T in S
  static constexpr double se2_log_exp = 1e-13;      // log(exp x) vs x, angle < pi - 1e-3
  static constexpr double se2_compose_rot = 1e-13;  // a * b vs the 3x3 product
  static constexpr double se2_compose_trans = 1e-13;
  static constexpr double se2_inverse_rot = 1e-13;  // T T^-1 vs I
  static constexpr double se2_inverse_trans = 1e-13;
  static constexpr double se2_act = 1e-13;          // act(p) vs the 3x3 product
  static constexpr double se2_adjoint = 4e-13;      // Ad(T) x vs vee(T hat(x) T^-1)
  static constexpr double so2_exp = 1e-13;          // (cos, sin) vs libm
  static constexpr double so2_se2_rotation = 1e-13;  // SO2 exp vs SE2 exp's rotation
  static constexpr double so2_angle = 1e-13;        // angle() vs atan2
  static constexpr double so2_group = 1e-13;        // exp(log r) vs r, r r^-1 vs I
  static constexpr double so2_to_so3 = 1e-13;       // to_so3(r) vs SO3 exp about z
  // SO3 (lie_so3_scalars.cpp).
  static constexpr double so3_exp = 1e-13;         // exp vs Rodrigues
  static constexpr double so3_orthonormal = 1e-13;  // R^T R - I of exp(w)
  static constexpr double so3_log_group = 1e-13;    // Rodrigues(log R) vs R
  static constexpr double so3_log_twist = 1e-13;    // log R vs w, |w| < pi - 1e-3
  static constexpr double so3_log_twist_pi = 1e-13;  // log R vs w, |w| >= pi - 1e-3
  static constexpr double so3_round_trip = 1e-13;   // exp(log R) vs R in S
  static constexpr double so3_pi_group = 1e-13;     // conjugated (near) pi rotations: exp(log R) vs R
  static constexpr double so3_pi_angle = 1e-13;     // | |log R| - angle |
  static constexpr double so3_pi_axis = 1e-13;      // log R vs +-pi axis at pi
  static constexpr double so3_pi_se3 = 1e-13;       // SE3 exp(log (R, t)) vs (R, t)
  // Quaternion (lie_quaternion_scalars.cpp).
  static constexpr double quat_exp = 1e-13;          // R(exp w) vs Rodrigues
  static constexpr double quat_so3 = 1e-13;          // R(exp w) vs SO3 exp(w)
  static constexpr double quat_unit = 4e-13;         // | |q|^2 - 1 |, | |q' . q| - 1 |
  static constexpr double quat_log = 1e-13;          // log(exp w) vs w; -q; near pi on the group
  static constexpr double quat_matrix = 1e-13;       // Shepperd round trip, SO3 conversions
  static constexpr double quat_act = 2e-13;          // act(p) vs R p
  static constexpr double quat_product = 1e-13;      // R(q b) vs R(q) R(b), q q^-1
  static constexpr double quat_pow = 1e-13;          // q^1, (q^(1/2))^2
  static constexpr double quat_pow_angle = 4e-13;    // angle(q^t) vs t angle(q)
  static constexpr double quat_slerp = 1e-13;        // end points, hemisphere
  static constexpr double quat_slerp_speed = 8e-13;  // constant angular speed
};

template <>
struct Tolerance<float> {
  static constexpr std::uint32_t host_cases = 2000;
  static constexpr std::uint32_t target_cases = 100;
  static constexpr double compose = 4e-6;
  static constexpr double identity_rot = 4e-6;
  static constexpr double identity_trans = 4e-6;
  static constexpr double orthonormal = 4e-6;
  static constexpr double exp_inverse = 4e-6;
  static constexpr double adjoint = 4e-6;
  static constexpr double adjoint_matrix = 4e-6;
  static constexpr double exp_rot = 4e-6;
  static constexpr double exp_trans = 4e-6;
  static constexpr double round_trip_rot = 4e-6;
  static constexpr double round_trip_trans = 4e-6;
  static constexpr double conjugation = 4e-6;
  static constexpr double se2_exp_rot = 4e-6;
  static constexpr double se2_exp_trans = 4e-6;
  static constexpr double se2_embedding = 4e-6;
  static constexpr double se2_log_rot = 4e-6;
  static constexpr double se2_log_trans = 4e-6;
  static constexpr double se2_log_twist = 4e-6;
  static constexpr double se2_round_trip = 4e-6;
  static constexpr double se2_log_exp = 4e-6;
  static constexpr double se2_compose_rot = 4e-6;
  static constexpr double se2_compose_trans = 4e-6;
  static constexpr double se2_inverse_rot = 4e-6;
  static constexpr double se2_inverse_trans = 4e-6;
  static constexpr double se2_act = 4e-6;
  static constexpr double se2_adjoint = 1.6e-5;
  static constexpr double so2_exp = 4e-6;
  static constexpr double so2_se2_rotation = 4e-6;
  static constexpr double so2_angle = 4e-6;
  static constexpr double so2_group = 4e-6;
  static constexpr double so2_to_so3 = 4e-6;
  static constexpr double so3_exp = 4e-6;
  static constexpr double so3_orthonormal = 4e-6;
  static constexpr double so3_log_group = 4e-6;
  static constexpr double so3_log_twist = 4e-6;
  static constexpr double so3_log_twist_pi = 4e-6;
  static constexpr double so3_round_trip = 4e-6;
  static constexpr double so3_pi_group = 4e-6;
  static constexpr double so3_pi_angle = 4e-6;
  static constexpr double so3_pi_axis = 4e-6;
  static constexpr double so3_pi_se3 = 4e-6;
  static constexpr double quat_exp = 4e-6;
  static constexpr double quat_so3 = 4e-6;
  static constexpr double quat_unit = 1.6e-5;
  static constexpr double quat_log = 4e-6;
  static constexpr double quat_matrix = 4e-6;
  static constexpr double quat_act = 8e-6;
  static constexpr double quat_product = 4e-6;
  static constexpr double quat_pow = 4e-6;
  static constexpr double quat_pow_angle = 1.6e-5;
  static constexpr double quat_slerp = 4e-6;
  static constexpr double quat_slerp_speed = 3.2e-5;
};

template <>
struct Tolerance<LieFixed> {
  static constexpr double lsb = 0x1.0p-28;
  static constexpr std::uint32_t host_cases = 10000;
  static constexpr std::uint32_t target_cases = 1000;
  // R R', R t' + t, R p + t, R^T t: one fused sum per entry, correctly rounded from the Q28
  // operands (1e-15 for the rounding of the double reference itself).
  static constexpr double compose = 0.5 * lsb + 1e-15;
  static constexpr double identity_rot = 4 * lsb;
  static constexpr double identity_trans = 8 * lsb;
  static constexpr double orthonormal = 8 * lsb;
  static constexpr double exp_inverse = 48 * lsb;  // two exps, each within exp_rot / exp_trans
  static constexpr double adjoint = 8 * lsb;
  static constexpr double adjoint_matrix = 4 * lsb;
  static constexpr double exp_rot = 16 * lsb;
  static constexpr double exp_trans = 32 * lsb;
  static constexpr double round_trip_rot = 24 * lsb;
  static constexpr double round_trip_trans = 32 * lsb;
  static constexpr double conjugation = 32 * lsb;
  // SE2 / SO2: Q28 envelope |v| < 8, |p| < 8 (inputs |v|, |t|, |p| <= 2 m).
  static constexpr double se2_exp_rot = 4 * lsb;
  static constexpr double se2_exp_trans = 12 * lsb;
  static constexpr double se2_embedding = 24 * lsb;  // SE3 exp's own error enters
  static constexpr double se2_log_rot = 4 * lsb;
  static constexpr double se2_log_trans = 32 * lsb;  // max over 40 seeds: 19 LSB
  static constexpr double se2_log_twist = 24 * lsb;
  static constexpr double se2_round_trip = 32 * lsb;
  static constexpr double se2_log_exp = 32 * lsb;
  static constexpr double se2_compose_rot = 4 * lsb;
  static constexpr double se2_compose_trans = 4 * lsb;
  static constexpr double se2_inverse_rot = 4 * lsb;
  static constexpr double se2_inverse_trans = 8 * lsb;
  static constexpr double se2_act = 4 * lsb;
  static constexpr double se2_adjoint = 8 * lsb;
  static constexpr double so2_exp = 2 * lsb;
  static constexpr double so2_se2_rotation = 6 * lsb;  // the SE2 series below 1 vs sincos
  static constexpr double so2_angle = 2 * lsb;
  static constexpr double so2_group = 4 * lsb;
  static constexpr double so2_to_so3 = 24 * lsb;  // SO3 exp's own error enters
  // SO3.
  static constexpr double so3_exp = 16 * lsb;
  static constexpr double so3_orthonormal = 32 * lsb;  // two rows, each within so3_exp
  static constexpr double so3_log_group = 8 * lsb;
  static constexpr double so3_log_twist = 8 * lsb;
  static constexpr double so3_log_twist_pi = 16 * lsb;
  static constexpr double so3_round_trip = 24 * lsb;
  static constexpr double so3_pi_group = 24 * lsb;
  static constexpr double so3_pi_angle = 8 * lsb;
  static constexpr double so3_pi_axis = 8 * lsb;
  static constexpr double so3_pi_se3 = 24 * lsb;
  // Quaternion.
  static constexpr double quat_exp = 24 * lsb;
  static constexpr double quat_so3 = 24 * lsb;
  static constexpr double quat_unit = 16 * lsb;
  static constexpr double quat_log = 32 * lsb;
  static constexpr double quat_matrix = 32 * lsb;
  static constexpr double quat_act = 8 * lsb;
  static constexpr double quat_product = 32 * lsb;
  static constexpr double quat_pow = 48 * lsb;
  // Quaternion::angle() takes |v| by hypot3 (detail::norm3): measured 6 LSB for pow, 9.4 for
  // slerp's speed (10^4 cases). It formed |v|^2 until 2026-12-24, whose rounding to 1 LSB read
  // small angles up to ~1.3e-4 rad off, and these bounds were 3e-4.
  static constexpr double quat_pow_angle = 16 * lsb;
  static constexpr double quat_slerp = 48 * lsb;
  static constexpr double quat_slerp_speed = 32 * lsb;  // through angle(), as quat_pow_angle
};

}  // namespace lieact::test

namespace lieact::test::lie_scalars {

inline constexpr double kPi = 3.14159265358979323846;

inline Vec3<double> unit(Rng& rng) {
  for (;;) {
    const Vec3<double> u(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n = u.norm();
    if (n > 0.1 && n <= 1.0) return u / n;
  }
}

/// A random angle in [0, pi] covering the zones of the property suites: a quarter
/// log-uniform in [1e-9, 0.1] (tiny and small), a sixth within 1e-6 of pi, the rest uniform.
inline double zone_angle(Rng& rng) {
  const double u = rng.uniform();
  if (u < 0.25) return std::exp(rng.uniform(std::log(1e-9), std::log(0.1)));
  if (u < 0.25 + 1.0 / 6.0) return kPi - 1e-6 * rng.uniform();
  return rng.uniform(0.0, kPi);
}

/// Angles over [0, pi]: for i below their count the edge points (0, 1e-8, 1e-6, 1e-4, both
/// sides of the series threshold 0.163, 1, 2.83 where t^2 leaves Q28, 2.9, pi - 1e-3,
/// pi - 1e-6, pi - 1e-8, pi), then zone_angle.
inline double edge_or_zone_angle(std::uint32_t i, Rng& rng) {
  constexpr double kEdges[] = {0.0, 1e-8, 1e-6, 1e-4, 0.16, 0.17, 1.0, 2.83, 2.9, kPi - 1e-3, kPi - 1e-6,
                               kPi - 1e-8, kPi};
  constexpr std::uint32_t kN = sizeof kEdges / sizeof kEdges[0];
  return i < kN ? kEdges[i] : zone_angle(rng);
}

/// Rodrigues in double: I + sin t W + (1 - cos t) W^2 for w = t n (independent of the
/// library's coefficient code; 1 - cos t = 2 sin^2(t/2)).
inline Mat3<double> rodrigues(const Vec3<double>& w) {
  const double t = w.norm();
  if (t == 0) return Mat3<double>::Identity();
  const Mat3<double> k = hat(Vec3<double>(w / t));
  const double sh = std::sin(0.5 * t);
  return Mat3<double>::Identity() + std::sin(t) * k + (2 * sh * sh) * (k * k);
}

/// Fixed-size only (the board images have no heap).
template <typename Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) {
  return m.cwiseAbs().maxCoeff();
}

/// Largest error of one check, printed at the end and asserted against its bound.
struct Worst {
  const char* what;
  double bound;
  double value = 0;
  void add(double e) {
    if (!(e <= value)) value = e;  // NaN sticks
  }
  void report_and_check() const {
    print_value(what, value);
    LIEACT_CHECK_LE(value, bound);
  }
};

template <typename S>
std::uint32_t case_count() {
  return (on_target() ? Tolerance<S>::target_cases : Tolerance<S>::host_cases) * scale();
}

}  // namespace lieact::test::lie_scalars

/// Registers the three tests name_double, name_float and name_fixed of one typed set: each
/// prints `label<S>:` and runs run<S>(salt + k) (k = 0, 1, 2: one fixed seed per scalar).
#define LIEACT_LIE_SCALAR_SET(name, label, run, salt)                                          \
  LIEACT_TEST(name##_double) {                                                                \
    lieact::test::print(label "<double>:");                                                   \
    run<double>(salt);                                                                        \
  }                                                                                           \
  LIEACT_TEST(name##_float) {                                                                 \
    lieact::test::print(label "<float>:");                                                    \
    run<float>(salt + 1);                                                                     \
  }                                                                                           \
  LIEACT_TEST(name##_fixed) {                                                                 \
    lieact::test::print(label "<LieFixed> (Q28):");                                           \
    run<lieact::LieFixed>(salt + 2);                                                          \
  }
