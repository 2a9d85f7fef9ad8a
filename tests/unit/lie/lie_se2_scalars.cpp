/// One SE(2) / SO(2) test set run for every scalar of the core: double, float and the
/// fixed-point LieFixed (Q28), one typed body per algorithm with the bounds of each scalar
/// from test::Tolerance<S> (lie_scalars.hpp). Every result is cast to double and compared
/// with a reference formed in double from the same (S-rounded) inputs by an independent
/// formula: (cos, sin) and V v = ((sin t / t) I + ((1 - cos t) / t) J) v for exp, atan2 and
/// V^-1 = (t/2) cot(t/2) I - (t/2) J for log, the 3x3 homogeneous products for compose and
/// act, the conjugation T hat(x) T^-1 for the adjoint; plus the embedding into SE(3)
/// (to_se3(exp x) = SE3 exp(to_twist3 x), to_so3), the group identities (T T^-1 = I,
/// exp(log T) = T, log(exp x) = x) and hat / vee.
/// Inputs: angles over [-pi, pi] with the edge points first (0, 1e-8, the series thresholds
/// 0.163 and 1 of the Q28 exp, 2.83 where t^2 leaves Q28, pi - 1e-6, pi), then log-uniform in
/// [1e-9, 0.1], within 1e-6 of pi and uniform; |v|, |t|, |p| <= 2 m.
/// Q28 bounds are in LSBs (3.73e-9); the measured maxima are printed. Fixed seeds 1511-1513
/// (printed with the run's seed). Host 10^4 cases for Q28, 2000 for double / float; boards
/// 1000 / 100 (scale=N for more).

#include <lieact/lie/conversions.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include "lie_scalars.hpp"

#include <cmath>
#include <cstdint>

