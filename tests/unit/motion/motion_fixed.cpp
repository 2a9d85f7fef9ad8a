/// The motion module on fixed point (docs/motion.md, "Fixed point"): the 1-D law and the
/// joint-space generator on the planning scalar PlanFixed = WideFixed<40> (Q40 in int64),
/// run against a double generator fed the same inputs (the targets and limits converted
/// exactly from their fixed-point values).
///
/// Checked per cycle on the fixed generator's own state (rounding of absolute positions does
/// not swamp its differences: the state is integrated exactly up to 1 LSB per step):
/// |j| <= J, |a| <= A + tol, |v| <= V + tol with the stated per-scalar tolerance; the
/// emitted positions against the double run (bound in rad or m); a static target reached and
/// held at rest; protective stop comes to rest; determinism (two runs bit-identical).
/// Seeded fuzz: random targets every cycle, reversals, jumps, targets at the current
/// position, tiny and large distances, moving targets with feed-forward, override changes,
/// limits from small (J = 1) to Franka's (J = 7500 rad/s^3 / 6500 m/s^3).
/// Case counts: cases(host, board) x scale (LIEACT_TEST_SCALE / scale=N).

#include "motion_support.hpp"

#include <lieact/lie/se3.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

#include <cmath>
#include <cstdio>
#include <cstdint>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

using W = PlanFixed;
constexpr double kLsb = 0x1.0p-40;
constexpr int kJ = 6;
using JGw = JointMotionGenerator<W, kJ>;
using JGd = JointMotionGenerator<double, kJ>;
using VNw = JGw::VecN;
using VNd = JGd::VecN;

double d(W x) { return x.to_double(); }
/// The double nearest to x, then exactly the fixed value (the double run sees what the
/// fixed run sees).
W w(double x) { return W(x); }

/// Limits inside the fixed-point envelope (docs/motion.md): V in [0.02, 5], A in [0.2, 50],
/// J in [1, 1e4]; `kind` 0 random, 1 Franka joint 1 (2.175, 15, 7500), 2 small (0.05, 0.5, 1).
motion::AxisLimits<double> random_axis(Rng& rng, int kind) {
  if (kind == 1) return {2.175, 15.0, 7500.0};
  if (kind == 2) return {0.05, 0.5, 1.0};
  return {log_uniform(rng, 0.02, 5.0), log_uniform(rng, 0.2, 50.0), log_uniform(rng, 1.0, 1e4)};
}

struct JointRun {
  double worst_v = 0;  // max (|v| - V) / V over the fixed run's own state
  double worst_a = 0;
  double worst_j = 0;  // max |j| / J - 1 (j from consecutive accelerations)
  double worst_dev = 0;  // max |q_fixed - q_double| (rad)
  bool reached = false;
  bool reached_d = false;
  double final_gap = 0;  // max |q_fixed - q_double| once both hold the final target
  std::uint64_t steps = 0;
};

/// Scenario of one joint case: 0 static target, 1 new target every cycle, 2 reversals every
/// m cycles, 3 target = current position / zero move, 4 moving target with feed-forward then
/// static, 5 jumps with override changes and a protective stop + resume; each ends with a
/// static target held for `settle` cycles.
JointRun run_joint_case(Rng& rng, int scenario, int settle) {
  const int kind = static_cast<int>(rng.below(4));
  JointArray<motion::AxisLimits<W>, kJ> lw;
  JointArray<motion::AxisLimits<double>, kJ> ld;
  for (int i = 0; i < kJ; ++i) {
    const motion::AxisLimits<double> l = random_axis(rng, kind < 3 ? kind : 0);
    lw[static_cast<std::size_t>(i)] = {w(l.v), w(l.a), w(l.j)};
    ld[static_cast<std::size_t>(i)] = {d(w(l.v)), d(w(l.a)), d(w(l.j))};
  }
  const double Tr = rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 2.5e-4, 4e-3);
  const W Tw = w(Tr);
  const double T = d(Tw);
  VNw q0w;
  VNd q0d;
  for (int i = 0; i < kJ; ++i) {
    q0w(i) = w(rng.uniform(-3, 3));
    q0d(i) = d(q0w(i));
  }
  JGw gw(lw, Tw, q0w);
  JGd gd(ld, T, q0d);
  JointRun r;
  VNw tw = q0w;
  auto random_target = [&](double spread) {
    for (int i = 0; i < kJ; ++i) {
      const std::uint32_t k = rng.below(6);
      const double dist = k == 0 ? 0.0 : (k == 1 ? log_uniform(rng, 1e-9, 1e-5) : log_uniform(rng, 1e-3, spread));
      tw(i) = w(std::fmax(-5.0, std::fmin(5.0, d(gw.joint_state(i).p) + (rng.below(2) ? dist : -dist))));
    }
  };
  auto set_both = [&](const VNw& q) {
    gw.set_target(q);
    VNd qd;
    for (int i = 0; i < kJ; ++i) qd(i) = d(q(i));
    gd.set_target(qd);
  };
  double a_prev[kJ] = {0, 0, 0, 0, 0, 0};
  auto step_both = [&]() {
    const JointSample<W, kJ> sw = gw.step();
    const JointSample<double, kJ> sd = gd.step();
    for (int i = 0; i < kJ; ++i) {
      const motion::AxisState<W>& x = gw.joint_state(i);
      const motion::AxisLimits<double>& l = ld[static_cast<std::size_t>(i)];
      r.worst_v = std::fmax(r.worst_v, (std::fabs(d(x.v)) - l.v) / l.v);
      r.worst_a = std::fmax(r.worst_a, (std::fabs(d(x.a)) - l.a) / l.a);
      // allowance: the hold at rest sets a = 0 from |a| <= 8 LSB X / T^2 (joint.hpp)
      const double j = std::fabs(d(x.a) - a_prev[i]) / T - 16 * kLsb * 6.0 / (T * T * T);
      a_prev[i] = d(x.a);
      r.worst_j = std::fmax(r.worst_j, j / l.j - 1.0);
      r.worst_dev = std::fmax(r.worst_dev, std::fabs(d(sw.q(i)) - sd.q(i)));
    }
    ++r.steps;
    r.reached = sw.reached;
    r.reached_d = sd.reached;
  };
  const int n = 200 + static_cast<int>(rng.below(600));
  if (scenario == 0 || scenario == 3) {
    if (scenario == 0) random_target(2.0);
    set_both(tw);
  } else if (scenario == 4) {
    VNw qd;
    VNd qdd;
    random_target(0.5);
    for (int i = 0; i < kJ; ++i) {
      qd(i) = w(rng.uniform(-0.8, 0.8) * d(lw[static_cast<std::size_t>(i)].v));
      qdd(i) = d(qd(i));
    }
    VNd td;
    for (int i = 0; i < kJ; ++i) td(i) = d(tw(i));
    gw.set_target(tw, qd);
    gd.set_target(td, qdd);
  }
  const int m = 1 + static_cast<int>(rng.below(200));
  VNw other = tw;
  for (int c = 0; c < n; ++c) {
    if (scenario == 1) {
      random_target(1.0);
      set_both(tw);
    } else if (scenario == 2 && c % m == 0) {
      if (c == 0) {
        random_target(1.0);
        other = gw.target();
      }
      set_both(c / m % 2 == 0 ? other : q0w);
    } else if (scenario == 5 && c % m == 0) {
      const std::uint32_t k = rng.below(4);
      if (k == 0) {
        random_target(2.0);
        set_both(tw);
      } else if (k == 1) {
        const double o = rng.uniform(0.0, 1.0);
        gw.set_speed_override(w(o));
        gd.set_speed_override(d(w(o)));
      } else if (k == 2) {
        gw.protective_stop();
        gd.protective_stop();
      } else {
        gw.resume();
        gd.resume();
      }
    }
    step_both();
  }
  // End: static target at full speed, must be reached and held.
  gw.resume();
  gd.resume();
  gw.set_speed_override(W(1));
  gd.set_speed_override(1.0);
  random_target(1.0);
  set_both(tw);
  r.reached = false;
  r.reached_d = false;
  for (int c = 0; c < settle && !(r.reached && r.reached_d); ++c) step_both();
  for (int c = 0; c < 50; ++c) step_both();  // held
  for (int i = 0; i < kJ; ++i)
    r.final_gap = std::fmax(r.final_gap, std::fabs(d(gw.joint_state(i).p) - gd.joint_state(i).p));
  return r;
}

}  // namespace

