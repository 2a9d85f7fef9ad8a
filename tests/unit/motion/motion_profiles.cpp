/// Closed-form profiles and the online 1-D law against independent references: finite
/// differences of the profile samples, the Flash-Hogan closed form (eq. 4.32-4.41), and the
/// analytic 7-phase duration (checked here against a brute-force bisection on the duration of
/// a symmetric jerk schedule).

#include "motion_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::motion;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

/// Independent T_opt for rest-to-rest: bisection over the peak velocity vp of the symmetric
/// profile (accelerate to vp and back needs distance vp * t_acc(vp); cruise the rest).
double t_opt_bisect(double d, double V, double A, double J) {
  auto t_acc = [&](double vp) {  // time to reach vp from rest under A, J
    return vp * J >= A * A ? vp / A + A / J : 2.0 * std::sqrt(vp / J);
  };
  double lo = 0.0;
  double hi = V;
  if (V * t_acc(V) <= d) return 2.0 * t_acc(V) + (d - V * t_acc(V)) / V;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    if (m * t_acc(m) < d) lo = m; else hi = m;
  }
  return 2.0 * t_acc(lo);
}

}  // namespace

LIEACT_TEST(motion_sramp_duration_matches_bisection) {
  Rng rng = rng_for(501);
  const int n = cases(2000, 100);
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    const AxisLimits<double> l{log_uniform(rng, 0.01, 10), log_uniform(rng, 0.01, 100), log_uniform(rng, 0.1, 1e4)};
    const double d = log_uniform(rng, 1e-6, 10);
    const double t = SRampProfile<double>::plan(d, l).duration();
    const double r = t_opt_bisect(d, l.v, l.a, l.j);
    const double e = std::fabs(t - r) / r;
    worst = e > worst ? e : worst;
  }
  lieact::test::print_value("motion: S-ramp duration vs bisection, max rel error", worst);
  LIEACT_CHECK_LE(worst, 1e-9);
}

LIEACT_TEST(motion_profiles_are_consistent_and_within_limits) {
  Rng rng = rng_for(502);
  const int n = cases(200, 10);
  for (int i = 0; i < n; ++i) {
    const AxisLimits<double> l{log_uniform(rng, 0.1, 5), log_uniform(rng, 0.5, 20), log_uniform(rng, 5, 500)};
    const double d = log_uniform(rng, 1e-3, 5);
    const SRampProfile<double> s = SRampProfile<double>::plan(d, l);
    const TrapezoidalProfile<double> tr = TrapezoidalProfile<double>::plan(d, l.v, l.a);
    const MinimumJerkProfile<double> mj = MinimumJerkProfile<double>::plan(d, l);
    const ConstantVelocityProfile<double> cv{d, l.v};
    LIEACT_CHECK_NEAR(s.sample(s.duration() + 1.0).p, d, 1e-12 * (1 + d));
    LIEACT_CHECK_NEAR(s.sample(s.duration()).p, d, 1e-9 * (1 + d));
    LIEACT_CHECK_NEAR(tr.sample(tr.duration()).p, d, 1e-12 * (1 + d));
    LIEACT_CHECK_NEAR(mj.sample(mj.duration()).p, d, 1e-12 * (1 + d));
    LIEACT_CHECK_NEAR(cv.sample(cv.duration()).p, d, 1e-12 * (1 + d));
    // The S-ramp is the fastest of the jerk-limited ones; the trapezoid (no jerk limit) is
    // faster still, constant velocity fastest.
    LIEACT_CHECK_LE(cv.duration(), tr.duration() + 1e-12);
    LIEACT_CHECK_LE(tr.duration(), s.duration() + 1e-12);
    LIEACT_CHECK_LE(s.duration(), mj.duration() + 1e-12);
    // Samples: derivative consistency by central differences, limits respected.
    const double h = 1e-6 * s.duration();
    for (int k = 1; k < 50; ++k) {
      const double t = s.duration() * k / 50.0;
      const ProfileSample<double> x = s.sample(t);
      const double vfd = (s.sample(t + h).p - s.sample(t - h).p) / (2 * h);
      LIEACT_CHECK_NEAR(vfd, x.v, 1e-5 * l.v);
      LIEACT_CHECK_LE(std::fabs(x.v), l.v * (1 + 1e-12));
      LIEACT_CHECK_LE(std::fabs(x.a), l.a * (1 + 1e-12));
      const ProfileSample<double> m = mj.sample(mj.duration() * k / 50.0);
      LIEACT_CHECK_LE(std::fabs(m.v), l.v * (1 + 1e-9));
      LIEACT_CHECK_LE(std::fabs(m.a), l.a * (1 + 1e-9));
      LIEACT_CHECK_LE(std::fabs(m.j), l.j * (1 + 1e-9));
    }
  }
}

