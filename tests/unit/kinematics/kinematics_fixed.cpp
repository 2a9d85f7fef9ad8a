/// Kinematics on the fixed-point scalar (LieFixed = Fixed<28>, range +-8, 1 LSB = 3.73e-9):
/// FK, spatial / body / point Jacobians and the tool frame, incremental FK, the damped
/// least-squares step, sigma_min / manipulability / singularity report, the null-space term,
/// per-cycle limit rescaling and the range errors, all against the double implementation at
/// the same (exactly converted) input. Bounds are in LSB of Q28 (or metres where stated);
/// measured maxima are printed. Host: 1000 configurations per robot; boards: 50 (scale=N).
#include "kinematics_support.hpp"

#include <lieact/kinematics/kinematics.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

using Q = LieFixed;
constexpr double kLsb = 0x1.0p-28;

template <int N>
JointVector<double, N> exact(const JointVector<Q, N>& q) {
  return q.template cast<double>();
}
template <int N>
JointVector<Q, N> to_fx(const JointVector<double, N>& q) {
  return q.template cast<Q>();
}
Mat4<double> mat(const SE3<Q>& t) { return t.matrix().cast<double>(); }

struct Worst {
  double v = 0;
  void add(double x) {
    if (!(x <= v)) v = x;
  }
};

/// FK (flange and tool), spatial, body (flange, tool) and point Jacobians vs double.
template <int N>
void check_fk_jacobians(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  RobotModel<double, N> md = make_model<double, N>(table);
  RobotModel<Q, N> mq = make_model<Q, N>(table);
  const SE3<double> tool = SE3<double>::exp((Twist<double>() << 0.3, -0.2, 0.5, 0.01, 0.02, 0.15).finished());
  const SE3<Q> tool_fx = SE3<Q>::from_rotation_translation_unchecked(tool.rotation_matrix().cast<Q>(), tool.translation().cast<Q>());
  md.chain.set_flange_T_tool(SE3<double>::from_rotation_translation_unchecked(tool_fx.rotation_matrix().cast<double>(),
                                                                                tool_fx.translation().cast<double>()));
  mq.chain.set_flange_T_tool(tool_fx);
  Worst rot, trans, tool_e, js, jb, jbt, jp, jpt, fjt_pose, fjt_j;
  bool checked_ok = true;
  const int n = cases(1000, 50);
  for (int k = 0; k < n; ++k) {
    const JointVector<Q, N> qq = to_fx<N>(random_q(md, rng));
    const JointVector<double, N> q = exact<N>(qq);
    const SE3<double> td = md.chain.forward(q);
    const Result<SE3<Q>, KinError> tq = mq.chain.forward_checked(qq);
    if (!tq.ok()) checked_ok = false;
    rot.add(max_abs(tq.value.rotation_matrix().cast<double>() - td.rotation_matrix()));
    trans.add(max_abs(tq.value.translation().cast<double>() - td.translation()));
    tool_e.add(max_abs(mat(mq.chain.forward_tool(qq)) - md.chain.forward_tool(q).matrix()));
    js.add(max_abs(mq.chain.spatial_jacobian(qq).template cast<double>() - md.chain.spatial_jacobian(q)));
    jb.add(max_abs(mq.chain.body_jacobian(qq).template cast<double>() - md.chain.body_jacobian(q)));
    jbt.add(max_abs(mq.chain.body_jacobian_tool(qq).template cast<double>() - md.chain.body_jacobian_tool(q)));
    jp.add(max_abs(mq.chain.point_jacobian(qq).template cast<double>() - md.chain.point_jacobian(q)));
    jpt.add(max_abs(mq.chain.point_jacobian_tool(qq).template cast<double>() - md.chain.point_jacobian_tool(q)));
    // forward_and_jacobian_tool: against forward_tool and the spatial Jacobian of double
    // (the double one is checked against finite differences of forward_tool and KDL).
    SE3<Q> t_tool;
    Jacobian<Q, N> j_tool;
    mq.chain.forward_and_jacobian_tool(qq, t_tool, j_tool);
    fjt_pose.add(max_abs(mat(t_tool) - md.chain.forward_tool(q).matrix()));
    fjt_j.add(max_abs(j_tool.template cast<double>() - md.chain.spatial_jacobian(q)));
  }
  lieact::test::print(table.name);
  lieact::test::print_value("  configurations", n);
  lieact::test::print_value("  FK rotation entries, LSB", rot.v / kLsb);
  lieact::test::print_value("  FK translation, LSB", trans.v / kLsb);
  lieact::test::print_value("  FK tool, LSB", tool_e.v / kLsb);
  lieact::test::print_value("  spatial Jacobian, LSB", js.v / kLsb);
  lieact::test::print_value("  body Jacobian (flange / tool), LSB", std::fmax(jb.v, jbt.v) / kLsb);
  lieact::test::print_value("  point Jacobian (flange / tool), LSB", std::fmax(jp.v, jpt.v) / kLsb);
  lieact::test::print_value("  forward_and_jacobian_tool pose / Jacobian, LSB", std::fmax(fjt_pose.v, fjt_j.v) / kLsb);
  LIEACT_CHECK(checked_ok);
  LIEACT_CHECK_LE(rot.v, 16 * kLsb);
  LIEACT_CHECK_LE(trans.v, 16 * kLsb);
  LIEACT_CHECK_LE(tool_e.v, 32 * kLsb);
  LIEACT_CHECK_LE(js.v, 16 * kLsb);
  LIEACT_CHECK_LE(jb.v, 32 * kLsb);
  LIEACT_CHECK_LE(jbt.v, 48 * kLsb);
  LIEACT_CHECK_LE(jp.v, 16 * kLsb);
  LIEACT_CHECK_LE(jpt.v, 32 * kLsb);
  LIEACT_CHECK_LE(fjt_pose.v, 32 * kLsb);  // as forward_tool
  LIEACT_CHECK_LE(fjt_j.v, 16 * kLsb);     // as spatial_jacobian
}

template <int N>
InverseConfig<Q, N> config_fx(const RobotModel<Q, N>& m) {
  InverseConfig<Q, N> c;
  c.geometry = m.geometry;
  return c;
}
template <int N>
InverseConfig<double, N> config_d(const RobotModel<double, N>& m) {
  InverseConfig<double, N> c;
  c.geometry = m.geometry;
  return c;
}

