/// The rest of the Lie room on the fixed-point scalar (Fixed<28>): SO2fx / SE2fx edges,
/// DualQuaternionfx, the SO3 / SE3 Jacobians and their inverses, distance, mean and
/// interpolate. Each check compares against the double code of the exactly converted input
/// (the fixed-point input converted to double, so only the fixed-point arithmetic is
/// measured), over the full angle range with its edge points (0, 1e-8, the series
/// thresholds, pi - 1e-6, pi); the double Jacobians are checked against central finite
/// differences of exp / log, and the fixed ones by J J^-1 = I in Q28. Saturation status is
/// checked on inputs outside the envelope of docs/fixed_point.md. Bounds are in LSB of Q28
/// (3.73e-9); the measured maxima are printed. Host: ~1e4 cases per check; boards: ~200
/// (scale=N multiplies).

#include <lieact/lie/conversions.hpp>
#include <lieact/lie/distance.hpp>
#include <lieact/lie/dual_quaternion.hpp>
#include <lieact/lie/jacobians.hpp>
#include <lieact/lie/mean.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact_test/test.hpp>

#include "fixed_lie_support.hpp"

#include <cmath>
#include <cstdint>

namespace {

using lieact::fixed_lie_test::count;
using lieact::fixed_lie_test::kLsb;
using lieact::fixed_lie_test::kPi;
using lieact::fixed_lie_test::to_d;
using lieact::fixed_lie_test::to_fx;
using lieact::fixed_lie_test::unit;
using lieact::FixedStatus;
using Q = lieact::LieFixed;
using lieact::DualQuaterniond;
using lieact::DualQuaternionfx;
using lieact::SE2d;
using lieact::SE2fx;
using lieact::SE3d;
using lieact::SE3fx;
using lieact::SO2d;
using lieact::SO2fx;
using lieact::SO3d;
using lieact::SO3fx;
using Td = lieact::Twist<double>;
using Tq = lieact::Twistfx;
using T2d = lieact::Twist2<double>;
using T2q = lieact::Twist2<Q>;
using V2d = lieact::Vec2<double>;
using V2q = lieact::Vec2<Q>;
using V3d = lieact::Vec3<double>;
using V3q = lieact::Vec3fx;
using M3d = lieact::Mat3<double>;
using M6d = lieact::Mat6<double>;
using M3q = lieact::Mat3fx;
using M6q = lieact::Mat6fx;


/// Angles in [0, pi] with the edge points first (both series thresholds: 0.163 of the exp
/// coefficients, 1.0 of the fixed-point Jacobian series).
double angle_at(std::uint32_t i, lieact::test::Rng& rng) {
  constexpr double kEdges[] = {0.0,  1e-8, 1e-6, 1e-4,       0.16,       0.17,       0.999,
                               1.0,  1.01, 2.83, 2.9,        kPi - 1e-3, kPi - 1e-6, kPi};
  constexpr std::uint32_t kN = sizeof kEdges / sizeof kEdges[0];
  if (i < kN) return kEdges[i];
  return rng.uniform(0.0, kPi);
}

/// Fixed-size only (the board images have no heap).
template <typename D>
double max_abs(const Eigen::MatrixBase<D>& m) {
  return m.cwiseAbs().maxCoeff();
}

template <typename M>
auto dbl(const M& m) {
  return m.template cast<double>().eval();
}

SE2d to_d(const SE2fx& a) {
  return SE2d::from_rotation_translation_unchecked(a.rotation().cos().to_double(), a.rotation().sin().to_double(),
                                                   a.translation().cast<double>());
}
SE2fx to_fx(const SE2d& a) {
  return SE2fx::from_rotation_translation_unchecked(Q(a.rotation().cos()), Q(a.rotation().sin()),
                                                   a.translation().cast<Q>());
}

struct Err {
  double rot = 0;
  double trans = 0;
  void add(const SE3d& a, const SE3d& b) {
    rot = std::fmax(rot, max_abs(a.rotation_matrix() - b.rotation_matrix()));
    trans = std::fmax(trans, max_abs(a.translation() - b.translation()));
  }
  void add(const SE2d& a, const SE2d& b) {
    rot = std::fmax(rot, max_abs(a.rotation().matrix() - b.rotation().matrix()));
    trans = std::fmax(trans, max_abs(a.translation() - b.translation()));
  }
};

void report(const char* what, const Err& e) {
  lieact::test::print(what);
  lieact::test::print_value("  max rotation entry error", e.rot);
  lieact::test::print_value("  max translation error (m)", e.trans);
}

SE3d random_pose(double angle, double max_t, lieact::test::Rng& rng) {
  return SE3d(SO3d::exp(unit(rng) * angle), unit(rng) * rng.uniform(0.0, max_t));
}

SE2d random_pose2(double angle, lieact::test::Rng& rng) {
  const double a = rng.below(2) ? angle : -angle;
  const double r = rng.uniform(0.0, 2.0);
  const double phi = rng.uniform(-kPi, kPi);
  return SE2d(SO2d::exp(a), V2d(r * std::cos(phi), r * std::sin(phi)));
}

// ---------------------------------------------------------------------------------------
// SO2fx / SE2fx

// SO2fx / SE2fx exp, log, compose, inverse, act and the checked members against double:
// the SE2 / SO2 set over double, float and Q28 (tests/unit/lie/lie_se2_scalars.cpp).

LIEACT_TEST(so2q_from_matrix_and_se2q_edges) {
  auto rng = lieact::test::rng_for(402);
  const std::uint32_t n = count(2000, 100);
  double err = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    // A scaled, perturbed rotation: (m00 + m11, m10 - m01) reaches 2 * 3 = 6, whose square
    // is far outside Q28; the projection must still give the rotation.
    const double a = rng.uniform(-kPi, kPi);
    const double k = rng.uniform(1e-3, 3.0);
    lieact::Mat2<double> m = k * SO2d::exp(a).matrix();
    m(0, 1) += rng.uniform(-1e-3, 1e-3) * k;
    const SO2fx r = SO2fx::from_matrix(m.cast<Q>());
    const SO2d ref = SO2d::from_matrix(m.cast<Q>().cast<double>());
    err = std::fmax(err, max_abs(r.matrix().cast<double>() - ref.matrix()));
  }
  lieact::test::print_value("SO2fx::from_matrix of scaled matrices (|k| <= 3) vs double", err);
  LIEACT_CHECK_LE(err, 4 * kLsb);
  LIEACT_CHECK(SO2fx::from_matrix(lieact::Mat2<Q>::Zero()).cos() == Q(1));
  // Exact zero and the identity; a tiny rotation keeps its angle (no squared norm).
  LIEACT_CHECK(SE2fx::exp(T2q::Zero()).translation() == V2q::Zero());
  LIEACT_CHECK(SE2fx().log() == T2q::Zero());
  T2q x;
  x << Q::from_raw(3), Q(1.5), Q(-0.5);
  const SE2fx t = SE2fx::exp(x);
  LIEACT_CHECK(t.log()(0) == Q::from_raw(3));
  LIEACT_CHECK_NEAR(t.log().cast<double>()(1), 1.5, 4 * kLsb);
  // pi and |theta| beyond 2.83 (theta^2 out of range): in range, exact to a few LSB.
  x << Q(kPi), Q(1.0), Q(2.0);
  const SE2d ref = SE2d::exp(x.cast<double>());
  FixedStatus st;
  const SE2fx tp = SE2fx::exp(x, st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK_LE(max_abs(to_d(tp).translation() - ref.translation()), 8 * kLsb);
}

// ---------------------------------------------------------------------------------------
// DualQuaternionfx

/// Dual quaternion coefficients compared up to the common sign (q and -q are one pose).
double dq_err(const DualQuaternionfx& a, const DualQuaterniond& b) {
  const lieact::Vec4<double> ar = a.real().coeffs().cast<double>();
  const lieact::Vec4<double> ad = a.dual().cast<double>();
  const double sg = ar.dot(b.real().coeffs()) < 0 ? -1.0 : 1.0;
  return std::fmax(max_abs(sg * ar - b.real().coeffs()), max_abs(sg * ad - b.dual()));
}

DualQuaterniond dq_to_d(const DualQuaternionfx& a) {
  return DualQuaterniond::from_coeffs_unchecked(a.real().coeffs().cast<double>(), a.dual().cast<double>());
}

LIEACT_TEST(dual_quaternionq_matches_double) {
  auto rng = lieact::test::rng_for(403);
  const std::uint32_t n = count(10000, 200);
  double from_e = 0;
  Err to_e;
  Err comp_e;
  Err exp_e;
  Err log_e;
  Err inv_e;
  double act_e = 0;
  Err sclerp_e;
  bool status_ok = true;
  for (std::uint32_t i = 0; i < n; ++i) {
    const SE3fx aq = to_fx(random_pose(angle_at(i % 48, rng), 2.0, rng));
    const SE3fx bq = to_fx(random_pose(rng.uniform(0.0, kPi), 2.0, rng));
    const SE3d ad = to_d(aq);
    const SE3d bd = to_d(bq);
    const DualQuaternionfx qa = DualQuaternionfx::from_se3(aq);
    const DualQuaternionfx qb = lieact::to_dual_quaternion(bq);
    from_e = std::fmax(from_e, dq_err(qa, DualQuaterniond::from_se3(ad)));
    to_e.add(to_d(qa.to_se3()), ad);
    FixedStatus st;
    comp_e.add(to_d(qa.compose(qb, st).to_se3()), ad * bd);
    inv_e.add(to_d((qa * qa.inverse()).to_se3()), SE3d());
    const V3q p = (unit(rng) * rng.uniform(0.0, 2.0)).cast<Q>();
    act_e = std::fmax(act_e, max_abs(qa.act(p, st).cast<double>() - ad.act(p.cast<double>())));
    const Tq xq = ad.log().cast<Q>();
    exp_e.add(to_d(DualQuaternionfx::exp(xq, st).to_se3()), SE3d::exp(xq.cast<double>()));
    log_e.add(SE3d::exp(qa.log(st).cast<double>()), to_d(qa.to_se3()));
    if (!st.ok()) status_ok = false;
    if (!(qa.compose(qb, st).dual() == (qa * qb).dual()) || !(qa.act(p, st) == qa.act(p)) ||
        !(qa.log(st) == qa.log()) || !(DualQuaternionfx::exp(xq, st).dual() == DualQuaternionfx::exp(xq).dual()))
      status_ok = false;
    // sclerp at a random parameter, against the double sclerp of the same elements.
    if (i % 4 == 0) {
      const Q s(rng.uniform(0.0, 1.0));
      const DualQuaternionfx m = lieact::sclerp(qa, qb, s);
      const DualQuaterniond md = lieact::sclerp(dq_to_d(qa), dq_to_d(qb), s.to_double());
      sclerp_e.add(to_d(m.to_se3()), md.to_se3());
    }
  }
  lieact::test::print_value("DualQuaternionfx::from_se3 coefficients vs double", from_e);
  report("DualQuaternionfx to_se3(from_se3 T) vs T:", to_e);
  report("DualQuaternionfx a * b vs SE3d product:", comp_e);
  report("DualQuaternionfx q q^-1 vs I:", inv_e);
  lieact::test::print_value("DualQuaternionfx act(p) vs double, |p| <= 2 m", act_e);
  report("DualQuaternionfx::exp vs SE3d::exp:", exp_e);
  report("SE3d::exp(DualQuaternionfx::log) vs the pose:", log_e);
  report("sclerp vs double sclerp of the same elements:", sclerp_e);
  LIEACT_CHECK(status_ok);
  LIEACT_CHECK_LE(from_e, 8 * kLsb);
  LIEACT_CHECK_LE(to_e.rot, 16 * kLsb);
  LIEACT_CHECK_LE(to_e.trans, 16 * kLsb);
  LIEACT_CHECK_LE(comp_e.rot, 32 * kLsb);
  LIEACT_CHECK_LE(comp_e.trans, 32 * kLsb);
  LIEACT_CHECK_LE(inv_e.rot, 16 * kLsb);
  LIEACT_CHECK_LE(inv_e.trans, 16 * kLsb);
  LIEACT_CHECK_LE(act_e, 32 * kLsb);  // max over 40 seeds: 18 LSB
  LIEACT_CHECK_LE(exp_e.rot, 32 * kLsb);
  LIEACT_CHECK_LE(exp_e.trans, 32 * kLsb);
  LIEACT_CHECK_LE(log_e.rot, 32 * kLsb);
  LIEACT_CHECK_LE(log_e.trans, 32 * kLsb);
  LIEACT_CHECK_LE(sclerp_e.rot, 64 * kLsb);
  LIEACT_CHECK_LE(sclerp_e.trans, 64 * kLsb);
}

// ---------------------------------------------------------------------------------------
// Jacobians

/// Central finite differences of the double exp: column j of J_l(x) is
/// (log(exp(x + h e_j) exp(x)^-1) - log(exp(x - h e_j) exp(x)^-1)) / 2h; J_r with exp(x)^-1
/// on the left.
M6d se3_fd_jacobian(const Td& x, bool left) {
  constexpr double h = 1e-6;
  const SE3d e_inv = SE3d::exp(x).inverse();
  M6d j;
  for (int c = 0; c < 6; ++c) {
    Td dx = Td::Zero();
    dx(c) = h;
    const SE3d p = SE3d::exp(Td(x + dx));
    const SE3d m = SE3d::exp(Td(x - dx));
    const Td lp = left ? (p * e_inv).log() : (e_inv * p).log();
    const Td lm = left ? (m * e_inv).log() : (e_inv * m).log();
    j.col(c) = (lp - lm) / (2 * h);
  }
  return j;
}

M3d so3_fd_jacobian(const V3d& w, bool left) {
  constexpr double h = 1e-6;
  const SO3d e_inv = SO3d::exp(w).inverse();
  M3d j;
  for (int c = 0; c < 3; ++c) {
    V3d dw = V3d::Zero();
    dw(c) = h;
    const SO3d p = SO3d::exp(V3d(w + dw));
    const SO3d m = SO3d::exp(V3d(w - dw));
    const V3d lp = left ? (p * e_inv).log() : (e_inv * p).log();
    const V3d lm = left ? (m * e_inv).log() : (e_inv * m).log();
    j.col(c) = (lp - lm) / (2 * h);
  }
  return j;
}

LIEACT_TEST(jacobians_double_match_finite_differences) {
  // The reference itself: the double Jacobians against central differences of exp / log
  // (angle < pi - 0.05 keeps the differenced log away from its branch cut).
  auto rng = lieact::test::rng_for(404);
  const std::uint32_t n = count(300, 10);
  double so3 = 0;
  double se3 = 0;
  double inv = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    Td x;
    x.head<3>() = unit(rng) * std::fmin(angle_at(i % 32, rng), kPi - 0.05);
    x.tail<3>() = unit(rng) * rng.uniform(0.0, 2.0);
    const V3d w = x.head<3>();
    so3 = std::fmax(so3, max_abs(lieact::so3_left_jacobian(w) - so3_fd_jacobian(w, true)));
    so3 = std::fmax(so3, max_abs(lieact::so3_right_jacobian(w) - so3_fd_jacobian(w, false)));
    const M6d fl = se3_fd_jacobian(x, true);
    const M6d fr = se3_fd_jacobian(x, false);
    se3 = std::fmax(se3, max_abs(lieact::se3_left_jacobian(x) - fl));
    se3 = std::fmax(se3, max_abs(lieact::se3_right_jacobian(x) - fr));
    inv = std::fmax(inv, max_abs(lieact::se3_left_jacobian_inverse(x) * fl - M6d::Identity()));
    inv = std::fmax(inv, max_abs(lieact::se3_right_jacobian_inverse(x) * fr - M6d::Identity()));
  }
  lieact::test::print_value("SO3 J_l, J_r (double) vs finite differences", so3);
  lieact::test::print_value("SE3 J_l, J_r (double) vs finite differences", se3);
  lieact::test::print_value("SE3 J^-1 (double) * finite-difference J vs I", inv);
  LIEACT_CHECK_LE(so3, 1e-7);
  LIEACT_CHECK_LE(se3, 1e-7);
  LIEACT_CHECK_LE(inv, 1e-7);
}

