#pragma once
// The LAN9118 driver (lieact/board/lan9118.hpp) as lwIP's frame device (hal/lwip): what the
// MPS2 images on Ethernet share (the MXT images, mxt_board.hpp; the controller image's
// link=udp, controller_mps2.cpp). Allocation-free.
#include <cstddef>
#include <cstdint>
#include <lieact/hal/lwip/lwip_stack.hpp>

namespace lieact::app {

template <class Nic>
class Lan9118Device final : public hal::lwip::FrameDevice {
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
