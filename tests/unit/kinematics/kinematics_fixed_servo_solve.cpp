/// The servo's form of the fixed-point damped solve (issue 16, round j): CartesianServo::step
/// asks solve_increment for no manipulability (SolveNeeds{false}) and passes its
/// SigmaWarmStart, which also carries the increment solve's power of two from the last cycle
/// (rhs_k: one substitution instead of two when the hinted exponent is strictly inside the
/// window the full procedure stops in). Against the full procedure of the same call (the
/// same Jacobian, increment and sigma warm vector, no hint, every value asked for), on
/// servo-like paths that drive each shipped arm toward its wrist, elbow and shoulder
/// singularities and a rank loss (two at once) and back, the increment's size jumping over
/// five decades: the same decisions every step (error / refusal, damping lambda, kinds, the
/// four measures the look-ahead divides by their margins, sigma_min bit for bit), the same
/// joint increment bit for bit wherever both choose the same exponent, and otherwise within
/// the rounding of the solve (counted, printed, and checked against double). Seeds fixed and
/// printed; host: 3 000 steps a path, boards: 150 (scale=N). A hint 1..4 away from the last
/// exponent (the increment jumping) is tried too: it must fall back to the full procedure.
#include "kinematics_support.hpp"

#include <lieact/kinematics/kinematics.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

using Q = LieFixed;
constexpr double kLsb = 0x1.0p-28;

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

/// The joint value of joint `i` in [lower, upper] (ready elsewhere) where measure `which`
/// (0 wrist, 1 elbow, 2 shoulder) is smallest (double, a grid of 4 000).
template <int N>
double singular_value_of(const RobotModel<double, N>& md, int i, int which) {
  double best = md.ready(i), best_m = 1e300;
  for (int g = 0; g <= 4000; ++g) {
    JointVector<double, N> q = md.ready;
    q(i) = md.limits.lower(i) + (md.limits.upper(i) - md.limits.lower(i)) * g / 4000.0;
    const SingularityReport<double> r =
        singularity_geometry<double, N>(md.chain.spatial_jacobian(q), md.geometry, SingularityMargins<double>{});
    const double m = which == 0 ? r.wrist : which == 1 ? r.elbow : r.shoulder;
    if (m >= 0 && m < best_m) {
      best_m = m;
      best = q(i);
    }
  }
  return best;
}

struct Tally {
  long steps = 0, same_dq = 0, differ = 0, decisions_differ = 0, damped = 0, refused = 0;
  long off_differ = 0;  ///< steps where a hint 1..4 off the last exponent gave another dq
  long kinds[4] = {0, 0, 0, 0};
  double worst_rel = 0;      ///< |dq hinted - dq full|_inf / |dq full|_inf where they differ
  double worst_lsb = 0;      ///< the same in LSB
  double worst_vs_double = 0;  ///< max over both forms of |dq - dq double|_inf / |dq double|_inf (regular steps)
  double worst_full_vs_double = 0;
};

