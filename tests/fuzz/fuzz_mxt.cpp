/// libFuzzer target: the MXT datagram decoder (as a command and as a reply, with a counter
/// rule from the input) and the controller model answering it.
#include "fuzz_common.hpp"

#include <lieact/hal/mxt/controller_model.hpp>
#include <lieact/hal/mxt/protocol.hpp>

using namespace lieact::hal::mxt;

namespace {

ControllerConfig model_config() {
  ControllerConfig c;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    c.q_min[k] = -3.0f;
    c.q_max[k] = 3.0f;
    c.qd_max[k] = 2.0f;
    c.pulses_per_rad[k] = 100000.0f;
  }
  c.filter_ms = 5.0f;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ControllerModel model(model_config());
  for (const bool reply : {false, true}) {
    const CounterRule rule{size > 0 && (data[0] & 1u) != 0, size >= 4 ? static_cast<std::uint32_t>(data[size - 1]) : 0u};
    const Decoded d = decode(data, size, reply, rule);
    LIEACT_FUZZ_REQUIRE(d.ok() == (d.error == DecodeError::None));
    LIEACT_FUZZ_REQUIRE(static_cast<std::size_t>(d.error) < kDecodeErrorCount);
    if (size != kDatagramSize) {
      LIEACT_FUZZ_REQUIRE(d.error == DecodeError::WrongSize);
      continue;
    }
    // Every field round-trips: the encoder gives back the input bytes.
    std::uint8_t out[kDatagramSize];
    LIEACT_FUZZ_REQUIRE(encode(d.value, out, sizeof out) == kDatagramSize);
    for (std::size_t k = 0; k < kDatagramSize; ++k) LIEACT_FUZZ_REQUIRE(out[k] == data[k]);
  }
  // The model answers what decodes as a command; its answer decodes as a reply.
  std::uint8_t answer[kDatagramSize];
  if (model.answer(data, size, static_cast<lieact::TimeNs>(model.counters().datagrams) * 7'110'000, answer)) {
    const Decoded r = decode(answer, sizeof answer, true);
    LIEACT_FUZZ_REQUIRE(r.ok());
    for (int i = 0; i < 6; ++i) {
      const float q = model.commanded()[static_cast<std::size_t>(i)];
      LIEACT_FUZZ_REQUIRE(q >= -3.0f && q <= 3.0f);
    }
  }
  return 0;
}
