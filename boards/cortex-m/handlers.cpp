// Default system handlers. Boards or applications override the weak ones (SysTick for the
// cycle counter, SVC/PendSV for a scheduler).
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>

#include <cstdint>

extern "C" void lieact_fault_entry();

extern "C" __attribute__((weak)) void lieact_svc_handler() { lieact_fault_entry(); }
extern "C" __attribute__((weak)) void lieact_pendsv_handler() { lieact_fault_entry(); }
extern "C" __attribute__((weak)) void lieact_systick_handler() {}
extern "C" void lieact_unexpected_irq() {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  char buf[16];
  lieact::board::write("\n*** FAULT: unexpected interrupt, exception ");
  lieact::fmt::put_u64(buf, sizeof buf, ipsr & 0x1FFu);
  lieact::board::write(buf);
  lieact::board::write("\n");
  lieact_board_exit(lieact::board::kFatalExitCode);
}
