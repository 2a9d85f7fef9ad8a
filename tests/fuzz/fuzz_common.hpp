#pragma once
/// Shared helpers of the decoder fuzz targets: an invariant check that aborts loudly (so
/// libFuzzer records the input) and the re-encode check every decoder target applies.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include <lieact/wire/crc.hpp>

#define LIEACT_FUZZ_REQUIRE(cond) \
  do {                            \
    if (!(cond)) __builtin_trap(); \
  } while (0)

namespace lieact::fuzz {

/// Copies the input into buf and overwrites its last 4 bytes with the CRC-32C of the rest, so
/// the fuzzer also reaches the payload checks behind the CRC (which random bytes almost never
/// pass). Returns the size, or 0 when the input is too short or too long for buf.
inline std::size_t with_valid_crc(const std::uint8_t* data, std::size_t size, std::uint8_t* buf,
                                  std::size_t cap) {
  if (size < 12 || size > cap) return 0;
  std::memcpy(buf, data, size);
  const std::uint32_t c = wire::crc32c(buf, size - 4);
  for (std::size_t k = 0; k < 4; ++k) buf[size - 4 + k] = static_cast<std::uint8_t>(c >> (8 * k));
  return size;
}

/// Runs body on the input as given and on its CRC-fixed copy.
template <typename Body>
void both_ways(const std::uint8_t* data, std::size_t size, Body body) {
  static std::uint8_t buf[1024];
  body(data, size);
  const std::size_t n = with_valid_crc(data, size, buf, sizeof buf);
  if (n != 0) body(buf, n);
}

/// A frame a decoder accepted must re-encode, and the re-encoded frame must decode.
template <typename Value, typename Encode, typename Decode>
void require_reencodes(const Value& v, std::uint32_t sequence, Encode encode, Decode decode) {
  std::uint8_t out[256];
  const auto e = encode(v, sequence, out, sizeof out);
  LIEACT_FUZZ_REQUIRE(e.ok());
  const auto d = decode(out, e.size);
  LIEACT_FUZZ_REQUIRE(d.ok() && d.sequence == sequence);
}

}  // namespace lieact::fuzz
