#pragma once
/// What every board provides to the images linked for it (test runner, demos, firmware).
///
/// Contexts: all functions may be called from thread mode; `lieact_board_write` and
/// `lieact_board_exit` also from fault and assert handlers. None allocates.

#include <cstddef>
#include <cstdint>
#include <cstring>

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

/// The first occurrence of `word` in `text`, or nullptr: std::strstr without newlib's two-way
/// search (1 KiB of flash in a size-bound image; command lines are a few hundred bytes).
inline const char* find_text(const char* text, const char* word) noexcept {
  for (;; ++text) {
    std::size_t i = 0;
    while (word[i] != '\0' && text[i] == word[i]) ++i;
    if (word[i] == '\0') return text;
    if (*text == '\0') return nullptr;
  }
}

/// The decimal number right after `word` in a command line (`cycles=2000` for word
/// "cycles="), or `fallback` when the word is absent or no digit follows it.
inline std::uint32_t cmdline_u32(const char* cmd, const char* word, std::uint32_t fallback) {
  const char* p = find_text(cmd, word);
  if (p == nullptr) return fallback;
  p += std::strlen(word);
  std::uint32_t v = 0;
  bool any = false;
  for (; *p >= '0' && *p <= '9'; ++p) {
    v = v * 10u + static_cast<std::uint32_t>(*p - '0');
    any = true;
  }
  return any ? v : fallback;
}

/// Exit code of a run that ended in a fault or a failed assert.
inline constexpr int kFatalExitCode = 255;

}  // namespace lieact::board