struct JacErr {
  double so3 = 0;
  double so3_inv = 0;
  double se3 = 0;
  double se3_inv = 0;
  double so3_id = 0;
  double se3_id = 0;
  double q_ratio = 0;   // max |Q entry| / |v| (double), the envelope of the SE3 blocks
  double qi_ratio = 0;  // max |J^-1 Q J^-1 entry| / |v|
};

/// All eight Jacobians of x in Q28 against double of the converted input, and J J^-1 - I.
void jacobian_case(const Tq& xq, JacErr& e, bool& status_ok) {
  const Td xd = xq.cast<double>();
  const V3q wq = xq.head<3>();
  const V3d wd = xd.head<3>();
  FixedStatus st;
  const M3q jl = lieact::so3_left_jacobian(wq, st);
  const M3q jr = lieact::so3_right_jacobian(wq, st);
  const M3q jli = lieact::so3_left_jacobian_inverse(wq, st);
  const M3q jri = lieact::so3_right_jacobian_inverse(wq, st);
  e.so3 = std::fmax(e.so3, max_abs(dbl(jl) - lieact::so3_left_jacobian(wd)));
  e.so3 = std::fmax(e.so3, max_abs(dbl(jr) - lieact::so3_right_jacobian(wd)));
  e.so3_inv = std::fmax(e.so3_inv, max_abs(dbl(jli) - lieact::so3_left_jacobian_inverse(wd)));
  e.so3_inv = std::fmax(e.so3_inv, max_abs(dbl(jri) - lieact::so3_right_jacobian_inverse(wd)));
  e.so3_id = std::fmax(e.so3_id, max_abs(dbl(M3q(jl * jli)) - M3d::Identity()));
  e.so3_id = std::fmax(e.so3_id, max_abs(dbl(M3q(jr * jri)) - M3d::Identity()));
  const M6q sl = lieact::se3_left_jacobian(xq, st);
  const M6q sr = lieact::se3_right_jacobian(xq, st);
  const M6q sli = lieact::se3_left_jacobian_inverse(xq, st);
  const M6q sri = lieact::se3_right_jacobian_inverse(xq, st);
  e.se3 = std::fmax(e.se3, max_abs(dbl(sl) - lieact::se3_left_jacobian(xd)));
  e.se3 = std::fmax(e.se3, max_abs(dbl(sr) - lieact::se3_right_jacobian(xd)));
  e.se3_inv = std::fmax(e.se3_inv, max_abs(dbl(sli) - lieact::se3_left_jacobian_inverse(xd)));
  e.se3_inv = std::fmax(e.se3_inv, max_abs(dbl(sri) - lieact::se3_right_jacobian_inverse(xd)));
  e.se3_id = std::fmax(e.se3_id, max_abs(dbl(M6q(sl * sli)) - M6d::Identity()));
  e.se3_id = std::fmax(e.se3_id, max_abs(dbl(M6q(sr * sri)) - M6d::Identity()));
  const double nv = xd.tail<3>().norm();
  if (nv > 0.1) {
    e.q_ratio = std::fmax(e.q_ratio, max_abs(lieact::se3_left_jacobian(xd).bottomLeftCorner<3, 3>()) / nv);
    e.qi_ratio =
        std::fmax(e.qi_ratio, max_abs(lieact::se3_left_jacobian_inverse(xd).bottomLeftCorner<3, 3>()) / nv);
  }
  // The plain forms give the same values.
  if (!(lieact::se3_left_jacobian_inverse(xq) == sli) || !(lieact::so3_left_jacobian(wq) == jl))
    status_ok = false;
  if (!st.ok()) status_ok = false;
}

