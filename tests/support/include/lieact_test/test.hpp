#pragma once
/// lieact's test vocabulary, shared by host (cmocka) and board (semihosting) runners.
///
/// The same test sources compile for every preset. A test is a function registered with
/// LIEACT_TEST; checks record a failure with file, line and values and let the test go on
/// (on the host, cmocka ends the test at the first failure). Random inputs come from
/// `Rng`, seeded from `seed()`, which is fixed, printed at start, and overridable on the host
/// with the environment variable LIEACT_SEED and on the boards with `seed=N` on the
/// semihosting command line.
///
/// No allocation, no exceptions, no stdio in this header: it is linked into board images.

#include <cstddef>
#include <cstdint>

namespace lieact::test {

struct Case {
  const char* name;
  void (*fn)();
  Case* next;
};

/// Adds a case to the registry (called from static constructors, in file order).
void register_case(Case* c) noexcept;

struct Registrar {
  explicit Registrar(Case* c) noexcept { register_case(c); }
};

/// The words of the board command line a suite's own tests read, beyond the runner's seed=
/// and scale=: "key=" admits key=<value>, any other text that word alone. Declared once per
/// test file that reads words (LIEACT_TEST_WORDS); the board runner refuses every word that
/// neither it nor a table of the image admits, so a typo cannot go unnoticed.
struct WordTable {
  const char* const* words;
  std::size_t n;
  WordTable* next;
};

/// Adds a table (called from static constructors).
void register_words(WordTable* t) noexcept;

struct WordsRegistrar {
  explicit WordsRegistrar(WordTable* t) noexcept { register_words(t); }
};

/// Failure reporting (implemented per runner).
void check_failed(const char* file, int line, const char* expr) noexcept;
void check_near_failed(const char* file, int line, const char* expr_a, const char* expr_b,
                       double a, double b, double tol) noexcept;
void check_le_failed(const char* file, int line, const char* expr_a, const char* expr_b,
                     double a, double b) noexcept;

/// Output (semihosting on boards, stdout on the host). No formatting beyond these.
void print(const char* text) noexcept;
void print_value(const char* label, double value) noexcept;  ///< "label value\n", %.6e style
void print_u64(const char* label, std::uint64_t value) noexcept;

/// The seed for this run: fixed default, printed once by the runner.
std::uint64_t seed() noexcept;

/// Deterministic pseudo random numbers (splitmix64); never seeded from a clock.
class Rng {
 public:
  explicit Rng(std::uint64_t s) noexcept : state_(s) {}
  std::uint64_t next_u64() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n).
  std::uint32_t below(std::uint32_t n) noexcept {
    return static_cast<std::uint32_t>((next_u64() >> 32) % n);
  }

 private:
  std::uint64_t state_;
};

/// A per-test generator: the run seed mixed with a test-specific salt, so tests do not
/// depend on each other's consumption of random numbers.
inline Rng rng_for(std::uint64_t salt) noexcept { return Rng(seed() ^ (salt * 0x2545F4914F6CDD1Dull)); }

/// Scale factor for case counts: 1 by default; long runs set LIEACT_TEST_SCALE (host) or
/// `scale=N` (boards). Board runners may use a smaller default for slow soft-float cores.
std::uint32_t scale() noexcept;

/// Progress of a long loop, for long runs only: with scale() > 1 it prints one line
/// "progress <test> <done>/<total>" each time `done` crosses a tenth of `total`; in the default
/// short runs (scale 1, CI) it prints nothing. Call it after each iteration with the count done.
void progress(std::uint64_t done, std::uint64_t total) noexcept;

/// True on the QEMU boards (slow emulation, soft float on M3): tests may use fewer cases.
bool on_target() noexcept;

}  // namespace lieact::test

#define LIEACT_TEST_CAT2(a, b) a##b
#define LIEACT_TEST_CAT(a, b) LIEACT_TEST_CAT2(a, b)

/// Defines and registers a test: `LIEACT_TEST(se3_exp_log_round_trip) { ... }`.
#define LIEACT_TEST(name)                                                              \
  static void name();                                                                  \
  static ::lieact::test::Case LIEACT_TEST_CAT(name, _case){#name, &name, nullptr};     \
  static ::lieact::test::Registrar LIEACT_TEST_CAT(name, _reg){&LIEACT_TEST_CAT(name, _case)}; \
  static void name()

/// The words this file's tests read from the board command line (see WordTable), e.g.
/// `LIEACT_TEST_WORDS("icount=1");` at file scope, once per file.
#define LIEACT_TEST_WORDS(...)                                                                        \
  static const char* const lieact_test_words_[] = {__VA_ARGS__};                                    \
  static ::lieact::test::WordTable lieact_test_word_table_{lieact_test_words_,                      \
                                                           sizeof lieact_test_words_ / sizeof lieact_test_words_[0], nullptr}; \
  static ::lieact::test::WordsRegistrar lieact_test_words_reg_ { &lieact_test_word_table_ }

#define LIEACT_CHECK(cond)                                                  \
  do {                                                                      \
    if (!(cond)) ::lieact::test::check_failed(__FILE__, __LINE__, #cond);   \
  } while (0)

/// |a - b| <= tol (NaN fails).
#define LIEACT_CHECK_NEAR(a, b, tol)                                                        \
  do {                                                                                      \
    const double lieact_a_ = static_cast<double>(a);                                        \
    const double lieact_b_ = static_cast<double>(b);                                        \
    const double lieact_t_ = static_cast<double>(tol);                                      \
    const double lieact_d_ = lieact_a_ - lieact_b_;                                         \
    if (!(lieact_d_ <= lieact_t_ && -lieact_d_ <= lieact_t_))                               \
      ::lieact::test::check_near_failed(__FILE__, __LINE__, #a, #b, lieact_a_, lieact_b_,   \
                                        lieact_t_);                                         \
  } while (0)

/// a <= b (NaN fails).
#define LIEACT_CHECK_LE(a, b)                                                               \
  do {                                                                                      \
    const double lieact_a_ = static_cast<double>(a);                                        \
    const double lieact_b_ = static_cast<double>(b);                                        \
    if (!(lieact_a_ <= lieact_b_))                                                          \
      ::lieact::test::check_le_failed(__FILE__, __LINE__, #a, #b, lieact_a_, lieact_b_);    \
  } while (0)
