#pragma once
// FrameDevice: raw Ethernet frames between a network stack (hal/ipv4, hal/lwip) and a MAC
// driver (the LAN9118 of the mps2 boards), and the static IPv4 settings of one interface.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

/// Raw Ethernet frames without the FCS. Control-task context.
/// - send_frame(f, n): Ok when the whole frame was handed to the MAC; WouldBlock when its
///   transmit buffer is full (the frame is dropped, as a busy wire would).
/// - receive_frame(buf, cap, n): Ok with one frame in buf[0..n); WouldBlock when none waits;
///   Overflow when the next frame is larger than cap (it is dropped).
class FrameDevice {
 public:
  virtual HalStatus send_frame(const std::uint8_t* frame, std::size_t n) noexcept = 0;
  virtual HalStatus receive_frame(std::uint8_t* buf, std::size_t cap, std::size_t& n) noexcept = 0;

 protected:
  FrameDevice() = default;
  FrameDevice(const FrameDevice&) = default;
  FrameDevice& operator=(const FrameDevice&) = default;
  ~FrameDevice() = default;
};

/// One interface's static IPv4 settings, addresses in host byte order (gateway 0: none, only
/// the interface's own subnet is reachable).
struct NetConfig {
  std::uint32_t address = 0;
  std::uint32_t netmask = 0xFFFFFF00u;
  std::uint32_t gateway = 0;
  std::array<std::uint8_t, 6> mac{};
};

}  // namespace lieact::hal
