// Tracking of sensor-driven targets (issue 12): `bench_motion_tracking table [cycles]` prints
// the tracking error p50/p99/max of the SE(3) generator (double) and of the per-axis
// time-optimal reference follower (box limits (V, A, J) per axis, a superset of the
// generator's Euclidean limits) for random walks, white-noise jitter, circles with and without
// the target twist and jumps; `bench_motion_tracking count <scenario> <cycles>` only runs the
// generator, for callgrind (run-motion-bench.sh takes the difference of two cycle counts); in
// double, or in float (the targets rounded to float) by bench_motion_tracking_float.
// Limits {1, 4, 40, 2, 8, 80} at 1 kHz; seed 0x5EED.
#include <lieact/motion/generator.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace lieact;

namespace {

const MotionLimits<double> kLim{1, 4, 40, 2, 8, 80};
constexpr double kT = 1e-3;

struct Lcg {
  std::uint64_t x = 0x5EEDu;
  double operator()() {  // uniform in [-1, 1)
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  }
};

struct Scenario {
  const char* name;
  int kind;      // 0 walk, 1 jitter, 2 circle, 3 circle + twist, 4 jumps, 5 static (held)
  double step;   // walk step per axis and cycle / jitter radius / jump size
  bool rot;      // the rotation walks (else translation)
  bool both;
};

const Scenario kScenarios[] = {
    {"walk 3-D 1 um", 0, 1e-6, false, false},     {"walk 3-D 0.1 mm", 0, 1e-4, false, false},
    {"walk 3-D 1 mm", 0, 1e-3, false, false},     {"walk rotation 3-D 1 mrad", 0, 1e-3, true, false},
    {"walk both 0.1 mm + 0.1 mrad", 0, 1e-4, false, true},
    {"jitter, ball 1 mm", 1, 1e-3, false, false}, {"circle r 0.1 m, 0.5 m/s, no twist", 2, 0, false, false},
    {"circle, with the target twist", 3, 0, false, false},
    {"jumps of 0.2 m every 0.5 s", 4, 0.2, false, false},
    {"static target, reached and held", 5, 0, false, false},
};

/// Per-axis time-optimal reference on a 3-vector.
struct Reference {
  motion::AxisLimits<double> lim;
  Vec3<double> p = Vec3<double>::Zero(), v = Vec3<double>::Zero(), a = Vec3<double>::Zero();
  void step(const Vec3<double>& goal, const Vec3<double>& u) {
    for (int i = 0; i < 3; ++i) {
      const motion::AxisState<double> x{p(i), v(i), a(i)};
      const double j = motion::choose_jerk(x, goal(i), lim, kT, motion::AxisMode::Track, u(i));
      const motion::AxisState<double> y = motion::advance(x, j, kT);
      p(i) = y.p;
      v(i) = y.v;
      a(i) = y.a;
    }
  }
};

struct Target {
  SE3<double> pose;
  Twist<double> twist = Twist<double>::Zero();
  Vec3<double> r = Vec3<double>::Zero();  // rotation vector (reference)
  Vec3<double> u = Vec3<double>::Zero();  // origin velocity (reference feed-forward)
};

/// The target of scenario s at cycle k (walk state kept in p, r).
Target target_at(const Scenario& s, int k, Lcg& rng, Vec3<double>& p, Vec3<double>& r) {
  Target t;
  switch (s.kind) {
    case 0:
      for (int i = 0; i < 3; ++i) {
        if (!s.rot || s.both) p(i) += s.step * rng();
        if (s.rot || s.both) r(i) += s.step * rng();
      }
      break;
    case 1: {
      Vec3<double> x;
      do x = Vec3<double>(rng(), rng(), rng()); while (x.norm() > 1);
      p = s.step * x;
      break;
    }
    case 2:
    case 3: {
      const double w = 5.0, rad = 0.1, tk = k * kT;
      p = Vec3<double>(rad * std::cos(w * tk) - rad, rad * std::sin(w * tk), 0);
      t.u = Vec3<double>(-rad * w * std::sin(w * tk), rad * w * std::cos(w * tk), 0);
      if (s.kind == 3) t.twist.tail<3>() = t.u;
      break;
    }
    case 4:
      if (k % 500 == 0) p = s.step * Vec3<double>(rng(), rng(), rng());
      break;
    default:
      p = Vec3<double>(0.1, -0.05, 0.2);
      r = Vec3<double>(0.2, 0.1, -0.3);
      break;
  }
  t.pose = SE3<double>(SO3<double>::exp(r), p);
  t.r = r;
  return t;
}

struct Pct {
  double p50, p99, max;
};
Pct pct(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const auto at = [&](double q) { return x[static_cast<std::size_t>(q * static_cast<double>(x.size() - 1))]; };
  return {at(0.5), at(0.99), x.back()};
}

void table(int cycles) {
  std::printf("| scenario | part | generator p50 | p99 | max | reference p50 | p99 | max | max ratio |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Scenario& s : kScenarios) {
    if (s.kind == 5) continue;
    Lcg rng;
    Vec3<double> p = Vec3<double>::Zero(), r = Vec3<double>::Zero();
    MotionGenerator<double> g(kLim, kT, SE3<double>());
    Reference rl{{kLim.v_lin, kLim.a_lin, kLim.j_lin}}, ra{{kLim.v_ang, kLim.a_ang, kLim.j_ang}};
    std::vector<double> el, ea, rel, rea;
    for (int k = 0; k < cycles; ++k) {
      const Target t = target_at(s, k, rng, p, r);
      if (s.kind == 3) {
        g.set_target(t.pose, t.twist);
      } else {
        g.set_target(t.pose);
      }
      const SE3<double> pose = g.step().pose;
      rl.step(t.pose.translation(), s.kind == 3 ? t.u : Vec3<double>::Zero());
      ra.step(t.r, Vec3<double>::Zero());
      el.push_back((t.pose.translation() - pose.translation()).norm());
      ea.push_back((t.pose.rotation() * pose.rotation().inverse()).log().norm());
      rel.push_back((t.pose.translation() - rl.p).norm());
      rea.push_back((t.r - ra.p).norm());
    }
    const bool lin = !s.rot || s.both, ang = s.rot || s.both;
    for (int part = 0; part < 2; ++part) {
      if ((part == 0 && !lin) || (part == 1 && !ang)) continue;
      const Pct a = pct(part == 0 ? el : ea), b = pct(part == 0 ? rel : rea);
      std::printf("| %s | %s | %.3g | %.3g | %.3g | %.3g | %.3g | %.3g | %.2f |\n", s.name,
                  part == 0 ? "m" : "rad", a.p50, a.p99, a.max, b.p50, b.p99, b.max, a.max / b.max);
    }
  }
}

#ifdef LIEACT_BENCH_FLOAT
using CountScalar = float;
constexpr const char* kCountScalarName = "float";
#else
using CountScalar = double;
constexpr const char* kCountScalarName = "double";
#endif

/// The generator on scenario s in scalar S (float: the double targets rounded to float).
template <typename S>
double count(int scenario, int cycles) {
  const Scenario& s = kScenarios[scenario];
  Lcg rng;
  Vec3<double> p = Vec3<double>::Zero(), r = Vec3<double>::Zero();
  // Targets precomputed, always kMaxCycles of them: the difference of two counts is the
  // generator's (set_target + step), not the scenario's.
  constexpr int kMaxCycles = 8000;
  if (cycles > kMaxCycles) cycles = kMaxCycles;
  std::vector<SE3<S>> poses;
  std::vector<Twist<S>> twists;
  poses.reserve(kMaxCycles);
  twists.reserve(kMaxCycles);
  for (int k = 0; k < kMaxCycles; ++k) {
    const Target t = target_at(s, k, rng, p, r);
    poses.push_back(SE3<S>::from_rotation_translation_unchecked(t.pose.rotation_matrix().cast<S>(),
                                                                t.pose.translation().cast<S>()));
    twists.push_back(t.twist.cast<S>());
  }
  const MotionLimits<S> lim{S(kLim.v_lin), S(kLim.a_lin), S(kLim.j_lin), S(kLim.v_ang), S(kLim.a_ang), S(kLim.j_ang)};
  MotionGenerator<S> g(lim, S(kT), SE3<S>());
  double sum = 0;
  for (int k = 0; k < cycles; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (s.kind == 3) {
      g.set_target(poses[i], twists[i]);
    } else {
      g.set_target(poses[i]);
    }
    sum += static_cast<double>(g.step().pose.translation()(0));
  }
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "table") == 0) {
    table(argc >= 3 ? std::atoi(argv[2]) : 10000);
    return 0;
  }
  if ((argc == 4 || argc == 5) && std::strcmp(argv[1], "count") == 0) {
    // One scalar per executable: a second instantiation in this translation unit changes
    // GCC's inlining of the first (its unit growth limit), and so the counted instructions.
    if (argc == 5 && std::strcmp(argv[4], kCountScalarName) != 0) {
      std::fprintf(stderr, "this build counts %s (bench_motion_tracking%s)\n", kCountScalarName,
                   std::strcmp(kCountScalarName, "float") == 0 ? "_float" : "");
      return 2;
    }
    std::printf("%.17g\n", count<CountScalar>(std::atoi(argv[2]), std::atoi(argv[3])));
    return 0;
  }
  if (argc == 2 && std::strcmp(argv[1], "names") == 0) {
    for (const Scenario& s : kScenarios) std::printf("%s\n", s.name);
    return 0;
  }
  std::fprintf(stderr, "usage: %s table [cycles] | count <scenario 0-9> <cycles> [double|float] | names\n", argv[0]);
  return 2;
}