/// One DLS step in fixed vs double at the same Jacobian, and Newton iterations in fixed that
/// bring the pose error down to the Q28 floor.
template <int N>
void check_dls(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<double, N> md = make_model<double, N>(table);
  const RobotModel<Q, N> mq = make_model<Q, N>(table);
  const InverseConfig<double, N> cd = config_d(md);
  const InverseConfig<Q, N> cq = config_fx(mq);
  Worst rel_dq, sigma_e, manip_e, final_err;
  double worst_ratio = 0;  // (pose error after one fixed step - after one double step) / before
  int tried = 0;
  const int n = cases(300, 20);
  for (int k = 0; k < n; ++k) {
    const JointVector<double, N> q_target = random_q(md, rng, 0.2);
    JointVector<double, N> q0 = q_target;
    for (int i = 0; i < N; ++i) q0(i) += rng.uniform(-0.02, 0.02);
    JointVector<Q, N> qq = to_fx<N>(q0);
    const SE3<double> target_d = md.chain.forward(q_target);
    const SE3<Q> target = SE3<Q>::from_rotation_translation_unchecked(target_d.rotation_matrix().cast<Q>(),
                                                                      target_d.translation().cast<Q>());
    // the single step against double at the same (exact) Jacobian and increment
    SE3<Q> t;
    Jacobian<Q, N> j;
    mq.chain.forward_and_jacobian(qq, t, j);
    FixedStatus st;
    const SpatialIncrement<Q> dx{(target * t.inverse(st)).log(st)};
    LIEACT_CHECK(st.ok());
    const InverseResult<Q, N> rq = solve_increment<Q, N>(j, dx, cq);
    const InverseResult<double, N> rd = solve_increment<double, N>(j.template cast<double>(),
                                                                   SpatialIncrement<double>{dx.twist.cast<double>()}, cd);
    LIEACT_CHECK(rq.ok() && rd.ok());
    if (rd.singularity.sigma_min < 0.1) continue;  // regular configurations (as the double suite)
    ++tried;
    rel_dq.add(max_abs(rq.dq.template cast<double>() - rd.dq) / max_abs(rd.dq));
    // not above the double estimate (both are upper bounds of sigma_min; Fixed keeps the
    // smaller of two, see inverse.hpp)
    sigma_e.add(static_cast<double>(rq.singularity.sigma_min) - rd.singularity.sigma_min);
    manip_e.add(std::fabs(static_cast<double>(rq.singularity.manipulability) - rd.singularity.manipulability));
    double err = max_abs(dx.twist.cast<double>());
    // the first step in double from the same q, for the step-ratio comparison
    const double e1_double = spatial_increment(md.chain.forward(JointVector<double, N>(exact<N>(qq) + rd.dq)), target_d).twist.norm();
    for (int s = 0; s < 4; ++s) {
      mq.chain.forward_and_jacobian(qq, t, j);
      const SpatialIncrement<Q> d{(target * t.inverse()).log()};
      const InverseResult<Q, N> r = solve_increment<Q, N>(j, d, cq);
      LIEACT_CHECK(r.ok());
      qq += r.dq;
      const double e1 = spatial_increment(md.chain.forward(exact<N>(qq)), target_d).twist.norm();
      if (s == 0) worst_ratio = std::fmax(worst_ratio, (e1 - e1_double) / err);
      err = e1;
    }
    final_err.add(err);
  }
  lieact::test::print(table.name);
  lieact::test::print_value("  regular configurations", tried);
  lieact::test::print_value("  DLS dq fixed vs double, relative", rel_dq.v);
  lieact::test::print_value("  sigma_min fixed - double (max)", sigma_e.v);
  lieact::test::print_value("  manipulability fixed vs double", manip_e.v);
  lieact::test::print_value("  max (error after one step, fixed - double) / error before", worst_ratio);
  lieact::test::print_value("  max pose error after 4 steps (double FK of the fixed q)", final_err.v);
  LIEACT_CHECK(tried > 0);
  LIEACT_CHECK_LE(rel_dq.v, 1e-4);
  // (regular configurations, sigma >= 0.1, where damping is off: seeds 1..20 <= 1.4e-3)
  LIEACT_CHECK_LE(sigma_e.v, 5e-3);
  LIEACT_CHECK_LE(manip_e.v, 1e-6);
  LIEACT_CHECK_LE(worst_ratio, 1e-4);  // the fixed step reduces the error as much as double
  LIEACT_CHECK_LE(final_err.v, 1e-6);
}

}  // namespace

LIEACT_TEST(kinfix_table_conversion_is_bit_exact) {
  // The integer-only conversion of the model tables equals Fixed<28>(double) bit for bit.
  Rng rng = lieact::test::rng_for(4401);
  int bad = 0;
  const double edges[] = {0.0, -0.0, 0.5, -0.5, 1.5 * kLsb, 2.5 * kLsb, -2.5 * kLsb, 0.49 * kLsb, 7.999999999,
                          8.0, -8.0, -8.5, 1e300, -1e300, 1e-300, 3.141592653589793, -1.5707963267948966};
  for (double x : edges)
    if (detail::fixed_raw_from_double_bits(x, 28) != Q(x).raw()) ++bad;
  for (int k = 0; k < cases(20000, 500); ++k) {
    const double x = rng.uniform(-9.0, 9.0) * std::ldexp(1.0, -static_cast<int>(rng.below(30)));
    if (detail::fixed_raw_from_double_bits(x, 28) != Q(x).raw()) ++bad;
    if (detail::fixed_raw_from_double_bits(x, 20) != Fixed<20>(x).raw()) ++bad;
  }
  const RobotModel<Q, 6> m = models::rv6s<Q>();
  for (int i = 0; i < 6; ++i)
    if (m.limits.upper(i) != Q(models::rv6s_table.upper[i]) || m.ready(i) != Q(models::rv6s_table.ready[i])) ++bad;
  lieact::test::print_value("mismatches", bad);
  LIEACT_CHECK(bad == 0);
  // A constexpr table: folded at compile time (no double arithmetic on the board).
  constexpr CycleLimitTable<Q, 6> ct = cycle_limit_table<Q, 6>(models::rv6s_table, 0.004);
  static_assert(ct.step[0].raw() == Q(models::rv6s_table.velocity[0] * 0.004).raw());
  const CycleLimits<Q, 6> cl = make_cycle_limits(ct);
  const CycleLimits<Q, 6> cs = CycleLimits<Q, 6>::from_si(models::rv6s<double>().limits, 0.004);
  LIEACT_CHECK(cl.step == cs.step && cl.step_change == cs.step_change && cl.step_change2 == cs.step_change2);
}

LIEACT_TEST(kinfix_fk_jacobians_rv6s) { check_fk_jacobians(models::rv6s_table, 4411); }
LIEACT_TEST(kinfix_fk_jacobians_rv6sl) { check_fk_jacobians(models::rv6sl_table, 4412); }
LIEACT_TEST(kinfix_fk_jacobians_ur5) { check_fk_jacobians(models::ur5_table, 4413); }
LIEACT_TEST(kinfix_fk_jacobians_panda) { check_fk_jacobians(models::panda_table, 4414); }

