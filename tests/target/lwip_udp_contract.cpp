/// DatagramSocket contract on lwip::UdpSocket (hal/lwip) over the LAN9118 with its PHY in
/// loopback under QEMU: both sockets live on the board's one address, so every datagram goes
/// through lwIP's UDP, IPv4 and ARP (the board resolves its own address) and the Ethernet
/// driver and comes back. No network needed.
#include <lieact/board/lan9118.hpp>
#include <lieact/hal/lwip/lwip_stack.hpp>
#include <lieact/hal/sim/sim_clock.hpp>

#include "hal_contract/datagram.hpp"

namespace {

using lieact::hal::HalStatus;
namespace lw = lieact::hal::lwip;

constexpr std::uint32_t kIp = 0x0A000002u;  // 10.0.0.2

class Nic final : public lw::FrameDevice {
 public:
  HalStatus send_frame(const std::uint8_t* f, std::size_t n) noexcept override { return nic.send(f, n); }
  HalStatus receive_frame(std::uint8_t* b, std::size_t cap, std::size_t& n) noexcept override { return nic.receive(b, cap, n); }
  lieact::board::Lan9118 nic;
};

lw::Stack& stack() {
  static Nic dev;
  static lieact::hal::SimClock clock;
  static lw::Stack s;
  if (!s.started()) {
    const bool nic_ok = dev.nic.start({0x02, 0x00, 0x5E, 0x10, 0x00, 0x03}, true) == HalStatus::Ok;
    lw::NetConfig c;
    c.address = kIp;
    c.mac = dev.nic.mac();
    LIEACT_CHECK(nic_ok);
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::Ok);
  }
  return s;
}

struct LwipUdpFixture {
  static constexpr const char* kName = "lwip::UdpSocket (LAN9118 PHY loopback)";
  lw::UdpSocket sa{stack()};
  lw::UdpSocket sb{stack()};
  lieact::hal::DatagramSocket& a() { return sa; }
  lieact::hal::DatagramSocket& b() { return sb; }
  lieact::hal::Endpoint any_local() { return lieact::hal::Endpoint{kIp, 0}; }
  void settle() {
    for (int k = 0; k < 8; ++k) stack().poll();
  }
};

}  // namespace

LIEACT_DATAGRAM_CONTRACT(hal_datagram_lwip, LwipUdpFixture)
