/// ControlLoop (hal/control_loop.hpp) against small fakes of Clock, RobotArm and Gripper.
#include <lieact/hal/control_loop.hpp>

#include "control_support.hpp"

using namespace lieact;
using namespace lieact::control;
using namespace lieact::control_test;
using hal::HalStatus;

namespace {

using Vec = JointVector<double, 6>;

/// Manual clock: each now() costs `cost` ns (simulated work), wait_until jumps to the deadline.
struct FakeClock final : hal::Clock {
  mutable TimeNs t = 1000000000;
  TimeNs cost = 0;
  TimeNs now() const noexcept override {
    const TimeNs r = t;
    t += cost;
    return r;
  }
  HalStatus wait_until(TimeNs d) noexcept override {
    if (!time_valid(d)) return HalStatus::BadArgument;
    if (d > t) t = d;
    return HalStatus::Ok;
  }
};

/// Ideal arm: the sample of a cycle is the previous set-point; `link` false = LinkDown.
struct FakeArm final : hal::RobotArm<double, 6> {
  bool started = false;
  bool link = true;
  std::uint32_t fault = 0;
  Vec q;
  std::uint32_t seq = 0;
  std::uint32_t commands = 0;
  explicit FakeArm(const Vec& q0) : q(q0) {}
  HalStatus start() noexcept override {
    started = true;
    return HalStatus::Ok;
  }
  void stop() noexcept override { started = false; }
  hal::LinkState state() const noexcept override {
    return !started ? hal::LinkState::Down : (link ? hal::LinkState::Up : hal::LinkState::Lost);
  }
  HalStatus read_feedback(hal::JointFeedback<double, 6>& out) noexcept override {
    if (!started) return HalStatus::NotStarted;
    if (!link) return HalStatus::LinkDown;
    out.q = q;
    out.qd.setZero();
    out.sequence = ++seq;
    out.time = static_cast<TimeNs>(seq) * 1000;  // a new stamp per sample (else: frozen feedback)
    out.fault_code = fault;
    return fault != 0u ? HalStatus::Fault : HalStatus::Ok;
  }
  HalStatus command(const Vector& qc, TimeNs) noexcept override {
    if (!started) return HalStatus::NotStarted;
    if (!qc.allFinite()) return HalStatus::BadArgument;
    ++commands;
    q = qc;
    return HalStatus::Ok;
  }
};

struct FakeGripper final : hal::Gripper {
  bool started = false;
  hal::GripperStatus status{hal::GripperState::Idle, 80000, 0, 0, 0};
  int grips = 0;
  int resets = 0;
  hal::Micrometres last_width = 0;
  hal::Millinewtons last_force = 0;
  HalStatus start() noexcept override {
    started = true;
    return HalStatus::Ok;
  }
  void stop() noexcept override { started = false; }
  hal::RunState run_state() const noexcept override {
    return started ? hal::RunState::Started : hal::RunState::Stopped;
  }
  hal::GripperLimits limits() const noexcept override { return {0, 85000, 150000, 100000}; }
  HalStatus open() noexcept override { return HalStatus::Ok; }
  HalStatus close() noexcept override { return HalStatus::Ok; }
  HalStatus move_to(hal::Micrometres, hal::MicrometresPerS) noexcept override { return HalStatus::Ok; }
  HalStatus grip(hal::Micrometres w, hal::Millinewtons f) noexcept override {
    ++grips;
    last_width = w;
    last_force = f;
    status.state = hal::GripperState::Moving;
    return HalStatus::Ok;
  }
  HalStatus reset() noexcept override {
    ++resets;
    return HalStatus::Ok;
  }
  HalStatus poll(TimeNs now, hal::GripperStatus& out) noexcept override {
    if (!started) return HalStatus::NotStarted;
    status.time = now;
    out = status;
    return HalStatus::Ok;
  }
};

}  // namespace

LIEACT_TEST(control_loop_runs_cycles_and_commands_the_arm) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& task = fresh_task(cfg);
  FakeClock clock;
  FakeArm arm(cfg.model.ready);
  FakeGripper gripper;
  hal::ControlLoop<double, 6> loop(clock, arm, gripper, task);
  LIEACT_CHECK(loop.start() == HalStatus::Ok);
  loop.run(10);
  LIEACT_CHECK(task.synced());
  LIEACT_CHECK(arm.commands == 10u);
  LIEACT_CHECK(loop.execution().count() == 10u);
  LIEACT_CHECK(loop.jitter().max() == 0);
  LIEACT_CHECK(loop.errors().command == 0u);
  const SE3<double> t0 = cfg.model.chain.forward_tool(arm.q);
  LIEACT_CHECK(task.push_command(absolute(shifted(t0, 0.05, 0.0, 0.0), clock.now())));
  loop.run(400);
  LIEACT_CHECK(task.state() == State::Holding);
  const SE3<double> t1 = cfg.model.chain.forward_tool(arm.q);
  LIEACT_CHECK_NEAR((t1.translation() - t0.translation()).norm(), 0.05, 1e-9);
  LIEACT_CHECK(loop.errors().missed_deadlines == 0u);
}