void report(const char* what, const JacErr& e) {
  lieact::test::print(what);
  lieact::test::print_value("  SO3 J_l, J_r entries", e.so3);
  lieact::test::print_value("  SO3 J_l^-1, J_r^-1 entries", e.so3_inv);
  lieact::test::print_value("  SE3 J_l, J_r entries", e.se3);
  lieact::test::print_value("  SE3 J_l^-1, J_r^-1 entries", e.se3_inv);
  lieact::test::print_value("  SO3 J J^-1 - I in Q28", e.so3_id);
  lieact::test::print_value("  SE3 J J^-1 - I in Q28", e.se3_id);
  lieact::test::print_value("  max |Q entry| / |v|", e.q_ratio);
  lieact::test::print_value("  max |J^-1 Q J^-1 entry| / |v|", e.qi_ratio);
}

LIEACT_TEST(jacobians_q_match_double_over_full_angle_range) {
  auto rng = lieact::test::rng_for(405);
  const std::uint32_t n = count(10000, 200);
  JacErr e;
  JacErr edge;
  bool ok = true;
  for (std::uint32_t i = 0; i < n; ++i) {
    Td x;
    x.head<3>() = unit(rng) * angle_at(i % 48, rng);
    x.tail<3>() = unit(rng) * rng.uniform(0.0, 2.0);
    jacobian_case(x.cast<Q>(), e, ok);
    // The edge of the envelope: |v| up to 3.9 m (X V + V X reaches 2 |v|), status ok.
    if (i % 8 == 0) {
      x.tail<3>() = unit(rng) * 3.9;
      jacobian_case(x.cast<Q>(), edge, ok);
    }
  }
  report("Jacobians in Q28 vs double, |w| in [0, pi], |v| <= 2 m:", e);
  report("Jacobians in Q28 vs double, |w| in [0, pi], |v| = 3.9 m:", edge);
  LIEACT_CHECK_LE(edge.se3, 64 * kLsb);
  LIEACT_CHECK_LE(edge.se3_inv, 128 * kLsb);
  LIEACT_CHECK(ok);
  LIEACT_CHECK_LE(e.so3, 8 * kLsb);
  LIEACT_CHECK_LE(e.so3_inv, 8 * kLsb);
  LIEACT_CHECK_LE(e.se3, 32 * kLsb);
  LIEACT_CHECK_LE(e.se3_inv, 64 * kLsb);
  LIEACT_CHECK_LE(e.so3_id, 16 * kLsb);
  LIEACT_CHECK_LE(e.se3_id, 64 * kLsb);
}

