/// libFuzzer target: the command decoder on Q28 against the double one (fuzz_diff.hpp),
/// gripper sign and range included.
#include "fuzz_diff.hpp"

using namespace lieact;
using namespace lieact::wire;

namespace {

void one(const std::uint8_t* data, std::size_t size) {
  const auto d = decode_command<double>(data, size);
  const auto q = decode_command<fuzz::Q>(data, size);
  LIEACT_FUZZ_REQUIRE(fuzz::verdicts_agree(d.error, q.error, data, size, 12));
  if (!(d.ok() && q.ok())) return;
  const Command<double>& a = d.value;
  const Command<fuzz::Q>& b = q.value;
  LIEACT_FUZZ_REQUIRE(b.kind == a.kind && b.stamp == a.stamp && b.frame == a.frame);
  switch (a.kind) {
    case CommandKind::AbsoluteTarget: LIEACT_FUZZ_REQUIRE(fuzz::poses_close(b.target, a.target)); break;
    case CommandKind::RelativeTarget:
      for (int i = 0; i < 6; ++i) LIEACT_FUZZ_REQUIRE(fuzz::close(b.increment(i), a.increment(i), fuzz::kTol));
      break;
    case CommandKind::JointJog:
      LIEACT_FUZZ_REQUIRE(b.joint_count == a.joint_count && b.jog_duration == a.jog_duration);
      for (std::size_t k = 0; k < kWireMaxJoints; ++k)
        LIEACT_FUZZ_REQUIRE(fuzz::close(b.joint_velocity[k], a.joint_velocity[k], fuzz::kTol));
      break;
    case CommandKind::Gripper:
      LIEACT_FUZZ_REQUIRE(fuzz::close(b.gripper_width, a.gripper_width, fuzz::kTol) &&
                          fuzz::close(b.gripper_speed, a.gripper_speed, fuzz::kTol) &&
                          fuzz::close(b.gripper_force, a.gripper_force, fuzz::kTol));
      LIEACT_FUZZ_REQUIRE(a.gripper_width >= 0.0 && b.gripper_width >= fuzz::Q(0));
      break;
    case CommandKind::Stop:
    case CommandKind::Reset:
    case CommandKind::Heartbeat: break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  lieact::fuzz::both_ways(data, size, one);
  return 0;
}
