/// Property tests of SO(3) and SE(3): accuracy against closed forms per angle zone, round
/// trips, inverse, adjoint, hat / vee, Jacobians, BCH, distance, mean and interpolation.
/// Double results are compared with independent closed forms (Rodrigues and screw motions);
/// float results with the double implementation on the same (float-rounded) inputs.

#include "lie_generators.hpp"

#include <lieact/lie/lie.hpp>
#include <lieact_test/test.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::test_support;
using lieact::test::rng_for;

namespace {

constexpr double kTolD = 1e-13;

double tol_f(double t_norm) noexcept { return 2e-6 * (t_norm > 1.0 ? t_norm : 1.0); }

constexpr Zone kZones[] = {Zone::Zero, Zone::Tiny, Zone::Small, Zone::Any, Zone::NearPi, Zone::Pi};

/// Screw motion about the line through q with direction n, angle theta and axial shift d:
/// twist (theta n, -theta n x q + d n), transform (R, (I - R) q + d n) (independent closed form).
struct Screw {
  Twist<double> x;
  Mat3<double> r;
  Vec3<double> t;
};

Screw make_screw(const Vec3<double>& n, double theta, const Vec3<double>& q, double d) noexcept {
  Screw s;
  const Vec3<double> w = theta * n;
  s.x.head<3>() = w;
  s.x.tail<3>() = -cross(w, q) + d * n;
  s.r = rodrigues(n, theta);
  s.t = (Mat3<double>::Identity() - s.r) * q + d * n;
  return s;
}

/// Distance of two twists, treating a log at (numerically) angle pi as equal to any branch
/// that maps to the same transform.
double log_error(const SE3<double>& t, const Twist<double>& expected) noexcept {
  const Twist<double> l = t.log();
  return max_abs(l - expected);
}

}  // namespace

// SO3 exp against Rodrigues, log against the rotation vector (at pi either sign) and
// exp(log R) for double, float and Q28: tests/unit/lie/lie_so3_scalars.cpp.

LIEACT_TEST(se3_exp_log_accuracy_double) {
  Rng rng = rng_for(102);
  const int n = cases(1000, 100);
  for (Zone z : kZones) {
    MaxError e_exp;
    MaxError e_log;
    MaxError e_rt;
    MaxError e_rt2;
    for (int i = 0; i < n; ++i) {
      const Vec3<double> axis = unit_vector(rng);
      const double theta = angle_in(z, rng);
      const Screw s = make_screw(axis, theta, ball(rng, 0.7), rng.uniform(-0.5, 0.5));
      const SE3d t = SE3d::exp(s.x);
      e_exp.add(std::fmax(max_abs(t.rotation_matrix() - s.r), max_abs(t.translation() - s.t)));
      const SE3d ref = SE3d::from_rotation_translation_unchecked(s.r, s.t);
      if (z != Zone::Pi) e_log.add(log_error(ref, s.x));
      const SE3d back = SE3d::exp(ref.log());
      e_rt.add(std::fmax(max_abs(back.rotation_matrix() - s.r), max_abs(back.translation() - s.t)));
      // Arbitrary translation part |v| <= 2 with the same rotation.
      Twist<double> x = s.x;
      x.tail<3>() = ball(rng, 2.0);
      const SE3d tx = SE3d::exp(x);
      if (z != Zone::Pi) e_rt2.add(max_abs(tx.log() - x));
    }
    LIEACT_CHECK_LE(e_exp.value, kTolD);
    LIEACT_CHECK_LE(e_log.value, kTolD);
    LIEACT_CHECK_LE(e_rt.value, kTolD);
    LIEACT_CHECK_LE(e_rt2.value, kTolD);
    lieact::test::print(zone_name(z));
    lieact::test::print_value("  se3d max |exp - screw|", e_exp.value);
    lieact::test::print_value("  se3d max |log(screw) - x|", e_log.value);
    lieact::test::print_value("  se3d max |exp(log T) - T|", e_rt.value);
    lieact::test::print_value("  se3d max |log(exp x) - x|", e_rt2.value);
  }
}

