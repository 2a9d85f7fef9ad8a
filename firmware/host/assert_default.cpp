// Default programmer-error handler of the host library: report and abort. Boards and
// applications that link their own `lieact_assert_failed` replace it (weak definition).
#include <lieact/config.hpp>

#include <cstdio>
#include <cstdlib>

extern "C" __attribute__((weak, noreturn)) void lieact_assert_failed(const char* expr, const char* file, int line) {
  std::fprintf(stderr, "lieact: assertion failed: %s\n  at %s:%d\n", expr, file, line);
  std::abort();
}
