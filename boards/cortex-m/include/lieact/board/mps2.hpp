#pragma once
/// Memory map and interrupt numbers of the MPS2 FPGA images AN385 (Cortex-M3) and AN386
/// (Cortex-M4F) as QEMU 7.2 models them (hw/arm/mps2.c): both images share the peripheral
/// layout. The APB UARTs are CMSDK UARTs clocked by the 25 MHz system clock; each has its own
/// receive and transmit interrupt line (TX = RX + 1); the overflow lines of UART0..2 are ORed
/// into IRQ 12 (lieact's driver polls the overrun bit instead of using it).

#include <cstdint>

namespace lieact::board::mps2 {

inline constexpr std::uint32_t kSysClkHz = 25'000'000u;  ///< CPU, SysTick and APB clock

struct UartInfo {
  std::uintptr_t base;
  unsigned rx_irq;
  unsigned tx_irq;
};

inline constexpr unsigned kUartCount = 3;  ///< UART0..2 are wired in lieact's vector table
inline constexpr UartInfo kUart[kUartCount] = {
    {0x40004000u, 0u, 1u},
    {0x40005000u, 2u, 3u},
    {0x40006000u, 4u, 5u},
};
inline constexpr unsigned kUartOverflowIrq = 12u;
/// CMSDK APB timers (32-bit down counters at the APB clock; IRQ 8 and 9).
inline constexpr std::uintptr_t kTimer0Base = 0x40000000u;
inline constexpr std::uintptr_t kTimer1Base = 0x40001000u;
/// SMSC LAN9118 Ethernet controller (lan9118.hpp).
inline constexpr std::uintptr_t kEthBase = 0x40200000u;
inline constexpr unsigned kEthIrq = 13u;
inline constexpr unsigned kDeviceIrqs = 32u;

}  // namespace lieact::board::mps2