LIEACT_TEST(kinfix_incremental_fk) {
  // 1 kHz, |qd| <= 0.8 rad/s varying smoothly; Newton-Schulz re-projection every 64 cycles,
  // without and with re-derivation. Reference: double FK at the accumulated fixed q.
  Rng rng = lieact::test::rng_for(4420);
  const RobotModel<double, 6> md = models::ur5<double>();
  const RobotModel<Q, 6> mq = models::ur5<Q>();
  const JointVector<Q, 6> q0 = to_fx<6>(random_q(md, rng, 0.5));
  IncrementalFk<Q, 6> inc(mq.chain, q0, 64, 0);
  IncrementalFk<Q, 6> inc_r(mq.chain, q0, 64, 1000);  // re-derived from absolute FK every 1000
  JointVector<double, 6> amp, freq;
  for (int i = 0; i < 6; ++i) {
    amp(i) = rng.uniform(0.2, 0.8) * 1e-3;
    freq(i) = rng.uniform(0.5, 3.0);
  }
  const int cycles = cases(10000, 300);
  Worst rot, trans, jac, rederived;
  for (int c = 0; c < cycles; ++c) {
    JointVector<double, 6> dq;
    for (int i = 0; i < 6; ++i) dq(i) = amp(i) * std::cos(freq(i) * c * 1e-3 + i);
    inc.step(to_fx<6>(dq));
    inc_r.step(to_fx<6>(dq));
    if (c % 50 == 49 || c == cycles - 1) {
      const JointVector<double, 6> q = exact<6>(inc.q());
      const SE3<double> ref = md.chain.forward(q);
      rot.add(max_abs(inc.base_T_flange().rotation_matrix().cast<double>() - ref.rotation_matrix()));
      trans.add(max_abs(inc.base_T_flange().translation().cast<double>() - ref.translation()));
      jac.add(max_abs(inc.spatial_jacobian().cast<double>() - md.chain.spatial_jacobian(q)));
      rederived.add(max_abs(inc_r.base_T_flange().matrix().cast<double>() - ref.matrix()));
    }
  }
  lieact::test::print_value("cycles", cycles);
  lieact::test::print_value("incremental vs absolute FK: rotation entries", rot.v);
  lieact::test::print_value("incremental vs absolute FK: translation (m)", trans.v);
  lieact::test::print_value("incremental Jacobian vs absolute", jac.v);
  lieact::test::print_value("the same, re-derived every 1000 cycles (matrix entries / m)", rederived.v);
  // Without re-derivation the rounding of the Q28 increments adds up (partly coherently, see
  // docs/fixed_point.md "Composition"): reported, bounded loosely; with re-derivation every
  // 1000 cycles the drift stays within the 10 um target.
  LIEACT_CHECK_LE(rot.v, 5e-5);
  LIEACT_CHECK_LE(trans.v, 5e-5);
  LIEACT_CHECK_LE(jac.v, 5e-5);
  LIEACT_CHECK_LE(rederived.v, 1e-5);
}

LIEACT_TEST(kinfix_dls_rv6s) { check_dls(models::rv6s_table, 4431); }
LIEACT_TEST(kinfix_dls_ur5) { check_dls(models::ur5_table, 4432); }
LIEACT_TEST(kinfix_dls_panda) { check_dls(models::panda_table, 4433); }

namespace {

/// Near the wrist / elbow / shoulder singularities of a 6R arm: the fixed report gives the
/// same measures (within bounds) and kinds as double; at the exact singular configuration DLS
/// damps with lambda_max and the pseudo-inverse refuses.
void check_singularity_reports(const RobotModelTable<6>& table, int elbow_joint, double elbow_singular,
                               std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<double, 6> md = make_model<double, 6>(table);
  const RobotModel<Q, 6> mq = make_model<Q, 6>(table);
  const InverseConfig<double, 6> cd = config_d(md);
  const InverseConfig<Q, 6> cq = config_fx(mq);
  Worst wrist, elbow, shoulder, sigma, sigma_dbl;
  int kind_mismatch = 0, reports = 0, under = 0;
  const int n = cases(600, 30);
  for (int k = 0; k < n; ++k) {
    JointVector<double, 6> q = random_q(md, rng, 0.05);
    if (k % 3 == 0) q(4) = rng.uniform(-0.15, 0.15);                               // wrist
    if (k % 3 == 1) q(elbow_joint) = elbow_singular + rng.uniform(-0.15, 0.15);  // elbow
    const JointVector<Q, 6> qq = to_fx<6>(q);
    const Jacobian<Q, 6> jq = mq.chain.spatial_jacobian(qq);
    const SpatialIncrement<Q> dx{Twist<Q>::Constant(Q(0.001))};
    const InverseResult<Q, 6> rq = solve_increment<Q, 6>(jq, dx, cq);
    if (!rq.ok()) lieact::test::print(to_string(rq.error));
    const InverseResult<double, 6> rd =
        solve_increment<double, 6>(jq.cast<double>(), SpatialIncrement<double>{Twist<double>::Constant(Q(0.001).to_double())}, cd);
    LIEACT_CHECK(rq.ok());
    wrist.add(std::fabs(static_cast<double>(rq.singularity.wrist) - rd.singularity.wrist));
    elbow.add(std::fabs(static_cast<double>(rq.singularity.elbow) - rd.singularity.elbow));
    shoulder.add(std::fabs(static_cast<double>(rq.singularity.shoulder) - rd.singularity.shoulder));
    // sigma_min against the eigenvalues of J J^T (double, independent solver) where damping is
    // active. Unlike double, the Q28 estimate may also fall below the true value near
    // singularities (rounding of the iterates; then it damps more): bounded by 0.5 sigma_0.
    {
      const Jacobian<double, 6> jd = jq.cast<double>();
      Eigen::SelfAdjointEigenSolver<Mat6<double>> es(Mat6<double>(jd * jd.transpose()));
      const double s_ref = std::sqrt(std::fmax(0.0, es.eigenvalues()(0)));
      const double sq = static_cast<double>(rq.singularity.sigma_min);
      // resolution: sigma'^2 = (sigma / 2)^2 of a few hundred LSB, sigma ~ 2e-3; below it the
      // estimate is 0 (damping is then within 1 % of lambda_max anyway)
      if (s_ref < 0.04) {
        sigma.add(std::fabs(sq - s_ref) / 0.04);
        sigma_dbl.add(std::fabs(rd.singularity.sigma_min - s_ref) / 0.04);
      }
      if (sq < s_ref * (1 - 1e-4) - 0.02) ++under;  // below by more than 0.5 sigma_0
    }
    // kinds agree unless a measure is within 1e-6 of its margin
    const auto near = [](double v, double m) { return std::fabs(v - m) < 1e-6; };
    const SingularityMargins<double> mg;
    const bool ambiguous = near(rd.singularity.wrist, mg.wrist) || near(rd.singularity.elbow, mg.elbow) ||
                           near(rd.singularity.shoulder, mg.shoulder) || near(rd.singularity.sigma_min, mg.sigma);
    if (!ambiguous && rq.singularity.kinds != rd.singularity.kinds) ++kind_mismatch;
    if (rq.singularity.any()) ++reports;
  }
  lieact::test::print(table.name);
  lieact::test::print_value("  configurations", n);
  lieact::test::print_value("  with a singularity report", reports);
  lieact::test::print_value("  kind mismatches", kind_mismatch);
  lieact::test::print_value("  wrist measure error", wrist.v);
  lieact::test::print_value("  elbow measure error", elbow.v);
  lieact::test::print_value("  shoulder measure error (m)", shoulder.v);
  lieact::test::print_value("  |sigma_min - eigen| / sigma_0 where sigma < sigma_0", sigma.v);
  lieact::test::print_value("  the same for the double estimate", sigma_dbl.v);
  lieact::test::print_value("  sigma_min below eigen - 0.02", under);
  LIEACT_CHECK(kind_mismatch == 0);
  LIEACT_CHECK(reports > 0);
  LIEACT_CHECK_LE(wrist.v, 64 * kLsb);
  LIEACT_CHECK_LE(elbow.v, 256 * kLsb);
  LIEACT_CHECK_LE(shoulder.v, 64 * kLsb);
  // Known limit: within ~2e-2 of a singularity lambda_min(A') is a few thousand LSB and the
  // 3-step estimate is coarse, in double as well (seeds 1..10: double 0.05..0.37 sigma_0,
  // fixed 0.1..0.43 sigma_0 = 0.017; the damping set from it differs by < 2 (s/s0) ds/s0).
  LIEACT_CHECK_LE(sigma.v, std::fmax(0.5, sigma_dbl.v + 0.05));
  LIEACT_CHECK(under == 0);
  // Exact singular configurations: wrist q5 = 0 and the elbow.
  for (int w = 0; w < 2; ++w) {
    JointVector<double, 6> q = md.ready;
    if (w == 0) q(4) = 0.0;
    else q(elbow_joint) = elbow_singular;
    const Jacobian<Q, 6> j = mq.chain.spatial_jacobian(to_fx<6>(q));
    const SpatialIncrement<Q> dx{(Twist<Q>() << Q(0.001), Q(-0.002), Q(0.001), Q(0.001), Q(0.002), Q(-0.001)).finished()};
    InverseConfig<Q, 6> c = cq;
    const InverseResult<Q, 6> d = solve_increment<Q, 6>(j, dx, c);
    LIEACT_CHECK(d.ok());
    LIEACT_CHECK(d.singularity.has(w == 0 ? kSingularityWrist : kSingularityElbow));
    LIEACT_CHECK_LE(static_cast<double>(d.singularity.sigma_min), 1e-3);
    LIEACT_CHECK_NEAR(static_cast<double>(d.lambda), static_cast<double>(c.lambda_max), 1e-3);
    LIEACT_CHECK_LE(max_abs(d.dq), 1.0);
    c.method = InverseMethod::PseudoInverse;
    const InverseResult<Q, 6> p = solve_increment<Q, 6>(j, dx, c);
    LIEACT_CHECK(p.error == KinError::Singular);
    LIEACT_CHECK(max_abs(p.dq) == 0.0);
  }
}

}  // namespace