LIEACT_TEST(motion_fixed_norm_tests_without_roots_decide_as_the_norm) {
  // clip_norm and norm_positive skip the Q40 square root where it only decides a comparison
  // (the exact |x| <= r of norm_le, x != 0): the result must be the one of the norm formed
  // and compared, bit for bit, on vectors around the clip radius (|x| / r from 1 - 1e-9 to
  // 1 + 1e-9 and spread wide, r = the rounded norm and 1 LSB either side, where the exact
  // and the rounded comparison differ), tiny vectors (a few LSB), zero, saturated entries.
  auto rng = rng_for(611);
  const int n = cases(20000, 300);
  int bad = 0;
  int boundary = 0;
  for (int i = 0; i < n; ++i) {
    const double r = std::exp(rng.uniform(std::log(1e-9), std::log(1e4)));
    const int kind = static_cast<int>(rng.below(4));
    Vec3<W> x;
    for (int k = 0; k < 3; ++k) {
      if (kind == 0) x(k) = W::from_raw(static_cast<std::int64_t>(rng.below(7)) - 3);
      else if (kind == 3 && k == 0) x(k) = rng.below(2) != 0 ? W::max() : W::lowest();
      else x(k) = W(rng.uniform(-1.0, 1.0) * r);
    }
    if (kind == 1) {  // scale x to |x| = r (1 + few LSB-sized relative offsets)
      const W nx = motion::norm_of(x);
      if (nx > W(0)) x = x * (W(r * (1.0 + rng.uniform(-1e-9, 1e-9))) / nx);
    }
    const W rw(r);
    const W nx = motion::norm_of(x);
    const Vec3<W> ref = nx <= rw ? x : Vec3<W>(x * (rw / nx));
    const Vec3<W> got = motion::clip_norm(x, rw);
    for (int k = 0; k < 3; ++k) bad += got(k).raw() != ref(k).raw() ? 1 : 0;
    // exactly on the rounded norm, and 1 LSB either side
    for (int dr = -1; dr <= 1; ++dr) {
      const W rr = W::from_raw(nx.raw() + (nx == W::max() && dr > 0 ? 0 : dr));
      const Vec3<W> ref2 = nx <= rr ? x : Vec3<W>(x * (rr / nx));
      const Vec3<W> got2 = motion::clip_norm(x, rr);
      for (int k = 0; k < 3; ++k) bad += got2(k).raw() != ref2(k).raw() ? 1 : 0;
    }
    bad += motion::norm_positive(x) != (nx > W(0)) ? 1 : 0;
    // the cases where the exact test clips and the rounded one does not (|x| > n = r)
    if (!ScalarTraits<W>::hypot3_le(x(0), x(1), x(2), nx)) ++boundary;
  }
  bad += motion::norm_positive(Vec3<W>(W(0), W(0), W(0))) ? 1 : 0;
  bad += motion::norm_positive(Vec3<W>(W(0), W::from_raw(-1), W(0))) ? 0 : 1;
  lieact::test::print_value("cases", n);
  lieact::test::print_value("clip_norm / norm_positive differences from the norm formed", bad);
  lieact::test::print_value("cases with |x| > r = rounded |x| (exact and rounded test differ)", boundary);
  LIEACT_CHECK(bad == 0);
  LIEACT_CHECK(boundary > 0);
}