LIEACT_TEST(jacobians_q_near_zero_and_beyond_pi) {
  auto rng = lieact::test::rng_for(406);
  const std::uint32_t n = count(3000, 60);
  JacErr small;
  JacErr large;
  double jl_large = 0;
  bool ok = true;
  for (std::uint32_t i = 0; i < n; ++i) {
    // |w| = 2^-27 .. 1 (few-LSB rotations keep their Jacobian), |v| <= 2.
    Td x;
    const double a = std::ldexp(1.0, -static_cast<int>(rng.below(27))) * rng.uniform(0.5, 1.0);
    x.head<3>() = unit(rng) * a;
    x.tail<3>() = unit(rng) * rng.uniform(0.0, 2.0);
    jacobian_case(x.cast<Q>(), small, ok);
    // pi < |w| <= 4.5 (J^-1 still in range; h = (t/2) cot(t/2) negative), |v| <= 0.5.
    x.head<3>() = unit(rng) * rng.uniform(kPi, 4.5);
    x.tail<3>() = unit(rng) * rng.uniform(0.0, 0.5);
    jacobian_case(x.cast<Q>(), large, ok);
    // J_l alone is in range for any |w| < 8 (t^2 = 49 would not be).
    const V3q wq = (unit(rng) * rng.uniform(4.5, 7.9)).cast<Q>();
    FixedStatus st;
    const M3q jl = lieact::so3_left_jacobian(wq, st);
    if (!st.ok()) ok = false;
    jl_large = std::fmax(jl_large, max_abs(dbl(jl) - lieact::so3_left_jacobian(V3d(wq.cast<double>()))));
  }
  report("Jacobians, |w| = 2^-27 .. 1:", small);
  report("Jacobians, pi < |w| <= 4.5, |v| <= 0.5 m:", large);
  lieact::test::print_value("SO3 J_l, 4.5 <= |w| < 7.9", jl_large);
  LIEACT_CHECK(ok);
  LIEACT_CHECK_LE(small.so3, 4 * kLsb);
  LIEACT_CHECK_LE(small.so3_inv, 4 * kLsb);
  LIEACT_CHECK_LE(small.se3, 16 * kLsb);
  LIEACT_CHECK_LE(small.se3_inv, 16 * kLsb);
  LIEACT_CHECK_LE(large.so3, 8 * kLsb);
  LIEACT_CHECK_LE(large.so3_inv, 64 * kLsb);
  LIEACT_CHECK_LE(large.se3, 32 * kLsb);
  LIEACT_CHECK_LE(large.se3_inv, 256 * kLsb);
  LIEACT_CHECK_LE(jl_large, 8 * kLsb);
  // Zero twist: the identity exactly.
  LIEACT_CHECK(lieact::se3_left_jacobian(Tq(Tq::Zero())) == M6q::Identity());
  LIEACT_CHECK(lieact::se3_right_jacobian_inverse(Tq(Tq::Zero())) == M6q::Identity());
}

