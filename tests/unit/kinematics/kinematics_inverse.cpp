/// Jacobian inverse: pose error reduction (Newton-like steps converge quadratically), sigma_min
/// and manipulability against an eigen decomposition, approach to the wrist, elbow and shoulder
/// singularities of the RV-6S and UR5 with velocity limits and advance reports, exact singular
/// configurations, the redundant Panda's null-space term, frames of increments, bad input.
#include "kinematics_support.hpp"

#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>

#include <Eigen/Eigenvalues>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

constexpr double kPi = 3.141592653589793;

template <int N>
InverseConfig<double, N> config_of(const RobotModel<double, N>& m) {
  InverseConfig<double, N> c;
  c.geometry = m.geometry;
  return c;
}

/// Newton steps q <- q + solve(log(T_target T(q)^-1)) from a nearby start converge to the target.
template <int N>
void check_convergence(const RobotModel<double, N>& m, std::uint64_t salt, InverseMethod method) {
  Rng rng = lieact::test::rng_for(salt);
  InverseConfig<double, N> cfg = config_of(m);
  cfg.method = method;
  int converged = 0, tried = 0;
  double worst_ratio = 0;
  for (int k = 0; k < cases(200, 10); ++k) {
    const JointVector<double, N> q_target = random_q(m, rng, 0.2);
    JointVector<double, N> q = q_target;
    for (int i = 0; i < N; ++i) q(i) += rng.uniform(-0.02, 0.02);
    const SE3<double> target = m.chain.forward(q_target);
    SE3<double> t;
    Jacobian<double, N> j;
    m.chain.forward_and_jacobian(q, t, j);
    InverseResult<double, N> r0 = solve_increment<double, N>(j, spatial_increment(t, target), cfg);
    if (r0.singularity.sigma_min < 0.1) continue;  // this check is about regular configurations
    ++tried;
    double err = spatial_increment(t, target).twist.norm();
    const double e0 = err;
    const int steps = method == InverseMethod::Transpose ? 400 : 6;
    for (int s = 0; s < steps; ++s) {
      m.chain.forward_and_jacobian(q, t, j);
      const SpatialIncrement<double> dx = spatial_increment(t, target);
      const InverseResult<double, N> r = solve_increment<double, N>(j, dx, cfg);
      LIEACT_CHECK(r.ok());
      q += r.dq;
      const double e1 = spatial_increment(m.chain.forward(q), target).twist.norm();
      if (method != InverseMethod::Transpose && err > 1e-6) worst_ratio = std::max(worst_ratio, e1 / (err * err));
      err = e1;
    }
    if (method == InverseMethod::Transpose ? err < 1e-2 * e0 : err < 1e-12) ++converged;
  }
  lieact::test::print(m.name);
  lieact::test::print_value("  configurations", tried);
  lieact::test::print_value("  converged", converged);
  if (method != InverseMethod::Transpose) lieact::test::print_value("  max e_{k+1} / e_k^2", worst_ratio);
  LIEACT_CHECK(tried > 0);
  LIEACT_CHECK(converged == tried);
  // quadratic convergence of Newton's method (constant depends on the arm's second derivatives)
  if (method != InverseMethod::Transpose) LIEACT_CHECK_LE(worst_ratio, 10.0);
}

/// Minimises |measure(q0 + t e_joint)| over t in [lo, hi] (golden section): a singular configuration.
template <int N, typename F>
JointVector<double, N> find_singular(JointVector<double, N> q, int joint, double lo, double hi, F measure) {
  const double g = 0.6180339887498949;
  double a = lo, b = hi;
  for (int it = 0; it < 200; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    JointVector<double, N> qc = q, qd = q;
    qc(joint) = c;
    qd(joint) = d;
    if (measure(qc) < measure(qd)) b = d;
    else a = c;
  }
  q(joint) = 0.5 * (a + b);
  return q;
}

struct ApproachResult {
  int first_flag_cycle = -1;
  double measure_at_flag = 0;
  double max_velocity_ratio = 0;
  bool finite = true;
  bool kind_ok = false;
};

