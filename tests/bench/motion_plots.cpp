// SVG plots of example motions for docs/motion.md:
//   bench_motion_plots <output-dir>
// writes motion_static.svg, motion_jump.svg, motion_reversal.svg, motion_moving.svg: position,
// velocity, acceleration and jerk over time of the translation's x coordinate, all from
// finite differences of the emitted poses (T = 1 ms; limits 1 m/s, 4 m/s^2, 40 m/s^3).
#include <lieact/motion/motion.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace lieact;

namespace {

struct Series {
  std::vector<double> p, v, a, j;
};

void write_svg(const std::string& path, const char* title, const Series& s, double T) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return;
  const int W = 800, H = 170, M = 50;
  std::fprintf(f, "<svg xmlns='http://www.w3.org/2000/svg' width='%d' height='%d' font-family='sans-serif' font-size='12'>\n", W, 4 * H + 40);
  std::fprintf(f, "<text x='10' y='20' font-size='15'>%s</text>\n", title);
  const std::vector<double>* rows[4] = {&s.p, &s.v, &s.a, &s.j};
  const char* names[4] = {"position x [m]", "velocity [m/s]", "acceleration [m/s^2]", "jerk [m/s^3]"};
  const char* colors[4] = {"#1f77b4", "#2ca02c", "#d62728", "#9467bd"};
  for (int r = 0; r < 4; ++r) {
    const std::vector<double>& y = *rows[r];
    double lo = 0, hi = 0;
    for (double x : y) {
      lo = std::fmin(lo, x);
      hi = std::fmax(hi, x);
    }
    if (hi - lo < 1e-12) hi = lo + 1;
    const int top = 30 + r * H;
    std::fprintf(f, "<rect x='%d' y='%d' width='%d' height='%d' fill='none' stroke='#888'/>\n", M, top, W - M - 10, H - 30);
    std::fprintf(f, "<text x='%d' y='%d'>%s (%.3g .. %.3g)</text>\n", M + 5, top + 14, names[r], lo, hi);
    const double zy = top + (H - 30) * (hi - 0) / (hi - lo);
    std::fprintf(f, "<line x1='%d' y1='%.1f' x2='%d' y2='%.1f' stroke='#ccc'/>\n", M, zy, W - 10, zy);
    std::fprintf(f, "<polyline fill='none' stroke='%s' stroke-width='1.3' points='", colors[r]);
    const std::size_t n = y.size();
    const std::size_t stride = n > 1600 ? n / 1600 : 1;
    for (std::size_t i = 0; i < n; i += stride) {
      const double px = M + (W - M - 10) * static_cast<double>(i) / static_cast<double>(n > 1 ? n - 1 : 1);
      const double py = top + (H - 30) * (hi - y[i]) / (hi - lo);
      std::fprintf(f, "%.1f,%.1f ", px, py);
    }
    std::fprintf(f, "'/>\n");
  }
  std::fprintf(f, "<text x='%d' y='%d'>time 0 .. %.2f s</text>\n</svg>\n", M, 4 * H + 35, static_cast<double>(s.p.size()) * T);
  std::fclose(f);
}

template <class TargetFn>
Series simulate(int cycles, TargetFn target) {
  const double T = 1e-3;
  MotionGenerator<double> g(MotionLimits<double>{1, 4, 40, 2, 8, 80}, T, SE3<double>());
  Series s;
  double pp = 0, pv = 0, pa = 0;
  for (int k = 0; k < cycles; ++k) {
    g.set_target(target(k, g));
    const double p = g.step().pose.translation()(0);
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
  const double T = 1e-3;
  write_svg(dir + "/motion_static.svg", "Static target 1.5 m away (rest to rest)",
            simulate(2500, [](int, const MotionGenerator<double>&) { return at(1.5); }), T);
  write_svg(dir + "/motion_jump.svg", "Target jumps from 1.5 m to 0.4 m at t = 0.8 s",
            simulate(3000, [](int k, const MotionGenerator<double>&) { return at(k < 800 ? 1.5 : 0.4); }), T);
  write_svg(dir + "/motion_reversal.svg", "Target reverses every 0.35 s between +0.5 m and -0.5 m (eq. 4.44), then rests at 0",
            simulate(3500, [](int k, const MotionGenerator<double>&) { return at(k > 2100 ? 0.0 : ((k / 350) % 2 ? -0.5 : 0.5)); }), T);
  write_svg(dir + "/motion_moving.svg", "Target moving at 0.5 m/s from x = 0.3 m, stops at t = 2 s",
            simulate(3500, [](int k, const MotionGenerator<double>&) { return at(0.3 + 0.5 * std::fmin(k, 2000) * 1e-3); }), T);
  std::printf("wrote %s/motion_{static,jump,reversal,moving}.svg\n", dir.c_str());
  return 0;
}