LIEACT_TEST(motion_fixed_joint_fuzz_against_double) {
  auto rng = rng_for(601);
  const int n = cases(240, 2);
  double wv = 0, wa = 0, wj = 0, dev_static = 0, dev_all = 0, gap = 0;
  int unreached = 0;
  std::uint64_t steps = 0;
  for (int c = 0; c < n; ++c) {
    const int scenario = c % 6;
    const JointRun r = run_joint_case(rng, scenario, 200000);
    wv = std::fmax(wv, r.worst_v);
    wa = std::fmax(wa, r.worst_a);
    wj = std::fmax(wj, r.worst_j);
    dev_all = std::fmax(dev_all, r.worst_dev);
    if (r.reached && r.reached_d) gap = std::fmax(gap, r.final_gap);
    if (scenario == 0 || scenario == 3) dev_static = std::fmax(dev_static, r.worst_dev);
    if (!r.reached) {
      ++unreached;
      if (unreached <= 12) {
        test::print_u64("  unreached: case", static_cast<std::uint64_t>(c));
        test::print_u64("    scenario", static_cast<std::uint64_t>(scenario));
        test::print_u64("    double reached", r.reached_d ? 1u : 0u);
      }
    }
    steps += r.steps;
  }
  test::print_u64("joint cases (6 joints)", static_cast<std::uint64_t>(n));
  test::print_u64("cycles", steps);
  test::print_value("max (|v| - V) / V, fixed own state", wv);
  test::print_value("max (|a| - A) / A, fixed own state", wa);
  test::print_value("max |j| / J - 1, fixed own state", wj);
  test::print_value("max |q_fixed - q_double|, rest-to-rest (rad)", dev_static);
  test::print_value("max |q_fixed - q_double|, all scenarios (rad)", dev_all);
  test::print_value("max |q_fixed - q_double| at the held final target (rad)", gap);
  test::print_u64("fixed runs whose final static target was not reached and held", static_cast<std::uint64_t>(unreached));
  LIEACT_CHECK_LE(wv, 1e-6);
  LIEACT_CHECK_LE(wa, 1e-6);
  LIEACT_CHECK_LE(wj, 1e-6);
  LIEACT_CHECK(unreached == 0);
  // Both hold the same target: within the sum of the reach tolerances, 64 LSB (1 + |q|) each
  // (double's is far smaller), |q| <= 5.
  LIEACT_CHECK_LE(gap, 64 * kLsb * 6.0 + 1e-12);
  // The trajectories themselves differ by design (the fixed synchronisation scale is capped,
  // max_sync_scale), so their distance is reported, not bounded here; the unsynchronised law
  // is compared cycle by cycle in motion_fixed_law_matches_double.
}

/// The 1-D law alone (choose_jerk + advance, no synchronisation) on the same inputs in
/// fixed and double: static goals, a new goal every m cycles (jumps and reversals), moving
/// goals with feed-forward, and protective stops; emitted positions compared each cycle.
LIEACT_TEST(motion_fixed_law_matches_double) {
  auto rng = rng_for(602);
  const int n = cases(800, 8);
  double dev = 0;
  double dev_rel = 0;
  double wv = 0, wa = 0;
  int close_cases = 0;
  std::uint64_t steps = 0;
  for (int c = 0; c < n; ++c) {
    const motion::AxisLimits<double> l0 = random_axis(rng, static_cast<int>(rng.below(4)) % 3);
    const motion::AxisLimits<W> lw{w(l0.v), w(l0.a), w(l0.j)};
    const motion::AxisLimits<double> ld{d(lw.v), d(lw.a), d(lw.j)};
    const W Tw = w(rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 2.5e-4, 4e-3));
    const double T = d(Tw);
    motion::AxisState<W> xw{w(rng.uniform(-2, 2)), W(0), W(0)};
    motion::AxisState<double> xd{d(xw.p), 0.0, 0.0};
    W gw = xw.p;
    W uw = W(0);
    const int m = 1 + static_cast<int>(rng.below(300));
    const int len = 300 + static_cast<int>(rng.below(3000));
    bool stop = false;
    double case_dev = 0;
    for (int k = 0; k < len; ++k) {
      if (k % m == 0) {
        const std::uint32_t kind = rng.below(5);
        stop = kind == 4;
        const double dist = kind == 0 ? 0.0 : log_uniform(rng, 1e-9, 2.0);
        gw = w(std::fmax(-5.0, std::fmin(5.0, d(xw.p) + (rng.below(2) ? dist : -dist))));
        uw = kind == 3 ? w(rng.uniform(-0.8, 0.8) * ld.v) : W(0);
      }
      const motion::AxisMode mode = stop ? motion::AxisMode::Stop : motion::AxisMode::Track;
      const W jw = motion::choose_jerk(xw, gw, lw, Tw, mode, stop ? W(0) : uw);
      const double jd = motion::choose_jerk(xd, d(gw), ld, T, mode, stop ? 0.0 : d(uw));
      xw = motion::advance(xw, motion::clamp_to(jw, -lw.j, lw.j), Tw);
      xd = motion::advance(xd, motion::clamp_to(jd, -ld.j, ld.j), T);
      if (!stop) gw = gw + Tw * uw;
      const double e = std::fabs(d(xw.p) - xd.p);
      dev = std::fmax(dev, e);
      case_dev = std::fmax(case_dev, e);
      // relative to the distance covered per period at full speed (V T)
      dev_rel = std::fmax(dev_rel, e / (ld.v * T));
      wv = std::fmax(wv, (std::fabs(d(xw.v)) - ld.v) / ld.v);
      wa = std::fmax(wa, (std::fabs(d(xw.a)) - ld.a) / ld.a);
      ++steps;
    }
    if (case_dev <= 1e-9) ++close_cases;
  }
  test::print_u64("1-D cases", static_cast<std::uint64_t>(n));
  test::print_u64("cycles", steps);
  test::print_value("max |p_fixed - p_double| (m)", dev);
  test::print_value("max |p_fixed - p_double| / (V T)", dev_rel);
  test::print_u64("cases within 1e-9 m of double at every cycle", static_cast<std::uint64_t>(close_cases));
  test::print_value("max (|v| - V) / V, fixed", wv);
  test::print_value("max (|a| - A) / A, fixed", wa);
  LIEACT_CHECK_LE(wv, 1e-6);
  LIEACT_CHECK_LE(wa, 1e-6);
  // Where a discrete decision (dead-beat feasible or not, bracket side) falls differently on
  // its boundary the two runs part by up to tens of V T before meeting again at the goal
  // (measured 2.5e-2 m = 54 V T at 2000 cases); most runs agree to 1e-9 m throughout.
  LIEACT_CHECK_LE(dev_rel, 200.0);
  LIEACT_CHECK(close_cases * 2 >= n);
}