// ---------------------------------------------------------------------------------------
// distance, mean, interpolate

LIEACT_TEST(distance_q_matches_double) {
  auto rng = lieact::test::rng_for(407);
  const std::uint32_t n = count(10000, 200);
  double rot = 0;
  double trans = 0;
  double comb = 0;
  bool ok = true;
  constexpr double kScales[] = {1.0, 2.0, 0.5};
  for (std::uint32_t i = 0; i < n; ++i) {
    // Pose pairs with |t| <= 2 m each (relative translation <= 4 m); L = 0.5 m only for
    // pairs within 1 m (the envelope: |w|^2 + (|v| / L)^2 < 64).
    const double l = kScales[i % 3];
    const double max_t = l < 1.0 ? 0.5 : 2.0;
    const SE3fx a = to_fx(random_pose(rng.uniform(0.0, kPi), max_t, rng));
    const SE3fx b = to_fx(random_pose(angle_at(i % 48, rng), max_t, rng));
    const SE3d ad = to_d(a);
    const SE3d bd = to_d(b);
    FixedStatus st;
    const Q lq(l);
    rot = std::fmax(rot, std::fabs(lieact::rotation_distance(a, b).to_double() - lieact::rotation_distance(ad, bd)));
    trans = std::fmax(trans, std::fabs(lieact::translation_distance(a, b, st).to_double() -
                                       lieact::translation_distance(ad, bd)));
    comb = std::fmax(comb, std::fabs(lieact::distance(a, b, lq, st).to_double() -
                                     lieact::distance(ad, bd, lq.to_double())));
    if (!st.ok()) ok = false;
  }
  lieact::test::print_value("rotation_distance vs double (rad)", rot);
  lieact::test::print_value("translation_distance vs double (m), relative |t| <= 4 m", trans);
  lieact::test::print_value("distance(L = 0.5, 1, 2) vs double", comb);
  LIEACT_CHECK(ok);
  // Near pi the angle is ill-conditioned in the matrix entries (d theta ~ dR / sin theta).
  LIEACT_CHECK_LE(rot, 1e-6);
  LIEACT_CHECK_LE(trans, 1e-6);
  LIEACT_CHECK_LE(comb, 2e-6);
}

