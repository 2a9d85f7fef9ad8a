/// Trajectory fuzzing: seeded random target sequences against the SE(3)
/// generator, in double (limits checked by finite differences of the emitted poses) and in
/// float (limits checked on the generator's own state; emitted poses compared with the double
/// run on the same inputs). Every run inside the envelope reaches and holds its final static
/// target, in double and in float (the generator integrates its errors, so rounding of
/// absolute poses does not keep float from settling; docs/motion.md "Error state").
///
/// Case count: cases(1000, 4) times the scale (LIEACT_TEST_SCALE=N or scale=N on the host,
/// scale=N on the boards). A million-case run: LIEACT_TEST_SCALE=1000 ctest -R motion_fuzz
/// (or build/host/tests/unit/test_motion_fuzz scale=1000); seed with LIEACT_SEED.
///
/// Scenarios per case (chosen at random): a static target; a new random target every cycle;
/// reversals between two poses every m cycles (eq. 4.44's worst case); a target at the
/// current pose and exact zeros; a target moving at constant speed (set every cycle, half of
/// them with the twist for feed-forward); jumps mixed with speed override changes and state
/// injection; a feed-forward target whose pose jumps and whose velocity reverses or changes
/// (up to 1.5 V) every m cycles, extrapolated by the generator in between. Each ends with a static target that must be reached
/// and held at rest. Limits range over six decades, periods over two.

#include "motion_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

struct Stats {
  double worst_fd = 0;        // max FD ratio (double)
  double worst_state_f = 0;   // max state ratio (float)
  double worst_pose_f = 0;    // max |p_f - p_d| / (1 + |p|), rest-to-rest runs
  double worst_overshoot = 0; // rest-to-rest along-track overshoot in units of J T^3
  std::uint64_t steps = 0;
  int cases = 0;
  int unreached = 0;
  int unreached_outside = 0;  // double runs outside the envelope that did not reach (reported)
  int float_outside = 0;
  int float_unreached = 0;  // float runs inside the envelope that did not reach
  int nan = 0;
};

SE3<float> to_f(const SE3<double>& x) { return x.cast<float>(); }

/// Generator limits ratio on the float generator's own state (after a step with jerk j).
double state_ratio(const MotionGenerator<float>& g, const Vec3<float>& a_prev, const Vec3<float>& al_prev,
                   const MotionLimits<double>& l, double T) {
  const Twist<float> acc = g.acceleration();
  const Vec3<double> a = acc.tail<3>().cast<double>();
  const Vec3<double> al = acc.head<3>().cast<double>();
  // Rounding allowance as for finite differences (the hold step sets v = a = 0 within it).
  const double xs = 1.0 + g.target().translation().cast<double>().cwiseAbs().maxCoeff();
  const double e = 1.1920928955078125e-07;
  const double jl = (a - a_prev.cast<double>()).norm() / T - 16 * e * xs / (T * T * T);
  const double ja = (al - al_prev.cast<double>()).norm() / T - 16 * e * 4.0 / (T * T * T);
  const Twist<float> tw = g.twist();
  const Vec3<double> w = tw.head<3>().cast<double>();
  const Vec3<double> v = g.origin_velocity().cast<double>();
  double r = v.norm() / l.v_lin;
  for (double x : {a.norm() / l.a_lin, jl / l.j_lin, w.norm() / l.v_ang, al.norm() / l.a_ang, ja / l.j_ang})
    r = x > r ? x : r;
  return r;
}

