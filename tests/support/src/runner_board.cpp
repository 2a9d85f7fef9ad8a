// Board runner (QEMU Cortex-M boards over semihosting, and the Linux board): runs every
// registered case, reports each check failure with its values, prints a summary line
// "N passed, N failed" and exits with min(failed cases, 255). No allocation, no printf.
// A command-line word that neither the runner (seed=N, scale=N) nor the image's own tests
// (LIEACT_TEST_WORDS) read is refused before any case runs: one line naming it and the words
// the image reads, exit status 64.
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
/// The line refusing the word (n characters at w), with the words this image reads.
void refuse_word(const char* w, std::size_t n) noexcept {
  char word[64];
  std::size_t k = 0;
  for (; k < n && k + 1 < sizeof word; ++k) word[k] = w[k];
  word[k] = '\0';
  put("lieact tests: unknown word '");
  put(word);
  put("' (this image reads seed=<n> scale=<n>");
  for (const WordTable* t = first_word_table(); t != nullptr; t = t->next) {
    for (std::size_t i = 0; i < t->n; ++i) {
      put(" ");
      put(t->words[i]);
    }
  }
  put(")\n");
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
  if (lieact_board_cmdline(cmdline, sizeof cmdline) >= 0) {
    std::size_t n = 0;
    if (const char* w = unknown_word(cmdline, n)) {
      refuse_word(w, n);
      return 64;
    }
    apply_options(cmdline);
  }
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