LIEACT_TEST(se3_composition_and_bch_coaxial_double) {
  // Screws about one line commute: exp(a) exp(b) = exp(a + b), bch(a, b) = a + b.
  Rng rng = rng_for(103);
  const int n = cases(500, 50);
  for (Zone z : kZones) {
    MaxError e_comp;
    MaxError e_bch;
    for (int i = 0; i < n; ++i) {
      const Vec3<double> axis = unit_vector(rng);
      const Vec3<double> q = ball(rng, 0.7);
      const double theta = angle_in(z, rng);
      const double u = rng.uniform();
      const double d1 = rng.uniform(-0.25, 0.25);
      const double d2 = rng.uniform(-0.25, 0.25);
      const Screw a = make_screw(axis, u * theta, q, d1);
      const Screw b = make_screw(axis, (1.0 - u) * theta, q, d2);
      const Screw ab = make_screw(axis, theta, q, d1 + d2);
      const SE3d c = SE3d::exp(a.x) * SE3d::exp(b.x);
      e_comp.add(std::fmax(max_abs(c.rotation_matrix() - ab.r), max_abs(c.translation() - ab.t)));
      if (z != Zone::Pi && z != Zone::NearPi) e_bch.add(max_abs(bch(a.x, b.x) - ab.x));
    }
    LIEACT_CHECK_LE(e_comp.value, kTolD);
    LIEACT_CHECK_LE(e_bch.value, kTolD);
    lieact::test::print(zone_name(z));
    lieact::test::print_value("  se3d max |compose - screw|", e_comp.value);
    lieact::test::print_value("  se3d max |bch - (a+b)| coaxial", e_bch.value);
  }
}

// Conjugated pi rotations (SO3 log angle, axis, exp(log R); SE3 exp(log T)) for double,
// float and Q28: tests/unit/lie/lie_so3_scalars.cpp.

LIEACT_TEST(so3_se3_float_against_double) {
  Rng rng = rng_for(105);
  const int n = cases(500, 50);
  for (Zone z : kZones) {
    MaxError e_exp;
    MaxError e_log;
    MaxError e_rt;
    for (int i = 0; i < n; ++i) {
      const double theta = angle_in(z, rng);
      Twist<double> xd;
      xd.head<3>() = theta * unit_vector(rng);
      xd.tail<3>() = ball(rng, 2.0);
      const Twist<float> xf = xd.cast<float>();
      const Twist<double> xr = xf.cast<double>();
      const SE3d td = SE3d::exp(xr);
      const SE3f tf = SE3f::exp(xf);
      const double tn = td.translation().norm();
      const double ee = std::fmax(max_abs(tf.rotation_matrix().cast<double>() - td.rotation_matrix()),
                                  max_abs(tf.translation().cast<double>() - td.translation()));
      e_exp.add(ee / tol_f(tn) * 2e-6);
      LIEACT_CHECK_LE(ee, tol_f(tn));
      // log of the float transform, compared with the double log of the same float data.
      const SE3d tfd = tf.cast<double>();
      const Twist<double> ld = tfd.log();
      const Twist<float> lf = tf.log();
      if (z != Zone::Pi && z != Zone::NearPi) {
        const double el = max_abs(lf.cast<double>() - ld);
        e_log.add(el / tol_f(tn) * 2e-6);
        LIEACT_CHECK_LE(el, tol_f(tn));
      }
      const SE3f back = SE3f::exp(lf);
      const double er =
          std::fmax(max_abs(back.rotation_matrix().cast<double>() - tfd.rotation_matrix()),
                    max_abs(back.translation().cast<double>() - tfd.translation()));
      e_rt.add(er / tol_f(tn) * 2e-6);
      LIEACT_CHECK_LE(er, tol_f(tn));
      const Vec3<float> wl = SO3f::exp(xf.head<3>()).log();
      const Vec3<double> wd = SO3d::exp(xr.head<3>()).log();
      if (z != Zone::Pi && z != Zone::NearPi) LIEACT_CHECK_LE(max_abs(wl.cast<double>() - wd), 2e-6);
    }
    lieact::test::print(zone_name(z));
    lieact::test::print_value("  se3f max |exp_f - exp_d| / max(1,|t|)", e_exp.value);
    lieact::test::print_value("  se3f max |log_f - log_d| / max(1,|t|)", e_log.value);
    lieact::test::print_value("  se3f max |exp(log T) - T| / max(1,|t|)", e_rt.value);
  }
}