void run_case(Rng& rng, Stats& st) {
  const bool extreme = rng.below(4) == 0;
  MotionLimits<double> lim = random_limits(rng, extreme);
  const double T = log_uniform(rng, 2e-4, 1e-2);
  // At most 0.5 rad per period (create() refuses more than 1 rad; finite differences of the
  // poses cannot measure a turn of pi per period). Seed 777 at scale 30 found 6.5 rad.
  if (lim.v_ang * T > 0.5) lim.v_ang = 0.5 / T;
  const SE3<double> start = random_pose(rng, SE3<double>());
  // Keep rest-to-rest motions below ~4000 periods: distances scaled to the limits.
  const motion::AxisLimits<double> ll{lim.v_lin, lim.a_lin, lim.j_lin};
  const motion::AxisLimits<double> la{lim.v_ang, lim.a_ang, lim.j_ang};
  auto shrink = [&](const SE3<double>& from, const SE3<double>& to) {
    const Vec3<double> dt = to.translation() - from.translation();
    const Vec3<double> dr = (to.rotation() * from.rotation().inverse()).log();
    const double tl = motion::SRampProfile<double>::plan(dt.norm(), ll).duration();
    const double ta = motion::SRampProfile<double>::plan(dr.norm(), la).duration();
    const double tmax = std::fmax(tl, ta);
    double f = tmax > 3000 * T ? std::pow(3000 * T / tmax, 3.0) : 1.0;
    return SE3<double>(SO3<double>::exp(Vec3<double>(f * dr)) * from.rotation(),
                       Vec3<double>(from.translation() + f * dt));
  };
  const std::uint32_t scenario = rng.below(7);
  const int n_moving = scenario == 0 ? 0 : static_cast<int>(rng.below(600)) + 1;
  SE3<double> final_goal = shrink(start, random_pose(rng, start));
  if (rng.below(10) == 0) final_goal = start;  // target at the current pose

  // Reach envelope (docs/motion.md): the acceleration limit must be reachable within 10^4
  // periods at the jerk limit (A <= 1e4 J T, translation and rotation). Outside it the runs
  // are still checked for limits and NaN; reaching is reported, not required.
  const bool float_in = lim.a_lin <= 1e4 * lim.j_lin * T && lim.a_ang <= 1e4 * lim.j_ang * T;
  if (!float_in) ++st.float_outside;
  MotionGenerator<double> gd(lim, T, start);
  const MotionLimits<float> limf{float(lim.v_lin), float(lim.a_lin), float(lim.j_lin),
                                 float(lim.v_ang), float(lim.a_ang), float(lim.j_ang)};
  MotionGenerator<float> gf(limf, float(T), to_f(start));
  FdChecker fd(lim, T, start);
  Vec3<float> af = Vec3<float>::Zero(), alf = Vec3<float>::Zero();
  bool injected = false;
  const SE3<double> pa = shrink(start, random_pose(rng, start));
  const SE3<double> pb = shrink(start, random_pose(rng, start));
  const int m = static_cast<int>(rng.below(50)) + 1;
  const Vec3<double> drift = unit3(rng) * lim.v_lin * rng.uniform(0.1, 1.5);
  const Vec3<double> spin = unit3(rng) * lim.v_ang * rng.uniform(0.1, 1.5);
  const SE3<double> rest_start = start;
  const double rest_dist = (final_goal.translation() - start.translation()).norm();

  double case_pose_f = 0;
  bool f_reached = false;
  auto both_targets = [&](const SE3<double>& t) {
    gd.set_target(t);
    gf.set_target(to_f(t));
  };
  auto moving_twist = [](const Vec3<double>& w, const Vec3<double>& pdot, const SE3<double>& at) {
    Twist<double> t;
    t.head<3>() = w;
    t.tail<3>() = pdot - cross(w, at.translation());
    return t;
  };
  auto both_twist = [&](const SE3<double>& t, const Twist<double>& tw) {
    gd.set_target(t, tw);
    gf.set_target(to_f(t), Twist<float>(tw.cast<float>()));
  };
  auto one_step = [&]() {
    const MotionSample<double> sd = gd.step();
    const MotionSample<float> sf = gf.step();
    fd.add(sd.pose);
    const double rs = state_ratio(gf, af, alf, lim, T);
    const Twist<float> acc = gf.acceleration();
    af = acc.tail<3>();
    alf = acc.head<3>();
    st.worst_state_f = rs > st.worst_state_f ? rs : st.worst_state_f;
    if (!sf.pose.translation().allFinite() || !sf.pose.rotation_matrix().allFinite()) ++st.nan;
    if (!injected && float_in && scenario == 0) {
      const double e = (sf.pose.translation().cast<double>() - sd.pose.translation()).norm() /
                       (1.0 + sd.pose.translation().norm());
      case_pose_f = e > case_pose_f ? e : case_pose_f;
    }
    ++st.steps;
    f_reached = sf.reached;
    return sd.reached;
  };

  for (int k = 0; k < n_moving; ++k) {
    switch (scenario) {
      case 1: both_targets(shrink(gd.pose(), random_pose(rng, gd.pose()))); break;
      case 2: both_targets((k / m) % 2 ? pa : pb); break;
      case 3: both_targets(k % 2 ? gd.pose() : start); break;
      case 4: {  // constant speed; with feed-forward in every other case (twist given)
        const double t = k * T;
        const SE3<double> tk(SO3<double>::exp(Vec3<double>(t * spin)) * pa.rotation(),
                             Vec3<double>(pa.translation() + t * drift));
        if (m % 2 == 0) {
          both_twist(tk, moving_twist(spin, drift, tk));
        } else {
          both_targets(tk);
        }
        break;
      }
      case 6: {  // feed-forward target set every m cycles: new pose (jump) and/or velocity
        // (reversal, up to 1.5 V), extrapolated by the generators in between
        if (k % m == 0) {
          const std::uint32_t kind = rng.below(3);
          const SE3<double> at = kind == 0 ? shrink(gd.pose(), random_pose(rng, gd.pose())) : gd.target();
          const double sgn = kind == 1 ? -1.0 : 1.0;
          const Vec3<double> dv = kind == 2 ? Vec3<double>(unit3(rng) * lim.v_lin * rng.uniform(0.0, 1.5))
                                            : Vec3<double>(sgn * drift);
          both_twist(at, moving_twist(Vec3<double>(sgn * spin), dv, at));
        }
        break;
      }
      default: {
        if (rng.below(20) == 0) both_targets(shrink(gd.pose(), random_pose(rng, gd.pose())));
        if (rng.below(50) == 0) {
          const double k_ovr = rng.below(4) == 0 ? 0.0 : rng.uniform(0.05, 1.0);
          gd.set_speed_override(k_ovr);
          gf.set_speed_override(float(k_ovr));
        }
        if (rng.below(100) == 0) {  // inject the own state (an arm that followed exactly)
          gd.inject_state(gd.pose(), gd.twist(), gd.acceleration());
          gf.inject_state(gf.pose(), gf.twist(), gf.acceleration());
          injected = true;
        }
        break;
      }
    }
    one_step();
  }
  gd.set_speed_override(1.0);
  gf.set_speed_override(1.0f);
  both_targets(final_goal);
  bool reached = false;
  double overshoot = 0;
  for (int k = 0; k < 200000 && !reached; ++k) {
    reached = one_step();
    if (scenario == 0 && rest_dist > 0) {
      const Vec3<double> u = (final_goal.translation() - rest_start.translation()) / rest_dist;
      const double o = (gd.pose().translation() - final_goal.translation()).dot(u) / (lim.j_lin * T * T * T);
      overshoot = o > overshoot ? o : overshoot;
    }
  }
  // The float run gets extra steps once the double one reached: its discrete decisions can
  // part from double's in the moving phases and leave it much farther away (seed 0, scale 15,
  // case 6380: 38 m from the goal at J = 1 m/s^3, moving at 0.65 m/s after 400 000 steps; it
  // settles well within 4e6).
  for (int k = 0; k < 4000000 && reached && !f_reached && float_in; ++k) one_step();
  // Held at rest afterwards.
  for (int k = 0; k < 5 && reached; ++k) reached = one_step();
  if (float_in && !f_reached) {
    ++st.float_unreached;
    if (st.float_unreached <= 3) {  // diagnostics: how far from settling the float run is
      const SE3<float> tf = gf.target();
      const double e = 1.1920928955078125e-07;
      lieact::test::print_u64("motion fuzz: float unreached, case", static_cast<std::uint64_t>(st.cases));
      lieact::test::print_u64("  scenario", scenario);
      lieact::test::print_value("  lin error / tol", double((gf.pose().translation() - tf.translation()).norm() / gf.reach_tolerance_lin()));
      lieact::test::print_value("  ang error / tol", double((tf.rotation() * gf.pose().rotation().inverse()).log().norm() / gf.reach_tolerance_ang()));
      lieact::test::print_value("  |v|", double(gf.origin_velocity().norm()));
      lieact::test::print_value("  |w|", double(gf.twist().head<3>().norm()));
      lieact::test::print_value("  |p_target|", double(tf.translation().norm()));
      lieact::test::print_value("  J_lin T^3 / eps", lim.j_lin * T * T * T / e);
      lieact::test::print_value("  J_ang T^3 / eps", lim.j_ang * T * T * T / e);
    }
  }
  if (float_in && f_reached) st.worst_pose_f = case_pose_f > st.worst_pose_f ? case_pose_f : st.worst_pose_f;
  if (!reached && !float_in) ++st.unreached_outside;
  if (!reached && float_in) {
    ++st.unreached;
    if (st.unreached <= 5) {  // diagnostics for a failing case
      lieact::test::print("motion fuzz: unreached case (index, scenario, T, double reached, float reached)");
      lieact::test::print_u64("  case", static_cast<std::uint64_t>(st.cases));
      lieact::test::print_u64("  scenario", scenario);
      lieact::test::print_value("  T", T);
      lieact::test::print_u64("  double reached", gd.step().reached ? 1 : 0);
      lieact::test::print_u64("  float reached", gf.step().reached ? 1 : 0);
      lieact::test::print_value("  double lin error", (gd.pose().translation() - final_goal.translation()).norm());
      lieact::test::print_value("  double ang error", (final_goal.rotation() * gd.pose().rotation().inverse()).log().norm());
      lieact::test::print_value("  double |v|", gd.origin_velocity().norm());
      lieact::test::print_value("  double |w|", gd.twist().head<3>().norm());
      lieact::test::print_value("  v_lin", lim.v_lin);
      lieact::test::print_value("  a_lin", lim.a_lin);
      lieact::test::print_value("  j_lin", lim.j_lin);
      lieact::test::print_value("  v_ang", lim.v_ang);
      lieact::test::print_value("  a_ang", lim.a_ang);
      lieact::test::print_value("  j_ang", lim.j_ang);
    }
  }
  if (!fd.finite) ++st.nan;
  st.worst_fd = fd.worst() > st.worst_fd ? fd.worst() : st.worst_fd;
  st.worst_overshoot = overshoot > st.worst_overshoot ? overshoot : st.worst_overshoot;
  ++st.cases;
}

}  // namespace