/// Drives the flange along the FK path from q_start to the singular q_sing (straight in joint
/// space, 400 cycles of 4 ms, then 100 more cycles holding the singular target) with DLS and
/// limit rescaling; tracks the first report of `kind` and the joint velocities.
template <int N, typename F>
ApproachResult approach(const RobotModel<double, N>& m, const JointVector<double, N>& q_start,
                        const JointVector<double, N>& q_sing, SingularityKind kind, F measure) {
  const double dt = 0.004;
  InverseConfig<double, N> cfg = config_of(m);
  JointState<double, N> st;
  st.q = q_start;
  ApproachResult res;
  const int n = 400;
  for (int c = 0; c < n + 100; ++c) {
    const double s = std::min(1.0, static_cast<double>(c + 1) / n);
    const SE3<double> target = m.chain.forward(q_start + s * (q_sing - q_start));
    SE3<double> t;
    Jacobian<double, N> j;
    m.chain.forward_and_jacobian(st.q, t, j);
    const InverseResult<double, N> r = solve_increment<double, N>(j, spatial_increment(t, target), cfg);
    if (!r.ok() || !detail::all_finite(r.dq)) res.finite = false;
    if (res.first_flag_cycle < 0 && r.singularity.has(kind)) {
      res.first_flag_cycle = c;
      res.measure_at_flag = measure(st.q);
      res.kind_ok = true;
    }
    const LimitScale<double> ls = limit_scale(m.limits, st, r.dq, dt);
    const JointVector<double, N> dq = ls.scale * r.dq;
    for (int i = 0; i < N; ++i)
      res.max_velocity_ratio = std::max(res.max_velocity_ratio, std::fabs(dq(i) / dt) / m.limits.velocity(i));
    st.advance(dq, dt);
  }
  return res;
}

template <int N>
double geometry_measure(const RobotModel<double, N>& m, const JointVector<double, N>& q, int which) {
  const SingularityReport<double> r = singularity_geometry<double, N>(m.chain.spatial_jacobian(q), m.geometry, SingularityMargins<double>{});
  return which == 0 ? r.wrist : which == 1 ? r.elbow : r.shoulder;
}

void check_singularities(const RobotModel<double, 6>& m, const JointVector<double, 6>& ready) {
  const SingularityKind kinds[3] = {kSingularityWrist, kSingularityElbow, kSingularityShoulder};
  const char* names[3] = {"wrist", "elbow", "shoulder"};
  const int joint[3] = {4, 2, 1};
  for (int w = 0; w < 3; ++w) {
    auto meas = [&](const JointVector<double, 6>& q) { return geometry_measure(m, q, w); };
    // The local minimum of the measure (along one joint, from the ready pose) nearest to ready.
    const int jj = joint[w];
    const double lo = std::max(m.limits.lower(jj), ready(jj) - kPi), hi = std::min(m.limits.upper(jj), ready(jj) + kPi);
    const int grid = 400;
    double best_at = ready(jj), best_dist = 1e9;
    auto at = [&](double v) {
      JointVector<double, 6> q = ready;
      q(jj) = v;
      return meas(q);
    };
    const double step = (hi - lo) / grid;
    for (int g = 1; g < grid; ++g) {
      const double v = lo + g * step;
      const double mv = at(v);
      if (mv < at(v - step) && mv <= at(v + step) && mv < 0.05 && std::fabs(v - ready(jj)) < best_dist) {
        best_dist = std::fabs(v - ready(jj));
        best_at = v;
      }
    }
    LIEACT_CHECK(best_dist < 1e9);
    const JointVector<double, 6> q_sing = find_singular<6>(ready, jj, best_at - step, best_at + step, meas);
    LIEACT_CHECK_LE(meas(q_sing), 1e-9);
    // Start 0.5 rad before the singularity, on the side of the ready pose.
    JointVector<double, 6> q_start = q_sing;
    q_start(joint[w]) += (ready(joint[w]) > q_sing(joint[w]) ? 0.5 : -0.5);
    const ApproachResult r = approach(m, q_start, q_sing, kinds[w], meas);
    lieact::test::print(m.name);
    lieact::test::print(names[w]);
    lieact::test::print_value("  singular q_j", q_sing(joint[w]));
    lieact::test::print_value("  first report at cycle", r.first_flag_cycle);
    lieact::test::print_value("  measure at first report", r.measure_at_flag);
    lieact::test::print_value("  max |qd| / v_max", r.max_velocity_ratio);
    LIEACT_CHECK(r.finite);
    LIEACT_CHECK(r.kind_ok);
    LIEACT_CHECK(r.first_flag_cycle >= 0 && r.first_flag_cycle < 400);
    LIEACT_CHECK(r.measure_at_flag > 0.02);  // reported well before the arm gets there
    LIEACT_CHECK_LE(r.max_velocity_ratio, 1.0 + 1e-12);
    // The exact singular configuration: a reason, finite damped increments, pinv refuses.
    InverseConfig<double, 6> cfg = config_of(m);
    const Jacobian<double, 6> j = m.chain.spatial_jacobian(q_sing);
    const SpatialIncrement<double> dx{(Twist<double>() << 0.001, -0.002, 0.001, 0.001, 0.002, -0.001).finished()};
    const InverseResult<double, 6> d = solve_increment<double, 6>(j, dx, cfg);
    LIEACT_CHECK(d.ok());
    LIEACT_CHECK(d.singularity.has(kinds[w]));
    LIEACT_CHECK(detail::all_finite(d.dq));
    LIEACT_CHECK_LE(d.singularity.sigma_min, 1e-6);
    LIEACT_CHECK_NEAR(d.lambda, cfg.lambda_max, 1e-6);
    cfg.method = InverseMethod::PseudoInverse;
    const InverseResult<double, 6> p = solve_increment<double, 6>(j, dx, cfg);
    LIEACT_CHECK(p.error == KinError::Singular);
    LIEACT_CHECK(p.singularity.has(kinds[w]));
    LIEACT_CHECK_LE(max_abs(p.dq), 0.0);
  }
}

}  // namespace