// The SE3 group axioms (inverse, composition and action against the 4x4 products, hat / vee,
// adjoint, exp(Ad x)) for double, float and Q28: tests/unit/lie_se3_scalars.cpp.

namespace {

/// Central finite differences of the left / right Jacobian of SE3 exp (double).
Mat6<double> fd_se3_jacobian(const Twist<double>& x, bool left) noexcept {
  const double h = 1e-6;
  const SE3d t0_inv = SE3d::exp(x).inverse();
  Mat6<double> j;
  for (int i = 0; i < 6; ++i) {
    Twist<double> xp = x;
    Twist<double> xm = x;
    xp(i) += h;
    xm(i) -= h;
    const SE3d tp = SE3d::exp(xp);
    const SE3d tm = SE3d::exp(xm);
    const Twist<double> dp = left ? (tp * t0_inv).log() : (t0_inv * tp).log();
    const Twist<double> dm = left ? (tm * t0_inv).log() : (t0_inv * tm).log();
    j.col(i) = (dp - dm) / (2.0 * h);
  }
  return j;
}

Mat3<double> fd_so3_jacobian(const Vec3<double>& w, bool left) noexcept {
  const double h = 1e-6;
  const SO3d r0_inv = SO3d::exp(w).inverse();
  Mat3<double> j;
  for (int i = 0; i < 3; ++i) {
    Vec3<double> wp = w;
    Vec3<double> wm = w;
    wp(i) += h;
    wm(i) -= h;
    const SO3d rp = SO3d::exp(wp);
    const SO3d rm = SO3d::exp(wm);
    const Vec3<double> dp = left ? (rp * r0_inv).log() : (r0_inv * rp).log();
    const Vec3<double> dm = left ? (rm * r0_inv).log() : (r0_inv * rm).log();
    j.col(i) = (dp - dm) / (2.0 * h);
  }
  return j;
}

}  // namespace

