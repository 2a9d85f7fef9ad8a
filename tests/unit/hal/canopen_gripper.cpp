/// CanOpenGripper driving the CiA 402 gripper node simulator over the in-memory bus: the
/// start-up script, a full scenario (home, open, move to width, grasp with a force limit,
/// release) in inverted node units, and every fault ending in its documented state
/// (docs/gripper.md). Times are simulated (4 ms control cycles), never wall-clock.
#include <lieact_test/test.hpp>

#include "canopen_support.hpp"

using namespace lieact;
using namespace lieact::test_canopen;

namespace {

constexpr TimeNs kMs = Bench::kMs;

FaultKind kind_of(const GripperStatus& st) { return static_cast<FaultKind>(st.fault_code >> 24); }

bool is_fault(const GripperStatus& st) { return st.state == GripperState::Fault; }
bool not_moving(const GripperStatus& st) { return st.state != GripperState::Moving; }

/// Node 5 at 250 kbit/s, 0.1 um units counting up when closing, starting half open.
struct Inverted {
  GripperNodeConfig node{};
  CanOpenGripperConfig grip{};
  Inverted() {
    node.node = 5;
    node.bitrate = 250'000;
    node.counts_per_mm = 10'000;
    node.closing_positive = true;
    node.start_width = 30'000;
    node.max_velocity = 1'500'000;
    node.heartbeat_ms = 20;
    grip.master.node = 5;
    grip.master.bitrate = 250'000;
    grip.count_at_min = 850'000;
    grip.count_at_max = 0;
    grip.homing_speed = 500'000;  // 50 mm/s
    grip.acceleration = 20'000'000;
    grip.following_window = 20'000;
  }
};

void start_ready(Bench& b, int cycles = 400) {
  LIEACT_CHECK(b.gripper.start() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(cycles));
}

}  // namespace

LIEACT_TEST(canopen_gripper_startup_script) {
  Bench b;
  LIEACT_CHECK(b.gripper.start() == HalStatus::Ok);
  int used = 0;
  (void)b.until([&](const GripperStatus&) { return b.gripper.phase() == CanOpenGripper::Phase::Ready; }, 200, &used);
  LIEACT_CHECK(b.gripper.phase() == CanOpenGripper::Phase::Ready);
  lieact::test::print_u64("cycles to ready (4 ms each)", static_cast<std::uint64_t>(used + 1));
  LIEACT_CHECK(used < 80);
  // 0x1017 was 0: the master switched the producer on (50 ms) and consumes it with 2 x 50 + 10 ms.
  LIEACT_CHECK(b.node.find(0x1017, 0)->value == 50u);
  LIEACT_CHECK(b.gripper.master().heartbeat_timeout() == 110 * kMs);
  // The mapping the node now holds (CiA 301 entries index << 16 | sub << 8 | bits).
  LIEACT_CHECK(b.node.find(0x1A00, 0)->value == 3 && b.node.find(0x1A00, 1)->value == 0x60410010u &&
               b.node.find(0x1A00, 2)->value == 0x60640020u && b.node.find(0x1A00, 3)->value == 0x60770010u);
  LIEACT_CHECK(b.node.find(0x1600, 0)->value == 2 && b.node.find(0x1600, 1)->value == 0x60400010u &&
               b.node.find(0x1600, 2)->value == 0x607A0020u);
  LIEACT_CHECK(b.node.find(0x1601, 0)->value == 2 && b.node.find(0x1601, 1)->value == 0x60810020u &&
               b.node.find(0x1601, 2)->value == 0x60720010u);
  LIEACT_CHECK(b.node.find(0x1800, 1)->value == 0x181u && b.node.find(0x1800, 2)->value == 1u);
  LIEACT_CHECK(b.node.find(0x1400, 1)->value == 0x201u && b.node.find(0x1401, 1)->value == 0x301u);
  LIEACT_CHECK(b.node.find(0x6061, 0)->value == 1u);  // profile position after homing
  LIEACT_CHECK(b.node.nmt_state() == NmtState::Operational);
  LIEACT_CHECK(b.node.drive_state() == cia402::State::OperationEnabled && b.node.homed());
  const char* expect = "lieact gripper sim";
  const char* got = b.gripper.device_name();
  bool same = true;
  for (int k = 0; expect[k] != '\0' || got[k] != '\0'; ++k) same = same && expect[k] == got[k];
  LIEACT_CHECK(same);
  LIEACT_CHECK(b.log.bad == 0);
  LIEACT_CHECK(b.log.nmt == 2);  // reset node, start
  LIEACT_CHECK(b.log.last_nmt.data[0] == 0x01 && b.log.last_nmt.data[1] == 1);
  // Every cycle in operational: RPDO2, RPDO1, SYNC; the node answers TPDO1 on each SYNC.
  const std::uint32_t s0 = b.log.sync, t0 = b.log.tpdo1, r0 = b.log.rpdo1;
  for (int k = 0; k < 25; ++k) (void)b.cycle();
  LIEACT_CHECK(b.log.sync - s0 == 25 && b.log.rpdo1 - r0 == 25 && b.log.tpdo1 - t0 == 25);
  LIEACT_CHECK(b.log.heartbeat >= 2);
  LIEACT_CHECK(b.gripper.master().refused().total == 0);
}