LIEACT_TEST(inverse_dls_converges_quadratically) {
  check_convergence(models::rv6s<double>(), 4301, InverseMethod::DampedLeastSquares);
  check_convergence(models::ur5<double>(), 4302, InverseMethod::DampedLeastSquares);
  check_convergence(models::panda<double>(), 4303, InverseMethod::DampedLeastSquares);
}

LIEACT_TEST(inverse_pinv_and_transpose_reduce_error) {
  check_convergence(models::rv6sl<double>(), 4304, InverseMethod::PseudoInverse);
  if (!lieact::test::on_target()) check_convergence(models::ur5<double>(), 4305, InverseMethod::Transpose);
}

/// sigma_min and manipulability against the eigenvalues of A = J J^T (independent solver).
LIEACT_TEST(inverse_sigma_and_manipulability) {
  Rng rng = lieact::test::rng_for(4310);
  const RobotModel<double, 6> m = models::ur5<double>();
  InverseConfig<double, 6> cfg = config_of(m);
  double worst_small = 0, worst_manip = 0;
  for (int k = 0; k < cases(500, 20); ++k) {
    JointVector<double, 6> q = random_q(m, rng);
    if (k % 2 == 0) q(4) = rng.uniform(-0.05, 0.05);  // near the wrist singularity
    const Jacobian<double, 6> j = m.chain.spatial_jacobian(q);
    const Mat6<double> a = j * j.transpose();
    Eigen::SelfAdjointEigenSolver<Mat6<double>> es(a);
    const double s_ref = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    const double manip_ref = std::sqrt(std::max(0.0, es.eigenvalues().prod()));
    const InverseResult<double, 6> r = solve_increment<double, 6>(j, SpatialIncrement<double>{Twist<double>::Zero()}, cfg);
    if (s_ref < cfg.sigma_0) worst_small = std::max(worst_small, std::fabs(r.singularity.sigma_min - s_ref) / cfg.sigma_0);
    worst_manip = std::max(worst_manip, std::fabs(r.singularity.manipulability - manip_ref) / std::max(manip_ref, 1e-3));
    LIEACT_CHECK(r.singularity.sigma_min >= s_ref * (1 - 1e-9) - 1e-9);  // Rayleigh quotient >= lambda_min
  }
  lieact::test::print_value("max |sigma - ref| / sigma_0 where damping is active", worst_small);
  lieact::test::print_value("max rel |manipulability - ref|", worst_manip);
  LIEACT_CHECK_LE(worst_small, 1e-2);
  LIEACT_CHECK_LE(worst_manip, 1e-8);
}

LIEACT_TEST(inverse_singularities_rv6s) {
  const RobotModel<double, 6> m = models::rv6s<double>();
  check_singularities(m, m.ready);
}

LIEACT_TEST(inverse_singularities_ur5) {
  const RobotModel<double, 6> m = models::ur5<double>();
  check_singularities(m, m.ready);
}

