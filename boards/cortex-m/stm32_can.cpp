// CAN1 of the STM32F405: clock, pins, interrupt entries and the driver instance. In a static
// library: images that never call can1() link none of it (the board's weak entries stay).
#include <lieact/board/stm32_can.hpp>

#include <new>

namespace lieact::board::stm32 {

namespace {

constexpr std::uintptr_t kRcc = 0x40023800u, kRccAhb1enr = kRcc + 0x30u, kRccApb1enr = kRcc + 0x40u;
constexpr std::uintptr_t kGpioB = 0x40020400u, kGpioModer = kGpioB + 0x00u, kGpioAfrh = kGpioB + 0x24u;
constexpr std::uint8_t kIrqPriority = 0x80;

alignas(Can1) unsigned char g_storage[sizeof(Can1)];
Can1Regs g_regs;
Can1* g_can1 = nullptr;

}  // namespace

Can1& can1(const hal::Clock& clock) noexcept {
  if (g_can1 != nullptr) return *g_can1;
  cortex_m::reg32(kRccAhb1enr) |= 1u << 1;   // GPIOB
  cortex_m::reg32(kRccApb1enr) |= 1u << 25;  // CAN1
  // PB8, PB9: alternate function (MODER = 10), AF9 = CAN1.
  cortex_m::reg32(kGpioModer) = (cortex_m::reg32(kGpioModer) & ~(0xFu << 16)) | (0xAu << 16);
  cortex_m::reg32(kGpioAfrh) = (cortex_m::reg32(kGpioAfrh) & ~0xFFu) | 0x99u;
  g_can1 = ::new (static_cast<void*>(g_storage)) Can1(g_regs, clock, kApb1Hz);
  for (unsigned irq : {kCan1TxIrq, kCan1Rx0Irq, kCan1Rx1Irq, kCan1SceIrq}) {
    cortex_m::nvic_set_priority(irq, kIrqPriority);
    cortex_m::nvic_clear_pending(irq);
    cortex_m::nvic_enable(irq);
  }
  return *g_can1;
}

}  // namespace lieact::board::stm32

using lieact::board::stm32::g_can1;

extern "C" void lieact_stm32_can1_tx_irq() {
  if (g_can1 != nullptr) g_can1->on_tx_interrupt();
}
extern "C" void lieact_stm32_can1_rx0_irq() {
  if (g_can1 != nullptr) g_can1->on_rx_interrupt(0);
}
extern "C" void lieact_stm32_can1_rx1_irq() {
  if (g_can1 != nullptr) g_can1->on_rx_interrupt(1);
}
extern "C" void lieact_stm32_can1_sce_irq() {
  if (g_can1 != nullptr) g_can1->on_status_interrupt();
}
