#pragma once
// The controller application on fixed point (issue 16), for boards without an FPU (the
// Cortex-M3 image): the fixed control task (control::FixedControlTask: Q28 poses and joints,
// Q40 plan) through hal::ControlLoop, the simulated RV-6S arm in fixed point (SimArm<LieFixed>:
// Q28 positions, its law in Q40) and the simulated gripper (integers), fed by wire frames on a
// byte stream, publishing status frames. As controller_node.hpp (same options, the same
// report keys for lieact_hil), with the commanded-rate monitor in integers: no floating point
// anywhere in the image (no_float_in_app_images).
#include <cstdint>
#include <lieact/control/fixed_config.hpp>

#include "controller_node.hpp"

namespace lieact::app {

using FixedTask = control::FixedControlTask;
using FixedJointVec = JointVector<LieFixed, kJoints>;

/// Commanded-rate monitor in integers: the finite differences of the Q28 set-points (raw,
/// exact in int64) against v dt, a dt^2, j dt^3 (Q40 rates of the fixed configuration times
/// the Q40 period, as Q28 raw), ratios in 1e-4 units; position margins in Q28.
class FixedLimitMonitor {
 public:
  FixedLimitMonitor(const control::FixedControlConfig<kJoints>& c, TimeNs period_ns) noexcept : lim_(c.model.limits) {
    const PlanFixed dt = control::scalar_from_decimal<PlanFixed>(period_ns, 9);
    for (int i = 0; i < kJoints; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const PlanFixed v = c.rates.velocity(i) * dt;
      const PlanFixed a = c.rates.acceleration(i) * dt * dt;
      const PlanFixed j = c.rates.jerk(i) * dt * dt * dt;
      // Q40 -> Q28 raw, at least 1.
      step_[0][k] = v.raw() >> 12 > 0 ? v.raw() >> 12 : 1;
      step_[1][k] = a.raw() >> 12 > 0 ? a.raw() >> 12 : 1;
      step_[2][k] = j.raw() >> 12 > 0 ? j.raw() >> 12 : 1;
    }
  }

  void add(const FixedJointVec& q, TimeNs now) noexcept {
    now_ = now;
    for (int i = 0; i < kJoints; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const std::int64_t x = q(i).raw();
      const std::int64_t lo = lim_.lower(i).raw(), hi = lim_.upper(i).raw();
      const std::int64_t margin = x - lo < hi - x ? x - lo : hi - x;
      if (margin < min_margin_) min_margin_ = margin;
      if (n_ >= 1) ratio(r_[0], x - h_[0][k], step_[0][k]);
      if (n_ >= 2) ratio(r_[1], x - 2 * h_[0][k] + h_[1][k], step_[1][k]);
      if (n_ >= 3) ratio(r_[2], x - 3 * h_[0][k] + 3 * h_[1][k] - h_[2][k], step_[2][k]);
      h_[2][k] = h_[1][k];
      h_[1][k] = h_[0][k];
      h_[0][k] = x;
    }
    if (n_ < 3) ++n_;
    ++count_;
  }
  void gap() noexcept { n_ = 0; }

  /// Worst |difference| / limit of the velocity (0), acceleration (1), jerk (2), in 1e-4.
  std::int64_t ratio_e4(int k) const noexcept { return r_[static_cast<std::size_t>(k)]; }
  /// Closest approach to a position limit, Q28 raw (negative: beyond).
  std::int64_t min_margin_raw() const noexcept { return min_margin_; }
  std::uint64_t worst_at() const noexcept { return worst_at_; }
  TimeNs worst_time() const noexcept { return worst_time_; }

