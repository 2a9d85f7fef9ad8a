/// Servo stop bench (docs/control.md, "Joint limits that always hold"): what the joint filter
/// costs in path and time. Per model, random cases: the servo follows a target that moves at a
/// random speed (0.05..0.5 of the linear velocity limit; user Cartesian limits = the model's
/// own x 1 and x 2), then a protective stop
/// at a random cycle. Two servos see the same inputs: the Cartesian-only plan (joint_filter
/// off: the generator's stop, joints not limited in acceleration / jerk) and the filtered one.
/// Reported: the path deviation of the filtered stop (distance of each tool position, from the
/// stop to rest, to the polyline of the Cartesian stop its own generator planned) p50 / p99 /
/// max, split into the filter's lag (distance of the commanded tool from the tool of the
/// reference joints, with its ratio to the bound sum_i (5 v_i dt + D_i) |dp/dq_i|: the lag band plus each joint's own stop distance) and the
/// reference's own deviation (DLS damping, rescale), the slowdown (time to rest filtered /
/// Cartesian-only) p50 / p99 / max, and how often the Cartesian-only plan broke a joint
/// acceleration or jerk limit (stops to a reachable rest pose apart from those to an unreachable
/// one, where the DLS oscillates about the closest joints), the worst ratio of the following
/// before the stop, and the cases that do not come to rest in 3000 cycles. Reports; never asserts.
///   bench_servo_stops [cases per model = 200]
///   bench_servo_stops count <cycles> <0|1>   (callgrind: updates without / with the filter)
#include <lieact/control/servo.hpp>
#include <lieact/kinematics/models/panda.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/test.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

using namespace lieact;
using namespace lieact::control;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

double to_polyline(const Vec3<double>& p, const std::vector<Vec3<double>>& line) {
  double best = 1e300;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const Vec3<double> d = line[k + 1] - line[k];
    const double l2 = d.squaredNorm();
    double t = l2 > 0.0 ? (p - line[k]).dot(d) / l2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    best = std::min(best, (line[k] + t * d - p).norm());
  }
  if (line.size() == 1) best = (p - line[0]).norm();
  return best;
}

template <int N>
struct Joints {  // finite-difference rate check of one sample stream
  JointVector<double, N> q[4];
  void restart(const JointVector<double, N>& x) {
    for (auto& h : q) h = x;
  }
  double push(const JointVector<double, N>& x, const JointLimits<double, N>& l, double dt) {
    q[3] = q[2];
    q[2] = q[1];
    q[1] = q[0];
    q[0] = x;
    double r = 0.0;
    for (int i = 0; i < N; ++i) {
      const double a = (q[0](i) - 2.0 * q[1](i) + q[2](i)) / (dt * dt);
      const double j = (q[0](i) - 3.0 * q[1](i) + 3.0 * q[2](i) - q[3](i)) / (dt * dt * dt);
      r = std::max({r, std::fabs(a) / l.acceleration(i), std::fabs(j) / l.jerk(i)});
    }
    return r;
  }
};

