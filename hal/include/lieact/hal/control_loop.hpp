#pragma once
// ControlLoop: the HAL glue of the control task. One run_cycle() reads the arm feedback and the
// gripper status, calls ControlTask::cycle(), sends the set-point and the gripper request, and
// measures the cycle with the clock (execution time and start jitter, TimingStats).
#include <cstdint>
#include <lieact/control/task.hpp>
#include <lieact/control/timing.hpp>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/gripper.hpp>
#include <lieact/hal/robot_arm.hpp>
#include <lieact/hal/status.hpp>
#include <lieact/util/divide.hpp>
#include <type_traits>

namespace lieact::hal {

static_assert(static_cast<int>(GripperState::Fault) == static_cast<int>(control::GripperDeviceState::Fault) &&
                  static_cast<int>(GripperState::Holding) == static_cast<int>(control::GripperDeviceState::Holding) &&
                  static_cast<int>(GripperState::Lost) == static_cast<int>(control::GripperDeviceState::Lost),
              "control::GripperDeviceState mirrors hal::GripperState");

/// Counters of HAL calls that did not return Ok (the task sees their effect through the
/// feedback flags; these say which call failed).
struct ControlLoopErrors {
  std::uint64_t feedback = 0;       ///< read_feedback: LinkDown, NotStarted, Fault, other
  std::uint64_t command = 0;        ///< arm.command not Ok
  std::uint64_t gripper_poll = 0;   ///< gripper.poll not Ok
  std::uint64_t gripper_request = 0;///< open/close/move_to/grip/reset not Ok
  std::uint64_t missed_deadlines = 0;  ///< periods skipped by wait_next() because it was late
};

/// Contract: control-task context only. start() starts arm and gripper and sets the first
/// deadline; run_cycle() does one cycle at once; wait_next() waits for the next period boundary
/// (absolute deadlines, so there is no drift; a cycle later than one whole period skips the
/// missed boundaries and counts them). The task's inbox is fed from another context.
/// P: the task's planning scalar (PlanFixed for control::FixedControlTask, else S).
/// Stats: the histogram of the two timing measures (a smaller one on a small image);
/// JitterStats: the start jitter's, when it differs (an image that reports only its maximum).
/// G = false: the loop of a task without a gripper (ControlTask's Gripper = false), built
/// without one: no gripper is started, polled or sent requests (the task never makes one).
template <typename S, int N, std::size_t C = 16, typename P = S, class Stats = control::TimingStats<>,
          class JitterStats = Stats, bool G = true>
class ControlLoop {
 public:
  using Task = control::ControlTask<S, N, C, P, G>;

  ControlLoop(Clock& clock, RobotArm<S, N>& arm, Gripper& gripper, Task& task) noexcept
    requires G
      : clock_(clock), arm_(arm), gripper_(&gripper), task_(task),
        exec_(task.config().cycle_budget_ns), jitter_(task.config().late_tolerance_ns) {}
  ControlLoop(Clock& clock, RobotArm<S, N>& arm, Task& task) noexcept
    requires(!G)
      : clock_(clock), arm_(arm), gripper_(), task_(task),
        exec_(task.config().cycle_budget_ns), jitter_(task.config().late_tolerance_ns) {}

  /// Starts the arm and the gripper (a gripper that cannot start is reported through its
  /// status; the arm is required). Ok, or the arm's start() error.
  HalStatus start() noexcept {
    const HalStatus a = arm_.start();
    if (a != HalStatus::Ok && a != HalStatus::AlreadyStarted) return a;
    if constexpr (G) {
      const HalStatus g = gripper_->start();
      if (g != HalStatus::Ok && g != HalStatus::AlreadyStarted) ++errors_.gripper_request;
    }
    deadline_ = clock_.now();
    return HalStatus::Ok;
  }
  void stop() noexcept {
    arm_.stop();
    if constexpr (G) gripper_->stop();
  }

