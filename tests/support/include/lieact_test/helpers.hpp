#pragma once
/// Small helpers several unit suites share (host and boards alike): case counts, byte
/// comparison. No allocation, no exceptions, no stdio: linked into board images.

#include <cstddef>
#include <cstdint>

namespace lieact::test {

/// Number of random cases: `host` on the host, `board` on the QEMU boards, times scale().
int cases(int host, int board) noexcept;

/// True when the two byte ranges have the same length and the same contents.
bool bytes_equal(const std::uint8_t* a, std::size_t na, const std::uint8_t* b, std::size_t nb) noexcept;

}  // namespace lieact::test