LIEACT_TEST(control_loop_measures_overruns_with_the_clock) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  cfg.overrun_stop_count = 3;
  Task<double>& task = fresh_task(cfg);
  FakeClock clock;
  FakeArm arm(cfg.model.ready);
  FakeGripper gripper;
  hal::ControlLoop<double, 6> loop(clock, arm, gripper, task);
  LIEACT_CHECK(loop.start() == HalStatus::Ok);
  loop.run(5);
  LIEACT_CHECK(task.counters().overruns == 0u);
  // Each cycle now takes 2 clock reads of 3 ms: 3 ms of execution (budget 4 ms) is fine...
  clock.cost = 3000000;
  loop.run(3);
  LIEACT_CHECK(loop.execution().overruns() == 0u);
  // ... 5 ms is not: counted by the loop's statistics and by the task, which stops after 3.
  clock.cost = 5000000;
  loop.run(5);
  lieact::test::print_u64("loop: execution p50 (ns)", static_cast<std::uint64_t>(loop.execution().p50()));
  lieact::test::print_u64("loop: execution max (ns)", static_cast<std::uint64_t>(loop.execution().max()));
  LIEACT_CHECK(loop.execution().overruns() == 5u);
  LIEACT_CHECK(task.counters().long_cycles >= 3u);
  LIEACT_CHECK(task.state() == State::ProtectiveStop);
  LIEACT_CHECK(task.reason() == Reason::LateCycle);
  LIEACT_CHECK(loop.errors().missed_deadlines > 0u);
}

LIEACT_TEST(control_loop_lost_link_and_drive_fault) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& task = fresh_task(cfg);
  FakeClock clock;
  FakeArm arm(cfg.model.ready);
  FakeGripper gripper;
  hal::ControlLoop<double, 6> loop(clock, arm, gripper, task);
  LIEACT_CHECK(loop.start() == HalStatus::Ok);
  loop.run(3);
  arm.link = false;
  loop.run(static_cast<std::uint32_t>(cfg.watchdog_ns / cfg.period_ns) + 2);
  LIEACT_CHECK(task.state() == State::Fault);
  LIEACT_CHECK(task.reason() == Reason::LostFeedback);
  LIEACT_CHECK(loop.errors().feedback > 0u);
  arm.link = true;
  loop.run(1);
  LIEACT_CHECK(task.push_command(simple<double>(wire::CommandKind::Reset, clock.now())));
  loop.run(1);
  LIEACT_CHECK(task.state() == State::Idle);
  arm.fault = 7;
  loop.run(1);
  LIEACT_CHECK(task.state() == State::Fault);
  LIEACT_CHECK(task.reason() == Reason::DriveFault);
}

LIEACT_TEST(control_loop_gripper_requests_in_device_units) {
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& task = fresh_task(cfg);
  FakeClock clock;
  FakeArm arm(cfg.model.ready);
  FakeGripper gripper;
  hal::ControlLoop<double, 6> loop(clock, arm, gripper, task);
  LIEACT_CHECK(loop.start() == HalStatus::Ok);
  loop.run(2);
  wire::Command<double> g = simple<double>(wire::CommandKind::Gripper, clock.now());
  g.gripper_width = 0.025;
  g.gripper_force = 12.5;
  LIEACT_CHECK(task.push_command(g));
  loop.run(1);
  LIEACT_CHECK(gripper.grips == 1);
  LIEACT_CHECK(gripper.last_width == 25000);
  LIEACT_CHECK(gripper.last_force == 12500);
  loop.run(1);
  LIEACT_CHECK(task.gripper_phase() == GripperPhase::Moving);
  gripper.status.state = hal::GripperState::Fault;
  loop.run(1);
  LIEACT_CHECK(task.gripper_phase() == GripperPhase::Fault);
  gripper.status.state = hal::GripperState::Idle;
  LIEACT_CHECK(task.push_command(simple<double>(wire::CommandKind::Reset, clock.now())));
  loop.run(1);
  LIEACT_CHECK(gripper.resets == 1);
  LIEACT_CHECK(task.gripper_phase() == GripperPhase::Idle);
}
