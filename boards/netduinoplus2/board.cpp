// Board netduinoplus2: STM32F405 (QEMU netduinoplus2): Cortex-M4F, 1 MiB flash, 128 KiB SRAM, 82 device interrupts.
#include <lieact/board/board.hpp>

#include "../cortex-m/vectors.hpp"

extern "C" const char* lieact_board_name(void) { return "netduinoplus2"; }

// CAN1 entries: weak, reporting an unexpected interrupt unless the image links the bxCAN
// driver (boards/cortex-m/stm32_can.cpp defines them).
#define LIEACT_STM32_WEAK_IRQ(name) \
  extern "C" __attribute__((weak)) void name() { lieact_unexpected_irq(); }
LIEACT_STM32_WEAK_IRQ(lieact_stm32_can1_tx_irq)
LIEACT_STM32_WEAK_IRQ(lieact_stm32_can1_rx0_irq)
LIEACT_STM32_WEAK_IRQ(lieact_stm32_can1_rx1_irq)
LIEACT_STM32_WEAK_IRQ(lieact_stm32_can1_sce_irq)
#undef LIEACT_STM32_WEAK_IRQ

namespace {

constexpr lieact::board::VectorTable<82> make_table() {
  lieact::board::VectorTable<82> t = lieact::board::make_vector_table<82>();
  t.device[19] = lieact_stm32_can1_tx_irq;   // CAN1_TX
  t.device[20] = lieact_stm32_can1_rx0_irq;  // CAN1_RX0
  t.device[21] = lieact_stm32_can1_rx1_irq;  // CAN1_RX1
  t.device[22] = lieact_stm32_can1_sce_irq;  // CAN1_SCE
  return t;
}

}  // namespace

__attribute__((section(".vectors"), used)) constexpr lieact::board::VectorTable<82> lieact_vector_table = make_table();
