/// DatagramSocket contract: SimDatagramNetwork everywhere, UdpSocket on 127.0.0.1 (port 0)
/// on the host.
#include <lieact/hal/sim/sim_datagram.hpp>

#include "hal_contract/datagram.hpp"

#ifdef LIEACT_HAL_POSIX
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/posix/udp_socket.hpp>
#endif

namespace {

struct SimDatagramFixture {
  static constexpr const char* kName = "SimDatagramNetwork";
  lieact::hal::SimDatagramNetwork<2, 4> net;
  lieact::hal::DatagramSocket& a() { return net.socket(0); }
  lieact::hal::DatagramSocket& b() { return net.socket(1); }
  lieact::hal::Endpoint any_local() { return lieact::hal::Endpoint::loopback(0); }
  void settle() {}
};

}  // namespace

LIEACT_DATAGRAM_CONTRACT(hal_datagram_sim, SimDatagramFixture)

#ifdef LIEACT_HAL_POSIX
namespace {
struct UdpFixture {
  static constexpr const char* kName = "UdpSocket";
  lieact::hal::UdpSocket sa;
  lieact::hal::UdpSocket sb;
  lieact::hal::DatagramSocket& a() { return sa; }
  lieact::hal::DatagramSocket& b() { return sb; }
  lieact::hal::Endpoint any_local() { return lieact::hal::Endpoint::loopback(0); }
  void settle() { lieact::hal::posix_pause(100'000); }
};
}  // namespace
LIEACT_DATAGRAM_CONTRACT(hal_datagram_udp, UdpFixture)
#endif