// ---------------------------------------------------------------------------------------
// SE(3): MotionGenerator<PlanFixed, LieFixed> (planning in Q40, poses SE3fx) against
// MotionGenerator<double> fed the same (exactly converted) inputs.

namespace {

using Q = LieFixed;
using Gq = MotionGenerator<W, Q>;
using Gd = MotionGenerator<double>;

SE3d to_d(const SE3fx& a) {
  return SE3d::from_rotation_translation_unchecked(a.rotation_matrix().cast<double>(), a.translation().cast<double>());
}
SE3fx to_fx(const SE3d& a) {
  return SE3fx::from_rotation_translation_unchecked(a.rotation_matrix().cast<Q>(), a.translation().cast<Q>());
}

/// kind 0 random inside the envelope, 1 Franka Cartesian (1.7 m/s, 13 m/s^2, 6500 m/s^3;
/// 2.5 rad/s, 25 rad/s^2, 12500 rad/s^3), 2 small (0.05, 0.5, 1; 0.1, 1, 2).
MotionLimits<double> se3_limits(Rng& rng, int kind) {
  if (kind == 1) return {1.7, 13.0, 6500.0, 2.5, 25.0, 12500.0};
  if (kind == 2) return {0.05, 0.5, 1.0, 0.1, 1.0, 2.0};
  return {log_uniform(rng, 0.02, 3.0), log_uniform(rng, 0.2, 30.0), log_uniform(rng, 1.0, 1e4),
          log_uniform(rng, 0.02, 3.0), log_uniform(rng, 0.2, 30.0), log_uniform(rng, 1.0, 1e4)};
}

double rot_dist(const SE3d& a, const SE3d& b) { return (a.rotation() * b.rotation().inverse()).log().norm(); }

/// Whether the synchronisation of a rest-to-rest leg from `from` to `to` slows a part by more
/// than the fixed generator's cap (profiles.hpp, max_sync_scale): then the fixed run takes
/// that part faster than the double one by design, and the paths are not compared.
bool sync_capped(const SE3d& from, const SE3d& to, const MotionLimits<double>& ld, const MotionLimits<W>& lq, W Tw) {
  const double d_lin = (to.translation() - from.translation()).norm();
  const double d_ang = rot_dist(to, from);
  if (!(d_lin > 0.0) || !(d_ang > 0.0)) return false;
  const double t_lin = motion::SRampProfile<double>::plan(d_lin, motion::AxisLimits<double>{ld.v_lin, ld.a_lin, ld.j_lin}).duration();
  const double t_ang = motion::SRampProfile<double>::plan(d_ang, motion::AxisLimits<double>{ld.v_ang, ld.a_ang, ld.j_ang}).duration();
  if (t_ang > t_lin && t_lin > 0.0) return t_ang / t_lin > d(motion::detail::max_sync_scale(lq.j_lin, Tw));
  if (t_lin > t_ang && t_ang > 0.0) return t_lin / t_ang > d(motion::detail::max_sync_scale(lq.j_ang, Tw));
  return false;
}

struct Se3Run {
  double worst_state = 0;  // max over v, a, j (lin, ang) of (|x| - allowance) / limit - 1
  double dev_lin = 0;      // max |p_q - p_d| (m)
  double dev_ang = 0;      // max rotation distance (rad)
  // The same over the legs that started with both runs at rest (the static target of
  // scenarios 0 and 3; the final target when both had reached the one before it).
  double dev_lin_rest = 0, dev_ang_rest = 0;
  bool final_leg_moving = false;  // the final target came while a run still moved
  int capped_legs = 0;            // legs from rest whose sync scale the fixed cap limits
  bool reached = false;
  bool reached_d = false;
  double rest_angle = 0;   // scenario 0: rotation distance from the start to the target (rad)
  double final_lin = 0;    // pose vs target once held (m, rad)
  double final_ang = 0;
  std::uint64_t steps = 0;
  double v_end = 0, w_end = 0, j_lin = 0, j_ang = 0, T = 0;
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the emitted raw values
};

/// scenario: 0 static, 1 target every cycle, 2 reversals every m cycles, 3 target at the
/// current pose, 4 moving target with feed-forward, 5 jumps + override + protective stop.
Se3Run run_se3_case(Rng& rng, int scenario, int settle) {
  const MotionLimits<double> l0 = se3_limits(rng, static_cast<int>(rng.below(4)) % 3);
  const MotionLimits<W> lq{w(l0.v_lin), w(l0.a_lin), w(l0.j_lin), w(l0.v_ang), w(l0.a_ang), w(l0.j_ang)};
  const MotionLimits<double> ld{d(lq.v_lin), d(lq.a_lin), d(lq.j_lin), d(lq.v_ang), d(lq.a_ang), d(lq.j_ang)};
  const W Tw = w(rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 5e-4, 4e-3));
  const double T = d(Tw);
  auto clampd = [](const SE3d& x) {  // keep |t|_inf <= 3 m (SE3fx envelope +-5 m)
    return SE3d(x.rotation(), Vec3<double>(x.translation().cwiseMax(-3.0).cwiseMin(3.0)));
  };
  const SE3fx start = to_fx(clampd(random_pose(rng, SE3d())));
  Gq gq(lq, Tw, start);
  Gd gd(ld, T, to_d(start));
  Se3Run r;
  bool leg_from_rest = true;  // both start at rest
  Vec3<double> a_prev = Vec3<double>::Zero();
  Vec3<double> al_prev = Vec3<double>::Zero();
  auto set_both = [&](const SE3fx& t) {
    gq.set_target(t);
    gd.set_target(to_d(t));
  };
  auto step_both = [&]() {
    const MotionSample<Q> sq = gq.step();
    const MotionSample<double> sd = gd.step();
    const SE3d pq = to_d(sq.pose);
    r.dev_lin = std::fmax(r.dev_lin, (pq.translation() - sd.pose.translation()).norm());
    r.dev_ang = std::fmax(r.dev_ang, rot_dist(pq, sd.pose));
    if (leg_from_rest) {
      r.dev_lin_rest = std::fmax(r.dev_lin_rest, (pq.translation() - sd.pose.translation()).norm());
      r.dev_ang_rest = std::fmax(r.dev_ang_rest, rot_dist(pq, sd.pose));
    }
    // own state in S
    const Vec3<double> v = gq.origin_velocity().cast<double>();
    const Vec3<double> a = gq.origin_acceleration().cast<double>();
    const Vec3<double> om = gq.angular_velocity().cast<double>();
    const Vec3<double> al = gq.angular_acceleration().cast<double>();
    const double hold = 16 * kLsb * 4.0 / (T * T * T);  // hold at rest: a set to 0 from <= 8 LSB X / T^2
    const double rs[6] = {v.norm() / ld.v_lin, a.norm() / ld.a_lin,
                          ((a - a_prev).norm() / T - hold) / ld.j_lin, om.norm() / ld.v_ang,
                          al.norm() / ld.a_ang, ((al - al_prev).norm() / T - hold) / ld.j_ang};
    for (double x : rs) r.worst_state = std::fmax(r.worst_state, x - 1.0);
    a_prev = a;
    al_prev = al;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t xs[2] = {static_cast<std::uint32_t>(sq.pose.translation()(i).raw()),
                                   static_cast<std::uint32_t>(sq.pose.rotation_matrix()(i, i).raw())};
      for (std::uint32_t x : xs) r.hash = (r.hash ^ x) * 1099511628211ull;
    }
    r.reached = sq.reached;
    r.reached_d = sd.reached;
    ++r.steps;
  };
  const int n = 100 + static_cast<int>(rng.below(500));
  const int m = 1 + static_cast<int>(rng.below(150));
  SE3fx a_pose = start;
  SE3fx b_pose = to_fx(clampd(random_pose(rng, to_d(start))));
  if (scenario == 0) {
    set_both(b_pose);
    if (sync_capped(to_d(start), to_d(b_pose), ld, lq, Tw)) {
      leg_from_rest = false;
      ++r.capped_legs;
    }
    r.rest_angle = rot_dist(to_d(b_pose), to_d(start));
  }
  if (scenario == 3) set_both(gq.pose());
  if (scenario == 4) {
    Twist<double> tw;
    tw.head<3>() = unit3(rng) * (rng.uniform(0.0, 0.6) * ld.v_ang);
    tw.tail<3>() = unit3(rng) * (rng.uniform(0.0, 0.6) * ld.v_lin);
    tw.tail<3>() -= cross(Vec3<double>(tw.head<3>()), to_d(b_pose).translation());  // origin speed <= 0.6 V
    const Twist<Q> twq = tw.cast<Q>();
    gq.set_target(b_pose, twq);
    gd.set_target(to_d(b_pose), twq.cast<double>());
  }
  for (int c = 0; c < n; ++c) {
    if (scenario == 1) {
      set_both(to_fx(clampd(random_pose(rng, to_d(gq.pose())))));
    } else if (scenario == 2 && c % m == 0) {
      set_both(c / m % 2 == 0 ? b_pose : a_pose);
    } else if (scenario == 5 && c % m == 0) {
      const std::uint32_t k = rng.below(4);
      if (k == 0) {
        set_both(to_fx(clampd(random_pose(rng, to_d(gq.pose())))));
      } else if (k == 1) {
        const W o = w(rng.uniform(0.0, 1.0));
        gq.set_speed_override(o);
        gd.set_speed_override(d(o));
      } else if (k == 2) {
        gq.protective_stop();
        gd.protective_stop();
      } else {
        gq.resume();
        gd.resume();
      }
    }
    step_both();
  }
  gq.resume();
  gd.resume();
  gq.set_speed_override(W(1));
  gd.set_speed_override(1.0);
  // Final static target near the current pose (reached within seconds even at the small
  // limits; far targets were exercised above).
  const SE3d here = to_d(gq.pose());
  const SE3fx fin = to_fx(clampd(SE3d(SO3d::exp(Vec3<double>(unit3(rng) * rng.uniform(0.0, 0.5))) * here.rotation(),
                                    Vec3<double>(here.translation() + unit3(rng) * rng.uniform(0.0, 0.05)))));
  // A leg from rest only when both runs had reached the target before (scenarios 0 and 3
  // give the first one n cycles, not always enough).
  leg_from_rest = (scenario == 0 || scenario == 3) && r.reached && r.reached_d;
  r.final_leg_moving = !leg_from_rest;
  if (leg_from_rest && sync_capped(here, to_d(fin), ld, lq, Tw)) {
    leg_from_rest = false;
    ++r.capped_legs;
  }
  set_both(fin);
  r.reached = false;
  r.reached_d = false;
  for (int c = 0; c < settle && !(r.reached && r.reached_d); ++c) {
    step_both();
  }
  for (int c = 0; c < 20; ++c) step_both();
  const SE3d pq = to_d(gq.pose());
  r.final_lin = (pq.translation() - to_d(fin).translation()).norm();
  r.final_ang = rot_dist(pq, to_d(fin));
  r.v_end = gq.origin_velocity().cast<double>().norm();
  r.w_end = gq.angular_velocity().cast<double>().norm();
  r.j_lin = ld.j_lin;
  r.j_ang = ld.j_ang;
  r.T = T;
  return r;
}

}  // namespace