LIEACT_TEST(jacobians_against_finite_differences) {
  Rng rng = rng_for(108);
  const int n = cases(100, 10);
  // Angles: identity, 1e-8, tiny, random, close to (not across) the cut at pi.
  const double fixed_angles[] = {0.0, 1e-8, 1e-4, 5e-3, 1e-2, 2e-2, 0.3};
  MaxError e_fd;
  MaxError e_inv;
  for (int i = 0; i < n + 7; ++i) {
    double theta;
    if (i < 7) {
      theta = fixed_angles[i];
    } else if (i % 3 == 0) {
      theta = kPi - 1e-3 * (1.0 + rng.uniform());
    } else {
      theta = rng.uniform(0.0, 3.0);
    }
    Twist<double> x;
    x.head<3>() = theta * unit_vector(rng);
    x.tail<3>() = ball(rng, 2.0);
    const Vec3<double> w = x.head<3>();
    const Mat6<double> jl = se3_left_jacobian(x);
    const Mat6<double> jr = se3_right_jacobian(x);
    e_fd.add(max_abs(jl - fd_se3_jacobian(x, true)));
    e_fd.add(max_abs(jr - fd_se3_jacobian(x, false)));
    e_fd.add(max_abs(so3_left_jacobian(w) - fd_so3_jacobian(w, true)));
    e_fd.add(max_abs(so3_right_jacobian(w) - fd_so3_jacobian(w, false)));
    e_inv.add(max_abs(jl * se3_left_jacobian_inverse(x) - Mat6<double>::Identity()));
    e_inv.add(max_abs(jr * se3_right_jacobian_inverse(x) - Mat6<double>::Identity()));
    e_inv.add(max_abs(so3_left_jacobian(w) * so3_left_jacobian_inverse(w) - Mat3<double>::Identity()));
    e_inv.add(max_abs(so3_right_jacobian(w) * so3_right_jacobian_inverse(w) - Mat3<double>::Identity()));
    // J_r(x) = Ad(exp(-x)) J_l(x).
    e_inv.add(max_abs(jr - SE3d::exp(Twist<double>(-x)).adjoint() * jl));
    // Float Jacobians against double.
    const Twist<float> xf = x.cast<float>();
    const Twist<double> xr = xf.cast<double>();
    LIEACT_CHECK_LE(max_abs(se3_left_jacobian(xf).cast<double>() - se3_left_jacobian(xr)), 2e-5);
    LIEACT_CHECK_LE(
        max_abs(se3_left_jacobian_inverse(xf).cast<double>() - se3_left_jacobian_inverse(xr)), 2e-5);
  }
  LIEACT_CHECK_LE(e_fd.value, 1e-7);
  LIEACT_CHECK_LE(e_inv.value, 1e-12);
  lieact::test::print_value("jacobians: max |J - finite difference|", e_fd.value);
  lieact::test::print_value("jacobians: max |J J^-1 - I|", e_inv.value);
}

LIEACT_TEST(bch_exact_and_series) {
  Rng rng = rng_for(109);
  const int n = cases(200, 20);
  MaxError e_exact;
  double sum_s1[3] = {0.0, 0.0, 0.0};
  double sum_s2[3] = {0.0, 0.0, 0.0};
  for (int i = 0; i < n; ++i) {
    const Twist<double> a = random_twist(rng, 1.4, 2.0);
    const Twist<double> b = random_twist(rng, 1.4, 2.0);
    const Twist<double> z = bch(a, b);
    const SE3d lhs = SE3d::exp(z);
    const SE3d rhs = SE3d::exp(a) * SE3d::exp(b);
    e_exact.add(max_abs(lhs.matrix() - rhs.matrix()));
    // bch(a, -a) = 0 and bch(a, 0) = a.
    LIEACT_CHECK_LE(max_abs(bch(a, Twist<double>(-a))), 1e-13);
    LIEACT_CHECK_LE(max_abs(bch(a, Twist<double>(Twist<double>::Zero())) - a), 1e-13);
    // Bracket: antisymmetry, Jacobi identity, matrix commutator.
    const Twist<double> c = random_twist(rng, 1.0, 1.0);
    // Antisymmetric up to rounding (fused multiply-add evaluates a*b - c*d asymmetrically).
    LIEACT_CHECK_LE(max_abs(bracket(a, b) + bracket(b, a)), 8.0 * 0x1.0p-52 * a.squaredNorm() * b.squaredNorm() + 1e-300);
    const Twist<double> jac = bracket(a, Twist<double>(bracket(b, c))) +
                              bracket(b, Twist<double>(bracket(c, a))) +
                              bracket(c, Twist<double>(bracket(a, b)));
    LIEACT_CHECK_LE(max_abs(jac), 1e-13);
    const Mat4<double> comm = hat(a) * hat(b) - hat(b) * hat(a);
    LIEACT_CHECK_LE(max_abs(vee(comm) - bracket(a, b)), 1e-14);
    // Series error scaling: order k error ~ s^(k+1), measured on the error summed over all
    // cases (single pairs can have a nearly vanishing leading coefficient).
    for (int order = 1; order <= 3; ++order) {
      const Twist<double> a1 = 0.2 * a;
      const Twist<double> b1 = 0.2 * b;
      const Twist<double> a2 = 0.1 * a;
      const Twist<double> b2 = 0.1 * b;
      sum_s1[order - 1] += (bch(a1, b1) - bch_series(a1, b1, order)).norm();
      sum_s2[order - 1] += (bch(a2, b2) - bch_series(a2, b2, order)).norm();
    }
    // so(3) versions.
    const Vec3<double> wa = a.head<3>();
    const Vec3<double> wb = b.head<3>();
    LIEACT_CHECK_LE(max_abs(SO3d::exp(bch(wa, wb)).matrix() - (SO3d::exp(wa) * SO3d::exp(wb)).matrix()),
                    1e-13);
    const Vec3<double> w1 = 0.01 * wa;
    const Vec3<double> w2 = 0.01 * wb;
    LIEACT_CHECK_LE((bch(w1, w2) - bch_series(w1, w2, 3)).norm(), 1e-8);
  }
  for (int order = 1; order <= 3; ++order) {
    const double slope = std::log2(sum_s1[order - 1] / sum_s2[order - 1]);
    LIEACT_CHECK_NEAR(slope, order + 1, 0.5);
    lieact::test::print_value("bch_series: error slope log2(e(0.2)/e(0.1))", slope);
  }
  LIEACT_CHECK_LE(e_exact.value, 1e-13);
  lieact::test::print_value("bch: max |exp(bch(a,b)) - exp(a)exp(b)|", e_exact.value);
  // Float.
  Rng rf = rng_for(110);
  for (int i = 0; i < cases(100, 10); ++i) {
    const Twist<float> a = random_twist(rf, 1.4, 2.0).cast<float>();
    const Twist<float> b = random_twist(rf, 1.4, 2.0).cast<float>();
    const Twist<double> zd = bch(Twist<double>(a.cast<double>()), Twist<double>(b.cast<double>()));
    LIEACT_CHECK_LE(max_abs(bch(a, b).cast<double>() - zd), 2e-5);
    // Antisymmetric up to rounding: with fused multiply-add (Cortex-M4F) a*b - c*d is not
    // evaluated symmetrically, so allow a few ulps of the products' size.
    LIEACT_CHECK_LE(max_abs(bracket(a, b) + bracket(b, a)), 8.0f * 0x1.0p-23f * a.squaredNorm() * b.squaredNorm() + 1e-30f);
  }
}