/// Exact singular values of q: RV-6S q5 = 0 (axes 4 and 6 coincide), UR5 q3 = 0 (stretched).
LIEACT_TEST(inverse_exact_singular_configurations) {
  const RobotModel<double, 6> rv = models::rv6s<double>();
  JointVector<double, 6> q = rv.ready;
  q(4) = 0.0;
  InverseConfig<double, 6> cfg = config_of(rv);
  const SpatialIncrement<double> dx{(Twist<double>() << 0.0, 0.0, 0.01, 0.0, 0.0, 0.0).finished()};
  InverseResult<double, 6> r = solve_increment<double, 6>(rv.chain.spatial_jacobian(q), dx, cfg);
  LIEACT_CHECK(r.ok() && r.singularity.has(kSingularityWrist) && detail::all_finite(r.dq));
  LIEACT_CHECK_LE(r.singularity.wrist, 1e-15);
  const RobotModel<double, 6> ur = models::ur5<double>();
  JointVector<double, 6> qu = ur.ready;
  qu(2) = 0.0;
  r = solve_increment<double, 6>(ur.chain.spatial_jacobian(qu), dx, config_of(ur));
  LIEACT_CHECK(r.ok() && r.singularity.has(kSingularityElbow) && detail::all_finite(r.dq));
  LIEACT_CHECK_LE(r.singularity.elbow, 1e-15);
  // A zero Jacobian (all rows lost): damped solution is zero, a reason is given.
  r = solve_increment<double, 6>(Jacobian<double, 6>::Zero(), dx, config_of(ur));
  LIEACT_CHECK(r.singularity.sigma_min <= 1e-12 && r.singularity.any());
  LIEACT_CHECK(detail::all_finite(r.dq));
}

/// Panda: the null-space term moves the joints toward mid-range without moving the flange.
LIEACT_TEST(inverse_redundant_null_space) {
  const RobotModel<double, 7> m = models::panda<double>();
  InverseConfig<double, 7> cfg = config_of(m);
  Rng rng = lieact::test::rng_for(4340);
  JointVector<double, 7> q = random_q(m, rng, 0.3);
  const SE3<double> target = m.chain.forward(q);
  auto h = [&](const JointVector<double, 7>& x) {
    double s = 0;
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (m.limits.lower(i) + m.limits.upper(i)), range = m.limits.upper(i) - m.limits.lower(i);
      s += (x(i) - mid) * (x(i) - mid) / (range * range);
    }
    return s;
  };
  const double h0 = h(q);
  double worst_drift = 0;
  for (int c = 0; c < 300; ++c) {
    SE3<double> t;
    Jacobian<double, 7> j;
    m.chain.forward_and_jacobian(q, t, j);
    const JointVector<double, 7> z = joint_limit_avoidance(q, m.limits, 1.0);
    const InverseResult<double, 7> r = solve_increment<double, 7>(j, spatial_increment(t, target), cfg, &z);
    LIEACT_CHECK(r.ok());
    // first-order task effect of the null-space part vanishes
    const InverseResult<double, 7> r0 = solve_increment<double, 7>(j, spatial_increment(t, target), cfg);
    worst_drift = std::max(worst_drift, max_abs(Twist<double>(j * (r.dq - r0.dq))));
    q += r.dq;
  }
  const double pose_err = spatial_increment(m.chain.forward(q), target).twist.norm();
  lieact::test::print_value("panda H before", h0);
  lieact::test::print_value("panda H after", h(q));
  lieact::test::print_value("panda max |J dq_null|", worst_drift);
  lieact::test::print_value("panda pose error after", pose_err);
  LIEACT_CHECK(h(q) < 0.9 * h0);
  LIEACT_CHECK_LE(worst_drift, 1e-12);
  LIEACT_CHECK_LE(pose_err, 1e-9);
}

/// Frames of increments: a body increment converted with to_spatial, and the decoupled
/// increment of eq. 4.21 (corrected), both give the same next pose as their definitions.
LIEACT_TEST(inverse_increment_frames) {
  Rng rng = lieact::test::rng_for(4320);
  for (int k = 0; k < cases(100, 10); ++k) {
    Twist<double> a, b;
    for (int i = 0; i < 6; ++i) {
      a(i) = rng.uniform(-1, 1);
      b(i) = rng.uniform(-0.01, 0.01);
    }
    const SE3<double> now = SE3<double>::exp(a);
    const SE3<double> next = now * SE3<double>::exp(b);  // body-frame step
    const BodyIncrement<double> bi = body_increment(now, next);
    const SpatialIncrement<double> si = spatial_increment(now, next);
    LIEACT_CHECK_LE(max_abs(bi.twist - b), 1e-14);
    LIEACT_CHECK_LE(max_abs(to_spatial(bi, now).twist - si.twist), 1e-14);
    LIEACT_CHECK_LE(max_abs((SE3<double>::exp(si.twist) * now).matrix() - next.matrix()), 1e-14);
    // Decoupled: R' = R_d R, p' = p + dp.
    const Vec3<double> w = b.head<3>(), dp = b.tail<3>();
    const SE3<double> rd(SO3<double>::exp(w), Vec3<double>::Zero());
    const SE3<double> dec(rd.rotation() * now.rotation(), Vec3<double>(now.translation() + dp));
    const SpatialIncrement<double> sd = spatial_from_decoupled(now.translation(), w, dp);
    // first order in the increment: exp(sd) now = dec + O(|b|^2)
    LIEACT_CHECK_LE(max_abs((SE3<double>::exp(sd.twist) * now).matrix() - dec.matrix()), 1e-3 * 1e-1);
  }
}

