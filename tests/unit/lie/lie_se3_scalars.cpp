/// One SE(3) test set run for every scalar of the core: double, float and the fixed-point
/// LieFixed (Q28), as one typed body per algorithm with the tolerances of each scalar from
/// test::Tolerance<S>. Every result is cast to double and compared with a reference formed in
/// double from the same (S-rounded) inputs by an independent formula: the 4x4 homogeneous
/// products, the conjugation T hat(x) T^-1, Rodrigues and the series of V for exp, the closed
/// inverse (R^T, -R^T t); plus the group identities (T T^-1 = I, exp(-x) = exp(x)^-1,
/// exp(Ad x) = T exp(x) T^-1, exp(log T) = T, R^T R = I) and hat / vee.
/// Inputs: rotation angles over [0, pi] with the edge points first (0, 1e-8, the series
/// threshold, 2.83 where t^2 leaves Q28, pi - 1e-8, pi), |t| <= 2 m, twists with |w|, |v| <= 1.
/// The fixed-point bounds are in LSBs of Q28 (3.73e-9); fused products (one rounding per
/// entry) are asserted correctly rounded (half an LSB). The measured maxima are printed.
/// Fixed seeds 1501-1503 (printed with the run's seed). Host 10^4 cases per scalar for Q28,
/// 2000 for double / float; boards 1000 / 100 (scale=N for more).

#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include "lie_scalars.hpp"

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <type_traits>


