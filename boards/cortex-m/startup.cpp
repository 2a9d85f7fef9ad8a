// Reset handler and C++ runtime start for the Cortex-M boards: copy .data, zero .bss, enable
// the FPU where present (before any floating-point instruction), trap unaligned/divide-by-zero
// and enable the configurable faults so they are reported as what they are, run static
// constructors, call main and exit through the board.
#include <lieact/board/board.hpp>

#include <cstdint>

extern "C" {
extern std::uint32_t __data_load;
extern std::uint32_t __data_start;
extern std::uint32_t __data_end;
extern std::uint32_t __bss_start;
extern std::uint32_t __bss_end;
using InitFn = void (*)();
extern InitFn __preinit_array_start[];
extern InitFn __preinit_array_end[];
extern InitFn __init_array_start[];
extern InitFn __init_array_end[];

// The application's main, reached under another name (C++ forbids calling main).
int lieact_application_main() asm("main");

// -nostartfiles leaves these undefined; nothing registers with them in lieact images.
void _init() {}
void _fini() {}
void* __dso_handle = nullptr;
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }
}

namespace {
volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
constexpr std::uint32_t kCPACR = 0xE000ED88u;
constexpr std::uint32_t kCCR = 0xE000ED14u;
constexpr std::uint32_t kSHCSR = 0xE000ED24u;
}  // namespace

extern "C" [[noreturn]] __attribute__((used)) void lieact_reset_handler() {
#if defined(__ARM_FP)
  reg(kCPACR) = reg(kCPACR) | (0xFu << 20);  // CP10, CP11 full access
  asm volatile("dsb\n\tisb" ::: "memory");
#endif
  reg(kCCR) = reg(kCCR) | (1u << 4);                            // DIV_0_TRP
  reg(kSHCSR) = reg(kSHCSR) | (1u << 16) | (1u << 17) | (1u << 18);  // MemManage, BusFault, UsageFault

  const std::uint32_t* src = &__data_load;
  for (std::uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0u;

  for (InitFn* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (InitFn* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  lieact_board_exit(lieact_application_main());
}