namespace {

using lieact::Mat2;
using lieact::Mat3;
using lieact::SE2;
using lieact::SE3;
using lieact::SO2;
using lieact::SO3;
using lieact::Twist2;
using lieact::Vec2;
using lieact::Vec3;
using lieact::test::Rng;
using lieact::test::Tolerance;
using lieact::test::lie_scalars::case_count;
using lieact::test::lie_scalars::kPi;
using lieact::test::lie_scalars::max_abs;
using lieact::test::lie_scalars::Worst;
using lieact::test::lie_scalars::zone_angle;
using SE2d = lieact::SE2<double>;

/// Angles over [-pi, pi] with the edge points first, then the zones (both signs).
double angle_at(std::uint32_t i, Rng& rng) {
  constexpr double kEdges[] = {0.0,  1e-8, 1e-6, 1e-4, 0.16, 0.17,       0.999,      1.0,
                               1.01, 2.83, 2.9,  kPi - 1e-3, kPi - 1e-6, kPi - 1e-8, kPi};
  constexpr std::uint32_t kN = sizeof kEdges / sizeof kEdges[0];
  const double a = i < kN ? kEdges[i] : zone_angle(rng);
  return rng.below(2) ? a : -a;
}

Vec2<double> disc(double radius, Rng& rng) {
  const double r = rng.uniform(0.0, radius);
  const double phi = rng.uniform(-kPi, kPi);
  return Vec2<double>(r * std::cos(phi), r * std::sin(phi));
}

template <typename S>
SE2d to_d(const SE2<S>& a) {
  return a.template cast<double>();
}

/// A pose with rotation angle `angle` and |t| <= 2 m, rounded to S.
template <typename S>
SE2<S> random_pose(double angle, Rng& rng) {
  return SE2d(SO2<double>::exp(angle), disc(2.0, rng)).template cast<S>();
}

/// (R, t) entries of the difference of two poses (double).
double rot_error(const SE2d& a, const SE2d& b) { return max_abs(a.rotation().matrix() - b.rotation().matrix()); }
double trans_error(const SE2d& a, const SE2d& b) { return max_abs(a.translation() - b.translation()); }

/// exp of (w, vx, vy) in double: (cos t, sin t) and V v with a = sin t / t,
/// b = (1 - cos t) / t = 2 sin^2(t/2) / t (series below 1e-4).
SE2d exp_reference(const Twist2<double>& x) {
  const double t = x(0);
  double a;
  double b;
  if (std::fabs(t) < 1e-4) {
    a = 1 - t * t / 6;
    b = t / 2 - t * t * t / 24;
  } else {
    a = std::sin(t) / t;
    const double sh = std::sin(0.5 * t);
    b = 2 * sh * sh / t;
  }
  const Vec2<double> v(a * x(1) - b * x(2), b * x(1) + a * x(2));
  return SE2d::from_rotation_translation_unchecked(std::cos(t), std::sin(t), v);
}

/// log in double: t = atan2(s, c), V^-1 t with alpha = (t/2) cot(t/2) (series below 1e-4).
Twist2<double> log_reference(const SE2d& a) {
  const double t = std::atan2(a.rotation().sin(), a.rotation().cos());
  const double h = 0.5 * t;
  const double alpha = std::fabs(t) < 1e-4 ? 1 - t * t / 12 : h * std::cos(h) / std::sin(h);
  const Vec2<double> p = a.translation();
  return Twist2<double>(t, alpha * p(0) + h * p(1), -h * p(0) + alpha * p(1));
}

/// The homogeneous 3x3 matrix of (c, s, t) in double.
Mat3<double> matrix_of(const SE2d& a) {
  Mat3<double> m = Mat3<double>::Identity();
  m(0, 0) = a.rotation().cos();
  m(0, 1) = -a.rotation().sin();
  m(1, 0) = a.rotation().sin();
  m(1, 1) = a.rotation().cos();
  m(0, 2) = a.translation()(0);
  m(1, 2) = a.translation()(1);
  return m;
}

/// exp, log, the embedding into SE(3) and the round trips.
template <typename S>
void check_se2_exp_log(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst exp_rot{"  exp(x) rotation vs (cos, sin), angle in [-pi, pi]", Tol::se2_exp_rot};
  Worst exp_trans{"  exp(x) translation vs V v, |v| <= 2 m", Tol::se2_exp_trans};
  Worst embed{"  to_se3(exp x) vs SE3 exp(to_twist3 x)", Tol::se2_embedding};
  Worst log_rot{"  exp_double(log T) vs T, rotation", Tol::se2_log_rot};
  Worst log_trans{"  exp_double(log T) vs T, translation (m)", Tol::se2_log_trans};
  Worst log_twist{"  log T vs the closed form, angle < pi - 1e-3", Tol::se2_log_twist};
  Worst rt{"  exp(log T) vs T", Tol::se2_round_trip};
  Worst log_exp{"  log(exp x) vs x, angle < pi - 1e-3", Tol::se2_log_exp};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = angle_at(i % 64, rng);
    const Vec2<double> v = disc(2.0, rng);
    const Twist2<S> x = Twist2<double>(angle, v(0), v(1)).template cast<S>();
    const Twist2<double> x0 = x.template cast<double>();
    const SE2<S> e = SE2<S>::exp(x);
    const SE2d ref = exp_reference(x0);
    exp_rot.add(rot_error(to_d(e), ref));
    exp_trans.add(trans_error(to_d(e), ref));
    const SE3<S> e3 = SE3<S>::exp(lieact::to_twist3(x));
    embed.add(max_abs(lieact::to_se3(e).matrix().template cast<double>() - e3.matrix().template cast<double>()));
    const bool off_cut = std::fabs(angle) < kPi - 1e-3;
    if (off_cut) log_exp.add(max_abs(e.log().template cast<double>() - x0));

    const SE2<S> a = random_pose<S>(angle_at(i % 64, rng), rng);
    const SE2d a0 = to_d(a);
    const Twist2<S> l = a.log();
    const SE2d back = exp_reference(l.template cast<double>());
    log_rot.add(rot_error(back, a0));
    log_trans.add(trans_error(back, a0));
    const Twist2<double> lr = log_reference(a0);
    if (std::fabs(lr(0)) < kPi - 1e-3) log_twist.add(max_abs(l.template cast<double>() - lr));
    rt.add(max_abs(to_d(SE2<S>::exp(l)).matrix() - a0.matrix()));

    if constexpr (lieact::ScalarTraits<S>::bounded) {
      // The saturation-reporting members give the values of the plain ones (the traced
      // twin, bit for bit) and report nothing inside the envelope.
      lieact::FixedStatus st;
      LIEACT_CHECK(SE2<S>::exp(x, st).translation() == e.translation());
      LIEACT_CHECK(a.log(st) == l);
      LIEACT_CHECK(st.ok());
    }
  }
  exp_rot.report_and_check();
  exp_trans.report_and_check();
  embed.report_and_check();
  log_rot.report_and_check();
  log_trans.report_and_check();
  log_twist.report_and_check();
  rt.report_and_check();
  log_exp.report_and_check();
}