namespace {

// The vocabulary's fixed-point names (suffix q, ARCHITECTURE.md) stay the same types as fx.
static_assert(std::is_same_v<lieact::SE3q, lieact::SE3fx> && std::is_same_v<lieact::SO3q, lieact::SO3fx> &&
              std::is_same_v<lieact::Twistq, lieact::Twistfx> && std::is_same_v<lieact::Vec3q, lieact::Vec3fx>);

using lieact::Mat3;
using lieact::Mat4;
using lieact::Mat6;
using lieact::SE3;
using lieact::SO3;
using lieact::Twist;
using lieact::Vec3;
using lieact::Vec4;
using lieact::test::Rng;
using lieact::test::Tolerance;
using lieact::test::lie_scalars::case_count;
using lieact::test::lie_scalars::kPi;
using lieact::test::lie_scalars::max_abs;
using lieact::test::lie_scalars::unit;
using lieact::test::lie_scalars::Worst;
using SE3d = lieact::SE3<double>;

/// Rotation angles over the whole range with the edge points first.
double angle_at(std::uint32_t i, Rng& rng) {
  constexpr double kEdges[] = {0.0, 1e-8, 1e-6, 1e-4, 0.16, 0.17, 1.0, 2.83, 2.9, kPi - 1e-3, kPi - 1e-6,
                               kPi - 1e-8, kPi};
  constexpr std::uint32_t kN = sizeof kEdges / sizeof kEdges[0];
  if (i < kN) return kEdges[i];
  return rng.uniform(0.0, kPi);
}

/// Rotation and translation part of the difference of two poses (double).
double rot_error(const SE3d& a, const SE3d& b) { return max_abs(a.rotation_matrix() - b.rotation_matrix()); }
double trans_error(const SE3d& a, const SE3d& b) { return max_abs(a.translation() - b.translation()); }

/// exp of the twist (w, v) in double from Rodrigues and V = I + b W + c W^2, with the series
/// of b, c below 1e-3 (independent of the library's coefficient code).
SE3d exp_reference(const Twist<double>& x) {
  const Vec3<double> w = x.head<3>();
  const double t = w.norm();
  const Mat3<double> wh = lieact::hat(w);
  double a;
  double b;
  double c;
  if (t < 1e-3) {
    const double t2 = t * t;
    a = 1 - t2 / 6 + t2 * t2 / 120;
    b = 0.5 - t2 / 24 + t2 * t2 / 720;
    c = 1.0 / 6 - t2 / 120 + t2 * t2 / 5040;
  } else {
    a = std::sin(t) / t;
    b = (1 - std::cos(t)) / (t * t);
    c = (t - std::sin(t)) / (t * t * t);
  }
  const Mat3<double> r = Mat3<double>::Identity() + a * wh + b * wh * wh;
  const Mat3<double> v = Mat3<double>::Identity() + b * wh + c * wh * wh;
  return SE3d::from_rotation_translation_unchecked(r, v * x.tail<3>());
}

template <typename S>
SE3d to_d(const SE3<S>& a) {
  return SE3d::from_rotation_translation_unchecked(a.rotation_matrix().template cast<double>(),
                                                   a.translation().template cast<double>());
}

/// A pose with rotation angle `angle` and |t| <= 2 m, rounded to S.
template <typename S>
SE3<S> random_pose(double angle, Rng& rng) {
  return SE3d(SO3<double>::exp(unit(rng) * angle), unit(rng) * rng.uniform(0.0, 2.0)).template cast<S>();
}

/// A twist with |w| <= max_angle and |v| <= max_v, rounded to S.
template <typename S>
Twist<S> random_twist(double max_angle, double max_v, Rng& rng) {
  Twist<double> x;
  x.head<3>() = unit(rng) * rng.uniform(0.0, max_angle);
  x.tail<3>() = unit(rng) * rng.uniform(0.0, max_v);
  return x.template cast<S>();
}

/// Composition, inverse, action and adjoint against closed forms in double.
template <typename S>
void check_se3_products(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst compose{"  a * b vs the 4x4 product", Tol::compose};
  Worst inverse{"  inverse vs (R^T, -R^T t)", Tol::compose};
  Worst act{"  act(p) vs the homogeneous product, |p| <= 2 m", Tol::compose};
  Worst identity_rot{"  T T^-1, T^-1 T vs I (rotation)", Tol::identity_rot};
  Worst identity_trans{"  T T^-1, T^-1 T vs I (translation)", Tol::identity_trans};
  Worst orthonormal{"  R^T R - I of a * b", Tol::orthonormal};
  Worst adj_times{"  adjoint_times(x) vs vee(T hat(x) T^-1)", Tol::adjoint};
  Worst adj_mat{"  adjoint() vs [[R, 0], [hat(t) R, R]]", Tol::adjoint_matrix};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const SE3<S> a = random_pose<S>(angle_at(i % 64, rng), rng);
    const SE3<S> b = random_pose<S>(rng.uniform(0.0, kPi), rng);
    const Vec3<S> p = (unit(rng) * rng.uniform(0.0, 2.0)).template cast<S>();
    const Twist<S> x = random_twist<S>(1.0, 1.0, rng);
    // The exact S values, in double.
    const SE3d a0 = to_d(a);
    const SE3d b0 = to_d(b);
    const Mat4<double> ma = a0.matrix();
    const Vec3<double> p0 = p.template cast<double>();
    const Twist<double> x0 = x.template cast<double>();

    const SE3<S> ab = a * b;
    compose.add(max_abs(to_d(ab).matrix() - ma * b0.matrix()));
    const Mat3<double> rt = a0.rotation_matrix().transpose();
    inverse.add(max_abs(to_d(a.inverse()).rotation_matrix() - rt));
    inverse.add(max_abs(to_d(a.inverse()).translation() + rt * a0.translation()));
    act.add(max_abs(a.act(p).template cast<double>() - (ma * Vec4<double>(p0(0), p0(1), p0(2), 1.0)).head<3>()));
    for (const SE3d& e : {to_d(SE3<S>(a * a.inverse())), to_d(SE3<S>(a.inverse() * a))}) {
      identity_rot.add(rot_error(e, SE3d()));
      identity_trans.add(trans_error(e, SE3d()));
    }
    const Mat3<double> rr = ab.rotation_matrix().template cast<double>();
    orthonormal.add(max_abs(rr.transpose() * rr - Mat3<double>::Identity()));
    Mat4<double> ma_inv = Mat4<double>::Identity();
    ma_inv.topLeftCorner<3, 3>() = rt;
    ma_inv.topRightCorner<3, 1>() = -rt * a0.translation();
    const Twist<double> conj = lieact::vee(Mat4<double>(ma * lieact::hat(x0) * ma_inv));
    adj_times.add(max_abs(a.adjoint_times(x).template cast<double>() - conj));
    Mat6<double> ad_ref;
    ad_ref << a0.rotation_matrix(), Mat3<double>::Zero(), lieact::hat(a0.translation()) * a0.rotation_matrix(),
        a0.rotation_matrix();
    adj_mat.add(max_abs(a.adjoint().template cast<double>() - ad_ref));
    // SO3: Ad(R) w = vee(R hat(w) R^T); hat / vee exact.
    const Vec3<S> w = x.template head<3>();
    const Vec3<double> w0 = w.template cast<double>();
    const Vec3<double> rw = a.rotation().adjoint().template cast<double>() * w0;
    adj_times.add(max_abs(lieact::hat(rw) - a0.rotation_matrix() * lieact::hat(w0) * rt));
    LIEACT_CHECK(lieact::vee(lieact::hat(x)) == x);
    LIEACT_CHECK(Mat3<S>(lieact::hat(w) + lieact::hat(w).transpose()) == Mat3<S>::Zero());

    if constexpr (lieact::ScalarTraits<S>::bounded) {
      // The saturation-reporting members give the same values and report nothing inside
      // the envelope.
      lieact::FixedStatus st;
      const SE3<S> c = a.compose(b, st);
      LIEACT_CHECK(c.rotation_matrix() == ab.rotation_matrix());
      LIEACT_CHECK(c.translation() == ab.translation());
      LIEACT_CHECK(a.act(p, st) == a.act(p));
      LIEACT_CHECK(a.adjoint_times(x, st) == a.adjoint_times(x));
      const SE3<S> ai = a.inverse(st);
      LIEACT_CHECK(ai.translation() == a.inverse().translation());
      LIEACT_CHECK(st.ok());
    }
  }
  compose.report_and_check();
  inverse.report_and_check();
  act.report_and_check();
  identity_rot.report_and_check();
  identity_trans.report_and_check();
  orthonormal.report_and_check();
  adj_times.report_and_check();
  adj_mat.report_and_check();
}

