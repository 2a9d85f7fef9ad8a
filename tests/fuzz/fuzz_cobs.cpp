/// libFuzzer target: the COBS decoder and the stream reassembler on arbitrary bytes, plus
/// encode/decode round trips of the input taken as plain data.
#include "fuzz_common.hpp"

#include <lieact/wire/cobs.hpp>
#include <lieact/wire/frames.hpp>

#include <cstring>

using namespace lieact::wire;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::uint8_t a[4096];
  static std::uint8_t b[4200];
  static std::uint8_t c[4200];
  if (size > sizeof a) return 0;
  // As encoded data: decode; whatever decodes re-encodes to something that decodes the same.
  const CobsResult d = cobs_decode(data, size, a, sizeof a);
  if (d.ok()) {
    LIEACT_FUZZ_REQUIRE(d.size < size);
    const CobsResult e = cobs_encode(a, d.size, b, sizeof b);
    LIEACT_FUZZ_REQUIRE(e.ok() && e.size <= size);
    const CobsResult d2 = cobs_decode(b, e.size, c, sizeof c);
    LIEACT_FUZZ_REQUIRE(d2.ok() && d2.size == d.size && std::memcmp(a, c, d.size) == 0);
  }
  // As plain data: encode, no zero inside, decode in place gives the input back.
  const CobsResult e = cobs_encode(data, size, b, sizeof b);
  LIEACT_FUZZ_REQUIRE(e.ok() && e.size <= cobs_max_encoded_size(size));
  for (std::size_t i = 0; i < e.size; ++i) LIEACT_FUZZ_REQUIRE(b[i] != 0);
  const CobsResult back = cobs_decode(b, e.size, b, sizeof b);
  LIEACT_FUZZ_REQUIRE(back.ok() && back.size == size && (size == 0 || std::memcmp(b, data, size) == 0));
  // As a byte stream: frames never exceed the buffer.
  CobsStreamDecoder<cobs_max_encoded_size(kMaxFrameSize)> s;
  for (std::size_t i = 0; i < size; ++i)
    if (s.feed(data[i]) == CobsStreamDecoder<cobs_max_encoded_size(kMaxFrameSize)>::Event::Frame)
      LIEACT_FUZZ_REQUIRE(s.frame_size() < cobs_max_encoded_size(kMaxFrameSize));
  return 0;
}
