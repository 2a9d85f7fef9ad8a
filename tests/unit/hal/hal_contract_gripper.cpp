/// Gripper contract on SimGripper and on CanOpenGripper driving the CiA 402 node simulator
/// over the in-memory CAN bus.
#include <lieact/hal/sim/sim_gripper.hpp>

#include "canopen_support.hpp"

#include "hal_contract/gripper.hpp"

namespace {

struct SimGripperFixture {
  static constexpr const char* kName = "SimGripper";
  lieact::hal::SimGripper g{};
  lieact::TimeNs now = 0;
  lieact::hal::Gripper& gripper() { return g; }
  lieact::TimeNs advance(lieact::TimeNs dt) { return now += dt; }
  bool place_object(lieact::hal::Micrometres w) {
    g.place_object(w);
    return true;
  }
  bool inject_fault() {
    g.inject_fault(0x7);
    return true;
  }
};

/// The whole CANopen path: start-up script, homing, profile position, EMCY -> Fault.
struct CanOpenGripperFixture {
  static constexpr const char* kName = "CanOpenGripper";
  lieact::test_canopen::Bench b{};
  lieact::hal::Gripper& gripper() { return b.gripper; }
  lieact::TimeNs advance(lieact::TimeNs dt) { return b.advance(dt); }
  bool place_object(lieact::hal::Micrometres w) {
    b.node.place_object(w);
    return true;
  }
  bool inject_fault() {
    b.node.inject_fault(0xFF01);
    return true;
  }
};

}  // namespace

LIEACT_GRIPPER_CONTRACT(hal_gripper_sim, SimGripperFixture)
LIEACT_GRIPPER_CONTRACT(hal_gripper_canopen, CanOpenGripperFixture)
