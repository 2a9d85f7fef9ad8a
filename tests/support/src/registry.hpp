#pragma once
// Internal to the runners.
#include <lieact_test/test.hpp>

namespace lieact::test {
inline constexpr std::uint64_t kDefaultSeed = 0x11EAC7u;  // fixed; override with seed=N
Case* first_case() noexcept;
void set_seed(std::uint64_t s) noexcept;
void set_scale(std::uint32_t s) noexcept;
/// The case being run (its name appears in progress lines); set by the runners.
void set_current(const Case* c) noexcept;
bool parse_u64(const char* s, std::uint64_t& out) noexcept;
/// Reads "seed=N" and "scale=N" words.
void apply_options(const char* cmdline) noexcept;
/// The first word of `cmdline` after the first (the image's name) that is neither seed=N nor
/// scale=N (N a number parse_u64 reads) nor admitted by a registered WordTable, and its length
/// in `n`; nullptr when every word is admitted.
const char* unknown_word(const char* cmdline, std::size_t& n) noexcept;
/// The registered tables, in registration order.
const WordTable* first_word_table() noexcept;
}  // namespace lieact::test