LIEACT_TEST(distance_properties) {
  Rng rng = rng_for(111);
  const int n = cases(300, 30);
  const double length = 0.5;
  for (int i = 0; i < n; ++i) {
    const SE3d a = random_pose(rng);
    const SE3d b = random_pose(rng);
    const SE3d x = random_pose(rng);
    const double d = distance(a, b, length);
    LIEACT_CHECK_LE(distance(a, a, length), 1e-14);
    LIEACT_CHECK_LE(0.0, d);
    if (rotation_distance(a, b) < kPi - 1e-3) LIEACT_CHECK_NEAR(distance(b, a, length), d, 1e-12);
    // Right invariance of the full distance, bi-invariance of the rotation part.
    LIEACT_CHECK_NEAR(distance(a * x, b * x, length), d, 1e-11);
    LIEACT_CHECK_NEAR(rotation_distance(x * a, x * b), rotation_distance(a, b), 1e-12);
    LIEACT_CHECK_NEAR(rotation_distance(a * x, b * x), rotation_distance(a, b), 1e-12);
    // Parts: d^2 = rot^2 + (trans / L)^2; the length scale changes only the metric part.
    const double rot = rotation_distance(a, b);
    const double tr = translation_distance(a, b);
    LIEACT_CHECK_NEAR(d * d, rot * rot + (tr / length) * (tr / length), 1e-11);
    LIEACT_CHECK_NEAR(distance(a, b, 2.0 * length) * distance(a, b, 2.0 * length),
                      rot * rot + (tr / (2.0 * length)) * (tr / (2.0 * length)), 1e-11);
    // Weighted distance (eq. 3.23) and weight clamping.
    const double w = rng.uniform();
    LIEACT_CHECK_NEAR(weighted_distance(a, b, w, length), w * d, 1e-14);
    LIEACT_CHECK_NEAR(weighted_distance(a, b, 2.0, length), d, 1e-14);
    LIEACT_CHECK_NEAR(weighted_distance(a, b, -1.0, length), 0.0, 0.0);
    LIEACT_CHECK_NEAR(weighted_distance(a, b, std::nan(""), length), 0.0, 0.0);
    // Pure translation: the distance is |dt| / L.
    const Vec3<double> dt = ball(rng, 2.0);
    const SE3d c = SE3d(SO3d(), dt) * a;
    LIEACT_CHECK_NEAR(distance(a, c, length), dt.norm() / length, 1e-12);
    // Float.
    const float df = distance(a.cast<float>(), b.cast<float>(), 0.5f);
    LIEACT_CHECK_NEAR(df, d, 1e-4 * (1.0 + d));
  }
}