LIEACT_TEST(motion_minimum_jerk_phase_inference) {
  // eq. 4.38-4.41: from the velocity and the remaining distance alone, the time on the
  // Flash-Hogan profile is recovered, and the compositional increment (eq. 4.37/4.42)
  // reproduces the closed form.
  const MinimumJerkProfile<double> mj{0.8, 2.0};
  for (int k = 1; k < 100; ++k) {
    const double t = 2.0 * k / 100.0;
    const ProfileSample<double> x = mj.sample(t);
    const double ti = mj.infer_time(x.v, 0.8 - x.p);
    LIEACT_CHECK_NEAR(ti, t, 2e-6);  // sqrt(1 - 4 q) loses digits only at the peak
    const double inc = mj.next_increment(x.v, 0.8 - x.p, 0.01);
    LIEACT_CHECK_NEAR(inc, mj.sample(t + 0.01).v * 0.01, 2e-6);
  }
  // Peak velocity = 1.875 v_av (eq. 4.35).
  LIEACT_CHECK_NEAR(mj.sample(1.0).v, 1.875 * 0.8 / 2.0, 1e-12);
}

LIEACT_TEST(motion_1d_law_time_optimal_and_within_limits) {
  Rng rng = rng_for(503);
  const int n = cases(300, 6);
  const double T = 1e-3;
  double worst_ratio = 0;
  double worst_lim = 0;
  for (int i = 0; i < n; ++i) {
    const AxisLimits<double> l{log_uniform(rng, 0.1, 5), log_uniform(rng, 0.5, 20), log_uniform(rng, 5, 1000)};
    const double d = log_uniform(rng, 1e-3, 3) * (rng.below(2) ? 1 : -1);
    const double t_opt = SRampProfile<double>::plan(std::fabs(d), l).duration();
    if (t_opt < 50 * T) continue;
    AxisState<double> x{0, 0, 0};
    double pv = 0, pa = 0, pp = 0;
    int k = 0;
    for (k = 1; k < 200000; ++k) {
      x = advance(x, choose_jerk(x, d, l, T), T);
      const double v = (x.p - pp) / T, a = (v - pv) / T, j = (a - pa) / T;
      const double r = std::fmax(std::fabs(v) / l.v, std::fmax(k > 1 ? std::fabs(a) / l.a : 0, k > 2 ? (std::fabs(j) - 4e-5) / l.j : 0));
      worst_lim = r > worst_lim ? r : worst_lim;
      pp = x.p;
      pv = v;
      pa = a;
      if (x.p == d && x.v == 0 && x.a == 0) break;
      if (std::fabs(x.p - d) <= 64 * 2.2e-16 * (1 + std::fabs(d)) && std::fabs(x.v) <= 1e-12 && std::fabs(x.a) <= 1e-9) break;
    }
    const double ratio = k * T / (std::ceil(t_opt / T - 1e-9) * T);
    worst_ratio = ratio > worst_ratio ? ratio : worst_ratio;
  }
  lieact::test::print_value("motion: 1-D law worst time ratio", worst_ratio);
  lieact::test::print_value("motion: 1-D law worst limit ratio (finite differences)", worst_lim);
  LIEACT_CHECK_LE(worst_ratio, 1.10);
  LIEACT_CHECK_LE(worst_lim, 1.0 + 1e-9);
}
