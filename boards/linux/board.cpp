// Board linux: a Linux controller PC (native x86-64 or aarch64). Console is stdout, the
// command line is the process arguments joined by spaces.
#include <lieact/board/board.hpp>

#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace {
int g_argc = 0;
char** g_argv = nullptr;
}  // namespace

extern "C" void lieact_board_set_args(int argc, char** argv) {
  g_argc = argc;
  g_argv = argv;
}

extern "C" const char* lieact_board_name(void) { return "linux"; }

extern "C" void lieact_board_write(const char* text, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(1, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" [[noreturn]] void lieact_board_exit(int code) { std::exit(code); }

extern "C" int lieact_board_cmdline(char* buf, std::size_t cap) {
  if (cap == 0) return -1;
  std::size_t k = 0;
  for (int i = 0; i < g_argc; ++i) {
    for (const char* p = g_argv[i]; *p != '\0' && k + 1 < cap; ++p) buf[k++] = *p;
    if (i + 1 < g_argc && k + 1 < cap) buf[k++] = ' ';
  }
  buf[k] = '\0';
  return static_cast<int>(k);
}

extern "C" [[noreturn]] void lieact_assert_failed(const char* expr, const char* file, int line) {
  char buf[24];
  lieact::board::write("\n*** ASSERT FAILED: ");
  lieact::board::write(expr != nullptr ? expr : "?");
  lieact::board::write("\n  at ");
  lieact::board::write(file != nullptr ? file : "?");
  std::size_t n = 0;
  int v = line;
  char tmp[12];
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v > 0 && n < sizeof tmp);
  buf[0] = ':';
  for (std::size_t i = 0; i < n; ++i) buf[1 + i] = tmp[n - 1 - i];
  buf[n + 1] = '\n';
  lieact_board_write(buf, n + 2);
  std::_Exit(lieact::board::kFatalExitCode);
}