LIEACT_TEST(motion_fixed_se3_fuzz_against_double) {
  auto rng = rng_for(603);
  const int n = cases(64, 2);
  double ws = 0, dl = 0, da = 0, dl_static = 0, da_static = 0, fl = 0, fa = 0;
  int unreached = 0;
  int near_pi = 0;
  int final_moving = 0;  // static scenarios whose final target came while a run still moved
  int capped = 0;        // legs from rest not compared: the fixed sync scale capped
  std::uint64_t steps = 0;
  for (int c = 0; c < n; ++c) {
    const int scenario = lieact::test::on_target() ? (c == 0 ? 0 : 5) : c % 6;
    const Se3Run r = run_se3_case(rng, scenario, 100000);
    ws = std::fmax(ws, r.worst_state);
    dl = std::fmax(dl, r.dev_lin);
    da = std::fmax(da, r.dev_ang);
    if (scenario == 0 || scenario == 3) {
      dl_static = std::fmax(dl_static, r.dev_lin_rest);
      if (r.final_leg_moving) ++final_moving;
      capped += r.capped_legs;
      // A rotation by (nearly) pi has two geodesics; which one each run takes is decided by
      // the rounding of log near pi, so such runs are not compared (both must still arrive).
      if (r.rest_angle > 3.141592653589793 - 1e-3) ++near_pi;
      else da_static = std::fmax(da_static, r.dev_ang_rest);
    }
    if (!r.reached) {
      ++unreached;
      if (unreached <= 4) {
        test::print_u64("  not reached: case", static_cast<std::uint64_t>(c));
        test::print_u64("    scenario", static_cast<std::uint64_t>(scenario));
        test::print_u64("    double reached", r.reached_d ? 1u : 0u);
        test::print_value("    translation error (m)", r.final_lin);
        test::print_value("    rotation error (rad)", r.final_ang);
        test::print_value("    |v| (m/s)", r.v_end);
        test::print_value("    |w| (rad/s)", r.w_end);
        test::print_value("    J_lin", r.j_lin);
        test::print_value("    J_ang", r.j_ang);
        test::print_value("    T", r.T);
      }
    } else {
      fl = std::fmax(fl, r.final_lin);
      fa = std::fmax(fa, r.final_ang);
    }
    steps += r.steps;
  }
  test::print_u64("SE(3) cases", static_cast<std::uint64_t>(n));
  test::print_u64("cycles", steps);
  test::print_value("max limit ratio - 1, fixed own state (v, a, j; lin, ang)", ws);
  test::print_value("max |p_q - p_d| rest-to-rest (m)", dl_static);
  test::print_value("max rotation distance rest-to-rest (rad), rotations below pi - 1e-3", da_static);
  test::print_u64("rest-to-rest rotations within 1e-3 of pi (geodesic ambiguous, not compared)",
                  static_cast<std::uint64_t>(near_pi));
  test::print_u64("static runs whose final target came while moving (that leg compared under all scenarios)",
                  static_cast<std::uint64_t>(final_moving));
  test::print_u64("legs from rest whose synchronisation the fixed cap limits (not compared)",
                  static_cast<std::uint64_t>(capped));
  test::print_value("max |p_q - p_d| all scenarios (m)", dl);
  test::print_value("max rotation distance all scenarios (rad)", da);
  test::print_value("held pose vs target: translation (m)", fl);
  test::print_value("held pose vs target: rotation (rad)", fa);
  test::print_u64("fixed runs not reached and held", static_cast<std::uint64_t>(unreached));
  LIEACT_CHECK_LE(ws, 1e-6);
  LIEACT_CHECK(unreached == 0);
  // Held pose: the origin within the S reach tolerance plus the rounding to Q28; the rotation
  // within 64 LSB of Q28 (reach_tolerance_ang) plus the double evaluation.
  LIEACT_CHECK_LE(fl, 4 * 0x1.0p-28);
  LIEACT_CHECK_LE(fa, 80 * 0x1.0p-28);
  // Rest to rest the runs agree up to the rounding of the fixed state: 1.9e-4 m and 1.7e-4 rad
  // at most over seeds 1, 2, 3, 5, 7, 11, 99, 12345 at scale 8 (512 cases each), bounded with
  // about 5x room. Compared are only the legs that start with both runs at rest and whose
  // synchronisation the fixed cap leaves alone (sync_capped: that part then runs faster in
  // fixed point by design, e.g. seed 1 scale 8, case 315: 0.021 rad apart on a 0.107 rad
  // leg, as in the joint generator's comparison above). A final target that comes while a
  // run still moves is not rest to rest: with the fixed run creeping toward the first target
  // (its capped scale) and the double one barely moving, their synchronisation decisions
  // (on_line within each one's noise) can differ, e.g. seed 12345 scale 8, case 438: 0.165 rad
  // apart, both within their limits and arriving. Those legs count under all scenarios.
  LIEACT_CHECK_LE(dl_static, 1e-3);
  LIEACT_CHECK_LE(da_static, 2e-3);
}

