// Host runner: every registered case becomes a cmocka unit test. Seed and scale come from
// LIEACT_SEED / LIEACT_TEST_SCALE or from "seed=N scale=N" arguments. An argument that neither
// the runner (seed=N, scale=N, --filter=<text>) nor the suite's own tests (LIEACT_TEST_WORDS)
// read is refused before any case runs, as on the boards: one line naming it and the words the
// suite reads, exit status 64 (a mistyped "sede=7" would otherwise run with the default seed).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cstdarg>
#include <csetjmp>
#include <cstddef>
#include <string>
#include <vector>

extern "C" {
#include <cmocka.h>
}

#include "registry.hpp"

namespace lieact::test {

void print(const char* text) noexcept { std::fputs(text, stdout); }
void print_value(const char* label, double value) noexcept { std::printf("%s %.6e\n", label, value); }
void print_u64(const char* label, std::uint64_t value) noexcept {
  std::printf("%s %llu\n", label, static_cast<unsigned long long>(value));
}
bool on_target() noexcept { return false; }

void check_failed(const char* file, int line, const char* expr) noexcept {
  std::fflush(stdout);
  print_error("check failed: %s\n", expr);
  _fail(file, line);
}
void check_near_failed(const char* file, int line, const char* a, const char* b, double va, double vb,
                       double tol) noexcept {
  std::fflush(stdout);
  print_error("check failed: |%s - %s| <= %.3e\n  %s = %.17g\n  %s = %.17g\n  diff = %.3e\n", a, b, tol, a,
                 va, b, vb, va - vb);
  _fail(file, line);
}
void check_le_failed(const char* file, int line, const char* a, const char* b, double va, double vb) noexcept {
  std::fflush(stdout);
  print_error("check failed: %s <= %s\n  %s = %.17g\n  %s = %.17g\n", a, b, a, va, b, vb);
  _fail(file, line);
}

}  // namespace lieact::test

namespace {
void run_case(void** state) {
  auto* c = static_cast<lieact::test::Case*>(*state);
  lieact::test::set_current(c);
  c->fn();
}
int setup_case(void**) { return 0; }
}  // namespace

int main(int argc, char** argv) {
  using namespace lieact::test;
  std::string opts;
  if (const char* s = std::getenv("LIEACT_SEED")) opts += std::string(" seed=") + s;
  if (const char* s = std::getenv("LIEACT_TEST_SCALE")) opts += std::string(" scale=") + s;
  const char* filter = nullptr;
  std::string words = "suite";  // unknown_word skips the first word (a board's image name)
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--filter=", 9) == 0) {
      filter = argv[i] + 9;
    } else {
      opts += std::string(" ") + argv[i];
      words += std::string(" ") + argv[i];
    }
  }
  std::size_t n = 0;
  if (const char* w = unknown_word(words.c_str(), n)) {
    std::string reads = "seed=<n> scale=<n> --filter=<text>";
    for (const WordTable* t = first_word_table(); t != nullptr; t = t->next)
      for (std::size_t i = 0; i < t->n; ++i) reads += std::string(" ") + t->words[i];
    std::fprintf(stderr, "lieact tests: unknown word '%.*s' (this suite reads %s)\n", static_cast<int>(n), w,
                 reads.c_str());
    return 64;
  }
  apply_options(opts.c_str());
  std::printf("lieact tests: seed=%llu (0x%llx) scale=%u\n", static_cast<unsigned long long>(seed()),
              static_cast<unsigned long long>(seed()), scale());
  std::vector<CMUnitTest> tests;
  for (Case* c = first_case(); c != nullptr; c = c->next) {
    if (filter != nullptr && std::strstr(c->name, filter) == nullptr) continue;
    tests.push_back(CMUnitTest{c->name, run_case, setup_case, nullptr, c});
  }
  const char* group = argc > 0 ? std::strrchr(argv[0], '/') : nullptr;
  group = group != nullptr ? group + 1 : (argc > 0 ? argv[0] : "lieact");
  const int failed = _cmocka_run_group_tests(group, tests.data(), tests.size(), nullptr, nullptr);
  return failed > 255 ? 255 : failed;
}
