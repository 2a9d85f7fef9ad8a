/// CanBus contract on the in-memory SimCanNetwork (SocketCAN joins here when it lands).
#include <lieact/hal/sim/sim_can.hpp>

#include "hal_contract/can.hpp"

namespace {

struct SimCanFixture {
  static constexpr const char* kName = "SimCanNetwork";
  static constexpr std::uint32_t kBitrate = 500'000;
  lieact::hal::SimCanNetwork<3, 8> net;
  lieact::TimeNs now = 0;
  lieact::hal::CanBus& bus() { return net.endpoint(0); }
  lieact::hal::CanBus& peer() { return net.endpoint(1); }
  void settle() {
    now += 100'000;
    (void)net.deliver(now);
  }
  bool inject_bus_off() {
    net.endpoint(0).inject_bus_off();
    return true;
  }
};

}  // namespace

LIEACT_CAN_CONTRACT(hal_can_sim, SimCanFixture)