LIEACT_TEST(motion_fuzz_random_target_sequences) {
  Rng rng = rng_for(701);
  const int n = cases(1000, 4);
  Stats st;
  for (int i = 0; i < n; ++i) {
    run_case(rng, st);
    lieact::test::progress(static_cast<std::uint64_t>(i + 1), static_cast<std::uint64_t>(n));
  }
  lieact::test::print_u64("motion fuzz: cases", static_cast<std::uint64_t>(st.cases));
  lieact::test::print_u64("motion fuzz: steps", st.steps);
  lieact::test::print_value("motion fuzz: max limit ratio (double, finite differences)", st.worst_fd);
  lieact::test::print_value("motion fuzz: max limit ratio (float, own state)", st.worst_state_f);
  lieact::test::print_value("motion fuzz: max float pose error vs double (rel.)", st.worst_pose_f);
  lieact::test::print_value("motion fuzz: max rest-to-rest overshoot / (J T^3)", st.worst_overshoot);
  lieact::test::print_u64("motion fuzz: unreached", static_cast<std::uint64_t>(st.unreached));
  lieact::test::print_u64("motion fuzz: runs outside the envelope A <= 1e4 J T", static_cast<std::uint64_t>(st.float_outside));
  lieact::test::print_u64("motion fuzz: double runs outside the envelope not reaching", static_cast<std::uint64_t>(st.unreached_outside));
  lieact::test::print_u64("motion fuzz: float runs (inside) not reaching", static_cast<std::uint64_t>(st.float_unreached));
  LIEACT_CHECK(st.nan == 0);
  LIEACT_CHECK(st.unreached == 0);
  LIEACT_CHECK_LE(st.worst_fd, 1.0 + 1e-9);
  LIEACT_CHECK_LE(st.worst_state_f, 1.0 + state_tolerance<float>());
  LIEACT_CHECK_LE(st.worst_overshoot, 1.0);
  LIEACT_CHECK_LE(st.worst_pose_f, 5e-2);  // discrete branch decisions differ, not only rounding
  LIEACT_CHECK(st.float_unreached == 0);
}