/// exp against Rodrigues / V, exp(log T) = T, exp(-x) = exp(x)^-1, exp(Ad x) = T exp(x) T^-1.
template <typename S>
void check_se3_exp_log(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst exp_rot{"  exp(x) rotation vs Rodrigues, |w| in [0, pi]", Tol::exp_rot};
  Worst exp_trans{"  exp(x) translation vs V v, |v| <= 2 m", Tol::exp_trans};
  Worst rt_rot{"  exp(log T) vs T, rotation", Tol::round_trip_rot};
  Worst rt_trans{"  exp(log T) vs T, translation (m)", Tol::round_trip_trans};
  Worst neg_rot{"  exp(-x) exp(x) vs I, rotation", Tol::exp_inverse};
  Worst neg_trans{"  exp(-x) exp(x) vs I, translation", Tol::exp_inverse};
  Worst conj{"  exp(Ad x) vs T exp(x) T^-1", Tol::conjugation};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    Twist<double> xd;
    xd.head<3>() = unit(rng) * angle_at(i % 64, rng);
    xd.tail<3>() = unit(rng) * rng.uniform(0.0, 2.0);
    const Twist<S> x = xd.template cast<S>();
    const SE3d ref = exp_reference(x.template cast<double>());
    const SE3<S> e = SE3<S>::exp(x);
    exp_rot.add(rot_error(to_d(e), ref));
    exp_trans.add(trans_error(to_d(e), ref));

    const SE3<S> a = random_pose<S>(angle_at(i % 64, rng), rng);
    const SE3d back = to_d(SE3<S>::exp(a.log()));
    rt_rot.add(rot_error(back, to_d(a)));
    rt_trans.add(trans_error(back, to_d(a)));
    const SE3d ne = to_d(SE3<S>(SE3<S>::exp(Twist<S>(-x)) * e));
    neg_rot.add(rot_error(ne, SE3d()));
    neg_trans.add(trans_error(ne, SE3d()));

    const Twist<S> y = random_twist<S>(1.0, 1.0, rng);
    const SE3d lhs = to_d(SE3<S>::exp(a.adjoint_times(y)));
    const SE3d rhs = to_d(SE3<S>(a * SE3<S>::exp(y) * a.inverse()));
    conj.add(max_abs(lhs.matrix() - rhs.matrix()));
  }
  exp_rot.report_and_check();
  exp_trans.report_and_check();
  rt_rot.report_and_check();
  rt_trans.report_and_check();
  neg_rot.report_and_check();
  neg_trans.report_and_check();
  conj.report_and_check();
}

template <typename S>
void check_se3(std::uint64_t salt) {
  check_se3_products<S>(salt);
  check_se3_exp_log<S>(salt + 100);
}

}  // namespace

LIEACT_LIE_SCALAR_SET(se3_generic, "SE3", check_se3, 1501)