template <int N>
void bench_model(const RobotModel<double, N>& m, int cases, std::uint64_t salt, double user_scale) {
  using Servo = CartesianServo<double, N>;
  lieact::test::Rng rng(0x5e7f0ull ^ salt);
  std::vector<double> dev, slow, cart_ratio, follow_ratio, lag, ref_dev;
  int broke = 0, no_rest_a = 0, no_rest_b = 0, oscillating = 0, unreachable = 0;
  double cart_ratio_unreachable = 0.0;
  double joint_gap_ratio = 0.0;  // the per-joint part of the bound: gap / (5 v_i dt + D_i), max
  std::vector<double> lag_ratio;
  static Servo a(Servo::Config::for_model(m));
  static Servo b(Servo::Config::for_model(m));
  for (int c = 0; c < cases; ++c) {
    typename Servo::Config cfg = Servo::Config::for_model(m, 4000000);
    const double k = user_scale;
    cfg.motion.v_lin *= k;
    cfg.motion.a_lin *= k;
    cfg.motion.j_lin *= k;
    cfg.motion.v_ang *= k;
    cfg.motion.a_ang *= k;
    cfg.motion.j_ang *= k;
    typename Servo::Config cart = cfg;
    cart.joint_filter = false;
    a = Servo(cart);
    b = Servo(cfg);
    const double dt = 0.004;
    const SE3d start = a.command_pose();
    Vec3<double> dir(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.5, 0.5));
    dir /= dir.norm();
    const double speed = rng.uniform(0.05, 0.5) * cfg.motion.v_lin;
    ServoInput<double> in;
    in.guard = false;  // the stop under test is the commanded one
    in.target_twist.setZero();
    in.target_twist.tail<3>() = speed * dir;
    ServoOutput<double, N> oa, ob;
    const int stop_at = 50 + static_cast<int>(rng.below(150));
    Joints<N> ja;
    ja.restart(m.ready);
    double worst_cart = 0.0, worst_follow = 0.0;
    bool osc_a = false;
    JointVector<double, N> qd_prev = JointVector<double, N>::Zero();
    std::vector<Vec3<double>> path_a;
    std::vector<Vec3<double>> path_b;
    std::vector<Vec3<double>> path_ref;  // the filtered servo's reference joints' tool positions
    double lag_max = 0.0;
    std::array<double, N> brake{};  // D_i (below)
    double case_lag_ratio = 0.0;
    std::array<double, N> gap_prev{};
    int rest_a = -1, rest_b = -1;
    for (int t = 0; t < 3000 && (rest_a < 0 || rest_b < 0); ++t) {
      in.target = SE3d(start.rotation(), Vec3<double>(start.translation() + (speed * dt * t) * dir));
      if (t == stop_at) {
        a.protective_stop();
        b.protective_stop();
      }
      a.update(in, oa);
      b.update(in, ob);
      // The stop's own samples (the third difference reaches 3 cycles back, into the
      // following before it); the following before the stop is reported apart.
      const double r_cart = ja.push(oa.q, m.limits, dt);
      if (t >= stop_at && a.generator().at_rest()) {
        for (int i = 0; i < N; ++i)
          if (oa.qd(i) * qd_prev(i) < 0.0 && std::fabs(oa.qd(i)) > 0.1 * m.limits.velocity(i)) osc_a = true;
      }
      qd_prev = oa.qd;
      if (t >= stop_at) worst_cart = std::max(worst_cart, r_cart);
      else worst_follow = std::max(worst_follow, r_cart);
      // D_i: the largest stop distance of each filtered joint (from its velocity and
      // acceleration under its limits) since it last crossed its reference joint, over the
      // whole run (a gap built while following carries into the stop).
      for (int i = 0; i < N; ++i) {
        const std::size_t u = static_cast<std::size_t>(i);
        const double d_i = std::fabs(motion::stop_displacement(ob.qd(i), ob.qdd(i), m.limits.acceleration(i), m.limits.jerk(i)));
        const double g = ob.q(i) - b.reference().q(i);
        brake[u] = g * gap_prev[u] <= 0.0 ? d_i : std::max(brake[u], d_i);
        gap_prev[u] = g;
      }
      if (t >= stop_at) {
        path_a.push_back(b.generator().pose().translation());  // the filtered servo's own Cartesian stop
        path_b.push_back(m.chain.forward_tool(ob.q).translation());
        path_ref.push_back(m.chain.forward_tool(b.reference().q).translation());
        // The bound of the lag (docs/control.md, "The bound"): per joint the gap to the
        // reference is at most 5 v_i dt (the band of 4 periods about the filtered joint before
        // its step, plus that step) + D_i (the joint passes its reference by at most its stop
        // distance when it crossed it); to first order the commanded tool stays within
        // sum_i (5 v_i dt + D_i) |dp/dq_i| of the reference's tool.
        const Jacobian<double, N> jp = m.chain.point_jacobian_tool(ob.q);
        double bound = 0.0;
        for (int i = 0; i < N; ++i) {
          const double band_i = 5.0 * m.limits.velocity(i) * dt + brake[static_cast<std::size_t>(i)];
          bound += band_i * jp.col(i).template tail<3>().norm();
          joint_gap_ratio = std::max(joint_gap_ratio, std::fabs(ob.q(i) - b.reference().q(i)) / band_i);
        }
        const double l = (path_b.back() - path_ref.back()).norm();
        lag_max = std::max(lag_max, l);
        if (bound > 0.0) case_lag_ratio = std::max(case_lag_ratio, l / bound);
        if (rest_a < 0 && oa.result == ServoResult::Stopped && oa.qd.norm() < 1e-9) rest_a = t - stop_at;
        if (rest_b < 0 && ob.result == ServoResult::Stopped && ob.qd.norm() < 1e-9) rest_b = t - stop_at;
      }
    }
    double d = 0.0;
    for (const auto& p : path_b) d = std::max(d, to_polyline(p, path_a));
    dev.push_back(d);
    double dr = 0.0;
    for (const auto& p : path_ref) dr = std::max(dr, to_polyline(p, path_a));
    ref_dev.push_back(dr);
    lag.push_back(lag_max);
    lag_ratio.push_back(case_lag_ratio);
    if (rest_a < 0) ++no_rest_a;
    if (rest_b < 0) ++no_rest_b;
    // The Cartesian-only servo at rest at a singular pose: its joints alternate the sign of
    // their increment every cycle (the DLS step crosses the singularity, see docs/control.md)
    if (osc_a) ++oscillating;
    if (rest_a > 0 && rest_b > 0) slow.push_back(static_cast<double>(rest_b) / static_cast<double>(rest_a));
    // Where the Cartesian-only stop ended: its joints reach the generator's rest pose (the
    // tool within 1 mm) or the pose is out of reach (the target, unguarded, ran out of the
    // workspace or into a singularity; the DLS then oscillates about the closest joints).
    const bool reachable = (m.chain.forward_tool(oa.q).translation() - a.generator().pose().translation()).norm() < 1e-3;
    if (reachable) {
      cart_ratio.push_back(worst_cart);
      if (worst_cart > 1.0 + 1e-9) ++broke;
    } else {
      ++unreachable;
      cart_ratio_unreachable = std::max(cart_ratio_unreachable, worst_cart);
    }
    follow_ratio.push_back(worst_follow);
  }
  std::printf("| %s | %.0f x | %d | %.2e / %.2e / %.2e | %.2e / %.2e / %.2e | %.2e / %.2e / %.2e | %.2f / %.2f / %.2f (%.2f) | %.3f / %.3f / %.3f | %d of %d (%.2f / %.2f / %.2f x) | %d (%.0f x) | %.2f / %.2f / %.2f x | %d / %d / %d |\n",
              m.name, user_scale, cases, quantile(dev, 0.5), quantile(dev, 0.99), quantile(dev, 1.0), quantile(lag, 0.5),
              quantile(lag, 0.99), quantile(lag, 1.0), quantile(ref_dev, 0.5), quantile(ref_dev, 0.99), quantile(ref_dev, 1.0),
              quantile(lag_ratio, 0.5), quantile(lag_ratio, 0.99), quantile(lag_ratio, 1.0), joint_gap_ratio, quantile(slow, 0.5), quantile(slow, 0.99), quantile(slow, 1.0), broke,
              static_cast<int>(cart_ratio.size()), quantile(cart_ratio, 0.5), quantile(cart_ratio, 0.99), quantile(cart_ratio, 1.0),
              unreachable, cart_ratio_unreachable, quantile(follow_ratio, 0.5), quantile(follow_ratio, 0.99),
              quantile(follow_ratio, 1.0), oscillating, no_rest_a, no_rest_b);
}

