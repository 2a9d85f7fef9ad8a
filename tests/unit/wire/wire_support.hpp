#pragma once
/// Shared helpers of the wire suites (test_wire_unit): kept next to them, since the test
/// support library has no wire dependency.

#include <lieact/wire/crc.hpp>

#include <cstddef>
#include <cstdint>

namespace lieact::wire_test {

/// Recomputes the trailing CRC-32C (little-endian) after a test has edited a frame of n bytes.
inline void refresh_crc(std::uint8_t* f, std::size_t n) noexcept {
  const std::uint32_t c = wire::crc32c(f, n - 4);
  for (int k = 0; k < 4; ++k) f[n - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
}

}  // namespace lieact::wire_test