LIEACT_TEST(kinfix_singularities_rv6s) {
  // RV-6S elbow: upper arm and forearm aligned where q3 = -atan2(a3, d4) offset (searched in
  // double: the elbow measure vanishes there).
  const RobotModel<double, 6> md = models::rv6s<double>();
  double best = 0, best_m = 1e9;
  for (int g = 0; g <= 2000; ++g) {
    JointVector<double, 6> q = md.ready;
    q(2) = md.limits.lower(2) + (md.limits.upper(2) - md.limits.lower(2)) * g / 2000.0;
    const double m = singularity_geometry<double, 6>(md.chain.spatial_jacobian(q), md.geometry, SingularityMargins<double>{}).elbow;
    if (m < best_m) {
      best_m = m;
      best = q(2);
    }
  }
  lieact::test::print_value("rv6s elbow singular q3", best);
  check_singularity_reports(models::rv6s_table, 2, best, 4441);
}

LIEACT_TEST(kinfix_singularities_ur5) { check_singularity_reports(models::ur5_table, 2, 0.0, 4442); }

LIEACT_TEST(kinfix_pinv_and_transpose) {
  // Pseudo-inverse and transpose on Fixed against double at the same input (RV-6SL, regular).
  Rng rng = lieact::test::rng_for(4450);
  const RobotModel<double, 6> md = models::rv6sl<double>();
  const RobotModel<Q, 6> mq = models::rv6sl<Q>();
  Worst pinv, tr;
  for (int k = 0; k < cases(300, 20); ++k) {
    const JointVector<Q, 6> qq = to_fx<6>(random_q(md, rng, 0.1));
    Twist<double> x;
    for (int i = 0; i < 6; ++i) x(i) = rng.uniform(-0.002, 0.002);
    const Twist<Q> xq = x.cast<Q>();
    const Jacobian<Q, 6> j = mq.chain.spatial_jacobian(qq);
    for (int m = 0; m < 2; ++m) {
      InverseConfig<Q, 6> cq = config_fx(mq);
      InverseConfig<double, 6> cd = config_d(md);
      cq.method = cd.method = m == 0 ? InverseMethod::PseudoInverse : InverseMethod::Transpose;
      const InverseResult<double, 6> rd = solve_increment<double, 6>(j.cast<double>(), SpatialIncrement<double>{xq.cast<double>()}, cd);
      if (rd.singularity.sigma_min < 0.1) break;
      const InverseResult<Q, 6> rq = solve_increment<Q, 6>(j, SpatialIncrement<Q>{xq}, cq);
      if (!rq.ok()) lieact::test::print(to_string(rq.error));
      LIEACT_CHECK(rq.ok() && rd.ok());
      (m == 0 ? pinv : tr).add(max_abs(rq.dq.cast<double>() - rd.dq) / max_abs(rd.dq));
    }
  }
  lieact::test::print_value("pinv dq fixed vs double, relative", pinv.v);
  lieact::test::print_value("transpose dq fixed vs double, relative", tr.v);
  LIEACT_CHECK_LE(pinv.v, 1e-4);
  LIEACT_CHECK_LE(tr.v, 1e-4);
}

LIEACT_TEST(kinfix_pinv_threshold_in_lsb) {
  // The pseudo-inverse refuses below sigma'^2 = 4096 LSB trace(A') (inverse.hpp, kPinvShift;
  // written S(4096) the constant saturated at 8 in Q28 and the threshold was ~8 LSB). J =
  // diag(1, 1, 1, 1, 1, s): A' = J J^T / 4, sigma'^2 = s^2 / 4, trace(A') = (5 + s^2) / 4, so the
  // edge is s_e = sqrt(4 * 4096 * 2^-28 * 5 / (4 - 4096 * 2^-28)) = 8.7e-3 (closed form).
  const double t = 4096 * kLsb;
  const double s_edge = std::sqrt(5 * t / (1 - t));
  lieact::test::print_value("pinv edge sigma (closed form)", s_edge);
  const SpatialIncrement<Q> dx{(Twist<Q>() << Q(0.001), Q(-0.002), Q(0.001), Q(0.0005), Q(0.002), Q(-0.001)).finished()};
  for (const double f : {0.8, 0.95, 1.05, 1.25, 4.0}) {
    const double s = f * s_edge;
    Jacobian<Q, 6> j = Jacobian<Q, 6>::Identity();
    j(5, 5) = Q(s);
    InverseConfig<Q, 6> c;
    c.method = InverseMethod::PseudoInverse;
    const InverseResult<Q, 6> r = solve_increment<Q, 6>(j, dx, c);
    lieact::test::print_value("  s / s_edge", f);
    lieact::test::print_value("  sigma_min estimate / s", static_cast<double>(r.singularity.sigma_min) / static_cast<double>(Q(s)));
    // the estimate is the exact singular value to a few LSB here (a diagonal A')
    LIEACT_CHECK_NEAR(static_cast<double>(r.singularity.sigma_min), static_cast<double>(Q(s)), 1e-3 * s);
    if (f < 1) {
      LIEACT_CHECK(r.error == KinError::Singular);
      LIEACT_CHECK(max_abs(r.dq) == 0.0);
    } else {
      LIEACT_CHECK(r.ok());
      // dq = J^-1 dx: the last entry dx(5) / s, the others dx(i)
      LIEACT_CHECK_NEAR(static_cast<double>(r.dq(5)), static_cast<double>(dx.twist(5)) / static_cast<double>(Q(s)), 1e-4);
      for (int i = 0; i < 5; ++i) LIEACT_CHECK_NEAR(static_cast<double>(r.dq(i)), static_cast<double>(dx.twist(i)), 64 * kLsb);
    }
  }
}

