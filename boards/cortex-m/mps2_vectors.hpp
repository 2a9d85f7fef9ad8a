#pragma once
/// Vector table of the MPS2 boards (AN385, AN386): the common table plus the CMSDK UART0..2
/// receive and transmit lines and the LAN9118 Ethernet line (lan9118.cpp). The UART entries are weak and report an unexpected interrupt
/// unless the image links the CmsdkUart driver (cmsdk_uart.cpp defines them), so images that
/// use no UART are unchanged. Include from exactly one translation unit (the board's).

#include <lieact/board/mps2.hpp>

#include "vectors.hpp"

#define LIEACT_MPS2_WEAK_IRQ(name) \
  extern "C" __attribute__((weak)) void name() { lieact_unexpected_irq(); }
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart0_rx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart0_tx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart1_rx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart1_tx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart2_rx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_uart2_tx_irq)
LIEACT_MPS2_WEAK_IRQ(lieact_mps2_eth_irq)
#undef LIEACT_MPS2_WEAK_IRQ

namespace lieact::board {

constexpr VectorTable<mps2::kDeviceIrqs> make_mps2_vector_table() {
  VectorTable<mps2::kDeviceIrqs> t = make_vector_table<mps2::kDeviceIrqs>();
  t.device[mps2::kUart[0].rx_irq] = lieact_mps2_uart0_rx_irq;
  t.device[mps2::kUart[0].tx_irq] = lieact_mps2_uart0_tx_irq;
  t.device[mps2::kUart[1].rx_irq] = lieact_mps2_uart1_rx_irq;
  t.device[mps2::kUart[1].tx_irq] = lieact_mps2_uart1_tx_irq;
  t.device[mps2::kUart[2].rx_irq] = lieact_mps2_uart2_rx_irq;
  t.device[mps2::kUart[2].tx_irq] = lieact_mps2_uart2_tx_irq;
  t.device[mps2::kEthIrq] = lieact_mps2_eth_irq;
  return t;
}

}  // namespace lieact::board
