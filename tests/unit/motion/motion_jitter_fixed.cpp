/// Sensor-driven targets on fixed point (issue 12): the random walks of test_motion_jitter
/// on MotionGenerator<PlanFixed, LieFixed> (Q40 planning, SE3fx poses) and on double, fed the
/// same exactly converted targets. Both must meet the tracking bound of docs/motion.md
/// ("Sensor-driven targets": max error <= 3 x the per-axis reference's + 64 J T^3, plus 64
/// LSB of Q28 for the fixed poses) and no drift (second half <= max(1.5 x first, 3 x the
/// reference's second half) + the floor); the fixed generator's own state stays within its
/// limits (velocity and acceleration norms, jerk from acceleration differences, each with a
/// few LSB of Q40 allowance). A noise-driven follower is not pointwise reproducible across
/// scalars (the discrete decisions of the law part on the first rounding difference, then
/// both chase the same target), so the two are compared through the bound, and the largest
/// difference of their maximum errors is printed.
///
/// Cases: cases(12, 2) x scale, 10 000 cycles on the host, 1 000 on the boards; seed printed.

#include "motion_support.hpp"

#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

using W = PlanFixed;
using Q = LieFixed;
using SE3fx = SE3<Q>;
using SE3d = SE3<double>;

W w(double x) { return W(x); }
double d(W x) { return x.to_double(); }

SE3d to_d(const SE3fx& a) {
  return SE3d::from_rotation_translation_unchecked(a.rotation_matrix().cast<double>(), a.translation().cast<double>());
}
SE3fx to_fx(const SE3d& a) {
  return SE3fx::from_rotation_translation_unchecked(a.rotation_matrix().cast<Q>(), a.translation().cast<Q>());
}

struct Half {
  double first = 0, second = 0;
  void add(double e, bool late) { (late ? second : first) = std::fmax(late ? second : first, e); }
  double max() const { return std::fmax(first, second); }
};

}  // namespace

