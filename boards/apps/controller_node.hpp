#pragma once
// The controller application shared by the boards: the control task driving the simulated arm
// (RV-6S model, servo lag and latency) and the simulated gripper, fed by wire frames on a byte
// stream (UART on the Cortex-M boards, a socket on the Linux board), publishing a status frame
// every cycle. It watches its own output against the model's limits (commanded joint
// position, velocity, acceleration and jerk by finite differences) and prints a report at the
// end. Allocation-free; the board supplies the clock, the stream and the loop.
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <lieact/board/board.hpp>
#include <lieact/control/control.hpp>
#include <lieact/hal/control_loop.hpp>
#include <lieact/hal/sim/sim.hpp>
#include <lieact/hal/wire_link.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/util/format.hpp>

#include "node_report.hpp"

namespace lieact::app {

// The end-of-run report's formatting (node_report.hpp), for both nodes.
using report::counter;
using report::kv;
using report::num_i;
using report::num_u;
using report::say;
using report::timing;

using Scalar = float;
inline constexpr int kJoints = 6;
using Task = control::ControlTask<Scalar, kJoints>;
using JointVec = Eigen::Matrix<Scalar, kJoints, 1>;

struct NodeOptions {
  TimeNs period_ns = 7'110'000;  ///< the MXT cycle
  std::uint32_t servo_latency_cycles = 1;
  Scalar servo_tau_s = Scalar(0.004);
  /// Benchmarks without a host: the node feeds itself one feature per cycle, a target moving on
  /// a 3 cm circle (4 s per revolution) around the pose the task synced to.
  bool self_feed = false;
  /// Bytes the wire link decodes per cycle at most: at least what the port buffers between two
  /// cycles, so a stop behind a flood is seen in the next cycle (Linux: the socket buffer;
  /// M4F: the UART ring).
  std::size_t link_bytes_per_cycle = 4096;
  /// Deadman of the command link (docs/control.md): no feature, command or heartbeat for this
  /// long -> protective stop "link lost". The host tools send a heartbeat every 100 ms.
  TimeNs command_timeout_ns = 500'000'000;
  /// A status frame every this many cycles (1 = every cycle). The M4F under QEMU uses 2: its
  /// emulated UART carries about 25-30 kB/s in both directions together, which 148-byte
  /// status frames at 140 Hz (21 kB/s) plus a 100 Hz feature stream (9 kB/s) exceed.
  std::uint32_t status_every = 1;
  /// Consecutive overruns (cycles longer than half the period) before the task stops with
  /// LateCycle. Under QEMU the cycle's wall time follows the emulator's host: the MXT image's
  /// HIL raises it there (the overruns are still counted and reported).
  std::uint32_t overrun_stop_count = 3;
  /// No fresh feedback for this many periods: Fault(LostFeedback). The HIL of a robot behind a
  /// simulator in another process on a shared host raises it (tests/hil/run-mxt.sh).
  std::uint32_t watchdog_cycles = 8;
};

/// Ratio of the commanded joint rates to the model's limits (finite differences of the
/// set-points at the control period), and the closest approach to a position limit.
class LimitMonitor {
 public:
  LimitMonitor(const JointLimits<Scalar, kJoints>& l, TimeNs period_ns) noexcept
      : lim_(l), t_(static_cast<double>(period_ns) * 1e-9) {}

  void add(const JointVec& q, TimeNs now) noexcept {
    now_ = now;
    for (int i = 0; i < kJoints; ++i) {
      const double x = static_cast<double>(q(i));
      const double lo = static_cast<double>(lim_.lower(i)), hi = static_cast<double>(lim_.upper(i));
      const double margin = x - lo < hi - x ? x - lo : hi - x;
      if (margin < min_margin_) min_margin_ = margin;
      if (n_ >= 1) ratio(v_, (x - h_[0][i]) / t_, lim_.velocity(i));
      if (n_ >= 2) ratio(a_, (x - 2 * h_[0][i] + h_[1][i]) / (t_ * t_), lim_.acceleration(i));
      if (n_ >= 3) ratio(j_, (x - 3 * h_[0][i] + 3 * h_[1][i] - h_[2][i]) / (t_ * t_ * t_), lim_.jerk(i));
    }
    for (int i = 0; i < kJoints; ++i) {
      h_[2][i] = h_[1][i];
      h_[1][i] = h_[0][i];
      h_[0][i] = static_cast<double>(q(i));
    }
    if (n_ < 3) ++n_;
    ++count_;
  }
  /// A gap in the set-point stream (no command this cycle): differences restart.
  void gap() noexcept { n_ = 0; }

