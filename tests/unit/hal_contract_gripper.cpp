/// Gripper contract on SimGripper (the CiA 402 node over CAN joins here when it lands).
#include <lieact/hal/sim/sim_gripper.hpp>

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

}  // namespace

LIEACT_GRIPPER_CONTRACT(hal_gripper_sim, SimGripperFixture)
