#pragma once
// The LAN9118 driver (lieact/board/lan9118.hpp) as a network stack's frame device (hal/ipv4
// on the production MXT images, hal/lwip on the others): what the MPS2 images on Ethernet
// share (the MXT images, mxt_board.hpp; the controller image's link=udp, controller_mps2.cpp).
// Allocation-free.
#include <cstddef>
#include <cstdint>
#include <lieact/hal/frame_device.hpp>

namespace lieact::app {

template <class Nic>
class Lan9118Device final : public hal::FrameDevice {
 public:
  explicit Lan9118Device(Nic& n) noexcept : n_(n) {}
  hal::HalStatus send_frame(const std::uint8_t* f, std::size_t n) noexcept override { return n_.send(f, n); }
  hal::HalStatus receive_frame(std::uint8_t* b, std::size_t cap, std::size_t& n) noexcept override {
    return n_.receive(b, cap, n);
  }

 private:
  Nic& n_;
};

}  // namespace lieact::app