  double velocity_ratio() const noexcept { return v_; }
  double acceleration_ratio() const noexcept { return a_; }
  double jerk_ratio() const noexcept { return j_; }
  double min_margin() const noexcept { return min_margin_; }
  /// Set-point index (0-based, counting commanded cycles) of the last new worst ratio.
  std::uint64_t worst_at() const noexcept { return worst_at_; }
  TimeNs worst_time() const noexcept { return worst_time_; }

 private:
  void ratio(double& worst, double rate, Scalar limit) noexcept {
    const double r = (rate < 0 ? -rate : rate) / static_cast<double>(limit);
    if (r > worst) {
      worst = r;
      worst_at_ = count_;
      worst_time_ = now_;
    }
  }
  JointLimits<Scalar, kJoints> lim_;
  double t_;
  double h_[3][kJoints] = {};
  int n_ = 0;
  std::uint64_t count_ = 0, worst_at_ = 0;
  TimeNs now_ = 0, worst_time_ = 0;
  double v_ = 0, a_ = 0, j_ = 0, min_margin_ = 1e9;
};

/// A stream that carries nothing: a node without a host link (its task feeds itself).
class NullPort final : public hal::SerialPort {
 public:
  hal::HalStatus start(std::uint32_t) noexcept override {
    on_ = true;
    return hal::HalStatus::Ok;
  }
  void stop() noexcept override { on_ = false; }
  hal::RunState run_state() const noexcept override { return on_ ? hal::RunState::Started : hal::RunState::Stopped; }
  hal::HalStatus write(const std::uint8_t*, std::size_t n, std::size_t& written) noexcept override {
    written = n;
    return hal::HalStatus::Ok;
  }
  hal::HalStatus read(std::uint8_t*, std::size_t, std::size_t& got) noexcept override {
    got = 0;
    return hal::HalStatus::WouldBlock;
  }
  hal::SerialCounters counters() const noexcept override { return {}; }

 private:
  bool on_ = false;
};

/// The node's settings on a task configuration of any scalar (the float node below, the
/// fixed-point node of controller_node_fixed.hpp).
template <class Config>
void apply_node_options(Config& c, const NodeOptions& o) noexcept {
  // Features may be stamped up to 150 ms before they arrive (host pipeline + link); later
  // ones are stale. The watchdog allows for the servo latency plus a few cycles.
  c.freshness = FreshnessWindow{150'000'000, 20'000'000};
  c.watchdog_ns = static_cast<TimeNs>(o.watchdog_cycles) * o.period_ns;
  c.command_timeout_ns = o.command_timeout_ns;
  // Servo lag (one cycle latency plus tau 4 ms) at the joint velocity limits stays below
  // 0.1 rad; 0.2 rad apart is a following error.
  c.following_error = lieact::detail::lit<std::remove_cvref_t<decltype(c.following_error)>>(0.2);
  // The board's own cycle budget: a cycle longer than half the period counts as an overrun.
  c.cycle_budget_ns = o.period_ns / 2;
  c.late_tolerance_ns = o.period_ns / 2;
  c.overrun_stop_count = o.overrun_stop_count;
  // The arm's joint limits (the RV-6S model's own) hold for every set-point through the
  // servo's joint filter, whatever the Cartesian limits ask (docs/control.md, "Joint limits
  // that always hold"); the Cartesian limits are the model's own (1 m/s, 2 m/s^2, 20 m/s^3;
  // 1.5 rad/s, 3 rad/s^2, 30 rad/s^3): what a user of the arm would set (docs/hil.md).
  // The fixed task (the M3 image) runs the same filter in Q40 (docs/fixed_point.md, "The
  // joint filter on fixed point"); fixed_config's default is off, so it is set here.
  c.joint_filter = true;
}

/// default_config(rv6s, period) with the node's options; the model is built in place (no
/// model temporary: the production MXT image's deepest stack use is this construction).
inline control::ControlConfig<Scalar, kJoints> controller_config(const NodeOptions& o) noexcept {
  control::ControlConfig<Scalar, kJoints> c{models::rv6s<Scalar>(), MotionLimits<Scalar>{}, InverseConfig<Scalar, kJoints>{}};
  control::apply_model_defaults(c, o.period_ns);
  apply_node_options(c, o);
  return c;
}

inline hal::SimArmConfig<Scalar, kJoints> arm_config(const NodeOptions& o) noexcept {
  hal::SimArmConfig<Scalar, kJoints> a = hal::SimArmConfig<Scalar, kJoints>::from_model(models::rv6s<Scalar>(), o.period_ns);
  a.tau_s = static_cast<decltype(a.tau_s)>(o.servo_tau_s);
  a.latency_cycles = static_cast<int>(o.servo_latency_cycles);
  a.feedback_timeout_ns = 4 * o.period_ns;
  return a;
}

class ControllerNode {
 public:
  /// `robot`: the arm to drive (e.g. the MXT backend); null = the simulated arm in process.
  ControllerNode(hal::Clock& clock, hal::SerialPort& port, const NodeOptions& o,
                 hal::RobotArm<Scalar, kJoints>* robot = nullptr) noexcept
      : clock_(clock),
        opt_(o),
        made_(Task::create(controller_config(o))),
        arm_(arm_config(o)),
        gripper_(),
        external_(robot),
        loop_(clock, robot != nullptr ? *robot : static_cast<hal::RobotArm<Scalar, kJoints>&>(arm_), gripper_, made_.value),
        link_(port, clock, made_.value, o.link_bytes_per_cycle),
        monitor_(made_.value.config().model.limits, o.period_ns) {}