/// One path: joints `moving` go from ready to their singular values `to` and back (cosine
/// ramp), every joint also oscillates by 0.05 rad; the increment is a smooth twist whose size
/// changes every 97 steps by 10^(-5..0) of 1 mm / 1 mrad.
template <int N>
void run_path(const RobotModel<double, N>& md, const RobotModel<Q, N>& mq, const int* moving, const double* to, int nm,
              Rng& rng, Tally& t) {
  const InverseConfig<Q, N> cq = config_fx(mq);
  const InverseConfig<double, N> cd = config_d(md);
  SigmaWarmStart<Q> warm;  // the servo's
  const int steps = lieact::test::cases(3000, 150);
  double size = 1e-3;
  double phase[6];
  for (double& p : phase) p = rng.uniform(0.0, 6.283185307179586);
  for (int k = 0; k < steps; ++k) {
    if (k % 97 == 0) size = 1e-3 * std::pow(10.0, -rng.uniform(0.0, 5.0));
    const double u = 0.5 - 0.5 * std::cos(6.283185307179586 * k / steps);  // 0 -> 1 -> 0
    JointVector<double, N> q = md.ready;
    for (int m = 0; m < nm; ++m) q(moving[m]) = md.ready(moving[m]) + (to[m] - md.ready(moving[m])) * u;
    for (int i = 0; i < N; ++i) {
      q(i) += 0.05 * std::sin(0.003 * k * (i + 1) + (i < 6 ? phase[i] : 0.0));
      q(i) = std::fmin(std::fmax(q(i), md.limits.lower(i)), md.limits.upper(i));
    }
    const JointVector<Q, N> qq = q.template cast<Q>();
    const Jacobian<Q, N> jq = mq.chain.spatial_jacobian(qq);
    Twist<double> xd;
    for (int r = 0; r < 6; ++r) xd(r) = size * std::sin(0.0021 * k * (r + 2) + phase[r % 6]);
    const SpatialIncrement<Q> dx{xd.cast<Q>()};

    SigmaWarmStart<Q> cold = warm;  // the same sigma warm vector, no exponent hint
    cold.rhs_valid = false;
    SigmaWarmStart<Q> off = warm;  // a hint 1..4 away from the last exponent (a jump of the increment)
    off.rhs_valid = true;
    off.rhs_k = warm.rhs_k + (rng.below(2) == 0 ? -1 : 1) * static_cast<int>(1 + rng.below(4));
    const InverseResult<Q, N> ro = solve_increment<Q, N>(jq, dx, cq, nullptr, &off, SolveNeeds{false});
    const InverseResult<Q, N> rh = solve_increment<Q, N>(jq, dx, cq, nullptr, &warm, SolveNeeds{false});
    const InverseResult<Q, N> rf = solve_increment<Q, N>(jq, dx, cq, nullptr, &cold);
    ++t.steps;
    const bool same_decisions = rh.error == rf.error && rh.lambda == rf.lambda && rh.singularity.kinds == rf.singularity.kinds &&
                                rh.singularity.sigma_min == rf.singularity.sigma_min &&
                                rh.singularity.wrist == rf.singularity.wrist && rh.singularity.elbow == rf.singularity.elbow &&
                                rh.singularity.shoulder == rf.singularity.shoulder && rh.singularity.manipulability == Q(0);
    if (!same_decisions) ++t.decisions_differ;
    if (ro.error != rf.error || ro.lambda != rf.lambda) ++t.decisions_differ;
    if (ro.ok() && rf.ok()) {
      bool same_off = true;
      for (int i = 0; i < N; ++i) same_off = same_off && ro.dq(i) == rf.dq(i);
      if (!same_off) ++t.off_differ;
    }
    if (!rf.ok()) ++t.refused;
    if (rf.lambda > Q(0)) ++t.damped;
    for (int b = 0; b < 4; ++b)
      if (rf.singularity.kinds & (1 << b)) ++t.kinds[b];
    if (!rh.ok() || !rf.ok()) continue;
    bool same = true;
    for (int i = 0; i < N; ++i) same = same && rh.dq(i) == rf.dq(i);
    const double full = max_abs(rf.dq.template cast<double>());
    if (same) {
      ++t.same_dq;
    } else {
      ++t.differ;
      const double d = max_abs(JointVector<double, N>(rh.dq.template cast<double>() - rf.dq.template cast<double>()));
      t.worst_lsb = std::fmax(t.worst_lsb, d / kLsb);
      if (full > 0) t.worst_rel = std::fmax(t.worst_rel, d / full);
    }
    // against double at the same Jacobian and increment where damping is off in both
    // (regular steps) and the increment has at least 2^12 LSB per entry
    const InverseResult<double, N> rd =
        solve_increment<double, N>(jq.template cast<double>(), SpatialIncrement<double>{dx.twist.template cast<double>()}, cd);
    const double dd = max_abs(rd.dq);
    if (rd.ok() && rd.lambda == 0 && rf.lambda == Q(0) && dd > 4096 * kLsb) {
      t.worst_vs_double = std::fmax(t.worst_vs_double,
                                    max_abs(JointVector<double, N>(rh.dq.template cast<double>() - rd.dq)) / dd);
      t.worst_full_vs_double = std::fmax(t.worst_full_vs_double,
                                         max_abs(JointVector<double, N>(rf.dq.template cast<double>() - rd.dq)) / dd);
    }
  }
}

