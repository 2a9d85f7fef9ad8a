#pragma once
/// Vector table generator for the Cortex-M boards: the 16 system entries are common, each
/// board names how many device interrupts it has. Unused interrupts go to a handler that
/// reports them as faults (an interrupt nobody enabled is a bug).

#include <cstdint>

extern "C" {
extern std::uint32_t __stack_top;
void lieact_reset_handler();
void lieact_fault_entry();
void lieact_unexpected_irq();
void lieact_svc_handler();
void lieact_pendsv_handler();
void lieact_systick_handler();
}

namespace lieact::board {

using Vector = void (*)();

template <unsigned DeviceIrqs>
struct VectorTable {
  const void* initial_sp;
  Vector system[15];
  Vector device[DeviceIrqs];
};

template <unsigned DeviceIrqs>
constexpr VectorTable<DeviceIrqs> make_vector_table() {
  VectorTable<DeviceIrqs> t{};
  t.initial_sp = &__stack_top;
  t.system[0] = lieact_reset_handler;   // 1 Reset
  t.system[1] = lieact_fault_entry;     // 2 NMI
  t.system[2] = lieact_fault_entry;     // 3 HardFault
  t.system[3] = lieact_fault_entry;     // 4 MemManage
  t.system[4] = lieact_fault_entry;     // 5 BusFault
  t.system[5] = lieact_fault_entry;     // 6 UsageFault
  t.system[6] = nullptr;
  t.system[7] = nullptr;
  t.system[8] = nullptr;
  t.system[9] = nullptr;
  t.system[10] = lieact_svc_handler;     // 11 SVCall
  t.system[11] = lieact_unexpected_irq;  // 12 DebugMonitor
  t.system[12] = nullptr;
  t.system[13] = lieact_pendsv_handler;   // 14 PendSV
  t.system[14] = lieact_systick_handler;  // 15 SysTick
  for (unsigned i = 0; i < DeviceIrqs; ++i) t.device[i] = lieact_unexpected_irq;
  return t;
}

}  // namespace lieact::board
