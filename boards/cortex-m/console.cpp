// Board console, exit and command line over semihosting (shared by the QEMU Cortex-M boards).
#include <lieact/board/board.hpp>

#include "semihosting.hpp"

extern "C" void lieact_board_write(const char* text, std::size_t n) {
  char chunk[129];
  while (n > 0) {
    std::size_t k = n < sizeof chunk - 1 ? n : sizeof chunk - 1;
    for (std::size_t i = 0; i < k; ++i) chunk[i] = text[i];
    chunk[k] = '\0';
    lieact::board::semihosting::call(lieact::board::semihosting::kWrite0, chunk);
    text += k;
    n -= k;
  }
}

extern "C" [[noreturn]] void lieact_board_exit(int code) {
  // ADP_Stopped_ApplicationExit with the exit status (SYS_EXIT_EXTENDED).
  const std::uint32_t block[2] = {0x20026u, static_cast<std::uint32_t>(code)};
  lieact::board::semihosting::call(lieact::board::semihosting::kExitExtended, block);
  for (;;) {
    asm volatile("wfi");
  }
}

extern "C" int lieact_board_cmdline(char* buf, std::size_t cap) {
  if (cap == 0) return -1;
  struct {
    char* buf;
    std::uint32_t len;
  } block{buf, static_cast<std::uint32_t>(cap)};
  const std::uint32_t rc = lieact::board::semihosting::call(lieact::board::semihosting::kGetCmdline, &block);
  if (rc != 0) return -1;
  buf[cap - 1] = '\0';
  return static_cast<int>(block.len);
}