template <int N>
void check_model(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<double, N> md = make_model<double, N>(table);
  const RobotModel<Q, N> mq = make_model<Q, N>(table);
  Tally t;
  const SingularityGeometry& g = md.geometry;
  if (g.wrist[1] >= 0) {  // the wrist: the middle wrist joint to its singular value
    const int j[1] = {g.wrist[1]};
    const double v[1] = {singular_value_of<N>(md, g.wrist[1], 0)};
    run_path<N>(md, mq, j, v, 1, rng, t);
  }
  if (g.elbow >= 0) {
    const int j[1] = {g.elbow};
    const double v[1] = {singular_value_of<N>(md, g.elbow, 1)};
    run_path<N>(md, mq, j, v, 1, rng, t);
  }
  if (g.upper_arm >= 0 && g.shoulder >= 0) {  // the shoulder: the upper-arm joint
    const int j[1] = {g.upper_arm};
    const double v[1] = {singular_value_of<N>(md, g.upper_arm, 2)};
    run_path<N>(md, mq, j, v, 1, rng, t);
  }
  if (g.wrist[1] >= 0 && g.elbow >= 0) {  // two at once: the rank falls further
    const int j[2] = {g.wrist[1], g.elbow};
    const double v[2] = {singular_value_of<N>(md, g.wrist[1], 0), singular_value_of<N>(md, g.elbow, 1)};
    run_path<N>(md, mq, j, v, 2, rng, t);
  }
  {  // no geometry (the Panda) or a random regular path: joints 2 and 4 to a limit's side
    const int j[2] = {1, 3};
    const double v[2] = {md.limits.upper(1) - 0.05, md.limits.lower(3) + 0.05};
    run_path<N>(md, mq, j, v, 2, rng, t);
  }
  lieact::test::print(table.name);
  lieact::test::print_u64("  seed (salt)", salt);
  lieact::test::print_u64("  steps", static_cast<std::uint64_t>(t.steps));
  lieact::test::print_u64("  steps with a different decision (error, lambda, kinds, measures)", static_cast<std::uint64_t>(t.decisions_differ));
  lieact::test::print_u64("  damped steps", static_cast<std::uint64_t>(t.damped));
  lieact::test::print_u64("  refused steps", static_cast<std::uint64_t>(t.refused));
  lieact::test::print_u64("  wrist reports", static_cast<std::uint64_t>(t.kinds[0]));
  lieact::test::print_u64("  elbow reports", static_cast<std::uint64_t>(t.kinds[1]));
  lieact::test::print_u64("  shoulder reports", static_cast<std::uint64_t>(t.kinds[2]));
  lieact::test::print_u64("  rank-loss reports", static_cast<std::uint64_t>(t.kinds[3]));
  lieact::test::print_u64("  dq the same bit for bit", static_cast<std::uint64_t>(t.same_dq));
  lieact::test::print_u64("  dq different (another exponent)", static_cast<std::uint64_t>(t.differ));
  lieact::test::print_u64("  dq different with a hint 1..4 off", static_cast<std::uint64_t>(t.off_differ));
  lieact::test::print_value("  max |dq hinted - dq full| (LSB)", t.worst_lsb);
  lieact::test::print_value("  the same relative to |dq|", t.worst_rel);
  lieact::test::print_value("  max |dq - double| / |double|, hinted (regular steps)", t.worst_vs_double);
  lieact::test::print_value("  the same, full procedure", t.worst_full_vs_double);
  LIEACT_CHECK(t.decisions_differ == 0);
  LIEACT_CHECK(t.same_dq + t.differ > 0);
  LIEACT_CHECK(t.differ * 100 <= t.same_dq + t.differ);  // another exponent at most 1 % of the steps
  LIEACT_CHECK(t.off_differ * 100 <= t.same_dq + t.differ);
  LIEACT_CHECK_LE(t.worst_rel, 1e-6);                      // within the rounding of the solve
  // the hinted solve as close to double as the full one (the DLS suite's bound is 1e-4)
  LIEACT_CHECK_LE(t.worst_vs_double, std::fmax(2 * t.worst_full_vs_double, 1e-6));
}

}  // namespace

LIEACT_TEST(kinfix_servo_solve_rv6s) { check_model<6>(models::rv6s_table, 4701); }
LIEACT_TEST(kinfix_servo_solve_rv6sl) { check_model<6>(models::rv6sl_table, 4702); }
LIEACT_TEST(kinfix_servo_solve_ur5) { check_model<6>(models::ur5_table, 4703); }
LIEACT_TEST(kinfix_servo_solve_panda) { check_model<7>(models::panda_table, 4704); }