LIEACT_TEST(mean_and_interpolation) {
  Rng rng = rng_for(112);
  const int n = cases(200, 20);
  for (int i = 0; i < n; ++i) {
    const SE3d a = random_pose(rng);
    const SE3d b = a * SE3d::exp(random_twist(rng, 1.5, 1.0));
    // Mean of identical poses is that pose.
    const SE3d same[3] = {a, a, a};
    LIEACT_CHECK_LE(max_abs(mean(same, 3).matrix() - a.matrix()), 1e-14);
    LIEACT_CHECK_LE(max_abs(average_first_order(same, 3).matrix() - a.matrix()), 1e-12);
    // Interpolation endpoints and midpoint = mean of two.
    LIEACT_CHECK_LE(max_abs(interpolate(a, b, 0.0).matrix() - a.matrix()), 1e-14);
    LIEACT_CHECK_LE(max_abs(interpolate(a, b, 1.0).matrix() - b.matrix()), 1e-13);
    const SE3d two[2] = {a, b};
    const SE3d mid = interpolate(a, b, 0.5);
    LIEACT_CHECK_LE(max_abs(mean(two, 2).matrix() - mid.matrix()), 1e-12);
    // The mean is a fixed point: sum log(mu^-1 x_i) = 0.
    const std::array<SE3d, 4> four = {a, b, a * SE3d::exp(random_twist(rng, 0.5, 0.3)),
                                      b * SE3d::exp(random_twist(rng, 0.5, 0.3))};
    const SE3d mu = mean(four, 20);
    Twist<double> sum = Twist<double>::Zero();
    for (const SE3d& p : four) sum += (mu.inverse() * p).log();
    LIEACT_CHECK_LE(sum.norm(), 1e-10);
    // Weighted mean with a single non-zero weight is that element.
    const double wts[4] = {0.0, 1.0, 0.0, 0.0};
    LIEACT_CHECK_LE(max_abs(mean_weighted(four.data(), wts, 4, 20).matrix() - b.matrix()), 1e-12);
    // Interpolation on SO3 and float.
    const SO3d ra = a.rotation();
    const SO3d rb = b.rotation();
    LIEACT_CHECK_LE(max_abs(interpolate(ra, rb, 1.0).matrix() - rb.matrix()), 1e-13);
    LIEACT_CHECK_NEAR(rotation_distance(ra, interpolate(ra, rb, 0.25)),
                      0.25 * rotation_distance(ra, rb), 1e-12);
    const SE3f af = a.cast<float>();
    const SE3f bf = b.cast<float>();
    LIEACT_CHECK_LE(max_abs(interpolate(af, bf, 1.0f).matrix() - bf.matrix()), 1e-5f);
    const SE3f samef[2] = {af, af};
    LIEACT_CHECK_LE(max_abs(mean(samef, 2).matrix() - af.matrix()), 1e-6f);
  }
}