LIEACT_TEST(kinfix_null_space_panda) {
  const RobotModel<double, 7> md = models::panda<double>();
  const RobotModel<Q, 7> mq = models::panda<Q>();
  const InverseConfig<Q, 7> cq = config_fx(mq);
  Rng rng = lieact::test::rng_for(4460);
  JointVector<Q, 7> q = to_fx<7>(random_q(md, rng, 0.3));
  const SE3<Q> target = mq.chain.forward(q);
  const SE3<double> target_d = md.chain.forward(exact<7>(q));
  auto h = [&](const JointVector<Q, 7>& xq) {
    const JointVector<double, 7> x = exact<7>(xq);
    double s = 0;
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (md.limits.lower(i) + md.limits.upper(i)), range = md.limits.upper(i) - md.limits.lower(i);
      s += (x(i) - mid) * (x(i) - mid) / (range * range);
    }
    return s;
  };
  const double h0 = h(q);
  Worst drift, drift_d;
  const int cycles = cases(300, 40);
  // the same loop in double, from the same start
  JointVector<double, 7> qd = exact<7>(q);
  const InverseConfig<double, 7> cdd = config_d(md);
  for (int c = 0; c < cycles; ++c) {
    SE3<double> t;
    Jacobian<double, 7> j;
    md.chain.forward_and_jacobian(qd, t, j);
    const JointVector<double, 7> z = joint_limit_avoidance(qd, md.limits, 1.0);
    const InverseResult<double, 7> r = solve_increment<double, 7>(j, spatial_increment(t, target_d), cdd, &z);
    const InverseResult<double, 7> r0 = solve_increment<double, 7>(j, spatial_increment(t, target_d), cdd);
    drift_d.add(max_abs(Twist<double>(j * (r.dq - r0.dq))));
    qd += r.dq;
  }
  const double pose_err_d = spatial_increment(md.chain.forward(qd), target_d).twist.norm();
  auto hd = [&](const JointVector<double, 7>& x) { return h(x.cast<Q>()); };
  for (int c = 0; c < cycles; ++c) {
    SE3<Q> t;
    Jacobian<Q, 7> j;
    mq.chain.forward_and_jacobian(q, t, j);
    const JointVector<Q, 7> z = joint_limit_avoidance(q, mq.limits, Q(1));
    const SpatialIncrement<Q> dx{(target * t.inverse()).log()};
    const InverseResult<Q, 7> r = solve_increment<Q, 7>(j, dx, cq, &z);
    const InverseResult<Q, 7> r0 = solve_increment<Q, 7>(j, dx, cq);
    LIEACT_CHECK(r.ok() && r0.ok());
    drift.add(max_abs(j.cast<double>() * (r.dq - r0.dq).cast<double>()));
    q += r.dq;
  }
  const double pose_err = spatial_increment(md.chain.forward(exact<7>(q)), target_d).twist.norm();
  lieact::test::print_value("panda H before", h0);
  lieact::test::print_value("panda H after", h(q));
  lieact::test::print_value("panda max |J dq_null|", drift.v);
  lieact::test::print_value("panda pose error after", pose_err);
  lieact::test::print_value("panda H after, double", hd(qd));
  lieact::test::print_value("panda joints fixed vs double after the loop", max_abs(exact<7>(q) - qd));
  LIEACT_CHECK(h(q) < h0);
  LIEACT_CHECK_LE(max_abs(exact<7>(q) - qd), 1e-5);
  lieact::test::print_value("panda max |J dq_null|, double", drift_d.v);
  lieact::test::print_value("panda pose error after, double", pose_err_d);
  // The damped projection leaves a small task effect (damping active near singular
  // configurations) in double too: fixed within 1e-6 of it.
  LIEACT_CHECK_LE(drift.v, drift_d.v + 1e-6);
  LIEACT_CHECK_LE(pose_err, pose_err_d + 1e-6);
}

