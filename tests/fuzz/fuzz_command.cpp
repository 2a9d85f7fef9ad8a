/// libFuzzer target: the command-frame decoder (float and double) on arbitrary bytes.
#include "fuzz_common.hpp"

#include <lieact/wire/codec.hpp>

using namespace lieact::wire;

namespace {

void one(const std::uint8_t* data, std::size_t size) {
  const auto f = decode_command<float>(data, size);
  const auto d = decode_command<double>(data, size);
  LIEACT_FUZZ_REQUIRE(f.error == d.error);
  if (d.ok()) {
    LIEACT_FUZZ_REQUIRE(size == command_payload_size(d.value.kind) + kFrameOverhead);
    lieact::fuzz::require_reencodes(d.value, d.sequence,
        [](const auto& v, std::uint32_t s, std::uint8_t* o, std::size_t c) { return encode_command(v, s, o, c); },
        [](const std::uint8_t* b, std::size_t n) { return decode_command<double>(b, n); });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lieact::fuzz::both_ways(data, size, one);
  return 0;
}
