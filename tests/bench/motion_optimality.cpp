// Time-optimality and moving-target tables of the motion generator (issue 5), host only:
//   bench_motion_optimality [cases]      (default 10000)
// Reference: the time-optimal jerk-limited rest-to-rest duration T_opt computed here
// analytically (the classic 7-phase profile in its three cases), independent of the
// library's profiles.hpp. Ratio = time until `reached` / (ceil(T_opt / T) T).
#include <lieact/motion/motion.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace lieact;

namespace {

/// 7-phase rest-to-rest time: (a) V and A reached, (b) A reached but not V, (c) neither.
double t_opt(double d, double V, double A, double J) {
  if (d <= 0) return 0;
  if (V * J >= A * A) {  // A is reached before V would be
    const double d_va = V * (V / A + A / J);
    if (d >= d_va) return d / V + V / A + A / J;                 // (a) with cruise
    if (d >= 2 * A * A * A / (J * J)) {                          // (b) A plateau, no cruise
      const double vp = 0.5 * (-A * A / J + std::sqrt(A * A * A * A / (J * J) + 4 * A * d));
      return 2 * (vp / A + A / J);
    }
  } else {
    const double d_v = 2 * V * std::sqrt(V / J);
    if (d >= d_v) return d / V + 2 * std::sqrt(V / J);           // (a') V reached, A not
  }
  return 4 * std::cbrt(d / (2 * J));                             // (c) pure jerk
}

struct Lcg {
  std::uint64_t x;
  double u() {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(x >> 11) * 0x1.0p-53;
  }
  double log_u(double lo, double hi) { return lo * std::pow(hi / lo, u()); }
};

void report(const char* name, std::vector<double>& r) {
  std::sort(r.begin(), r.end());
  const auto q = [&](double p) { return r[static_cast<std::size_t>(p * static_cast<double>(r.size() - 1))]; };
  std::printf("| %s | %zu | %.4f | %.4f | %.4f | %.4f |\n", name, r.size(), q(0.5), q(0.99), r.back(), r.front());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10000;
  const double T = 1e-3;
  Lcg rng{0x0917u};
  std::printf("## Time optimality (rest to rest, T = 1 ms, T_opt >= 50 periods)\n\n");
  std::printf("| motion | cases | median | p99 | max | min |\n|---|---:|---:|---:|---:|---:|\n");
  std::vector<double> r1;
  while (static_cast<int>(r1.size()) < n) {
    const motion::AxisLimits<double> l{rng.log_u(0.05, 5), rng.log_u(0.2, 50), rng.log_u(2, 2000)};
    const double d = rng.log_u(1e-4, 5);
    const double to = t_opt(d, l.v, l.a, l.j);
    if (to < 50 * T || to > 30) continue;
    JointMotionGenerator<double, 1> g({l}, T, Eigen::Matrix<double, 1, 1>::Zero());
    g.set_target(Eigen::Matrix<double, 1, 1>(d));
    int k = 1;
    for (; k < 200000 && !g.step().reached; ++k) {
    }
    r1.push_back(k * T / (std::ceil(to / T - 1e-9) * T));
  }
  report("1-D (joint mode, one axis)", r1);
  std::vector<double> r6;
  const int n6 = n / 5;
  while (static_cast<int>(r6.size()) < n6) {
    const MotionLimits<double> l{rng.log_u(0.1, 3), rng.log_u(0.5, 20), rng.log_u(5, 500),
                                 rng.log_u(0.2, 6), rng.log_u(1, 40), rng.log_u(10, 1000)};
    Twist<double> tw;
    for (int i = 0; i < 3; ++i) tw(i) = (rng.u() * 2 - 1) * 1.7;
    for (int i = 3; i < 6; ++i) tw(i) = (rng.u() * 2 - 1) * 1.0;
    const SE3<double> goal(SO3<double>::exp(Vec3<double>(tw.head<3>())), Vec3<double>(tw.tail<3>()));
    const double tl = t_opt(goal.translation().norm(), l.v_lin, l.a_lin, l.j_lin);
    const double ta = t_opt(goal.rotation().log().norm(), l.v_ang, l.a_ang, l.j_ang);
    const double to = std::fmax(tl, ta);
    if (to < 50 * T || to > 30) continue;
    MotionGenerator<double> g(l, T, SE3<double>());
    g.set_target(goal);
    int k = 1;
    for (; k < 200000 && !g.step().reached; ++k) {
    }
    r6.push_back(k * T / (std::ceil(to / T - 1e-9) * T));
  }
  report("SE(3) coupled (vs slower of translation / rotation)", r6);

  std::printf("\n## Moving targets (T = 1 ms; limits 1 m/s, 4 m/s^2, 40 m/s^3, 2 rad/s, 8 rad/s^2, 80 rad/s^3)\n\n");
  const MotionLimits<double> ml{1, 4, 40, 2, 8, 80};
  std::printf("| scenario | cases | median | p99 | max |\n|---|---:|---:|---:|---:|\n");
  std::vector<double> jump;   // time to within 1 mm / 1 mrad after a jump, / T_opt(jump) from rest
  std::vector<double> track;  // time to within 1 mm / 1 mrad of a target moving at u < V
  std::vector<double> track_exact;  // time to within 1e-9 m / rad (zero lag)
  std::vector<double> lag_nofw;     // lag after 5 s without feed-forward [mm]
  for (int c = 0; c < n / 20; ++c) {
    MotionGenerator<double> g(ml, T, SE3<double>());
    const Vec3<double> dir = Vec3<double>(rng.u() - 0.5, rng.u() - 0.5, rng.u() - 0.5).normalized();
    const SE3<double> a(SO3<double>(), Vec3<double>(0.3 * dir));
    g.set_target(a);
    for (int k = 0; k < 300; ++k) g.step();  // moving toward a
    const Vec3<double> d2 = Vec3<double>(rng.u() - 0.5, rng.u() - 0.5, rng.u() - 0.5).normalized() * rng.log_u(0.05, 1.0);
    const SE3<double> b(SO3<double>::exp(Vec3<double>(0.5 * d2)), Vec3<double>(g.pose().translation() + d2));
    g.set_target(b);
    const double to = std::fmax(t_opt(d2.norm(), 1, 4, 40), t_opt(0.5 * d2.norm(), 2, 8, 80));
    int k = 1;
    for (; k < 100000; ++k) {
      const MotionSample<double> s = g.step();
      if ((s.pose.translation() - b.translation()).norm() < 1e-3 &&
          (b.rotation() * s.pose.rotation().inverse()).log().norm() < 1e-3 && g.origin_velocity().norm() < 1e-2)
        break;
    }
    jump.push_back(k * T / to);
    // Constant-speed target: starts 0.2 m away, moves at u in [0.1, 0.6] V, turns at 0.3 rad/s.
    // With feed-forward (set_target(pose, twist) every cycle): time to 1 mm / 1 mrad and to
    // 1e-9; without (set_target(pose)): the steady lag after 5 s.
    const double u = 0.1 + 0.5 * rng.u();
    const Vec3<double> side = Vec3<double>(dir(1), -dir(0), 0).normalized();
    auto target_at = [&](int kk) {
      return SE3<double>(SO3<double>::exp(Vec3<double>(0, 0, 0.3 * kk * T)), Vec3<double>(0.2 * dir + u * (kk * T) * side));
    };
    Twist<double> tw;
    tw.head<3>() = Vec3<double>(0, 0, 0.3);
    MotionGenerator<double> h(ml, T, SE3<double>());
    int k_mm = -1, k_exact = -1;
    for (k = 0; k < 20000 && k_exact < 0; ++k) {
      const SE3<double> t = target_at(k);
      tw.tail<3>() = u * side - cross(Vec3<double>(tw.head<3>()), t.translation());
      h.set_target(t, tw);
      const MotionSample<double> s = h.step();
      const SE3<double> tn = target_at(k + 1);
      const double el = (s.pose.translation() - tn.translation()).norm();
      const double ea = (tn.rotation() * s.pose.rotation().inverse()).log().norm();
      if (k_mm < 0 && el < 1e-3 && ea < 1e-3) k_mm = k + 1;
      if (el < 1e-9 && ea < 1e-9) k_exact = k + 1;
    }
    track.push_back(k_mm * T);
    track_exact.push_back(k_exact < 0 ? 1e9 : k_exact * T);
    MotionGenerator<double> h0(ml, T, SE3<double>());
    double lag = 0;
    for (k = 0; k < 5000; ++k) {
      h0.set_target(target_at(k));
      lag = (h0.step().pose.translation() - target_at(k + 1).translation()).norm();
    }
    lag_nofw.push_back(lag * 1e3);
  }
  std::sort(jump.begin(), jump.end());
  std::sort(track.begin(), track.end());
  std::sort(track_exact.begin(), track_exact.end());
  std::sort(lag_nofw.begin(), lag_nofw.end());
  auto q = [](const std::vector<double>& r, double p) { return r[static_cast<std::size_t>(p * static_cast<double>(r.size() - 1))]; };
  std::printf("| jump while moving: time to 1 mm / 1 mrad, / T_opt(jump from rest) | %zu | %.3f | %.3f | %.3f |\n", jump.size(), q(jump, 0.5), q(jump, 0.99), jump.back());
  std::printf("| constant-speed target (0.1..0.6 V, 0.3 rad/s), feed-forward: time to 1 mm / 1 mrad [s] | %zu | %.3f | %.3f | %.3f |\n", track.size(), q(track, 0.5), q(track, 0.99), track.back());
  std::printf("| same, time to 1e-9 m / 1e-9 rad (zero lag) [s] | %zu | %.3f | %.3f | %.3f |\n", track_exact.size(), q(track_exact, 0.5), q(track_exact, 0.99), track_exact.back());
  std::printf("| same without feed-forward (set_target(pose)): lag after 5 s [mm] | %zu | %.1f | %.1f | %.1f |\n", lag_nofw.size(), q(lag_nofw, 0.5), q(lag_nofw, 0.99), lag_nofw.back());

  // ns per cycle (steady clock around many cycles; p50/p99 over batches).
  std::printf("\n## Host time per cycle (ns, target changes every cycle, batches of 1000 cycles)\n\n| scalar | p50 | p99 | max |\n|---|---:|---:|---:|\n");
  auto time_it = [&](auto tag) {
    using S = decltype(tag);
    MotionGenerator<S> g(MotionLimits<S>{S(1), S(4), S(40), S(2), S(8), S(80)}, static_cast<S>(T), SE3<S>());
    std::vector<double> ns;
    Lcg r2{7};
    volatile S sink = S(0);
    for (int b = 0; b < 200; ++b) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 1000; ++k) {
        Twist<S> tw;
        for (int i = 0; i < 6; ++i) tw(i) = static_cast<S>(r2.u() * 2 - 1);
        g.set_target(SE3<S>::exp(tw));
        sink = sink + g.step().pose.translation()(0);
      }
      const auto t1 = std::chrono::steady_clock::now();
      ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()) / 1000.0);
    }
    std::sort(ns.begin(), ns.end());
    std::printf("| %s | %.0f | %.0f | %.0f |\n", sizeof(S) == 8 ? "double" : "float", q(ns, 0.5), q(ns, 0.99), ns.back());
  };
  time_it(double{});
  time_it(float{});
  std::printf("\n(ns include the target's SE3::exp and set_target's re-synchronisation.)\n");
  return 0;
}
