/// libFuzzer target: the clock-sync request and response decoders, and the host-side
/// sample arithmetic on whatever a decoder accepts (no overflow: UBSan watches).
#include "fuzz_common.hpp"

#include <lieact/wire/clock_sync.hpp>

using namespace lieact;
using namespace lieact::wire;

namespace {

void one(const std::uint8_t* data, std::size_t size) {
  const auto q = decode_clock_request(data, size);
  if (q.ok()) {
    lieact::fuzz::require_reencodes(q.value, q.sequence,
        [](const auto& v, std::uint32_t s, std::uint8_t* o, std::size_t c) { return encode_clock_request(v, s, o, c); },
        [](const std::uint8_t* b, std::size_t n) { return decode_clock_request(b, n); });
  }
  const auto r = decode_clock_response(data, size);
  if (r.ok()) {
    lieact::fuzz::require_reencodes(r.value, r.sequence,
        [](const auto& v, std::uint32_t s, std::uint8_t* o, std::size_t c) { return encode_clock_response(v, s, o, c); },
        [](const std::uint8_t* b, std::size_t n) { return decode_clock_response(b, n); });
    // t4 taken from the response's own stamps: any valid value must be handled without UB.
    for (TimeNs t4 : {r.value.t1, r.value.t3, kTimeMax, TimeNs{0}}) {
      const auto s = clock_sample(r.value, t4);
      if (s.ok()) {
        LIEACT_FUZZ_REQUIRE(s.value.delay >= 0);
        ClockOffsetEstimator<2> est;
        est.add(s.value);
        (void)est.to_controller(r.value.t1);
      }
    }
  }
  LIEACT_FUZZ_REQUIRE(!(q.ok() && r.ok()));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lieact::fuzz::both_ways(data, size, one);
  return 0;
}
