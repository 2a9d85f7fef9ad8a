/// libFuzzer target: a CANopen frame stream into the master side (CanOpenGripper with its
/// Master, SDO client, heartbeat/EMCY/TPDO decoders) and into the node simulator (NMT, SDO
/// server, RPDO, SYNC decoders), plus every frame decoder alone.
/// Input: records [flags, id lo, id hi, dt ms, data x dlc]; flags bit 7 extended (id then
/// takes two more bytes), bit 6 remote, bits 0..3 DLC (mod 9).
/// Invariants: nothing crashes; every frame either side sends is a valid classic frame with
/// the DLC its CiA 301 object fixes; the gripper status stays inside its documented ranges.
#include "fuzz_common.hpp"

#include <lieact/hal/canopen/frames.hpp>
#include <lieact/hal/canopen/gripper.hpp>
#include <lieact/hal/canopen/node_sim.hpp>

using namespace lieact;
using namespace lieact::hal;
using namespace lieact::hal::canopen;

namespace {

/// A CanBus whose receive side is the fuzz input and whose transmit side checks the layout.
class StreamBus final : public CanBus {
 public:
  explicit StreamBus(std::uint8_t node, bool master) : node_(node), master_(master) {}
  HalStatus start(std::uint32_t) noexcept override {
    if (started_) return HalStatus::AlreadyStarted;
    started_ = true;
    return HalStatus::Ok;
  }
  void stop() noexcept override {
    started_ = false;
    has_ = false;
  }
  BusState state() const noexcept override { return started_ ? BusState::Active : BusState::Stopped; }
  HalStatus send(const CanFrame& f) noexcept override {
    if (!started_) return HalStatus::NotStarted;
    LIEACT_FUZZ_REQUIRE(f.valid() && !f.extended && !f.remote);
    const CobId c = classify(f.id);
    if (master_) {
      if (f.id == kCobNmt) LIEACT_FUZZ_REQUIRE(f.dlc == 2 && f.data[1] == node_);
      else if (f.id == kCobSync) LIEACT_FUZZ_REQUIRE(f.dlc == 0);
      else if (c.function == Function::SdoRx) LIEACT_FUZZ_REQUIRE(f.dlc == 8 && c.node == node_);
      else LIEACT_FUZZ_REQUIRE((c.function == Function::Rpdo1 || c.function == Function::Rpdo2) && f.dlc == 6);
    } else {
      // PDO identifiers are whatever the stream configured; the fixed objects keep their DLC.
      if (f.id == cob_heartbeat(node_)) LIEACT_FUZZ_REQUIRE(f.dlc == 1);
      else if (f.id == cob_sdo_tx(node_) || f.id == cob_emcy(node_)) LIEACT_FUZZ_REQUIRE(f.dlc == 8);
      (void)c;
    }
    ++sent;
    return HalStatus::Ok;
  }
  HalStatus poll(CanFrame& out) noexcept override {
    if (!started_) return HalStatus::NotStarted;
    if (!has_) return HalStatus::WouldBlock;
    out = frame_;
    has_ = false;
    return HalStatus::Ok;
  }
  CanCounters counters() const noexcept override { return {}; }
  void put(const CanFrame& f) {
    frame_ = f;
    has_ = true;
  }
  std::uint32_t sent = 0;

 private:
  std::uint8_t node_;
  bool master_;
  bool started_ = false;
  bool has_ = false;
  CanFrame frame_{};
};

void decoders(const CanFrame& f) {
  NmtCommand c{};
  std::uint8_t node = 0;
  if (decode_nmt(f, c, node) == FrameError::None) {
    const CanFrame e = encode_nmt(c, node);
    LIEACT_FUZZ_REQUIRE(e.dlc == 2 && e.data[0] == f.data[0] && e.data[1] == f.data[1]);
  }
  NmtState s{};
  if (decode_heartbeat(f, 1, s) == FrameError::None) LIEACT_FUZZ_REQUIRE(encode_heartbeat(1, s).data[0] == f.data[0]);
  Emcy e{};
  if (decode_emcy(f, 1, e) == FrameError::None) {
    const CanFrame r = encode_emcy(1, e);
    for (std::size_t k = 0; k < 8; ++k) LIEACT_FUZZ_REQUIRE(r.data[k] == f.data[k]);
  }
  std::uint8_t counter = 0;
  if (decode_sync(f, counter) == FrameError::None) LIEACT_FUZZ_REQUIRE(counter <= 240);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  StreamBus mbus(1, true);
  StreamBus nbus(1, false);
  CanOpenGripper g(mbus);
  GripperNodeSim node(nbus);
  LIEACT_FUZZ_REQUIRE(g.start() == HalStatus::Ok);
  LIEACT_FUZZ_REQUIRE(node.power_on(0) == HalStatus::Ok);
  TimeNs now = 0;
  GripperStatus first;
  LIEACT_FUZZ_REQUIRE(g.poll(now, first) == HalStatus::Ok);  // NMT reset node goes out
  std::size_t i = 0;
  int op = 0;
  while (i + 4 <= size) {
    const std::uint8_t flags = data[i];
    CanFrame f{};
    f.extended = (flags & 0x80) != 0;
    f.remote = (flags & 0x40) != 0;
    f.dlc = static_cast<std::uint8_t>((flags & 0x0F) % 9);
    f.id = static_cast<std::uint32_t>(data[i + 1] | (data[i + 2] << 8));
    i += 3;
    if (f.extended) {
      if (i + 2 > size) break;
      f.id |= static_cast<std::uint32_t>(data[i] << 16 | data[i + 1] << 24);
      f.id &= CanFrame::kMaxExtendedId;
      i += 2;
    } else {
      f.id &= CanFrame::kMaxStandardId;
    }
    if (i >= size) break;
    now += static_cast<TimeNs>(data[i++]) * 1'000'000;
    for (std::size_t k = 0; k < f.dlc && i < size; ++k) f.data[k] = data[i++];
    decoders(f);
    mbus.put(f);
    nbus.put(f);
    GripperStatus st;
    LIEACT_FUZZ_REQUIRE(g.poll(now, st) == HalStatus::Ok);
    node.step(now);
    LIEACT_FUZZ_REQUIRE(st.width >= g.limits().min_width && st.width <= g.limits().max_width);
    LIEACT_FUZZ_REQUIRE(static_cast<int>(st.state) <= static_cast<int>(GripperState::Fault));
    LIEACT_FUZZ_REQUIRE((st.fault_code >> 24) <= static_cast<std::uint32_t>(FaultKind::NoFeedback));
    LIEACT_FUZZ_REQUIRE((st.state == GripperState::Fault) == (st.fault_code != 0));
    // Commands and resets interleaved with the stream, chosen by the stream itself.
    switch ((op++ + f.data[0]) % 16) {
      case 0: (void)g.move_to(40'000, 100'000); break;
      case 1: (void)g.grip(10'000, 50'000); break;
      case 2: (void)g.reset(); break;
      case 3: (void)g.open(); break;
      default: break;
    }
  }
  g.stop();
  return 0;
}