LIEACT_TEST(mean_and_interpolate_q_match_double) {
  auto rng = lieact::test::rng_for(408);
  const std::uint32_t n = count(1000, 20);
  Err se3_mean;
  Err se3_wmean;
  Err se3_avg;
  Err se3_interp;
  Err dq_mean;
  Err se2_mean;
  double so3_mean = 0;
  double so2_mean = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    // 5 or 12 poses (1/12 is not representable as 1 / Q(12)) within 0.6 rad and 0.6 m of a
    // random centre.
    const std::size_t k = (i % 2) ? 5 : 12;
    const SE3d centre = random_pose(rng.uniform(0.0, kPi), 2.0, rng);
    SE3fx xs[12];
    SE3d xd[12];
    Q ws[12];
    double wd[12];
    DualQuaternionfx qs[12];
    DualQuaterniond qd[12];
    SE2fx ps[12];
    SE2d pd[12];
    SO2fx rs[12];
    SO2d rd[12];
    SO3fx os[12];
    SO3d od[12];
    const SE2d centre2 = random_pose2(rng.uniform(0.0, kPi), rng);
    for (std::size_t j = 0; j < k; ++j) {
      Td dx;
      dx.head<3>() = unit(rng) * rng.uniform(0.0, 0.6);
      dx.tail<3>() = unit(rng) * rng.uniform(0.0, 0.6);
      xs[j] = to_fx(centre * SE3d::exp(dx));
      xd[j] = to_d(xs[j]);
      ws[j] = Q(rng.uniform(0.05, 1.0) / static_cast<double>(k));
      wd[j] = ws[j].to_double();
      qs[j] = DualQuaternionfx::from_se3(xs[j]);
      qd[j] = dq_to_d(qs[j]);
      os[j] = xs[j].rotation();
      od[j] = xd[j].rotation();
      const T2d d2(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
      ps[j] = to_fx(centre2 * SE2d::exp(d2));
      pd[j] = to_d(ps[j]);
      rs[j] = ps[j].rotation();
      rd[j] = pd[j].rotation();
    }
    se3_mean.add(to_d(lieact::mean(xs, k)), lieact::mean(xd, k));
    se3_wmean.add(to_d(lieact::mean_weighted(xs, ws, k)), lieact::mean_weighted(xd, wd, k));
    se3_avg.add(to_d(lieact::average_first_order(xs, k)), lieact::average_first_order(xd, k));
    dq_mean.add(to_d(lieact::mean(qs, k).to_se3()), lieact::mean(qd, k).to_se3());
    se2_mean.add(to_d(lieact::mean(ps, k)), lieact::mean(pd, k));
    so3_mean = std::fmax(so3_mean, max_abs(dbl(lieact::mean(os, k).matrix()) - lieact::mean(od, k).matrix()));
    so2_mean = std::fmax(so2_mean, max_abs(dbl(lieact::mean(rs, k).matrix()) - lieact::mean(rd, k).matrix()));
    const Q s(rng.uniform(0.0, 1.0));
    se3_interp.add(to_d(lieact::interpolate(xs[0], xs[1], s)), lieact::interpolate(xd[0], xd[1], s.to_double()));
  }
  report("SE3fx mean (5 and 12 poses) vs double:", se3_mean);
  report("SE3fx mean_weighted vs double:", se3_wmean);
  report("SE3fx average_first_order vs double:", se3_avg);
  report("DualQuaternionfx mean vs double:", dq_mean);
  report("SE2fx mean vs double:", se2_mean);
  lieact::test::print_value("SO3fx mean vs double", so3_mean);
  lieact::test::print_value("SO2fx mean vs double", so2_mean);
  report("SE3fx interpolate vs double:", se3_interp);
  for (const Err& e : {se3_mean, se3_wmean, se3_avg, dq_mean, se2_mean, se3_interp}) {
    LIEACT_CHECK_LE(e.rot, 64 * kLsb);
    LIEACT_CHECK_LE(e.trans, 64 * kLsb);
  }
  LIEACT_CHECK_LE(so3_mean, 64 * kLsb);
  LIEACT_CHECK_LE(so2_mean, 64 * kLsb);
}

