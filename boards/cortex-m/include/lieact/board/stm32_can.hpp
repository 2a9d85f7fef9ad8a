#pragma once
/// CAN1 of the STM32F405 (netduinoplus2 board): the bxCAN driver on MMIO at 0x40006400, its
/// interrupt lines (CAN1_TX 19, CAN1_RX0 20, CAN1_RX1 21, CAN1_SCE 22) and the pins PB8 (RX) /
/// PB9 (TX) in alternate function 9. QEMU 7.2 does not emulate bxCAN: the driver is tested
/// against a register model on the host (tests/unit/hal/hal_bxcan.cpp); on QEMU this is compiled,
/// not run.
#include <lieact/board/cortex_m.hpp>
#include <lieact/hal/bxcan/bxcan.hpp>

#include <cstdint>

namespace lieact::board::stm32 {

inline constexpr std::uintptr_t kCan1Base = 0x40006400u;
inline constexpr unsigned kCan1TxIrq = 19, kCan1Rx0Irq = 20, kCan1Rx1Irq = 21, kCan1SceIrq = 22;
inline constexpr std::uint32_t kApb1Hz = 42'000'000u;  ///< APB1 at SYSCLK 168 MHz / 4

/// Register access of CAN1; lock()/unlock() mask its four interrupt lines.
struct Can1Regs {
  std::uint32_t read(std::uint32_t off) noexcept { return cortex_m::reg32(kCan1Base + off); }
  void write(std::uint32_t off, std::uint32_t v) noexcept { cortex_m::reg32(kCan1Base + off) = v; }
  void lock() noexcept {
    for (unsigned irq : {kCan1TxIrq, kCan1Rx0Irq, kCan1Rx1Irq, kCan1SceIrq}) cortex_m::nvic_disable(irq);
  }
  void unlock() noexcept {
    for (unsigned irq : {kCan1TxIrq, kCan1Rx0Irq, kCan1Rx1Irq, kCan1SceIrq}) cortex_m::nvic_enable(irq);
  }
};

using Can1 = hal::bxcan::BxCan<Can1Regs>;

/// The CAN1 driver (one instance; the first call enables the peripheral clock, sets up PB8/PB9
/// and the interrupt lines; later calls return the same object). Receive stamps use `clock`.
Can1& can1(const hal::Clock& clock) noexcept;

}  // namespace lieact::board::stm32