 private:
  void ratio(std::int64_t& worst, std::int64_t d, std::int64_t step) noexcept {
    const std::int64_t m = d < 0 ? -d : d;
    // m < 2^32 (Q28 differences of |q| < 8), so m 1e4 fits.
    const std::int64_t r = (m * 10000 + step / 2) / step;
    if (r > worst) {
      worst = r;
      worst_at_ = count_;
      worst_time_ = now_;
    }
  }
  JointLimits<LieFixed, kJoints> lim_;
  std::int64_t step_[3][kJoints] = {};
  std::int64_t h_[3][kJoints] = {};
  std::int64_t r_[3] = {};
  int n_ = 0;
  std::uint64_t count_ = 0, worst_at_ = 0;
  TimeNs now_ = 0, worst_time_ = 0;
  std::int64_t min_margin_ = INT64_MAX;
};

inline control::FixedControlConfig<kJoints> fixed_controller_config(const NodeOptions& o) noexcept {
  control::FixedControlConfig<kJoints> c = control::fixed_config<kJoints, models::rv6s_table>(o.period_ns);
  apply_node_options(c, o);
  // The joint filter in Q40 (on, apply_node_options) costs about 10^5 M3 instructions per
  // cycle; its worst cycles (stops, jumps) take up to 4.4 ms of the 7.11 ms period under the
  // HIL's -icount (docs/fixed_point.md, "The joint filter on fixed point"). A cycle counts as an
  // overrun beyond 3/4 of the period here (half on the float images): still done before the
  // next period starts.
  c.cycle_budget_ns = o.period_ns / 4 * 3;
  return c;
}

/// The servo lag of the fixed arm: tau = 4 ms, as NodeOptions' default servo_tau_s (a float
/// option the fixed image does not read).
inline constexpr TimeNs kFixedServoTauNs = 4'000'000;

inline hal::SimArmConfig<LieFixed, kJoints> fixed_arm_config(const NodeOptions& o) noexcept {
  hal::SimArmConfig<LieFixed, kJoints> a =
      hal::SimArmConfig<LieFixed, kJoints>::from_model(models::rv6s<LieFixed>(), o.period_ns);
  a.tau_ns = kFixedServoTauNs;
  a.latency_cycles = static_cast<int>(o.servo_latency_cycles);
  a.feedback_timeout_ns = 4 * o.period_ns;
  return a;
}

class FixedControllerNode {
 public:
  FixedControllerNode(hal::Clock& clock, hal::SerialPort& port, const NodeOptions& o) noexcept
      : clock_(clock),
        opt_(o),
        made_(FixedTask::create(fixed_controller_config(o))),
        arm_(fixed_arm_config(o)),
        loop_(clock, arm_, gripper_, made_.value),
        link_(port, clock, made_.value, o.link_bytes_per_cycle),
        monitor_(made_.value.config(), o.period_ns) {}

  FixedControllerNode(const FixedControllerNode&) = delete;
  FixedControllerNode& operator=(const FixedControllerNode&) = delete;

  bool start() noexcept {
    if (!made_.ok()) return false;
    return loop_.start() == hal::HalStatus::Ok;
  }

  /// One control period, as ControllerNode::cycle.
  void cycle() noexcept {
    static_cast<void>(arm_.run_until(clock_.now()));
    link_.poll();
    if (opt_.self_feed) self_feed();
    const control::CycleOutput<LieFixed, kJoints>& out = loop_.run_cycle();
    if (out.send_command) monitor_.add(out.q_command, out.status.time);
    else monitor_.gap();
    if (++status_phase_ >= opt_.status_every) {
      status_phase_ = 0;
      static_cast<void>(link_.publish(out.status));
    }
  }

  hal::HalStatus wait_next() noexcept { return loop_.wait_next(); }
  void stop() noexcept { loop_.stop(); }

  /// The self-fed target: a 3 cm circle, 4 s per revolution (fixed sin / cos of the Q28 phase).
  void self_feed() noexcept {
    using T = ScalarTraits<LieFixed>;
    FixedTask& t = made_.value;
    if (!t.synced()) return;
    if (!have_center_) {
      center_ = t.target();
      have_center_ = true;
    }
    const LieFixed two_pi = lieact::detail::lit<LieFixed>(6.283185307179586);
    phase_ += two_pi * control::scalar_from_decimal<LieFixed>(opt_.period_ns, 9) / LieFixed(4);
    if (phase_ > two_pi) phase_ -= two_pi;
    const LieFixed r = lieact::detail::lit<LieFixed>(0.03);
    wire::FeatureMessage<LieFixed> m;
    m.source = 1;
    const Vec3<LieFixed> p = center_.translation() + Vec3<LieFixed>(r * (T::cos(phase_) - LieFixed(1)), r * T::sin(phase_), LieFixed(0));
    m.feature.p = SE3<LieFixed>(center_.rotation(), p);
    m.feature.t = TimeSpan::at(clock_.now());
    static_cast<void>(t.push_feature(m));
  }