LIEACT_TEST(motion_fixed_se3_deterministic_bit_identical) {
  std::uint64_t h[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    auto rng = rng_for(604);
    // host: jumps, override, stop and resume, then settling; board: targets every cycle only
    h[k] = lieact::test::on_target() ? run_se3_case(rng, 1, 0).hash : run_se3_case(rng, 5, 20000).hash;
  }
  LIEACT_CHECK(h[0] == h[1]);
}

// ---------------------------------------------------------------------------------------
// The stop-surface search started from the last period's jerk (bounded scalars,
// motion::detail::stop_surface_jerk_warm) against the cold search of the same law from the
// same state, on goal sequences that jitter, walk, jump, reverse or move every cycle.

namespace {

/// Rest position relative to the goal after one period at j, in double from the exact values
/// of the fixed state and constants (the law's stop surface, evaluated independently).
double surface_d(const motion::AxisState<W>& xr, double j, const motion::LawConstants<W>& k, const motion::AxisLimits<W>& lim,
                 W T) {
  const motion::AxisState<double> x{d(xr.p), d(xr.v), d(xr.a)};
  return motion::rest_after(x, j, d(k.a_plan), d(lim.j), d(T));
}

/// The root of surface_d on [lo, hi] by bisection (an end when the surface does not change sign).
double surface_root_d(const motion::AxisState<W>& xr, double lo, double hi, const motion::LawConstants<W>& k,
                      const motion::AxisLimits<W>& lim, W T) {
  if (surface_d(xr, hi, k, lim, T) <= 0.0) return hi;
  if (surface_d(xr, lo, k, lim, T) >= 0.0) return lo;
  for (int it = 0; it < 200 && lo < hi; ++it) {
    const double m = 0.5 * (lo + hi);
    if (m <= lo || m >= hi) break;
    (surface_d(xr, m, k, lim, T) < 0.0 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

LIEACT_TEST(motion_fixed_axis_at_rest_on_its_goal_takes_zero) {
  // static_goal_jerk gives an axis with e = v = a = 0 exactly the jerk 0 without running the
  // law (detail::static_goal_jerk_bounded): the law's own value there, for limits from 1 LSB
  // to Franka's, periods 0.25-8 ms, with and without the reciprocal constants, any last jerk.
  auto rng = rng_for(632);
  const int n = cases(20000, 400);
  int bad = 0;
  for (int c = 0; c < n; ++c) {
    motion::AxisLimits<W> lim{w(0), w(0), w(0)};
    W* f[3] = {&lim.v, &lim.a, &lim.j};
    const motion::AxisLimits<double> l0 = random_axis(rng, static_cast<int>(rng.below(3)));
    const double dv[3] = {l0.v, l0.a, l0.j};
    for (int i = 0; i < 3; ++i) {
      const int kind = static_cast<int>(rng.below(8));
      *f[i] = kind == 0 ? W::lsb() : (kind == 1 ? W::from_raw(static_cast<std::int64_t>(rng.below(1u << 20))) : w(dv[i]));
    }
    const W T = w(rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 2.5e-4, 8e-3));
    const W jp = w(rng.uniform(-2, 2) * l0.j);
    const motion::AxisState<W> x{W(0), W(0), W(0)};
    const motion::LawConstants<W> kr = motion::law_constants_reciprocal(lim, T);
    const motion::LawConstants<W> kp = motion::law_constants(lim, T);
    const W j1 = motion::choose_jerk(x, W(0), lim, T, motion::AxisMode::Track, W(0), motion::kAxisRootIterations, &kr, &jp);
    const W j2 = motion::choose_jerk(x, W(0), lim, T, motion::AxisMode::Track, W(0), motion::kAxisRootIterations, &kp, &jp);
    const W j3 = motion::choose_jerk(x, W(0), lim, T);
    if (!(j1 == W(0)) || !(j2 == W(0)) || !(j3 == W(0))) ++bad;
  }
  lieact::test::print_u64("zero states whose law is not 0", static_cast<std::uint64_t>(bad));
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(motion_fixed_warm_search_matches_cold_or_is_closer) {
  // Per cycle the law runs twice from the same state: with the axis' last jerk (the warm
  // start, two evaluations while the root moves little) and without (the cold
  // search of the ends, the kink and two Illinois steps); the axis moves with the warm jerk,
  // as the generator and the joint filter use it. Asserted at every cycle: the warm jerk is
  // the cold one, or both lie in the feasible interval (the limits hold for any jerk in it)
  // and the ends are decided alike (where the surface has one sign on the interval); against
  // the root of the stop surface (double, bisection, from the same state), the warm jerk is
  // never farther than the cold one plus one warm step (kWarmStep J: a secant inside a bracket
  // of that width; both are approximations, the cold one of two Illinois steps on the whole
  // interval), at most as far as the cold one's worst, and on average half as far or closer. Goals:
  // white-noise jitter of 1e-9..1e-2 around a point, random walks, jumps every few cycles,
  // reversals (sinusoids), moving goals with their velocity, and last jerks replaced by
  // random ones (a stale or corrupted start).
  auto rng = rng_for(631);
  const int n = cases(300, 6);
  std::uint64_t cycles = 0, same = 0, search = 0, ends = 0, closer = 0;
  std::uint64_t interior = 0, worse = 0;
  int bad_interval = 0, bad_end = 0;
  double worst_excess = 0, err_warm = 0, err_cold = 0, sum_warm = 0, sum_cold = 0;
  for (int c = 0; c < n; ++c) {
    const motion::AxisLimits<double> l0 = random_axis(rng, static_cast<int>(rng.below(4)) % 3);
    const motion::AxisLimits<W> lim{w(l0.v), w(l0.a), w(l0.j)};
    const W T = w(rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 2.5e-4, 8e-3));
    const motion::LawConstants<W> k = motion::law_constants_reciprocal(lim, T);
    const int kind = static_cast<int>(rng.below(6));
    const double amp = log_uniform(rng, 1e-9, 1e-2);
    const double period = log_uniform(rng, 0.05, 2.0);
    const int every = 1 + static_cast<int>(rng.below(40));
    const int iterations = rng.below(3) == 0 ? motion::kRootIterations : motion::kAxisRootIterations;
    motion::AxisState<W> x{w(rng.uniform(-1, 1)), w(rng.uniform(-0.5, 0.5) * l0.v), W(0)};
    double g0 = d(x.p) + (rng.below(2) ? 1.0 : -1.0) * log_uniform(rng, 1e-6, 0.5);
    double walk = g0;
    W jp = W(0);
    const int len = 200 + static_cast<int>(rng.below(1500));
    for (int t = 0; t < len; ++t) {
      const double time = t * d(T);
      double g = g0;
      double u = 0.0;
      if (kind == 0) g = g0 + amp * rng.uniform(-1.0, 1.0);
      else if (kind == 1) g = (walk += amp * rng.uniform(-1.0, 1.0));
      else if (kind == 2) g = (t % every == 0) ? (g0 = d(x.p) + (rng.below(2) ? 1.0 : -1.0) * log_uniform(rng, 1e-9, 1.0)) : g0;
      else if (kind == 3) g = g0 + 1e3 * amp * std::sin(6.283185307179586 * time / period);
      else if (kind == 4) {  // moving goal with its velocity, jittering
        u = 0.6 * l0.v * std::cos(6.283185307179586 * time / period);
        g = g0 + 0.6 * l0.v * period / 6.283185307179586 * std::sin(6.283185307179586 * time / period) + amp * rng.uniform(-1.0, 1.0);
      } else {  // jitter with a corrupted start every few cycles
        g = g0 + amp * rng.uniform(-1.0, 1.0);
        if (t % every == 0) jp = w(rng.uniform(-2.0, 2.0) * l0.j);
      }
      const W gw = w(g);
      const W uw = w(u);
      const W warm = motion::choose_jerk(x, gw, lim, T, motion::AxisMode::Track, uw, iterations, &k, &jp);
      const W cold = motion::choose_jerk(x, gw, lim, T, motion::AxisMode::Track, uw, iterations, &k,
                                         static_cast<const W*>(nullptr));
      ++cycles;
      // The interval of the law's relative state (where the two can differ: the stop surface).
      const W uu = motion::clamp_to(uw, -lim.v, lim.v);
      const motion::AxisState<W> xr{x.p - gw, x.v - uu, x.a};
      const motion::JerkInterval<W> iv = motion::feasible_jerks_rel(xr, lim.a, lim.j, lim.v - uu, lim.v + uu, T, &k);
      const double lo = d(iv.lo), hi = d(iv.hi);
      // (the law's surface is rounded to some LSB of Q40: one sign by more than 16 LSB)
      const double f_lo = surface_d(xr, lo, k, lim, T), f_hi = surface_d(xr, hi, k, lim, T);
      const double tol_end = 16 * kLsb + 1e-9 * std::fmax(std::fabs(f_lo), std::fabs(f_hi));
      const bool end_hi = f_hi < -tol_end, end_lo = f_lo > tol_end;  // one sign on the interval
      if (iv.ok && (end_hi || end_lo) && cold == (end_hi ? iv.hi : iv.lo)) {
        ++ends;
        if (warm != cold) ++bad_end;
      }
      if (warm.raw() == cold.raw()) {
        ++same;
      } else {
        ++search;
        if (!iv.ok || warm < iv.lo || warm > iv.hi || cold < iv.lo || cold > iv.hi) ++bad_interval;
        if (!end_hi && !end_lo) {
          const double r = surface_root_d(xr, lo, hi, k, lim, T);
          const double ew = std::fabs(d(warm) - r), ec = std::fabs(d(cold) - r);
          err_warm = std::fmax(err_warm, ew / l0.j);
          err_cold = std::fmax(err_cold, ec / l0.j);
          if (ew <= ec) ++closer;
          if (ew > ec + 0x1.0p-16 * l0.j) ++worse;
          sum_warm += ew / l0.j;
          sum_cold += ec / l0.j;
          ++interior;
          worst_excess = std::fmax(worst_excess, (ew - ec) / l0.j);
        }
      }
      x = motion::advance(x, warm, T);
      jp = warm;
    }
  }
  test::print_u64("cases", static_cast<std::uint64_t>(n));
  test::print_u64("cycles", cycles);
  test::print_u64("warm jerk = cold jerk, bit for bit", same);
  test::print_u64("different (stop-surface searches)", search);
  test::print_u64("cycles with the cold jerk at an end the surface decides (warm: the same end)", ends);
  test::print_u64("  of them with the warm jerk as close to the root or closer", closer);
  test::print_u64("  of them with the warm jerk farther from the root by more than 2^-16 J", worse);
  test::print_value("mean |warm - root| / J", sum_warm / static_cast<double>(interior > 0 ? interior : 1));
  test::print_value("mean |cold - root| / J", sum_cold / static_cast<double>(interior > 0 ? interior : 1));
  test::print_value("max |warm - root| / J", err_warm);
  test::print_value("max |cold - root| / J", err_cold);
  test::print_value("max (|warm - root| - |cold - root|) / J", worst_excess);
  LIEACT_CHECK(bad_interval == 0);
  LIEACT_CHECK(bad_end == 0);
  LIEACT_CHECK_LE(worst_excess, motion::detail::kWarmStep);
  LIEACT_CHECK_LE(err_warm, err_cold);
  LIEACT_CHECK(sum_warm < 0.5 * sum_cold);
  LIEACT_CHECK(interior > 0);
  LIEACT_CHECK(ends > 0);
}
