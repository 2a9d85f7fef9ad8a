/// libFuzzer target: the feature decoder on Q28 against the double one (fuzz_diff.hpp).
#include "fuzz_diff.hpp"

using namespace lieact;
using namespace lieact::wire;

namespace {

void one(const std::uint8_t* data, std::size_t size) {
  const auto d = decode_feature<double>(data, size);
  const auto q = decode_feature<fuzz::Q>(data, size);
  LIEACT_FUZZ_REQUIRE(fuzz::verdicts_agree(d.error, q.error, data, size, 28));
  if (!(d.ok() && q.ok())) return;
  LIEACT_FUZZ_REQUIRE(q.sequence == d.sequence && q.value.source == d.value.source);
  LIEACT_FUZZ_REQUIRE(q.value.feature.t == d.value.feature.t);
  for (int i = 0; i < 6; ++i) LIEACT_FUZZ_REQUIRE(fuzz::close(q.value.feature.s(i), d.value.feature.s(i), fuzz::kTol));
  LIEACT_FUZZ_REQUIRE(fuzz::poses_close(q.value.feature.p, d.value.feature.p));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lieact::fuzz::both_ways(data, size, one);
  return 0;
}