/// Composition, inverse, action, adjoint, hat / vee against closed forms in double.
template <typename S>
void check_se2_products(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst comp_rot{"  a * b vs the 3x3 product, rotation", Tol::se2_compose_rot};
  Worst comp_trans{"  a * b vs the 3x3 product, translation", Tol::se2_compose_trans};
  Worst inv_rot{"  T T^-1 vs I, rotation", Tol::se2_inverse_rot};
  Worst inv_trans{"  T T^-1 vs I, translation", Tol::se2_inverse_trans};
  Worst act{"  act(p) vs the 3x3 product, |p| <= 2 m", Tol::se2_act};
  Worst adj{"  Ad(T) x vs vee(T hat(x) T^-1)", Tol::se2_adjoint};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const SE2<S> a = random_pose<S>(angle_at(i % 64, rng), rng);
    const SE2<S> b = random_pose<S>(rng.uniform(-kPi, kPi), rng);
    const Vec2<S> p = disc(2.0, rng).template cast<S>();
    const Vec2<double> v = disc(1.0, rng);
    const Twist2<S> x = Twist2<double>(rng.uniform(-1.0, 1.0), v(0), v(1)).template cast<S>();
    const SE2d a0 = to_d(a);
    const Mat3<double> ma = matrix_of(a0);
    const Mat3<double> mab = ma * matrix_of(to_d(b));

    const SE2d ab = to_d(SE2<S>(a * b));
    comp_rot.add(max_abs(matrix_of(ab).template topLeftCorner<2, 2>() - mab.topLeftCorner<2, 2>()));
    comp_trans.add(max_abs(ab.translation() - mab.topRightCorner<2, 1>()));
    const SE2d id = to_d(SE2<S>(a * a.inverse()));
    inv_rot.add(rot_error(id, SE2d()));
    inv_trans.add(trans_error(id, SE2d()));
    const Vec2<double> p0 = p.template cast<double>();
    act.add(max_abs(a.act(p).template cast<double>() - (ma * Vec3<double>(p0(0), p0(1), 1.0)).head<2>()));
    // Ad(T) x = vee(T hat(x) T^-1), T^-1 = (R^T, -R^T t) in double.
    Mat3<double> ma_inv = Mat3<double>::Identity();
    ma_inv.topLeftCorner<2, 2>() = ma.topLeftCorner<2, 2>().transpose();
    ma_inv.topRightCorner<2, 1>() = -ma_inv.topLeftCorner<2, 2>() * a0.translation();
    const Twist2<double> x0 = x.template cast<double>();
    const Twist2<double> conj = lieact::vee2(Mat3<double>(ma * lieact::hat2(x0) * ma_inv));
    adj.add(max_abs((a.adjoint() * x).template cast<double>() - conj));
    // hat / vee exact.
    LIEACT_CHECK(lieact::vee2(lieact::hat2(x)) == x);
    LIEACT_CHECK(lieact::vee2(lieact::hat2(x(0))) == x(0));

    if constexpr (lieact::ScalarTraits<S>::bounded) {
      lieact::FixedStatus st;
      LIEACT_CHECK(a.compose(b, st).translation() == (a * b).translation());
      LIEACT_CHECK(a.inverse(st).translation() == a.inverse().translation());
      LIEACT_CHECK(a.act(p, st) == a.act(p));
      LIEACT_CHECK(st.ok());
    }
  }
  comp_rot.report_and_check();
  comp_trans.report_and_check();
  inv_rot.report_and_check();
  inv_trans.report_and_check();
  act.report_and_check();
  adj.report_and_check();
}

/// SO(2): exp against libm and against SE2 exp's rotation, angle against atan2, the group
/// identities, the embedding into SO(3).
template <typename S>
void check_so2(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst exp_e{"  SO2 exp (cos, sin) vs libm", Tol::so2_exp};
  Worst se2_rot{"  SO2 exp vs SE2 exp's rotation", Tol::so2_se2_rotation};
  Worst angle_e{"  SO2 angle() vs atan2", Tol::so2_angle};
  Worst group{"  SO2 exp(log r) vs r, r r^-1 vs I", Tol::so2_group};
  Worst so3{"  to_so3(r) vs SO3 exp about z", Tol::so2_to_so3};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const S th = S(angle_at(i % 64, rng));
    const double t0 = static_cast<double>(th);
    const SO2<S> r = SO2<S>::exp(th);
    const Mat2<double> mr = r.matrix().template cast<double>();
    exp_e.add(std::fmax(std::fabs(mr(0, 0) - std::cos(t0)), std::fabs(mr(1, 0) - std::sin(t0))));
    const Twist2<S> x(th, S(0), S(0));
    se2_rot.add(max_abs(mr - SE2<S>::exp(x).rotation().matrix().template cast<double>()));
    const SO2<S> rr = random_pose<S>(angle_at(i % 64, rng), rng).rotation();
    angle_e.add(std::fabs(static_cast<double>(rr.angle()) -
                          std::atan2(static_cast<double>(rr.sin()), static_cast<double>(rr.cos()))));
    group.add(max_abs((SO2<S>::exp(rr.log()).matrix() - rr.matrix()).template cast<double>()));
    group.add(max_abs((rr * rr.inverse()).matrix().template cast<double>() - Mat2<double>::Identity()));
    const SO3<S> z = SO3<S>::exp(Vec3<S>(S(0), S(0), th));
    so3.add(max_abs((lieact::to_so3(r).matrix() - z.matrix()).template cast<double>()));
  }
  exp_e.report_and_check();
  se2_rot.report_and_check();
  angle_e.report_and_check();
  group.report_and_check();
  so3.report_and_check();
}

template <typename S>
void check_se2(std::uint64_t salt) {
  check_se2_exp_log<S>(salt);
  check_se2_products<S>(salt + 100);
  check_so2<S>(salt + 200);
}

}  // namespace

LIEACT_LIE_SCALAR_SET(se2_so2_generic, "SE2 / SO2 ", check_se2, 1511)
