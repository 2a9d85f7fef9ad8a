/// SocketCanBus: the contract's error paths on any kernel, and the whole CanBus contract on
/// vcan0 where the kernel has CAN (this build machine has none: the HIL VM runs it there).
#include <lieact/hal/socketcan/socketcan.hpp>

#include <errno.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>
#include <linux/can.h>
#include <time.h>

#include "hal_contract/can.hpp"

using namespace lieact::hal;

namespace {

bool kernel_has_can() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  close(fd);
  return true;
}

struct SocketCanFixture {
  static constexpr const char* kName = "SocketCanBus(vcan0)";
  static constexpr std::uint32_t kBitrate = 500'000;
  SocketCanBus a{"vcan0"};
  SocketCanBus b{"vcan0"};
  CanBus& bus() { return a; }
  CanBus& peer() { return b; }
  void settle() {
    timespec ts{0, 1'000'000};
    nanosleep(&ts, nullptr);
  }
  bool inject_bus_off() { return false; }  // vcan has no controller
};

}  // namespace

LIEACT_TEST(hal_socketcan_error_paths) {
  SocketCanBus s("vcan0");
  CanFrame f{};
  f.id = 0x123;
  f.dlc = 1;
  LIEACT_CHECK(s.state() == BusState::Stopped);
  LIEACT_CHECK(s.send(f) == HalStatus::NotStarted && s.poll(f) == HalStatus::NotStarted);
  LIEACT_CHECK(s.start(0) == HalStatus::BadArgument);
  for (std::size_t k = 0; k < SocketCanBus::kMaxFilters; ++k) LIEACT_CHECK(s.set_filter(0x580, 0x780, false) == HalStatus::Ok);
  LIEACT_CHECK(s.set_filter(0x700, 0x780, false) == HalStatus::BadArgument);
  SocketCanBus missing("nosuchcan9");
  LIEACT_CHECK(missing.start(500'000) == HalStatus::IoError);
  LIEACT_CHECK(missing.last_errno() != 0);
  if (!kernel_has_can()) {
    LIEACT_CHECK(missing.last_errno() == EAFNOSUPPORT);
    lieact::test::print("  kernel without CAN (EAFNOSUPPORT): start() reports IoError\n");
  }
  s.stop();
  s.stop();
}

LIEACT_TEST(hal_can_socketcan_contract_on_vcan0) {
  if (!kernel_has_can() || if_nametoindex("vcan0") == 0) {
    return lieact::hal::contract::skip("SocketCanBus", "no vcan0 on this kernel (runs in the HIL VM)");
  }
  using C = lieact::hal::contract::CanContract<SocketCanFixture>;
  C::lifecycle();
  C::bad_frames();
  C::round_trip();
  C::transmit_full();
  C::receive_overflow();
  C::bus_off();
  C::stop_discards();
}