LIEACT_TEST(motion_jitter_fixed_walks) {
  Rng rng = rng_for(1205);
  const int n = cases(12, 2);
  const int cycles = lieact::test::on_target() ? 1000 : 10000;
  const MotionLimits<double> l0{1, 4, 40, 2, 8, 80};
  const MotionLimits<W> lq{w(l0.v_lin), w(l0.a_lin), w(l0.j_lin), w(l0.v_ang), w(l0.a_ang), w(l0.j_ang)};
  const double T = 1e-3;
  const double lsb = std::ldexp(1.0, -28);
  const double floor_lin = 64.0 * l0.j_lin * T * T * T + 64 * lsb;
  const double floor_ang = 64.0 * l0.j_ang * T * T * T + 64 * lsb;
  double worst_ratio_fx = 0, worst_ratio_d = 0, worst_state = 0, worst_gap = 0;
  for (int c = 0; c < n; ++c) {
    const int dims = 1 + static_cast<int>(rng.below(3));
    const int kind = static_cast<int>(rng.below(3));  // 0 translation, 1 rotation, 2 both
    const double step = log_uniform(rng, 1e-6, 1e-3);
    MotionGenerator<W, Q> gq(lq, w(T), SE3fx());
    MotionGenerator<double> gd(l0, T, SE3d());
    AxisReference rl{{l0.v_lin, l0.a_lin, l0.j_lin}, T}, ra{{l0.v_ang, l0.a_ang, l0.j_ang}, T};
    Half eq_lin, eq_ang, ed_lin, ed_ang, ref_lin, ref_ang;
    Vec3<double> p = Vec3<double>::Zero(), r = Vec3<double>::Zero();
    Vec3<double> a_prev = Vec3<double>::Zero(), al_prev = Vec3<double>::Zero();
    for (int k = 0; k < cycles; ++k) {
      Vec3<double> dv = Vec3<double>::Zero();
      for (int i = 0; i < dims; ++i) dv(i) = step * rng.uniform(-1, 1);
      if (kind != 1) p += dv;
      if (kind != 0) r += Vec3<double>(dv.reverse());
      // The target as Q28 represents it; the double generator gets the same values.
      const SE3fx tq = to_fx(SE3d(SO3<double>::exp(r), p));
      const SE3d td = to_d(tq);
      gq.set_target(tq);
      gd.set_target(td);
      const SE3d pq = to_d(gq.step().pose);
      const SE3d pd = gd.step().pose;
      rl.step(td.translation());
      ra.step(r);
      const bool late = 2 * k >= cycles;
      eq_lin.add((td.translation() - pq.translation()).norm(), late);
      eq_ang.add((td.rotation() * pq.rotation().inverse()).log().norm(), late);
      ed_lin.add((td.translation() - pd.translation()).norm(), late);
      ed_ang.add((td.rotation() * pd.rotation().inverse()).log().norm(), late);
      ref_lin.add((td.translation() - rl.p).norm(), late);
      ref_ang.add((r - ra.p).norm(), late);
      // Own state of the fixed generator (Q40 values converted exactly).
      Vec3<double> v, a, wv, al;
      for (int i = 0; i < 3; ++i) {
        v(i) = d(gq.origin_velocity()(i));
        a(i) = d(gq.origin_acceleration()(i));
        wv(i) = d(gq.angular_velocity()(i));
        al(i) = d(gq.angular_acceleration()(i));
      }
      const double q40 = std::ldexp(1.0, -40);
      double s = std::fmax(v.norm() / l0.v_lin, a.norm() / l0.a_lin);
      s = std::fmax(s, std::fmax(wv.norm() / l0.v_ang, al.norm() / l0.a_ang));
      if (k > 0) {
        s = std::fmax(s, ((a - a_prev).norm() - 8 * q40) / T / l0.j_lin);
        s = std::fmax(s, ((al - al_prev).norm() - 8 * q40) / T / l0.j_ang);
      }
      a_prev = a;
      al_prev = al;
      worst_state = std::fmax(worst_state, s);
    }
    const Half* eq[2] = {&eq_lin, &eq_ang};
    const Half* ed[2] = {&ed_lin, &ed_ang};
    const Half* rf[2] = {&ref_lin, &ref_ang};
    const double fl[2] = {floor_lin, floor_ang};
    for (int part = 0; part < 2; ++part) {
      if ((part == 0 && kind == 1) || (part == 1 && kind == 0)) continue;
      for (const Half* e : {eq[part], ed[part]}) {
        const double bound = 3.0 * rf[part]->max() + fl[part];
        const double drift = std::fmax(1.5 * e->first, 3.0 * rf[part]->second) + fl[part];
        if (!(e->max() <= bound) || !(e->second <= drift)) {
          lieact::test::print_value("fixed jitter walk out of bound: case", c);
          lieact::test::print_value("  dims", dims);
          lieact::test::print_value("  kind", kind);
          lieact::test::print_value("  step", step);
          lieact::test::print_value("  part", part);
          lieact::test::print(e == eq[part] ? "  fixed\n" : "  double\n");
          lieact::test::print_value("  reference max", rf[part]->max());
        }
        LIEACT_CHECK_LE(e->max(), bound);
        LIEACT_CHECK_LE(e->second, drift);
      }
      worst_ratio_fx = std::fmax(worst_ratio_fx, eq[part]->max() / rf[part]->max());
      worst_ratio_d = std::fmax(worst_ratio_d, ed[part]->max() / rf[part]->max());
      worst_gap = std::fmax(worst_gap, std::fabs(eq[part]->max() - ed[part]->max()) / rf[part]->max());
    }
  }
  LIEACT_CHECK_LE(worst_state, 1.0 + 1e-6);
  lieact::test::print_value("motion jitter fixed: worst error / reference, fixed", worst_ratio_fx);
  lieact::test::print_value("motion jitter fixed: worst error / reference, double", worst_ratio_d);
  lieact::test::print_value("motion jitter fixed: |fixed - double| / reference", worst_gap);
  lieact::test::print_value("motion jitter fixed: own-state limit ratio", worst_state);
}
