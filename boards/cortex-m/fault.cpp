// Fault and assert reporting for the Cortex-M boards. A fault prints which exception fired,
// the decoded fault status bits, the fault address where valid and the stacked registers, then
// exits with lieact::board::kFatalExitCode. A failed assert (lieact's, Eigen's, newlib's
// __assert_func) prints the expression and location and exits the same way. No printf, no heap.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>

#include <cstdint>

namespace {

volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }

void put(const char* s) { lieact::board::write(s); }

void put_hex(const char* label, std::uint32_t v) {
  char buf[16];
  put(label);
  lieact::fmt::put_hex32(buf, sizeof buf, v);
  put(buf);
}

/// The CFSR's bit names by bit number, each ended by a 0 (an empty name: a reserved bit),
/// bits 0..25 (the manual's MMFSR, BFSR and UFSR): one string, no table of pointers.
constexpr char kCfsrNames[] =
    "IACCVIOL\0DACCVIOL\0\0MUNSTKERR\0MSTKERR\0MLSPERR\0\0MMARVALID\0"
    "IBUSERR\0PRECISERR\0IMPRECISERR\0UNSTKERR\0STKERR\0LSPERR\0\0BFARVALID\0"
    "UNDEFINSTR\0INVSTATE\0INVPC\0NOCP\0\0\0\0\0UNALIGNED\0DIVBYZERO";

/// The names of the exception frame's eight words, each ended by a 0.
constexpr char kFrameNames[] = "R0\0R1\0R2\0R3\0R12\0LR\0PC\0xPSR";

/// The name after `name` in one of the 0-separated name strings above.
const char* next_name(const char* name) {
  while (*name != 0) ++name;
  return name + 1;
}

const char* exception_name(std::uint32_t ipsr) {
  switch (ipsr & 0x1FFu) {
    case 2: return "NMI";
    case 3: return "HardFault";
    case 4: return "MemManage";
    case 5: return "BusFault";
    case 6: return "UsageFault";
    default: return "unexpected exception";
  }
}

}  // namespace

extern "C" [[noreturn]] __attribute__((used)) void lieact_fault_report(const std::uint32_t* frame, std::uint32_t exc_return) {
  std::uint32_t ipsr;
  asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const std::uint32_t cfsr = reg(0xE000ED28u);
  const std::uint32_t hfsr = reg(0xE000ED2Cu);
  put("\n*** FAULT: ");
  put(exception_name(ipsr));
  put_hex(" (exception ", ipsr & 0x1FFu);
  put(")\n  CFSR");
  put_hex(" = ", cfsr);
  put(":");
  const char* name = kCfsrNames;
  for (std::uint32_t bit = 0; bit < 26; ++bit, name = next_name(name)) {
    if (*name != 0 && (cfsr & (1u << bit)) != 0u) {
      put(" ");
      put(name);
    }
  }
  put_hex("\n  HFSR = ", hfsr);
  if ((hfsr & (1u << 30)) != 0u) put(" FORCED");
  if ((hfsr & (1u << 1)) != 0u) put(" VECTTBL");
  if ((cfsr & (1u << 7)) != 0u) put_hex("\n  MMFAR = ", reg(0xE000ED34u));
  if ((cfsr & (1u << 15)) != 0u) put_hex("\n  BFAR = ", reg(0xE000ED38u));
  // The stacked frame in its order (R0 R1 R2 R3 R12, then LR PC xPSR on a line of their own).
  const char* reg_name = kFrameNames;
  for (std::uint32_t i = 0; i < 8; ++i, reg_name = next_name(reg_name)) {
    put(i == 0 || i == 5 ? "\n  " : "  ");
    put(reg_name);
    put_hex(" = ", frame[i]);
  }
  put_hex("\n  EXC_RETURN = ", exc_return);
  put("\n");
  lieact_board_exit(lieact::board::kFatalExitCode);
}

/// Entry for HardFault, MemManage, BusFault, UsageFault and NMI: pass the stacked frame of the
/// interrupted context (MSP or PSP, from EXC_RETURN bit 2) to the reporter.
extern "C" __attribute__((naked, used)) void lieact_fault_entry() {
  asm volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mov r1, lr\n\t"
      "b lieact_fault_report\n\t");
}

extern "C" [[noreturn]] void lieact_assert_failed(const char* expr, const char* file, int line) {
  char buf[24];
  put("\n*** ASSERT FAILED: ");
  put(expr != nullptr ? expr : "?");
  put("\n  at ");
  put(file != nullptr ? file : "?");
  put(":");
  lieact::fmt::put_i64(buf, sizeof buf, line);
  put(buf);
  put("\n");
  lieact_board_exit(lieact::board::kFatalExitCode);
}

/// newlib's assert() lands here; route it to the same handler.
extern "C" [[noreturn]] void __assert_func(const char* file, int line, const char*, const char* expr) {
  lieact_assert_failed(expr, file, line);
}