// ---------------------------------------------------------------------------------------
// Saturation outside the envelope

LIEACT_TEST(fixed_lie_ext_saturation_is_reported) {
  FixedStatus st;
  // SE2: log of |t| = 6 m at angle pi (|v| = (pi/2) 6 > 8); 4.5 m is inside.
  const SE2fx far2 = SE2fx(SO2fx::exp(Q(3.14159)), V2q(Q(6.0), Q(0)));
  (void)far2.log(st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  const SE2fx near2 = SE2fx(SO2fx::exp(Q(3.14159)), V2q(Q(4.5), Q(0)));
  const T2q l2 = near2.log(st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK_NEAR(l2.cast<double>().tail<2>().norm(), 4.5 * 3.14159 / 2, 1e-4);
  // SE2 compose / act leaving the range.
  const SE2fx big2(SO2fx(), V2q(Q(7.5), Q(0)));
  (void)big2.compose(big2, st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  (void)big2.act(V2q(Q(1), Q(0)), st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  (void)big2.inverse(st);
  LIEACT_CHECK(st.ok());
  // Dual quaternion: the dual part holds t / 2, the translation of a composition beyond 8 m
  // saturates where it is formed (act / log / to_se3).
  const DualQuaternionfx dq = DualQuaternionfx::from_se3(SE3fx(SO3fx(), V3q(Q(7.5), Q(0), Q(0))));
  const DualQuaternionfx dq2 = dq.compose(dq, st);
  LIEACT_CHECK(st.ok());
  (void)dq2.act(V3q::Zero(), st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  (void)dq.act(V3q(Q(1), Q(0), Q(0)), st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  // Jacobians: SO3 J_l^-1 near 2 pi (h = (t/2) cot(t/2) -> -inf), the SE3 blocks for a
  // large |v| at angle pi; J_l itself stays in range for |w| = 7.5.
  const V3q w62(Q(0), Q(6.2), Q(0));
  (void)lieact::so3_left_jacobian_inverse(w62, st);
  LIEACT_CHECK(!st.ok());
  st.clear();
  (void)lieact::so3_left_jacobian(V3q(Q(0), Q(0), Q(7.5)), st);
  LIEACT_CHECK(st.ok());
  Tq x;
  x << Q(0), Q(3.1), Q(0), Q(5.0), Q(5.0), Q(5.0);
  (void)lieact::se3_left_jacobian_inverse(x, st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  x << Q(0), Q(3.1), Q(0), Q(0), Q(0), Q(1.0);
  (void)lieact::se3_right_jacobian_inverse(x, st);
  (void)lieact::se3_left_jacobian(x, st);
  LIEACT_CHECK(st.ok());
  // distance: L = 0.1 m for a pair 2 m apart ((|v| / L) = 20 > 8); L = 1 m is inside.
  const SE3fx a(SO3fx(), V3q(Q(1.0), Q(0), Q(0)));
  const SE3fx b(SO3fx::exp(V3q(Q(0), Q(0), Q(1.0))), V3q(Q(-1.0), Q(0), Q(0)));
  (void)lieact::distance(a, b, Q(0.1), st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  const Q d1 = lieact::distance(a, b, Q(1.0), st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK_NEAR(d1.to_double(), lieact::distance(to_d(a), to_d(b), 1.0), 1e-7);
  // translation_distance of 6 m at angle pi: log saturates, reported.
  const SE3fx c(SO3fx::exp(V3q(Q(0), Q(3.14159), Q(0))), V3q(Q(6.0), Q(0), Q(0)));
  (void)lieact::translation_distance(SE3fx(), c, st);
  LIEACT_CHECK(st.overflow());
  // from_axis_angle_checked with an axis of length 3 (|axis|^2 = 9 > 8): NotUnit, and a
  // length-1 axis scaled by 1 + 1e-7 is accepted and normalised.
  const auto bad = lieact::from_axis_angle_checked(V3q(Q(3), Q(0), Q(0)), Q(1.0), Q(1e-6));
  LIEACT_CHECK(bad.error == lieact::LieError::NotUnit);
  const auto good = lieact::from_axis_angle_checked(V3q(Q(0), Q(1.0000001), Q(0)), Q(2.0), Q(1e-6));
  LIEACT_CHECK(good.error == lieact::LieError::None);
  LIEACT_CHECK_NEAR(good.value.angle().to_double(), 2.0, 8 * kLsb);
  // Conversions: SE2 -> SE3 embedding agrees with the SE3 exp of the embedded twist.
  T2q x2;
  x2 << Q(2.5), Q(1.0), Q(-0.5);
  const SE3fx e3 = lieact::to_se3(SE2fx::exp(x2));
  const SE3fx r3 = SE3fx::exp(lieact::to_twist3(x2));
  LIEACT_CHECK_LE(max_abs(to_d(e3).translation() - to_d(r3).translation()), 16 * kLsb);
  LIEACT_CHECK_LE(max_abs(to_d(e3).rotation_matrix() - to_d(r3).rotation_matrix()), 8 * kLsb);
}

}  // namespace
