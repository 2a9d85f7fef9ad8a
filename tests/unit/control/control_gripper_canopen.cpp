/// The control task fed by CanOpenGripper (the CiA 402 node simulator on the in-memory bus):
/// each gripper fault reaches the task as a GripperTransition into Fault carrying the fault
/// code with its reason (kind << 24 | detail); the arm keeps its state and the status reports
/// the gripper fault bit (docs/gripper.md, fault table).
#include "../hal/canopen_support.hpp"
#include "control_support.hpp"

using namespace lieact;
using namespace lieact::control_test;
namespace co = lieact::test_canopen;

namespace {

struct Rig {
  Task<double>& task = fresh_task<double>(ur5_config<double>());
  control_test::Bench<double> arm{task};
  co::Bench can{};
  std::uint32_t fault_event = 0;  ///< gripper_fault of the last GripperTransition into Fault
  int fault_events = 0;

  void cycle() {
    hal::GripperStatus st{};
    const hal::HalStatus p = can.gripper.poll(can.advance(co::Bench::kCycle), st);
    arm.gripper.valid = p == hal::HalStatus::Ok;
    arm.gripper.state = static_cast<GripperDeviceState>(st.state);
    arm.gripper.width_um = st.width;
    arm.gripper.force_mN = st.force;
    arm.gripper.fault_code = st.fault_code;
    const CycleOutput<double, 6>& out = arm.cycle();
    switch (out.gripper.action) {  // as ControlLoop::send_gripper does
      case GripperAction::Open: (void)can.gripper.open(); break;
      case GripperAction::Close: (void)can.gripper.close(); break;
      case GripperAction::Move: (void)can.gripper.move_to(out.gripper.width_um, out.gripper.speed_um_s); break;
      case GripperAction::Grip: (void)can.gripper.grip(out.gripper.width_um, out.gripper.force_mN); break;
      case GripperAction::Reset: (void)can.gripper.reset(); break;
      case GripperAction::None: break;
    }
    for (std::uint32_t i = 0; i < out.event_count; ++i) {
      const Event& e = out.events[i];
      if (e.kind == EventKind::GripperTransition && e.gripper_to == GripperPhase::Fault) {
        fault_event = e.gripper_fault;
        ++fault_events;
      }
    }
  }
  bool run_until_fault(int n) {
    for (int k = 0; k < n && fault_events == 0; ++k) cycle();
    return fault_events == 1;
  }
};

template <typename Inject>
void fault_reaches_task(hal::canopen::FaultKind kind, bool ready_first, Inject inject) {
  Rig r;
  LIEACT_CHECK(r.can.gripper.start() == hal::HalStatus::Ok);
  if (ready_first) {
    for (int k = 0; k < 120; ++k) r.cycle();
    LIEACT_CHECK(r.can.gripper.phase() == hal::canopen::CanOpenGripper::Phase::Ready);
    LIEACT_CHECK(r.task.gripper_phase() == GripperPhase::Idle);
  }
  const State before = r.task.state();
  inject(r.can);
  LIEACT_CHECK(r.run_until_fault(80));
  LIEACT_CHECK(static_cast<hal::canopen::FaultKind>(r.fault_event >> 24) == kind);
  LIEACT_CHECK(r.task.gripper_phase() == GripperPhase::Fault);
  LIEACT_CHECK(r.task.state() == before);  // the arm keeps its behaviour
  LIEACT_CHECK((r.arm.out->status.faults & wire::fault::kGripper) != 0u);
}

}  // namespace

LIEACT_TEST(control_gripper_canopen_faults_reach_task) {
  using hal::canopen::FaultKind;
  fault_reaches_task(FaultKind::Emcy, true, [](co::Bench& b) { b.node.inject_fault(0x2310); });
  fault_reaches_task(FaultKind::HeartbeatLost, true, [](co::Bench& b) { b.node.set_heartbeat(false); });
  fault_reaches_task(FaultKind::BusOff, true, [](co::Bench& b) { b.net.endpoint(0).inject_bus_off(); });
  fault_reaches_task(FaultKind::SdoAbort, false, [](co::Bench& b) { b.node.abort_next_sdo(0x08000022); });
  fault_reaches_task(FaultKind::FollowingError, true, [](co::Bench& b) {
    b.node.inject_following_error();
    (void)b.gripper.move_to(20'000, 100'000);
  });
  fault_reaches_task(FaultKind::CommandRefused, true, [](co::Bench& b) {
    b.node.refuse_commands(true);
    (void)b.gripper.move_to(20'000, 100'000);
  });
}

LIEACT_TEST(control_gripper_canopen_reset_command_clears_the_fault) {
  // The Reset command reaches the gripper in the cycle its status still says Fault: the task
  // must not latch that stale Fault again (found by the CAN VM HIL).
  Rig r;
  LIEACT_CHECK(r.can.gripper.start() == hal::HalStatus::Ok);
  for (int k = 0; k < 120; ++k) r.cycle();
  r.can.node.inject_fault(0x2310);
  LIEACT_CHECK(r.run_until_fault(20));
  LIEACT_CHECK(r.task.push_command(simple<double>(wire::CommandKind::Reset, r.arm.now)));
  for (int k = 0; k < 40; ++k) r.cycle();
  LIEACT_CHECK(r.task.gripper_phase() == GripperPhase::Idle);
  LIEACT_CHECK(r.can.gripper.phase() == hal::canopen::CanOpenGripper::Phase::Ready);
  LIEACT_CHECK(r.fault_events == 1);
  LIEACT_CHECK((r.arm.out->status.faults & wire::fault::kGripper) == 0u);
}
