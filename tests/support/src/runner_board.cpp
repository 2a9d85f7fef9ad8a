// Board runner (QEMU Cortex-M boards over semihosting, and the Linux board): runs every
// registered case, reports each check failure with its values, prints a summary line
// "N passed, N failed" and exits with min(failed cases, 255). No allocation, no printf.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>

#include "registry.hpp"

namespace lieact::test {
namespace {
int g_case_failures = 0;

void put(const char* s) noexcept { lieact::board::write(s); }
void put_int(std::int64_t v) noexcept {
  char buf[24];
  lieact::fmt::put_i64(buf, sizeof buf, v);
  put(buf);
}
void put_double(double v) noexcept {
  char buf[32];
  lieact::fmt::put_sci(buf, sizeof buf, v, 9);
  put(buf);
}
void where(const char* file, int line) noexcept {
  put("  ");
  put(file);
  put(":");
  put_int(line);
  put(": ");
}
}  // namespace

void print(const char* text) noexcept { put(text); }
void print_value(const char* label, double value) noexcept {
  put(label);
  put(" ");
  put_double(value);
  put("\n");
}
void print_u64(const char* label, std::uint64_t value) noexcept {
  char buf[24];
  put(label);
  put(" ");
  lieact::fmt::put_u64(buf, sizeof buf, value);
  put(buf);
  put("\n");
}

bool on_target() noexcept {
#if defined(__arm__)
  return true;
#else
  return false;
#endif
}

void check_failed(const char* file, int line, const char* expr) noexcept {
  ++g_case_failures;
  where(file, line);
  put("check failed: ");
  put(expr);
  put("\n");
}
void check_near_failed(const char* file, int line, const char* a, const char* b, double va, double vb,
                       double tol) noexcept {
  ++g_case_failures;
  where(file, line);
  put("check failed: |");
  put(a);
  put(" - ");
  put(b);
  put("| <= ");
  put_double(tol);
  put("\n    lhs = ");
  put_double(va);
  put("\n    rhs = ");
  put_double(vb);
  put("\n");
}
void check_le_failed(const char* file, int line, const char* a, const char* b, double va, double vb) noexcept {
  ++g_case_failures;
  where(file, line);
  put("check failed: ");
  put(a);
  put(" <= ");
  put(b);
  put("\n    lhs = ");
  put_double(va);
  put("\n    rhs = ");
  put_double(vb);
  put("\n");
}

}  // namespace lieact::test

#if defined(__linux__)
extern "C" void lieact_board_set_args(int argc, char** argv);
int main(int argc, char** argv) {
  lieact_board_set_args(argc, argv);
#else
int main() {
#endif
  using namespace lieact::test;
  char cmdline[256];
  if (lieact_board_cmdline(cmdline, sizeof cmdline) >= 0) apply_options(cmdline);
  put("lieact tests on ");
  put(lieact_board_name());
  put(": seed=");
  put_int(static_cast<std::int64_t>(seed()));
  put(" scale=");
  put_int(scale());
  put("\n");
  int passed = 0;
  int failed = 0;
  for (Case* c = first_case(); c != nullptr; c = c->next) {
    put("[ RUN      ] ");
    put(c->name);
    put("\n");
    g_case_failures = 0;
    set_current(c);
    c->fn();
    if (g_case_failures == 0) {
      ++passed;
      put("[       OK ] ");
    } else {
      ++failed;
      put("[  FAILED  ] ");
    }
    put(c->name);
    put("\n");
  }
  put_int(passed);
  put(" passed, ");
  put_int(failed);
  put(" failed\n");
  return failed > 255 ? 255 : failed;
}
