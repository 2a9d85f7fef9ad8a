#pragma once
/// Shared pieces of the HAL contract suites (STYLE 7): each interface's contract is written
/// once as a set of checks on a *fixture* type, and every backend supplies a fixture that
/// builds a fresh device (and its peer, where the interface needs one) plus a `settle()` that
/// lets traffic move: a simulator pumps its in-memory network; an OS backend waits a little.
/// Waiting is bounded by attempts, never timed: no check depends on wall-clock durations.
/// A check that needs an operation the backend reports Unsupported is skipped, and says so.

#include <lieact/hal/status.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cstddef>
#include <cstdint>

namespace lieact::hal::contract {

/// Attempts (settle + retry) before a contract gives up waiting for traffic.
inline constexpr int kSettleAttempts = 2000;

inline void skip(const char* backend, const char* what) noexcept {
  lieact::test::print("  skip (");
  lieact::test::print(backend);
  lieact::test::print("): ");
  lieact::test::print(what);
  lieact::test::print("\n");
}

using lieact::test::cases;

/// Random bytes from a seeded generator.
inline void fill_random(lieact::test::Rng& rng, std::uint8_t* d, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; ++k) d[k] = static_cast<std::uint8_t>(rng.next_u64() >> 56);
}

}  // namespace lieact::hal::contract

/// Registers contract check `Contract<Fixture>::check` as test `<prefix>_<check>`.
#define LIEACT_HAL_CONTRACT_CASE(prefix, Contract, Fixture, check) \
  LIEACT_TEST(prefix##_##check) { Contract<Fixture>::check(); }
