/// SerialPort contract on every backend: SimSerialLink everywhere, PtySerialPort (with an
/// FdSerialPort on the slave side as its peer) on the host.
#include <lieact/hal/sim/sim_serial.hpp>

#include "hal_contract/serial.hpp"

#ifdef LIEACT_HAL_POSIX
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/posix/serial.hpp>
#endif

namespace {

struct SimSerialFixture {
  static constexpr const char* kName = "SimSerialLink";
  static constexpr std::size_t kRxCapacity = 128;
  lieact::hal::SimSerialLink<128, 128> link;
  lieact::hal::SerialPort& port() { return link.a(); }
  lieact::hal::SerialPort& peer() { return link.b(); }
  void settle() { (void)link.transfer(); }
};

}  // namespace

LIEACT_SERIAL_CONTRACT(hal_serial_sim, SimSerialFixture)

#ifdef LIEACT_HAL_POSIX
namespace {
/// The pty master is the device under test; the peer opens the slave side by name once the
/// contract starts the master (a pty exists from construction, so open it right away).
struct PtySerialFixture {
  static constexpr const char* kName = "PtySerialPort";
  static constexpr std::size_t kRxCapacity = 0;  // the kernel applies flow control instead
  lieact::hal::PtySerialPort pty;
  lieact::hal::FdSerialPort slave{lieact::hal::FdSerialPort::open_path(pty.slave_name())};
  lieact::hal::SerialPort& port() { return pty; }
  lieact::hal::SerialPort& peer() { return slave; }
  void settle() { lieact::hal::posix_pause(200'000); }
};
}  // namespace
LIEACT_SERIAL_CONTRACT(hal_serial_pty, PtySerialFixture)

/// Same contract with the roles swapped: the slave fd is the device under test.
namespace {
struct FdSerialFixture {
  static constexpr const char* kName = "FdSerialPort";
  static constexpr std::size_t kRxCapacity = 0;
  lieact::hal::PtySerialPort pty;
  lieact::hal::FdSerialPort slave{lieact::hal::FdSerialPort::open_path(pty.slave_name())};
  lieact::hal::SerialPort& port() { return slave; }
  lieact::hal::SerialPort& peer() { return pty; }
  void settle() { lieact::hal::posix_pause(200'000); }
};
}  // namespace
LIEACT_SERIAL_CONTRACT(hal_serial_fd, FdSerialFixture)
#endif
