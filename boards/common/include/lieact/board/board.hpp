#pragma once
/// What every board provides to the images linked for it (test runner, demos, firmware).
///
/// Contexts: all functions may be called from thread mode; `lieact_board_write` and
/// `lieact_board_exit` also from fault and assert handlers. None allocates.

#include <cstddef>

extern "C" {
/// Board name, e.g. "qemu-mps2-an386".
const char* lieact_board_name(void);
/// Writes `n` bytes of text to the board console (semihosting on QEMU boards, stdout on Linux).
void lieact_board_write(const char* text, std::size_t n);
/// Ends the program with `code` as the host-visible exit status (semihosting exit on QEMU).
[[noreturn]] void lieact_board_exit(int code);
/// Copies the program's command line (NUL-terminated) into `buf`; returns its length or -1.
int lieact_board_cmdline(char* buf, std::size_t cap);
}

namespace lieact::board {

inline void write(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  lieact_board_write(text, n);
}

/// Exit code of a run that ended in a fault or a failed assert.
inline constexpr int kFatalExitCode = 255;

}  // namespace lieact::board