  const control::CycleOutput<S, N>& run_cycle() noexcept {
    const TimeNs t0 = clock_.now();
    if (cycles_ > 0) jitter_.add(t0 - deadline_);
    control::CycleInput<S, N> in;
    in.now = t0;
    in.last_cycle_ns = last_exec_;

    JointFeedback<S, N> fb;
    const HalStatus fs = arm_.read_feedback(fb);
    if (fs == HalStatus::Ok || fs == HalStatus::Fault) {
      have_sample_ = true;
      last_ = fb;
      in.arm.fresh = true;
      if (fs == HalStatus::Fault && last_.fault_code == 0u) last_.fault_code = 0xFFFFFFFFu;
    } else if (fs != HalStatus::WouldBlock) {
      ++errors_.feedback;
    }
    if (fs == HalStatus::Fault) ++errors_.feedback;
    in.arm.valid = have_sample_;
    in.arm.time = last_.time;
    in.arm.sequence = last_.sequence;
    in.arm.q = last_.q;
    in.arm.qd = last_.qd;
    in.arm.fault_code = in.arm.fresh ? last_.fault_code : 0u;

    if constexpr (G) {
      GripperStatus gs;
      const HalStatus gp = gripper_->poll(t0, gs);
      if (gp == HalStatus::Ok) {
        in.gripper.valid = true;
        in.gripper.state = static_cast<control::GripperDeviceState>(gs.state);
        in.gripper.width_um = gs.width;
        in.gripper.force_mN = gs.force;
        in.gripper.fault_code = gs.fault_code;
      } else {
        ++errors_.gripper_poll;
      }
    }

    const control::CycleOutput<S, N>& out = task_.cycle(in);
    if (out.send_command && arm_.command(out.q_command, t0) != HalStatus::Ok) ++errors_.command;
    if constexpr (G) {
      if (send_gripper(out.gripper) != HalStatus::Ok) ++errors_.gripper_request;
    }

    const TimeNs t1 = clock_.now();
    last_exec_ = t1 - t0;
    exec_.add(last_exec_);
    ++cycles_;
    return out;
  }

  /// Waits for the next period boundary after the current deadline.
  HalStatus wait_next() noexcept {
    const TimeNs period = task_.config().period_ns;
    deadline_ += period;
    const TimeNs now = clock_.now();
    if (now - deadline_ >= period) {
      // (now - deadline_) / period, both > 0, without the C runtime's 64-bit divide.
      const TimeNs missed = static_cast<TimeNs>(
          util::udiv64(static_cast<std::uint64_t>(now - deadline_), static_cast<std::uint64_t>(period)).quot);
      errors_.missed_deadlines += static_cast<std::uint64_t>(missed);
      deadline_ += missed * period;
    }
    return clock_.wait_until(deadline_);
  }

  /// n cycles at the period (run_cycle + wait_next).
  void run(std::uint32_t n) noexcept {
    for (std::uint32_t i = 0; i < n; ++i) {
      run_cycle();
      static_cast<void>(wait_next());
    }
  }

  /// Execution time of run_cycle() (overrun threshold = the task's cycle budget).
  const Stats& execution() const noexcept { return exec_; }
  /// Start time minus the deadline (overrun threshold = the task's late tolerance).
  const JitterStats& jitter() const noexcept { return jitter_; }
  const ControlLoopErrors& errors() const noexcept { return errors_; }
  std::uint64_t cycles() const noexcept { return cycles_; }
  TimeNs deadline() const noexcept { return deadline_; }

 private:
  HalStatus send_gripper(const control::GripperRequest& r) noexcept
    requires G
  {
    switch (r.action) {
      case control::GripperAction::None: return HalStatus::Ok;
      case control::GripperAction::Open: return gripper_->open();
      case control::GripperAction::Close: return gripper_->close();
      case control::GripperAction::Move: return gripper_->move_to(r.width_um, r.speed_um_s);
      case control::GripperAction::Grip: return gripper_->grip(r.width_um, r.force_mN);
      case control::GripperAction::Reset: return gripper_->reset();
    }
    return HalStatus::BadArgument;
  }

  Clock& clock_;
  RobotArm<S, N>& arm_;
  struct NoGripper {};
  [[no_unique_address]] std::conditional_t<G, Gripper*, NoGripper> gripper_;  ///< none without a gripper
  Task& task_;
  Stats exec_;
  JitterStats jitter_;
  ControlLoopErrors errors_{};
  JointFeedback<S, N> last_{};
  bool have_sample_ = false;
  TimeNs last_exec_ = -1;
  TimeNs deadline_ = 0;
  std::uint64_t cycles_ = 0;
};

}  // namespace lieact::hal