int count(int cycles, bool filter) {
  using Servo = CartesianServo<double, 6>;
  typename Servo::Config cfg = Servo::Config::for_model(models::ur5<double>());
  cfg.joint_filter = filter;
  static Servo s(cfg);
  const SE3d start = s.command_pose();
  ServoInput<double> in;
  ServoOutput<double, 6> out;
  for (int k = 0; k < cycles; ++k) {
    const double t = 0.004 * k;
    in.target = SE3d(start.rotation(), Vec3<double>(start.translation() + Vec3<double>(0.1 * std::sin(t), 0.1 - 0.1 * std::cos(t), 0.0)));
    in.target_twist << 0.0, 0.0, 0.0, 0.1 * std::cos(t), 0.1 * std::sin(t), 0.0;
    s.update(in, out);
  }
  return out.q.allFinite() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "count") == 0) return count(std::atoi(argv[2]), std::atoi(argv[3]) != 0);
  const int cases = argc >= 2 ? std::atoi(argv[1]) : 200;
  std::printf("| model | user Cartesian limits | cases | stop path deviation (m) p50 / p99 / max | of it the filter lag: tool of q to tool of q_ref (m) p50 / p99 / max | the reference's own deviation (m) p50 / p99 / max | lag / bound p50 / p99 / max (per joint: gap / (5 v dt + D), max) | stop slowdown p50 / p99 / max | Cartesian-only stops to a reachable pose over a joint acc/jerk limit (worst ratio p50 / p99 / max) | Cartesian-only stops to an unreachable pose (worst ratio) | Cartesian-only following before the stop: worst ratio p50 / p99 / max | Cartesian-only oscillating at rest / not at rest in 3000 cycles; filtered not at rest |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const double k : {1.0, 2.0}) {
    bench_model(models::ur5<double>(), cases, 1, k);
    bench_model(models::rv6s<double>(), cases, 2, k);
    bench_model(models::rv6sl<double>(), cases, 3, k);
    bench_model(models::panda<double>(), cases, 4, k);
  }
  return 0;
}