LIEACT_TEST(kinfix_limit_rescaling) {
  // limit_scale_cycle on Fixed (per-cycle units) against limit_scale in double (SI units) on
  // the same state and increment: the same scale factor, binding joint and kind, and the hard
  // limits hold for the fixed result.
  Rng rng = lieact::test::rng_for(4470);
  const double dt = 0.004;
  Worst ds, excess;
  int kind_mismatch = 0, hard_violations = 0, bound = 0, infeasible = 0;
  for (int r = 0; r < 2; ++r) {
    const RobotModel<double, 6> md = r == 0 ? models::rv6s<double>() : models::ur5<double>();
    const CycleLimits<Q, 6> cl = CycleLimits<Q, 6>::from_si(md.limits, dt);
    const CycleLimits<double, 6> cle = CycleLimits<double, 6>::from_si(md.limits, dt);
    for (int k = 0; k < cases(1000, 50); ++k) {
      CycleState<Q, 6> sq;
      sq.q = to_fx<6>(random_q(md, rng));
      JointVector<double, 6> dq;
      for (int i = 0; i < 6; ++i) {
        const double v = md.limits.velocity(i) * dt;
        sq.dq_prev(i) = Q(rng.uniform(-0.5, 0.5) * v);
        sq.ddq_prev(i) = Q(rng.uniform(-0.5, 0.5) * md.limits.acceleration(i) * dt * dt);
        dq(i) = rng.uniform(-2.0, 2.0) * v;
        if (k % 2 == 1) {  // rates nearly met: feasible cases bound by jerk, velocity or position
          const double jl = md.limits.jerk(i) * dt * dt * dt;
          sq.ddq_prev(i) = Q(rng.uniform(-0.5, 0.5) * jl);
          dq(i) = sq.dq_prev(i).to_double() + sq.ddq_prev(i).to_double() + rng.uniform(-1.5, 1.5) * jl;
        }
      }
      if (k % 4 == 0) sq.q(1) = Q(md.limits.upper(1) - 0.001);  // near a position limit
      const JointVector<Q, 6> dqq = to_fx<6>(dq);
      JointState<double, 6> sd;
      sd.q = exact<6>(sq.q);
      sd.qd = exact<6>(sq.dq_prev) / dt;
      sd.qdd = (exact<6>(sq.dq_prev) - (exact<6>(sq.dq_prev) - exact<6>(sq.ddq_prev))) / (dt * dt);
      const LimitScale<double> ld = limit_scale(md.limits, sd, exact<6>(dqq), dt);
      const LimitScale<Q> lq = limit_scale_cycle(cl, sq, dqq);
      LIEACT_CHECK(lq.error == KinError::None);
      if (ld.feasible) {
        ds.add(std::fabs(static_cast<double>(lq.scale) - ld.scale));
        if (std::fabs(ld.scale - 1.0) > 1e-4 && (lq.binding != ld.binding || lq.joint != ld.joint || !lq.feasible))
          ++kind_mismatch;
      } else {
        // Infeasible rates: s minimises the worst normalised violation; the fixed s must be as
        // good as the double one (in double arithmetic) up to a small excess.
        ++infeasible;
        if (lq.feasible || lq.binding != ld.binding) ++kind_mismatch;
        const JointVector<double, 6> dqd = exact<6>(dqq);
        auto violation = [&](double s) {
          double w = -1;
          for (int i = 0; i < 6; ++i) {
            const double v = ld.binding == LimitKind::Acceleration
                                 ? (std::fabs(dqd(i) * s / (dt * dt) - sd.qd(i) / dt) - md.limits.acceleration(i)) / md.limits.acceleration(i)
                                 : (std::fabs(dqd(i) * s / (dt * dt * dt) - sd.qd(i) / (dt * dt) - sd.qdd(i) / dt) - md.limits.jerk(i)) / md.limits.jerk(i);
            w = std::fmax(w, v);
          }
          return w;
        };
        excess.add((violation(static_cast<double>(lq.scale)) - violation(ld.scale)) / std::fmax(1.0, violation(ld.scale)));
      }
      if (ld.scale < 1.0) ++bound;
      const JointVector<Q, 6> applied = dqq * lq.scale;
      for (int i = 0; i < 6; ++i) {
        const Q qn = sq.q(i) + applied(i);
        if (qn > cl.upper(i) && applied(i) > Q(0)) ++hard_violations;
        if (qn < cl.lower(i) && applied(i) < Q(0)) ++hard_violations;
        if (abs(applied(i)) > cl.step(i) + Q::lsb() + Q::lsb()) ++hard_violations;
      }
      (void)cle;
    }
  }
  lieact::test::print_value("scale fixed vs double (rates feasible)", ds.v);
  lieact::test::print_value("infeasible cases", infeasible);
  lieact::test::print_value("excess of the least violation, relative", excess.v);
  // the per-cycle jerk limit j dt^3 is only ~750 LSB for the RV-6S at 4 ms: the violation is
  // resolved to ~1 / 750; asserted: 8 LSB of the smallest limit
  const double jmin = static_cast<double>(CycleLimits<Q, 6>::from_si(models::rv6s<double>().limits, dt).step_change2.minCoeff());
  lieact::test::print_value("smallest per-cycle jerk limit, LSB", jmin / kLsb);
  LIEACT_CHECK_LE(excess.v, 8 * kLsb / jmin);
  lieact::test::print_value("rescaled cases", bound);
  lieact::test::print_value("binding mismatches (scale < 1 - 1e-4)", kind_mismatch);
  lieact::test::print_value("hard-limit violations", hard_violations);
  LIEACT_CHECK(bound > 0);
  // the limits themselves are rounded to Q28 (jerk: 0.5 LSB of ~750): s moves by ~LSB / |dq|
  LIEACT_CHECK_LE(ds.v, 3e-5);
  // a different binding joint / kind only at near ties (two limits within rounding)
  LIEACT_CHECK(kind_mismatch * 200 <= bound);
  LIEACT_CHECK(hard_violations == 0);
}

LIEACT_TEST(kinfix_out_of_range_is_reported) {
  const RobotModel<Q, 6> m = models::ur5<Q>();
  const InverseConfig<Q, 6> cfg = config_fx(m);
  // A base frame 6.5 m away: FK would saturate, forward_checked says so.
  Chain<Q, 6>::Axes w, p;
  for (int i = 0; i < 6; ++i) {
    w[static_cast<std::size_t>(i)] = m.chain.screw(i).head<3>();
    p[static_cast<std::size_t>(i)] = cross(Vec3<Q>(m.chain.screw(i).head<3>()), Vec3<Q>(m.chain.screw(i).tail<3>()));
    p[static_cast<std::size_t>(i)](0) += Q(6.5);
  }
  SE3<Q> home = m.chain.home();
  home = SE3<Q>::from_rotation_translation_unchecked(home.rotation_matrix(), Vec3<Q>(home.translation() + Vec3<Q>(Q(6.5), Q(0), Q(0))));
  const Chain<Q, 6> far = Chain<Q, 6>::from_axes_points(w, p, home);
  const Result<SE3<Q>, KinError> f = far.forward_checked(m.ready);
  LIEACT_CHECK(f.error == KinError::OutOfRange);
  LIEACT_CHECK(m.chain.forward_checked(m.ready).ok());
  // Its Jacobian: A would leave the range, the solver refuses instead of returning garbage.
  const InverseResult<Q, 6> r = solve_increment<Q, 6>(far.spatial_jacobian(m.ready), SpatialIncrement<Q>{Twist<Q>::Zero()}, cfg);
  LIEACT_CHECK(r.error == KinError::OutOfRange && max_abs(r.dq) == 0.0);
  // A far target (|e| = 2): no saturation, the same increment as double (relative).
  const Jacobian<Q, 6> j = m.chain.spatial_jacobian(m.ready);
  const Twist<Q> big = (Twist<Q>() << Q(1.0), Q(-0.5), Q(0.3), Q(2.0), Q(-1.5), Q(0.7)).finished();
  const InverseResult<Q, 6> rq = solve_increment<Q, 6>(j, SpatialIncrement<Q>{big}, cfg);
  const InverseResult<double, 6> rd = solve_increment<double, 6>(j.cast<double>(), SpatialIncrement<double>{big.cast<double>()},
                                                                 config_d(models::ur5<double>()));
  LIEACT_CHECK(rq.ok());
  lieact::test::print_value("far target: dq fixed vs double, relative", max_abs(rq.dq.cast<double>() - rd.dq) / max_abs(rd.dq));
  LIEACT_CHECK_LE(max_abs(rq.dq.cast<double>() - rd.dq) / max_abs(rd.dq), 1e-4);
  // Weights below 1/2 would let A leave the range: refused.
  InverseConfig<Q, 6> c2 = cfg;
  c2.weights(2) = Q(0.25);
  const InverseResult<Q, 6> rb = solve_increment<Q, 6>(j, SpatialIncrement<Q>{big}, c2);
  LIEACT_CHECK(rb.error == KinError::BadArgument);
}