  ControllerNode(const ControllerNode&) = delete;
  ControllerNode& operator=(const ControllerNode&) = delete;

  /// Ok, or why the node cannot run (bad configuration, arm not reachable).
  bool start() noexcept {
    if (!made_.ok()) return false;
    return loop_.start() == hal::HalStatus::Ok;
  }

  /// One control period: the simulated arm catches up with the clock, the link is drained
  /// into the inbox, the task runs, the status goes out.
  void cycle() noexcept {
    if (external_ == nullptr) static_cast<void>(arm_.run_until(clock_.now()));
    const TimeNs l0 = clock_.now();
    link_.poll();
    TimeNs link_ns = clock_.now() - l0;
    if (opt_.self_feed) self_feed();
    const control::CycleOutput<Scalar, kJoints>& out = loop_.run_cycle();
    if (out.send_command) {
      monitor_.add(out.q_command, out.status.time);
    } else {
      monitor_.gap();
    }
    if (++status_phase_ >= opt_.status_every) {
      status_phase_ = 0;
      const TimeNs p0 = clock_.now();
      static_cast<void>(link_.publish(out.status));
      link_ns += clock_.now() - p0;
    }
    link_time_.add(link_ns);
  }

  hal::HalStatus wait_next() noexcept { return loop_.wait_next(); }
  /// Stops the arm (the MXT backend sends its end command) and the gripper.
  void stop() noexcept { loop_.stop(); }

  void self_feed() noexcept {
    Task& t = made_.value;
    if (!t.synced()) return;
    if (!have_center_) {
      center_ = t.target();
      have_center_ = true;
    }
    const Scalar step = Scalar(6.2831853) * static_cast<Scalar>(static_cast<double>(opt_.period_ns) * 1e-9) / Scalar(4);
    phase_ += step;
    if (phase_ > Scalar(6.2831853)) phase_ -= Scalar(6.2831853);
    wire::FeatureMessage<Scalar> m;
    m.source = 1;
    const Vec3<Scalar> p = center_.translation() +
                           Scalar(0.03) * Vec3<Scalar>(std::cos(phase_) - Scalar(1), std::sin(phase_), Scalar(0));
    m.feature.p = SE3<Scalar>(center_.rotation(), p);
    m.feature.t = TimeSpan::at(clock_.now());
    static_cast<void>(t.push_feature(m));
  }