  const FixedTask& task() const noexcept { return made_.value; }
  void restart_sequence() noexcept { made_.value.restart_sequence(); }

  /// The end-of-run report (the keys of ControllerNode::report). Returns the number of findings.
  int report() const noexcept {
    int bad = 0;
    const FixedTask& t = made_.value;
    say("controller: board ");
    say(lieact_board_name());
    say(", robot ");
    say(t.config().model.name);
    say(", fixed point (Q28, Q40 plan), period ");
    decimal(opt_.period_ns, 6, 3);
    say(" ms\n");
    if (!made_.ok()) {
      say("controller: configuration refused: ");
      say(control::to_string(made_.error));
      say("\n");
      return 1;
    }
    report::task_link_loop(t, link_.counters(), loop_);
    const char* names[3] = {"limit_ratio_velocity", "limit_ratio_acceleration", "limit_ratio_jerk"};
    for (int k = 0; k < 3; ++k) {
      say(names[k]);
      say(": ");
      decimal(monitor_.ratio_e4(k), 4, 4);
      // Set-points are Q28: allow the rounding of the finite differences (1e-3 of the limit).
      if (monitor_.ratio_e4(k) > 10010) {
        say(" EXCEEDED");
        ++bad;
      }
      say("\n");
    }
    kv("limit_worst_at_setpoint", monitor_.worst_at());
    kv("limit_worst_time_ns", static_cast<std::uint64_t>(monitor_.worst_time()));
    say("min_position_margin_rad: ");
    // Q28 raw -> 1e-4 rad.
    const std::int64_t m = monitor_.min_margin_raw();
    const std::int64_t m_e4 = m == INT64_MAX ? 99999999 : (m * 10000) / (std::int64_t{1} << 28);
    decimal(m_e4, 4, 4);
    say("\n");
    if (m < 0) ++bad;
    kv("arm_clamped_commands", arm_.clamped_commands());
    if (arm_.clamped_commands() != 0) ++bad;
    say(bad == 0 ? "controller: limits respected\n" : "controller: LIMITS EXCEEDED\n");
    return bad;
  }

 private:
  /// v 10^-scale printed with `decimals` decimals (decimals <= scale), integers only.
  static void decimal(std::int64_t v, int scale, int decimals) noexcept {
    if (v < 0) {
      say("-");
      v = -v;
    }
    std::int64_t unit = 1, drop = 1;
    for (int i = 0; i < scale; ++i) unit *= 10;
    for (int i = decimals; i < scale; ++i) drop *= 10;
    const std::int64_t r = (v + drop / 2) / drop;  // v 10^-decimals
    const std::int64_t u = unit / drop;
    num_u(static_cast<std::uint64_t>(r / u));
    say(".");
    const std::int64_t frac = r % u;
    for (std::int64_t p = u / 10; p > 1 && frac < p; p /= 10) say("0");
    num_u(static_cast<std::uint64_t>(frac));
  }
  hal::Clock& clock_;
  NodeOptions opt_;
  Result<FixedTask, control::ConfigError> made_;
  hal::SimArm<LieFixed, kJoints> arm_;
  hal::SimGripper gripper_;
  hal::ControlLoop<LieFixed, kJoints, 16, PlanFixed> loop_;
  hal::WireLink<LieFixed, FixedTask> link_;
  FixedLimitMonitor monitor_;
  SE3<LieFixed> center_{};
  bool have_center_ = false;
  std::uint32_t status_phase_ = 0;
  LieFixed phase_ = LieFixed(0);
};

}  // namespace lieact::app
