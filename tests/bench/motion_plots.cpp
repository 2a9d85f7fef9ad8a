// Figures of example motions for docs/motion.md:
//   bench_motion_plots <output-dir>
// writes motion_{static,jump,reversal,moving}.{csv,plot.json,svg}: the target and the emitted
// position, and velocity, acceleration and jerk against their limits, over time, of the
// translation's x coordinate, all from finite differences of the emitted poses (T = 1 ms;
// limits 1 m/s, 4 m/s^2, 40 m/s^3). Drawn by host/tools/lieact_plot.py (matplotlib).
#include <lieact/host/report.hpp>
#include <lieact/motion/motion.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace lieact;

namespace {

struct Series {
  std::vector<double> t, target, p, v, a, j;
};

bool write_figure(const std::string& dir, const std::string& name, const char* title, const Series& s) {
  namespace rep = lieact::host;
  rep::LinePlot f{title, "time (s)", {"position x (m)", "velocity (m/s)", "acceleration (m/s^2)", "jerk (m/s^3)"},
                  s.t,
                  {{"target", s.target, 0, true}, {"emitted", s.p, 0, false}, {"velocity", s.v, 1, false},
                   {"acceleration", s.a, 2, false}, {"jerk", s.j, 3, false}},
                  {{1, 1.0, "limit"}, {1, -1.0, "-limit"}, {2, 4.0, "limit"}, {2, -4.0, "-limit"},
                   {3, 40.0, "limit"}, {3, -40.0, "-limit"}}};
  return rep::write_plot(dir, name, f);
}

template <class TargetFn>
Series simulate(int cycles, TargetFn target) {
  const double T = 1e-3;
  MotionGenerator<double> g(MotionLimits<double>{1, 4, 40, 2, 8, 80}, T, SE3<double>());
  Series s;
  double pp = 0, pv = 0, pa = 0;
  for (int k = 0; k < cycles; ++k) {
    const SE3<double> goal = target(k, g);
    g.set_target(goal);
    const double p = g.step().pose.translation()(0);
    s.t.push_back(static_cast<double>(k + 1) * T);
    s.target.push_back(goal.translation()(0));
    const double v = (p - pp) / T, a = (v - pv) / T, j = (a - pa) / T;
    s.p.push_back(p);
    s.v.push_back(v);
    s.a.push_back(k >= 1 ? a : 0);
    s.j.push_back(k >= 2 ? j : 0);
    pp = p;
    pv = v;
    pa = a;
  }
  return s;
}

SE3<double> at(double x) { return SE3<double>(SO3<double>(), Vec3<double>(x, 0, 0)); }

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  bool ok = write_figure(dir, "motion_static", "Static target 1.5 m away (rest to rest)",
                         simulate(2500, [](int, const MotionGenerator<double>&) { return at(1.5); }));
  ok = write_figure(dir, "motion_jump", "Target jumps from 1.5 m to 0.4 m at t = 0.8 s",
                    simulate(3000, [](int k, const MotionGenerator<double>&) { return at(k < 800 ? 1.5 : 0.4); })) && ok;
  ok = write_figure(dir, "motion_reversal", "Target reverses every 0.35 s between +0.5 m and -0.5 m (eq. 4.44), then rests at 0",
                    simulate(3500, [](int k, const MotionGenerator<double>&) {
                      return at(k > 2100 ? 0.0 : ((k / 350) % 2 ? -0.5 : 0.5));
                    })) && ok;
  ok = write_figure(dir, "motion_moving", "Target moving at 0.5 m/s from x = 0.3 m, stops at t = 2 s",
                    simulate(3500, [](int k, const MotionGenerator<double>&) {
                      return at(0.3 + 0.5 * std::fmin(k, 2000) * 1e-3);
                    })) && ok;
  if (!ok) {
    std::fprintf(stderr, "bench_motion_plots: cannot write the figures' data in %s\n", dir.c_str());
    return 1;
  }
  std::string err;
  const int drawn = lieact::host::draw_plots(dir, err);
  if (drawn < 0) {
    std::fprintf(stderr, "bench_motion_plots: %s\n", err.c_str());
    return 1;
  }
  std::printf("wrote %s/motion_{static,jump,reversal,moving}.{csv,svg}\n", dir.c_str());
  return 0;
}