  const Task& task() const noexcept { return made_.value; }
  /// The task's producer side, for an input that pushes into the inbox itself from its own
  /// thread (the Linux controller's DDS input, controller_dds.cpp); the link must then carry
  /// nothing that the wire link would push (the inbox has one producer).
  Task& inbox_producer() noexcept { return made_.value; }
  /// A new authenticated peer on the link (wire v2 session): its sequence numbers restart.
  void restart_sequence() noexcept { made_.value.restart_sequence(); }
  const hal::ControlLoop<Scalar, kJoints>& loop() const noexcept { return loop_; }
  const hal::WireLinkCounters& link() const noexcept { return link_.counters(); }
  const LimitMonitor& monitor() const noexcept { return monitor_; }
  const hal::SimArm<Scalar, kJoints>& arm() const noexcept { return arm_; }

  /// The end-of-run report on the board console. Returns the number of findings that make the
  /// run a failure (limit exceeded, arm clamped, configuration refused).
  int report() const noexcept {
    int bad = 0;
    const Task& t = made_.value;
    say("controller: board ");
    say(lieact_board_name());
    say(", robot ");
    say(t.config().model.name);
    say(", period ");
    num_fixed(static_cast<double>(opt_.period_ns) * 1e-6, 3);
    say(" ms\n");
    if (!made_.ok()) {
      say("controller: configuration refused: ");
      say(control::to_string(made_.error));
      say("\n");
      return 1;
    }
    report::task_link_loop(t, link_.counters(), loop_);
    timing("link_ns", link_time_);  // the link's share of a cycle: poll (and open) + publish (and seal)
    ratio("limit_ratio_velocity", monitor_.velocity_ratio(), bad);
    ratio("limit_ratio_acceleration", monitor_.acceleration_ratio(), bad);
    ratio("limit_ratio_jerk", monitor_.jerk_ratio(), bad);
    kv("limit_worst_at_setpoint", monitor_.worst_at());
    kv("limit_worst_time_ns", static_cast<std::uint64_t>(monitor_.worst_time()));
    say("min_position_margin_rad: ");
    num_fixed(monitor_.min_margin(), 4);
    say("\n");
    if (monitor_.min_margin() < 0) ++bad;
    kv("arm_clamped_commands", arm_.clamped_commands());
    if (arm_.clamped_commands() != 0) ++bad;
    say(bad == 0 ? "controller: limits respected\n" : "controller: LIMITS EXCEEDED\n");
    return bad;
  }

 private:
  /// Fixed-point decimal without floating-point formatting support.
  static void num_fixed(double v, int decimals) noexcept {
    if (v < 0) {
      say("-");
      v = -v;
    }
    std::uint64_t scale = 1;
    for (int i = 0; i < decimals; ++i) scale *= 10u;
    const auto whole = static_cast<std::uint64_t>(v);
    auto frac = static_cast<std::uint64_t>((v - static_cast<double>(whole)) * static_cast<double>(scale) + 0.5);
    std::uint64_t w = whole;
    if (frac >= scale) {
      frac -= scale;
      ++w;
    }
    num_u(w);
    say(".");
    char b[24];
    fmt::put_u64(b, sizeof b, frac);
    std::size_t n = 0;
    while (b[n] != '\0') ++n;
    for (int i = static_cast<int>(n); i < decimals; ++i) say("0");
    say(b);
  }
  static void ratio(const char* k, double r, int& bad) noexcept {
    say(k);
    say(": ");
    num_fixed(r, 4);
    // Set-points are float: allow rounding of the finite differences (1e-3 of the limit).
    if (r > 1.001) {
      say(" EXCEEDED");
      ++bad;
    }
    say("\n");
  }

  hal::Clock& clock_;
  NodeOptions opt_;
  Result<Task, control::ConfigError> made_;
  hal::SimArm<Scalar, kJoints> arm_;
  hal::SimGripper gripper_;
  hal::RobotArm<Scalar, kJoints>* external_ = nullptr;
  hal::ControlLoop<Scalar, kJoints> loop_;
  hal::WireLink<Scalar, Task> link_;
  LimitMonitor monitor_;
  control::TimingStats<> link_time_;
  SE3<Scalar> center_{};
  bool have_center_ = false;
  std::uint32_t status_phase_ = 0;
  Scalar phase_ = Scalar(0);
};

}  // namespace lieact::app