// The fixed solve's kernels against independent forms: halving by scale_pow2 and
// scaled_pow2<N> against the Q28 division (the same value, ties to even),
// fixed::dot_promised against FusedSum within its promise, and detail::FusedSum against the exact
// 3- / 4-product sums of Fixed (dot3 / dot4, tested in test_fixed) and the exact sum in
// double of seven products of 26-bit raws and a 20-bit value (exact: |sum| < 2^53), rounded
// once.
LIEACT_TEST(kinfix_halving_and_fused_sums) {
  Rng rng = lieact::test::rng_for(4470);
  const std::int32_t edges[] = {0, 1, -1, 2, -2, 3, -3, 5, -5, 6, -6, INT32_MAX, INT32_MIN, INT32_MIN + 1};
  const int n = 20000;
  int halving_mismatches = 0, dot_mismatches = 0, exact_mismatches = 0;
  for (int t = 0; t < n + 14; ++t) {
    const std::int32_t r = t < 14 ? edges[t] : static_cast<std::int32_t>(static_cast<std::uint32_t>(rng.next_u64()));
    const Q x = Q::from_raw(r);
    if (detail::scale_pow2(x, -1).raw() != (x / Q(2)).raw()) ++halving_mismatches;
    if (detail::scale_pow2(x, -2).raw() != (x / Q(4)).raw()) ++halving_mismatches;
    if (detail::scaled_pow2<1>(x).raw() != (x / Q(2)).raw()) ++halving_mismatches;
    if (detail::scaled_pow2<2>(x).raw() != (x / Q(4)).raw()) ++halving_mismatches;
    if (detail::scaled_pow2<3>(x).raw() != detail::scale_pow2(x, -3).raw()) ++halving_mismatches;  // (Q(8) saturates)
    Q a[4], b[4];
    for (int k = 0; k < 4; ++k) {
      a[k] = Q::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(rng.next_u64())));
      b[k] = Q::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(rng.next_u64())));
    }
    detail::FusedSum<Q> s3(Q(0)), s4(Q(0));
    for (int k = 0; k < 3; ++k) s3.add(a[k], b[k]);
    for (int k = 0; k < 4; ++k) {
      if (k % 2 == 0) s4.add(a[k], b[k]);
      else s4.sub(a[k], b[k]);
    }
    if (s3.value().raw() != ScalarTraits<Q>::dot3(a[0], b[0], a[1], b[1], a[2], b[2]).raw()) ++dot_mismatches;
    if (b[1].raw() != INT32_MIN && b[3].raw() != INT32_MIN &&
        s4.value().raw() != ScalarTraits<Q>::dot4(a[0], b[0], a[1], -b[1], a[2], b[2], a[3], -b[3]).raw())
      ++dot_mismatches;
    const std::int32_t r7 = static_cast<std::int32_t>(rng.below(1u << 20)) - (1 << 19);
    detail::FusedSum<Q> s7(Q::from_raw(r7));
    double exact = static_cast<double>(r7) * 268435456.0;
    for (int k = 0; k < 7; ++k) {
      const std::int32_t p = static_cast<std::int32_t>(rng.below(1u << 26)) - (1 << 25);
      const std::int32_t q = static_cast<std::int32_t>(rng.below(1u << 26)) - (1 << 25);
      s7.add(Q::from_raw(p), Q::from_raw(q));
      exact += static_cast<double>(p) * static_cast<double>(q);
    }
    const double v = std::nearbyint(exact / 268435456.0);  // round to nearest even
    const double want = v > 2147483647.0 ? 2147483647.0 : (v < -2147483648.0 ? -2147483648.0 : v);
    if (static_cast<double>(s7.value().raw()) != want) ++exact_mismatches;
    {  // the range-promised dot kernel within its promise (|a| <= 2^29, 4 products): FusedSum's value
      detail::FusedSum<Q> sp(Q::from_raw(r7));
      for (int k = 0; k < 4; ++k) sp.sub(Q::from_raw(a[k].raw() >> 2), b[k]);
      std::uint8_t fl = 0;
      const std::int32_t v4 = detail::fixed::dot_promised<28, 4, -1>(
          r7, 4, [&](int k) { return a[k].raw() >> 2; }, [&](int k) { return b[k].raw(); }, fl);
      if (v4 != sp.value().raw()) ++dot_mismatches;
    }
  }
  lieact::test::print_value("halving mismatches", halving_mismatches);
  lieact::test::print_value("fused vs dot3 / dot4 mismatches", dot_mismatches);
  lieact::test::print_value("fused vs exact sum mismatches", exact_mismatches);
  LIEACT_CHECK(halving_mismatches == 0);
  LIEACT_CHECK(dot_mismatches == 0);
  LIEACT_CHECK(exact_mismatches == 0);
}

LIEACT_TEST(kinfix_pivot_reciprocal_within_its_bound) {
  // The LDL^T's division by a pivot (PivotReciprocal: a 31-bit reciprocal mantissa and a
  // shift) against the exactly rounded Q28 quotient (Fixed's own division): within
  // 1 LSB + |q| 2^-30 (two roundings and the mantissa's truncation), saturating where the
  // division saturates. Pivots log-uniform over the whole positive range, edges included.
  Rng rng = lieact::test::rng_for(4480);
  const std::int32_t d_edges[] = {1, 2, 3, 0x00010000, 0x0FFFFFFF, 0x10000000, 0x10000001, 0x40000000, INT32_MAX};
  const std::int32_t x_edges[] = {0, 1, -1, INT32_MAX, INT32_MIN, INT32_MIN + 1, 0x10000000, -0x10000000};
  const int n = cases(200000, 5000);
  double worst = 0;  // (|error| - 1) / |q|, q in LSB
  int over = 0, sat_mismatch = 0;
  for (int t = 0; t < n; ++t) {
    std::int32_t dr, xr;
    if (t < 9 * 8) {
      dr = d_edges[t / 8];
      xr = x_edges[t % 8];
    } else {
      const int bits = 1 + static_cast<int>(rng.below(31));  // d in [2^(bits-1), 2^bits)
      dr = static_cast<std::int32_t>((std::uint32_t{1} << (bits - 1)) | (static_cast<std::uint32_t>(rng.next_u64()) & ((std::uint32_t{1} << (bits - 1)) - 1)));
      xr = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng.next_u64()) >> rng.below(32));
      if (rng.below(2) == 0) xr = xr == INT32_MIN ? xr : -xr;
    }
    detail::PivotReciprocal<Q> r;
    r.set(Q::from_raw(dr));
    const Q got = r.divide(Q::from_raw(xr));
    const Q want = Q::from_raw(xr) / Q::from_raw(dr);
    const double q = static_cast<double>(xr) * 268435456.0 / static_cast<double>(dr);  // LSB
    // Far out of range both saturate alike; near the edge the bound below holds against the
    // saturated quotient (saturating only shortens the distance).
    if (std::fabs(q) >= 4294967296.0 && got.raw() != want.raw()) ++sat_mismatch;
    const double err = std::fabs(static_cast<double>(got.raw()) - static_cast<double>(want.raw()));
    if (err > 1.0 + std::fabs(q) * 0x1.0p-30) ++over;
    if (err > 1.0) worst = std::fmax(worst, (err - 1.0) / std::fabs(q));
  }
  lieact::test::print_value("pivot reciprocal: cases", n);
  lieact::test::print_value("  max (|error| - 1 LSB) / |q|", worst);
  lieact::test::print_value("  above 1 LSB + |q| 2^-30", over);
  lieact::test::print_value("  saturation mismatches", sat_mismatch);
  LIEACT_CHECK(over == 0);
  LIEACT_CHECK(sat_mismatch == 0);
}