LIEACT_TEST(inverse_bad_input) {
  const RobotModel<double, 6> m = models::rv6s<double>();
  const Jacobian<double, 6> j = m.chain.spatial_jacobian(m.ready);
  InverseConfig<double, 6> cfg = config_of(m);
  SpatialIncrement<double> dx{Twist<double>::Zero()};
  dx.twist(3) = __builtin_nan("");
  InverseResult<double, 6> r = solve_increment<double, 6>(j, dx, cfg);
  LIEACT_CHECK(r.error == KinError::NonFinite && max_abs(r.dq) == 0.0);
  dx.twist(3) = 0.0;
  Jacobian<double, 6> jb = j;
  jb(2, 2) = __builtin_inf();
  r = solve_increment<double, 6>(jb, dx, cfg);
  LIEACT_CHECK(r.error == KinError::NonFinite);
  cfg.weights(3) = 0.0;
  r = solve_increment<double, 6>(j, dx, cfg);
  LIEACT_CHECK(r.error == KinError::BadArgument);
  cfg = config_of(m);
  cfg.length_scale = -1.0;
  r = solve_increment<double, 6>(j, dx, cfg);
  LIEACT_CHECK(r.error == KinError::BadArgument);
  // Targets outside the workspace, non-rigid or non-finite targets.
  LIEACT_CHECK(m.check_target(m.chain.forward(m.ready), 1e-9) == KinError::None);
  LIEACT_CHECK(m.check_target(SE3<double>(SO3<double>(), Vec3<double>(3.0, 0, 0.5)), 1e-9) == KinError::OutsideWorkspace);
  LIEACT_CHECK(m.check_target(SE3<double>(SO3<double>(), Vec3<double>(0.0, 0, 0.8)), 1e-9) == KinError::OutsideWorkspace);
  LIEACT_CHECK(m.check_target(SE3<double>(SO3<double>(), Vec3<double>(__builtin_nan(""), 0, 0.5)), 1e-9) == KinError::NonFinite);
  Mat3<double> sh = Mat3<double>::Identity();
  sh(0, 1) = 0.2;
  LIEACT_CHECK(m.check_target(SE3<double>::from_rotation_translation_unchecked(sh, Vec3<double>(0.4, 0, 0.5)), 1e-9) == KinError::NotRigid);
  // Joints outside limits / non-finite.
  JointVector<double, 6> q = m.ready;
  int joint = -1;
  LIEACT_CHECK(m.check_joints(q) == KinError::None);
  q(1) = 3.0;
  LIEACT_CHECK(m.check_joints(q, &joint) == KinError::OutsideLimits && joint == 1);
  q(1) = 0.0;
  q(5) = __builtin_nan("");
  LIEACT_CHECK(m.check_joints(q, &joint) == KinError::NonFinite && joint == 5);
}

/// float: the same solve within float tolerance of double.
LIEACT_TEST(inverse_float_matches_double) {
  Rng rng = lieact::test::rng_for(4330);
  const RobotModel<double, 6> md = models::rv6s<double>();
  const RobotModel<float, 6> mf = models::rv6s<float>();
  InverseConfig<double, 6> cd = config_of(md);
  InverseConfig<float, 6> cf;
  cf.geometry = mf.geometry;
  double worst = 0;
  for (int k = 0; k < cases(300, 20); ++k) {
    const JointVector<double, 6> q = random_q(md, rng, 0.1);
    Twist<double> x;
    for (int i = 0; i < 6; ++i) x(i) = rng.uniform(-0.002, 0.002);
    const InverseResult<double, 6> rd = solve_increment<double, 6>(md.chain.spatial_jacobian(q), SpatialIncrement<double>{x}, cd);
    if (rd.singularity.sigma_min < 0.1) continue;
    const InverseResult<float, 6> rf = solve_increment<float, 6>(mf.chain.spatial_jacobian(q.cast<float>()),
                                                                 SpatialIncrement<float>{x.cast<float>()}, cf);
    worst = std::max(worst, max_abs(rf.dq.cast<double>() - rd.dq) / std::max(1e-3, max_abs(rd.dq)));
  }
  lieact::test::print_value("float vs double dq, relative (sigma_min >= 0.1)", worst);
  LIEACT_CHECK_LE(worst, 1e-4);
}
