/// libFuzzer target: the status decoder on Q28 against the double one (fuzz_diff.hpp).
#include "fuzz_diff.hpp"

using namespace lieact;
using namespace lieact::wire;

namespace {

void one(const std::uint8_t* data, std::size_t size) {
  const auto d = decode_status<double>(data, size);
  const auto q = decode_status<fuzz::Q>(data, size);
  LIEACT_FUZZ_REQUIRE(fuzz::verdicts_agree(d.error, q.error, data, size, 80));
  if (!(d.ok() && q.ok())) return;
  const Status<double>& a = d.value;
  const Status<fuzz::Q>& b = q.value;
  LIEACT_FUZZ_REQUIRE(b.time == a.time && b.state == a.state && b.joint_count == a.joint_count && b.faults == a.faults);
  LIEACT_FUZZ_REQUIRE(b.inbox_dropped == a.inbox_dropped && b.link_errors == a.link_errors &&
                      b.input_lost == a.input_lost && b.rejected == a.rejected && b.last_sequence == a.last_sequence);
  for (std::size_t k = 0; k < kWireMaxJoints; ++k)
    LIEACT_FUZZ_REQUIRE(fuzz::close(b.q[k], a.q[k], fuzz::kTol) && fuzz::close(b.qd[k], a.qd[k], fuzz::kTol));
  LIEACT_FUZZ_REQUIRE(fuzz::poses_close(b.pose, a.pose));
  LIEACT_FUZZ_REQUIRE(fuzz::close(b.gripper_width, a.gripper_width, fuzz::kTol));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lieact::fuzz::both_ways(data, size, one);
  return 0;
}