LIEACT_TEST(canopen_gripper_scenario_home_open_move_grasp_release) {
  Inverted cfg;
  Bench b(cfg.node, cfg.grip);
  LIEACT_CHECK(b.gripper.start() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(500));  // homing: 55 mm at 50 mm/s
  LIEACT_CHECK(b.node.homed() && b.node.width() == 85'000);
  GripperStatus st = b.cycle();
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 85'000 && st.force == 0);
  LIEACT_CHECK(b.gripper.master().heartbeat_timeout() == 50 * kMs);  // 2 x 20 + 10 ms
  // Move to 40 mm at 100 mm/s: 45 mm take 450 ms = 112.5 cycles (+ handshake latency).
  LIEACT_CHECK(b.gripper.move_to(40'000, 100'000) == HalStatus::Ok);
  int used = 0;
  st = b.until([](const GripperStatus& s) { return s.state == GripperState::Idle; }, 300, &used);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 40'000 && b.node.width() == 40'000);
  LIEACT_CHECK(used >= 112 && used <= 118);
  LIEACT_CHECK(b.node.find(0x607A, 0)->value == 450'000u);  // (85 - 40) mm x 10 000 counts/mm, closing positive
  LIEACT_CHECK(b.node.find(0x6081, 0)->value == 1'000'000u);  // 100 mm/s in counts/s
  // Grasp a 30 mm object, aiming at 10 mm with 50 N: stops on the object, holds 50 N.
  b.node.place_object(30'000);
  LIEACT_CHECK(b.gripper.grip(10'000, 50'000) == HalStatus::Ok);
  st = b.until([](const GripperStatus& s) { return s.state == GripperState::Holding; }, 200);
  LIEACT_CHECK(st.state == GripperState::Holding && st.width == 30'000);
  LIEACT_CHECK(b.node.find(0x6072, 0)->value == 357u);  // 50 N / 140 N rated, per mille
  LIEACT_CHECK_NEAR(st.force, 50'000, 140);             // one per mille of the rated force
  for (int k = 0; k < 50; ++k) st = b.cycle();          // holding stays holding (no following error fault)
  LIEACT_CHECK(st.state == GripperState::Holding && st.width == 30'000);
  // Release: open, the object stays behind.
  LIEACT_CHECK(b.gripper.open() == HalStatus::Ok);
  b.cycle();
  st = b.until(not_moving, 300);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 85'000 && st.force == 0 && !b.node.blocked());
  b.node.remove_object();
  LIEACT_CHECK(b.gripper.close() == HalStatus::Ok);
  b.cycle();
  st = b.until(not_moving, 300);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 0);
  // A grip that closes on nothing ends Lost.
  LIEACT_CHECK(b.gripper.open() == HalStatus::Ok);
  b.cycle();
  (void)b.until(not_moving, 300);
  LIEACT_CHECK(b.gripper.grip(20'000, 30'000) == HalStatus::Ok);
  b.cycle();
  st = b.until(not_moving, 300);
  LIEACT_CHECK(st.state == GripperState::Lost && st.width == 20'000 && st.force == 0);
  LIEACT_CHECK(b.log.bad == 0);
  // stop(): the fingers hold (halt), the node is told to stop (NMT stopped).
  b.gripper.stop();
  (void)b.advance(10 * kMs);
  LIEACT_CHECK(b.node.nmt_state() == NmtState::Stopped && b.node.width() == 20'000);
}

LIEACT_TEST(canopen_gripper_fault_heartbeat_lost) {
  Bench b;
  start_ready(b);
  (void)b.cycle();
  b.node.set_heartbeat(false);
  int used = 0;
  GripperStatus st = b.until(is_fault, 100, &used);
  LIEACT_CHECK(kind_of(st) == FaultKind::HeartbeatLost);
  // Detected between the consumer timeout (110 ms after the last beat) and one period later.
  LIEACT_CHECK((used + 1) * 4 >= 60 && (used + 1) * 4 <= 110 + 4);
  LIEACT_CHECK(b.gripper.open() == HalStatus::LinkDown && b.gripper.move_to(1000, 1000) == HalStatus::LinkDown);
  b.node.set_heartbeat(true);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(200));
  LIEACT_CHECK(b.gripper.move_to(40'000, 150'000) == HalStatus::Ok);
  b.cycle();
  st = b.until(not_moving, 200);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 40'000);
}

LIEACT_TEST(canopen_gripper_fault_emcy_and_fault_reset) {
  Bench b;
  start_ready(b);
  LIEACT_CHECK(b.gripper.move_to(10'000, 50'000) == HalStatus::Ok);
  for (int k = 0; k < 20; ++k) (void)b.cycle();
  const std::uint32_t nmt_before = b.log.nmt;
  b.node.inject_fault(0x2310);  // continuous over-current
  GripperStatus st = b.until(is_fault, 5);
  LIEACT_CHECK(kind_of(st) == FaultKind::Emcy);
  LIEACT_CHECK((st.fault_code & 0xFFFF) == 0x2310 && ((st.fault_code >> 16) & 0xFF) == 0x03);
  LIEACT_CHECK(b.gripper.fault().emcy.code == 0x2310 && b.log.last_emcy == 0x2310);
  const Micrometres w = b.node.width();
  for (int k = 0; k < 10; ++k) st = b.cycle();
  LIEACT_CHECK(st.state == GripperState::Fault && b.node.width() == w);  // the drive stopped
  LIEACT_CHECK(b.gripper.open() == HalStatus::Fault);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
  st = b.cycle();
  LIEACT_CHECK(st.state != GripperState::Fault && st.fault_code == 0);
  LIEACT_CHECK(b.ready_within(50));
  LIEACT_CHECK(b.log.nmt == nmt_before);  // fault reset through the controlword, no NMT reset
  LIEACT_CHECK(b.log.last_emcy == 0x0000);  // the node's error reset EMCY
  LIEACT_CHECK(b.gripper.homed() && b.node.homed());
  LIEACT_CHECK(b.gripper.move_to(10'000, 150'000) == HalStatus::Ok);
  b.cycle();
  st = b.until(not_moving, 200);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 10'000);
}

LIEACT_TEST(canopen_gripper_fault_sdo_abort_and_timeout) {
  {
    Bench b;
    LIEACT_CHECK(b.gripper.start() == HalStatus::Ok);
    b.node.abort_next_sdo(sdo::kAbortDeviceState);
    GripperStatus st = b.until(is_fault, 50);
    LIEACT_CHECK(kind_of(st) == FaultKind::SdoAbort && (st.fault_code & 0xFFFFFF) == 0x100000u);  // 0x1000:00
    LIEACT_CHECK(b.gripper.fault().sdo.abort_code == sdo::kAbortDeviceState && b.gripper.fault().sdo.server_abort);
    LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
    LIEACT_CHECK(b.ready_within(200));
  }
  {
    Bench b;
    LIEACT_CHECK(b.gripper.start() == HalStatus::Ok);
    for (int k = 0; k < 4; ++k) (void)b.cycle();
    b.node.mute_sdo(true);
    int used = 0;
    GripperStatus st = b.until(is_fault, 100, &used);
    LIEACT_CHECK(kind_of(st) == FaultKind::SdoAbort);
    LIEACT_CHECK(b.gripper.fault().sdo.status == HalStatus::Timeout &&
                 b.gripper.fault().sdo.abort_code == sdo::kAbortTimeout && !b.gripper.fault().sdo.server_abort);
    LIEACT_CHECK(used >= 24 && used <= 27);  // 100 ms SDO timeout in 4 ms cycles
    (void)b.cycle();
    LIEACT_CHECK(b.log.last_sdo_rx.data[0] == 0x80 && get_u32(&b.log.last_sdo_rx.data[4]) == sdo::kAbortTimeout);
    b.node.mute_sdo(false);
    LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
    LIEACT_CHECK(b.ready_within(200));
  }
}

LIEACT_TEST(canopen_gripper_fault_bus_off) {
  Bench b;
  start_ready(b);
  b.net.endpoint(0).inject_bus_off();
  GripperStatus st = b.until(is_fault, 3);
  LIEACT_CHECK(kind_of(st) == FaultKind::BusOff);
  LIEACT_CHECK(b.gripper.close() == HalStatus::LinkDown);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);  // controller restarted, node reset, homed again
  LIEACT_CHECK(b.net.endpoint(0).state() == BusState::Active);
  LIEACT_CHECK(b.ready_within(200));
  LIEACT_CHECK(b.gripper.homed());
}

LIEACT_TEST(canopen_gripper_fault_following_error) {
  Bench b;
  start_ready(b);
  b.node.inject_following_error();
  LIEACT_CHECK(b.gripper.move_to(20'000, 100'000) == HalStatus::Ok);
  GripperStatus st = b.until(is_fault, 20);
  LIEACT_CHECK(kind_of(st) == FaultKind::FollowingError);
  LIEACT_CHECK((b.gripper.controlword() & cia402::kCwHalt) != 0);  // halt sent
  for (int k = 0; k < 2; ++k) (void)b.cycle();                     // ... and reached the node
  const Micrometres w = b.node.width();
  for (int k = 0; k < 5; ++k) (void)b.cycle();
  LIEACT_CHECK(b.node.width() == w);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(50));
  for (int k = 0; k < 30; ++k) (void)b.cycle();
  LIEACT_CHECK(b.node.width() == w);  // the re-enabled drive stays where it stopped
}

LIEACT_TEST(canopen_gripper_fault_command_refused) {
  Bench b;
  start_ready(b);
  b.node.refuse_commands(true);
  LIEACT_CHECK(b.gripper.move_to(20'000, 100'000) == HalStatus::Ok);
  int used = 0;
  GripperStatus st = b.until(is_fault, 100, &used);
  LIEACT_CHECK(kind_of(st) == FaultKind::CommandRefused);
  LIEACT_CHECK(used * 4 >= 200 && used * 4 <= 220);  // set-point acknowledge timeout 200 ms
  LIEACT_CHECK((b.gripper.controlword() & cia402::kCwNewSetPoint) == 0);  // the set-point request is withdrawn
  const Micrometres w0 = b.node.width();
  b.node.refuse_commands(false);  // the drive listens again: it must not start the old move
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(50));
  for (int k = 0; k < 30; ++k) (void)b.cycle();
  LIEACT_CHECK(b.node.width() == w0);
  // Refused at start-up (the drive never leaves switch on disabled): CommandRefused too.
  Bench c;
  c.node.refuse_commands(true);
  LIEACT_CHECK(c.gripper.start() == HalStatus::Ok);
  st = c.until(is_fault, 400);
  LIEACT_CHECK(kind_of(st) == FaultKind::CommandRefused && (st.fault_code & 0xFFFF) == 0x0240);
}

LIEACT_TEST(canopen_gripper_quick_stop) {
  Bench b;
  start_ready(b);
  LIEACT_CHECK(b.gripper.move_to(0, 50'000) == HalStatus::Ok);
  for (int k = 0; k < 30; ++k) (void)b.cycle();
  LIEACT_CHECK(b.gripper.quick_stop() == HalStatus::Ok);
  for (int k = 0; k < 3; ++k) (void)b.cycle();
  LIEACT_CHECK(b.node.drive_state() == cia402::State::QuickStopActive);
  const Micrometres w = b.node.width();
  GripperStatus st{};
  for (int k = 0; k < 10; ++k) st = b.cycle();
  LIEACT_CHECK(b.node.width() == w && w > 0 && st.state == GripperState::Idle);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
  LIEACT_CHECK(b.ready_within(50));
  LIEACT_CHECK(b.node.drive_state() == cia402::State::OperationEnabled);
}

LIEACT_TEST(canopen_gripper_babbling_bus) {
  // Two malformed or foreign frames per millisecond from the node's side all along: the
  // master refuses each with a reason and the scenario still runs.
  Bench b;
  b.babbling = true;
  const std::uint64_t seed = lieact::test::seed();
  lieact::test::print_u64("babble seed", seed);
  b.node.babble(2, seed);
  start_ready(b);
  LIEACT_CHECK(b.gripper.move_to(25'000, 150'000) == HalStatus::Ok);
  b.cycle();
  GripperStatus st = b.until(not_moving, 200);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 25'000);
  const RefusedFrames& r = b.gripper.master().refused();
  lieact::test::print_u64("frames refused", r.total);
  LIEACT_CHECK(r.total > 100);
  LIEACT_CHECK(r.by_reason[static_cast<std::size_t>(FrameError::WrongLength)] > 0);
  LIEACT_CHECK(r.by_reason[static_cast<std::size_t>(FrameError::BadValue)] > 0);
  LIEACT_CHECK(r.by_reason[static_cast<std::size_t>(FrameError::Extended)] > 0);
  LIEACT_CHECK(r.by_reason[static_cast<std::size_t>(FrameError::Remote)] > 0);
  LIEACT_CHECK(b.gripper.master().overflows() == 0);
}

LIEACT_TEST(canopen_gripper_fault_foreign_nmt) {
  // Another master on the bus (endpoint 2) sends NMT commands to our node.
  {
    Bench b;
    start_ready(b);
    LIEACT_CHECK(b.net.endpoint(2).send(encode_nmt(NmtCommand::PreOperational, 1)) == HalStatus::Ok);
    GripperStatus st = b.until(is_fault, 40);  // the next heartbeat (50 ms) shows 0x7F
    LIEACT_CHECK(kind_of(st) == FaultKind::NodeState && (st.fault_code & 0xFF) == 0x7F);
    LIEACT_CHECK(b.node.nmt_state() == NmtState::PreOperational);
    LIEACT_CHECK(b.gripper.open() == HalStatus::LinkDown);
    LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
    LIEACT_CHECK(b.ready_within(200));
  }
  {
    Bench b;
    start_ready(b);
    // Reset communication: the node reboots with its default PDO mapping.
    LIEACT_CHECK(b.net.endpoint(2).send(encode_nmt(NmtCommand::ResetCommunication, 0)) == HalStatus::Ok);
    GripperStatus st = b.until(is_fault, 5);
    LIEACT_CHECK(kind_of(st) == FaultKind::NodeRestarted);
    LIEACT_CHECK(b.node.find(0x1A00, 0)->value == 1u);  // defaults back
    LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);
    LIEACT_CHECK(b.ready_within(200));
    LIEACT_CHECK(b.node.find(0x1A00, 0)->value == 3u);  // remapped by the new start-up
  }
}

LIEACT_TEST(canopen_gripper_fault_no_feedback) {
  // Another master invalidates TPDO1 (the node keeps its heartbeat): the SYNCs go unanswered.
  Bench b;
  start_ready(b);
  CanFrame inv = sdo::frame(cob_sdo_rx(1), 0x23, 0x1800, 1, kPdoInvalid | 0x181);
  LIEACT_CHECK(b.net.endpoint(2).send(inv) == HalStatus::Ok);
  int used = 0;
  GripperStatus st = b.until(is_fault, 60, &used);
  LIEACT_CHECK(kind_of(st) == FaultKind::NoFeedback);
  LIEACT_CHECK(used * 4 >= 100 && used * 4 <= 112);  // feedback timeout 100 ms
  LIEACT_CHECK(b.gripper.open() == HalStatus::LinkDown);
  LIEACT_CHECK(b.gripper.reset() == HalStatus::Ok);  // full restart remaps TPDO1
  LIEACT_CHECK(b.ready_within(200));
}