LIEACT_TEST(kinfix_sigma_warm_start_tracks_the_weakest_direction) {
  // A servo's view of sigma_min: the RV-6S moving 2 mrad a step on every joint with the wrist
  // through its singularity (q5 0.6 -> -0.6 rad) and back. The warm-started estimate (one
  // inverse iteration a step from the last one's vector, SigmaWarmStart) against the
  // eigenvalues of J J^T (double, independent solver) and against the cold 3-step estimate
  // of every step: as close where damping is active (sigma < sigma_0), never far below.
  const RobotModel<double, 6> md = make_model<double, 6>(models::rv6s_table);
  const RobotModel<Q, 6> mq = make_model<Q, 6>(models::rv6s_table);
  const InverseConfig<Q, 6> cq = config_fx(mq);
  InverseConfig<Q, 6> bad = cq;
  bad.sigma_warm_iterations = 0;
  LIEACT_CHECK(bad.validate() == KinError::BadArgument);
  const int steps = cases(1200, 200);
  SigmaWarmStart<Q> warm;
  Worst warm_e, cold_e, warm_all, cold_all;
  int under = 0, warm_used = 0;
  JointVector<double, 6> q = md.ready;
  const double q5_span = 1.2;
  for (int k = 0; k < steps; ++k) {
    const double u = static_cast<double>(k) / (steps / 2);  // 0..2: out and back
    const double s = u <= 1 ? u : 2 - u;
    q(4) = 0.6 - q5_span * s;
    for (int i = 0; i < 4; ++i) q(i) = md.ready(i) + 0.3 * std::sin(0.002 * k * (i + 1));
    q(5) = md.ready(5) + 0.002 * k;
    const JointVector<Q, 6> qq = to_fx<6>(q);
    const Jacobian<Q, 6> jq = mq.chain.spatial_jacobian(qq);
    const SpatialIncrement<Q> dx{Twist<Q>::Constant(Q(0.001))};
    if (warm.valid) ++warm_used;
    const InverseResult<Q, 6> rw = solve_increment<Q, 6>(jq, dx, cq, nullptr, &warm);
    const InverseResult<Q, 6> rc = solve_increment<Q, 6>(jq, dx, cq);
    LIEACT_CHECK(rw.ok() && rc.ok());
    const Jacobian<double, 6> jd = jq.cast<double>();
    Eigen::SelfAdjointEigenSolver<Mat6<double>> es(Mat6<double>(jd * jd.transpose()));
    const double s_ref = std::sqrt(std::fmax(0.0, es.eigenvalues()(0)));
    const double sw = static_cast<double>(rw.singularity.sigma_min);
    const double sc = static_cast<double>(rc.singularity.sigma_min);
    warm_all.add(std::fabs(sw - s_ref));
    cold_all.add(std::fabs(sc - s_ref));
    if (s_ref < 0.04) {
      warm_e.add(std::fabs(sw - s_ref) / 0.04);
      cold_e.add(std::fabs(sc - s_ref) / 0.04);
    }
    if (sw < s_ref * (1 - 1e-4) - 0.02) ++under;
  }
  lieact::test::print_value("sigma warm start: steps", steps);
  lieact::test::print_value("  steps that started warm", warm_used);
  lieact::test::print_value("  |sigma warm - eigen| / sigma_0 where sigma < sigma_0", warm_e.v);
  lieact::test::print_value("  the same, cold 3-step estimate", cold_e.v);
  lieact::test::print_value("  max |sigma warm - eigen| on the whole path", warm_all.v);
  lieact::test::print_value("  the same, cold", cold_all.v);
  lieact::test::print_value("  warm below eigen - 0.02", under);
  LIEACT_CHECK(warm_used >= steps * 9 / 10);
  LIEACT_CHECK(under == 0);
  LIEACT_CHECK_LE(warm_e.v, std::fmax(0.1, cold_e.v));
  LIEACT_CHECK_LE(warm_all.v, cold_all.v);
}

LIEACT_TEST(kinfix_check_target_agrees_with_double) {
  // RobotModel::check_target on Fixed (fused R^T R and det, issue 16) against double at the
  // same (exactly converted) poses: rigid poses, rotations sheared or scaled past the
  // tolerance (1e-4), reflections. Agreement unless an entry of R^T R - I is within 1e-6 of
  // the tolerance.
  Rng rng = lieact::test::rng_for(4490);
  const RobotModel<double, 6> md = make_model<double, 6>(models::rv6s_table);
  const RobotModel<Q, 6> mq = make_model<Q, 6>(models::rv6s_table);
  const double tol = 1e-4;
  const int n = cases(4000, 400);
  int mismatch = 0, rejected = 0, ambiguous = 0;
  for (int k = 0; k < n; ++k) {
    const SE3<double> t0 = md.chain.forward(random_q(md, rng));
    Mat3<double> r = t0.rotation_matrix();
    const int kind = k % 4;  // rigid, sheared, scaled, reflected
    if (kind == 1) r(rng.below(3), rng.below(3)) += rng.uniform(-4e-4, 4e-4);
    if (kind == 2) r *= 1.0 + rng.uniform(-2e-4, 2e-4);
    if (kind == 3) r.col(0) = -r.col(0);
    const Mat3<Q> rq = r.cast<Q>();
    const Mat3<double> re = rq.cast<double>();  // the pose both see
    const Vec3<Q> pq = t0.translation().cast<Q>();
    const Mat3<double> e = re.transpose() * re - Mat3<double>::Identity();
    if ((e.cwiseAbs().array() - tol).abs().minCoeff() < 1e-6) {
      ++ambiguous;
      continue;
    }
    const KinError kd = md.check_target(SE3<double>::from_rotation_translation_unchecked(re, pq.cast<double>()), tol);
    const KinError kq = mq.check_target(SE3<Q>::from_rotation_translation_unchecked(rq, pq), Q(tol));
    if (kd != kq) ++mismatch;
    if (kq == KinError::NotRigid) ++rejected;
  }
  lieact::test::print_value("check_target: poses", n);
  lieact::test::print_value("  refused as not rigid", rejected);
  lieact::test::print_value("  ambiguous (within 1e-6 of the tolerance)", ambiguous);
  lieact::test::print_value("  fixed / double disagreements", mismatch);
  LIEACT_CHECK(mismatch == 0);
  LIEACT_CHECK(rejected >= n / 4);
}
