/// MXT protocol (hal/mxt/protocol.hpp) against datagrams built by hand from the public layout
/// (offsets and IEEE-754 bit patterns written out here, independently of the codec), and the
/// MxtArm backend against the controller model over the in-memory datagram network.
#include <lieact/control/task.hpp>
#include <lieact/hal/control_loop.hpp>
#include <lieact/hal/mxt/chain_pose.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/hal/sim/sim_gripper.hpp>
#include <lieact/hal/mxt/sim_peer.hpp>
#include <lieact/hal/sim/sim_clock.hpp>
#include <lieact/hal/sim/sim_datagram.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact_test/test.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace {

using namespace lieact::hal;
using namespace lieact::hal::mxt;
using Bytes = std::array<std::uint8_t, 196>;

// Hand-built datagrams: little-endian fields at the public offsets.
void set16(Bytes& b, std::size_t off, std::uint16_t v) {
  b[off] = static_cast<std::uint8_t>(v & 0xFF);
  b[off + 1] = static_cast<std::uint8_t>(v >> 8);
}
void set32(Bytes& b, std::size_t off, std::uint32_t v) {
  b[off] = static_cast<std::uint8_t>(v & 0xFF);
  b[off + 1] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
  b[off + 2] = static_cast<std::uint8_t>((v >> 16) & 0xFF);
  b[off + 3] = static_cast<std::uint8_t>(v >> 24);
}
// binary32 bit patterns of the values used below.
constexpr std::uint32_t kOne = 0x3F800000u, kMinus2_5 = 0xC0200000u, kHalf = 0x3F000000u, kQuarter = 0x3E800000u,
                        kNaN = 0x7FC00000u, kInf = 0x7F800000u, kMinusInf = 0xFF800000u, k300 = 0x43960000u;

/// A joint move: joints (1, -2.5, 0.5, 0.25, 0...), output I/O at 900 mask 0x00FF data 0x12,
/// TCount 7, CCount 0x01020304, monitors: joint, filtered joint, encoder joint, pulse.
Bytes joint_move_bytes() {
  Bytes b{};
  set16(b, 0, 1);
  set16(b, 2, 2);
  set16(b, 4, 2);
  set32(b, 8, kOne);
  set32(b, 12, kMinus2_5);
  set32(b, 16, kHalf);
  set32(b, 20, kQuarter);
  set16(b, 48, 1);
  set16(b, 50, 1);
  set16(b, 52, 900);
  set16(b, 54, 0x00FF);
  set16(b, 56, 0x0012);
  set16(b, 58, 7);
  set32(b, 60, 0x01020304u);
  set16(b, 64, 5);
  set16(b, 108, 8);
  set16(b, 152, 3);
  return b;
}

LIEACT_TEST(mxt_decodes_hand_built_joint_move) {
  const Bytes b = joint_move_bytes();
  LIEACT_CHECK(b[52] == 0x84 && b[53] == 0x03);  // 900 little-endian
  LIEACT_CHECK(b[60] == 0x04 && b[63] == 0x01);
  const Decoded d = decode(b.data(), b.size(), false);
  LIEACT_CHECK(d.ok());
  const Datagram& v = d.value;
  LIEACT_CHECK(v.command == 1 && v.send_type == 2 && v.reply_type == 2 && v.reserved == 0);
  LIEACT_CHECK(v.payload.real(0) == 1.0f && v.payload.real(1) == -2.5f && v.payload.real(2) == 0.5f &&
               v.payload.real(3) == 0.25f && v.payload.real(4) == 0.0f && v.payload.real(7) == 0.0f);
  LIEACT_CHECK(v.send_io_type == 1 && v.reply_io_type == 1 && v.bit_top == 900 && v.bit_mask == 0x00FF &&
               v.io_data == 0x12 && v.tcount == 7 && v.ccount == 0x01020304u);
  LIEACT_CHECK(v.monitor_type(0) == 2 && v.monitor_type(1) == 5 && v.monitor_type(2) == 8 && v.monitor_type(3) == 3);
  // Re-encoding gives the same bytes.
  Bytes out{};
  LIEACT_CHECK(encode(v, out.data(), out.size()) == 196);
  LIEACT_CHECK(out == b);
}

LIEACT_TEST(mxt_encodes_at_public_offsets) {
  const float q[6] = {1.0f, -2.5f, 0.5f, 0.25f, 0.0f, 0.0f};
  Datagram d = joint_command(Command::Move, q, 6, 0x01020304u,
                             {DataType::Joint, DataType::FilteredJoint, DataType::EncoderJoint, DataType::Pulse});
  d.send_io_type = 1;
  d.reply_io_type = 1;
  d.bit_top = 900;
  d.bit_mask = 0x00FF;
  d.io_data = 0x12;
  d.tcount = 7;
  Bytes out{};
  LIEACT_CHECK(encode(d, out.data(), out.size()) == 196);
  LIEACT_CHECK(out == joint_move_bytes());
  LIEACT_CHECK(encode(d, out.data(), 195) == 0);  // too small: nothing written
}

LIEACT_TEST(mxt_pose_and_pulse_payloads) {
  Bytes b{};
  set16(b, 0, 1);
  set16(b, 2, 1);  // XYZ
  set32(b, 8, k300);  // x = 300 mm
  set32(b, 12, kMinus2_5);
  set32(b, 16, kHalf);
  set32(b, 20, kQuarter);  // a (rad)
  set32(b, 40, 7);         // structure flag 1 at payload offset 32
  set32(b, 44, 0x00100000u);
  set16(b, 64, 3);  // slot 1: pulses
  set32(b, 68, 0xFFFFFFFFu);  // -1
  set32(b, 72, 0x80000000u);  // INT32_MIN
  set32(b, 68 + 28, 123456);
  const Decoded d = decode(b.data(), b.size(), false);
  LIEACT_CHECK(d.ok());
  const Pose p = pose_of(d.value.payload);
  LIEACT_CHECK(p.x == 300.0f && p.y == -2.5f && p.z == 0.5f && p.a == 0.25f && p.b == 0.0f);
  LIEACT_CHECK(p.flags1 == 7u && p.flags2 == 0x00100000u);
  LIEACT_CHECK(d.value.slot1.data.integer(0) == -1 && d.value.slot1.data.integer(1) == INT32_MIN &&
               d.value.slot1.data.integer(7) == 123456);
  // make_pose writes the same payload words.
  LIEACT_CHECK(make_pose(p) == d.value.payload);
  // Pulses are integers: an all-ones exponent there is not a NaN.
  set16(b, 108, 9);
  set32(b, 112, kNaN);
  LIEACT_CHECK(decode(b.data(), b.size(), true).ok());
}

LIEACT_TEST(mxt_refuses_with_a_reason) {
  const Bytes good = joint_move_bytes();
  LIEACT_CHECK(decode(good.data(), 195, false).error == DecodeError::WrongSize);
  LIEACT_CHECK(decode(good.data(), 0, false).error == DecodeError::WrongSize);
  LIEACT_CHECK(decode(nullptr, 196, false).error == DecodeError::WrongSize);
  std::uint8_t big[197] = {};
  LIEACT_CHECK(decode(big, sizeof big, false).error == DecodeError::WrongSize);

  auto with = [&](auto edit) {
    Bytes b = good;
    edit(b);
    return b;
  };
  auto err = [](const Bytes& b, bool reply = false, CounterRule r = {}) { return decode(b.data(), b.size(), reply, r).error; };
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 0, 2); })) == DecodeError::UnknownCommand);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 0, 254); })) == DecodeError::UnknownCommand);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 2, 12); })) == DecodeError::UnknownType);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 2, 0); })) == DecodeError::UnknownType);   // a move of nothing
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 2, 5); })) == DecodeError::UnknownType);   // filtered is not commandable
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 4, 12); })) == DecodeError::UnknownType);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 108, 99); })) == DecodeError::UnknownType);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 152, 0xFFFF); })) == DecodeError::UnknownType);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 48, 3); })) == DecodeError::UnknownIoType);
  LIEACT_CHECK(err(with([](Bytes& b) { set16(b, 50, 7); })) == DecodeError::UnknownIoType);
  LIEACT_CHECK(err(with([](Bytes& b) { set32(b, 12, kNaN); })) == DecodeError::NonFinite);
  LIEACT_CHECK(err(with([](Bytes& b) { set32(b, 36, kMinusInf); })) == DecodeError::NonFinite);  // axis 8
  // Slot 1 is a filtered joint: an infinity there is refused in commands and replies.
  LIEACT_CHECK(err(with([](Bytes& b) { set32(b, 68, kInf); })) == DecodeError::NonFinite);
  LIEACT_CHECK(err(with([](Bytes& b) { set32(b, 68, kInf); }), true) == DecodeError::NonFinite);
  // Slot 3 is pulses: any bits are an integer.
  LIEACT_CHECK(err(with([](Bytes& b) { set32(b, 156, kNaN); })) == DecodeError::None);
  // The payload of a null command is not read; in a reply payload 0 is read as slot 0 (joint).
  const Bytes null_nan = with([](Bytes& b) {
    set16(b, 0, 0);
    set16(b, 2, 0);
    set32(b, 8, kNaN);
  });
  LIEACT_CHECK(err(null_nan) == DecodeError::None);
  LIEACT_CHECK(err(null_nan, true) == DecodeError::NonFinite);
  // Counter: after 0x01020304, the same is a duplicate, an older one goes backwards; the
  // counter may wrap.
  LIEACT_CHECK(err(good, false, CounterRule{true, 0x01020304u}) == DecodeError::CounterRepeated);
  LIEACT_CHECK(err(good, false, CounterRule{true, 0x01020305u}) == DecodeError::CounterBackwards);
  LIEACT_CHECK(err(good, false, CounterRule{true, 0x01020303u}) == DecodeError::None);
  const Bytes wrapped = with([](Bytes& b) { set32(b, 60, 2); });
  LIEACT_CHECK(err(wrapped, false, CounterRule{true, 0xFFFFFFFEu}) == DecodeError::None);
  LIEACT_CHECK(err(good, false, CounterRule{true, 2}) == DecodeError::None);
  for (std::size_t e = 0; e < kDecodeErrorCount; ++e) LIEACT_CHECK(to_string(static_cast<DecodeError>(e))[0] != '?');
}

LIEACT_TEST(mxt_random_datagrams_round_trip) {
  auto rng = lieact::test::rng_for(0x3a7);
  for (int k = 0; k < 2000; ++k) {
    Datagram d;
    const std::uint16_t cmds[3] = {0, 1, 255};
    d.command = cmds[rng.below(3)];
    d.send_type = static_cast<std::uint16_t>(1 + rng.below(3));
    for (int s = 0; s < kMonitors; ++s) d.set_monitor_type(s, static_cast<DataType>(rng.below(12)));
    d.send_io_type = static_cast<std::uint16_t>(rng.below(3));
    d.reply_io_type = static_cast<std::uint16_t>(rng.below(3));
    d.bit_top = static_cast<std::uint16_t>(rng.next_u64());
    d.bit_mask = static_cast<std::uint16_t>(rng.next_u64());
    d.io_data = static_cast<std::uint16_t>(rng.next_u64());
    d.tcount = static_cast<std::uint16_t>(rng.next_u64());
    d.ccount = static_cast<std::uint32_t>(rng.next_u64());
    for (int s = 0; s < kMonitors; ++s)
      for (int i = 0; i < kAxes; ++i) d.monitor(s).set_real(i, static_cast<float>(rng.uniform(-1e4, 1e4)));
    d.slot2.data.flags1 = static_cast<std::uint32_t>(rng.next_u64());
    Bytes b{};
    LIEACT_CHECK(encode(d, b.data(), b.size()) == 196);
    const Decoded r = decode(b.data(), b.size(), false);
    LIEACT_CHECK(r.ok());
    LIEACT_CHECK(r.value == d);
    // The ccount field sits at 60 whatever the host's byte order.
    LIEACT_CHECK(b[60] == static_cast<std::uint8_t>(d.ccount & 0xFF) && b[63] == static_cast<std::uint8_t>(d.ccount >> 24));
  }
}

// ------------------------------------------------------------------------------------------
/// R = Rz(c) Ry(b) Rx(a) from the three elementary matrices, row-major (independent of
/// xyz_abc_of's extraction).
void rpy_matrix(double a, double b, double c, double R[9]) {
  const double rx[9] = {1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a)};
  const double ry[9] = {std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b)};
  const double rz[9] = {std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1};
  double zy[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      zy[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) zy[3 * i + j] += rz[3 * i + k] * ry[3 * k + j];
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[3 * i + j] = 0;
      for (int k = 0; k < 3; ++k) R[3 * i + j] += zy[3 * i + k] * rx[3 * k + j];
    }
}

/// The XYZ feedback convention (docs/mxt.md): metres -> mm, R = Rz(C) Ry(B) Rx(A); angles
/// recovered for random and edge poses (B near and at +-pi/2: the recomposed matrix matches).
LIEACT_TEST(mxt_xyz_abc_convention) {
  lieact::test::Rng rng = lieact::test::rng_for(1701);
  const double pi = 3.14159265358979323846;
  for (int n = 0; n < 2000; ++n) {
    double a = rng.uniform(-pi, pi), b = rng.uniform(-pi / 2, pi / 2), c = rng.uniform(-pi, pi);
    if (n == 0) a = b = c = 0;
    if (n == 1) b = pi / 2;
    if (n == 2) b = -pi / 2;
    if (n == 3) b = pi / 2 - 1e-7;
    double R[9];
    rpy_matrix(a, b, c, R);
    const double t[3] = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    float out[6];
    xyz_abc_of(R, t, out);
    for (int i = 0; i < 3; ++i) LIEACT_CHECK(std::fabs(static_cast<double>(out[i]) - t[i] * 1e3) <= 1e-4);
    double back[9];
    rpy_matrix(out[3], out[4], out[5], back);
    for (int i = 0; i < 9; ++i) LIEACT_CHECK(std::fabs(back[i] - R[i]) <= 2e-6);
    if (std::fabs(std::fabs(b) - pi / 2) > 1e-3) {
      LIEACT_CHECK(std::fabs(static_cast<double>(out[3]) - a) <= 2e-6);
      LIEACT_CHECK(std::fabs(static_cast<double>(out[4]) - b) <= 2e-6);
      LIEACT_CHECK(std::fabs(static_cast<double>(out[5]) - c) <= 2e-6);
    }
  }
}

/// The model answers the XYZ reply types with its pose callback of the command (1), the
/// filter (4) and the encoders (7), read from the reply's bytes at the public offsets
/// (payload 0 at 8, slot k's type at 64 + 44 (k - 1), its payload 4 bytes on); without a
/// callback, zeros.
LIEACT_TEST(mxt_model_answers_xyz_feedback) {
  const auto m = lieact::models::rv6s<float>();
  ControllerConfig c = controller_config(m.limits, m.ready, 7'110'000);
  auto q_of = [](const std::uint8_t* b, std::size_t off) {
    std::uint32_t w = 0;
    for (int i = 3; i >= 0; --i) w = (w << 8) | b[off + static_cast<std::size_t>(i)];
    return std::bit_cast<float>(w);
  };
  float q[6];  // one small step from the start (a move beyond the per-cycle limit is refused)
  for (int i = 0; i < 6; ++i) q[i] = m.ready(i) + (i % 2 == 0 ? 0.001f : -0.001f);
  for (int with = 0; with < 2; ++with) {
    if (with != 0) {
      c.pose = [](const float* j, float* out, const void* ctx) {
        const float k = *static_cast<const float*>(ctx);
        for (int i = 0; i < 6; ++i) out[i] = k * j[i] + static_cast<float>(i);
      };
      static const float kScale = 1000.0f;
      c.pose_ctx = &kScale;
    }
    ControllerModel model(c);
    Bytes in{}, out{};
    Datagram null = joint_command(Command::Null, q, 6, 1, {DataType::Null, DataType::Null, DataType::Null, DataType::Null});
    LIEACT_CHECK(encode(null, in.data(), in.size()) == 196);
    LIEACT_CHECK(model.answer(in.data(), in.size(), 0, out.data()));
    const Datagram d = joint_command(Command::Move, q, 6, 2, {DataType::Pose, DataType::FilteredPose, DataType::EncoderPose, DataType::Joint});
    LIEACT_CHECK(encode(d, in.data(), in.size()) == 196);
    LIEACT_CHECK(model.answer(in.data(), in.size(), 7'110'000, out.data()));
    LIEACT_CHECK(out[2] == 1 && out[3] == 0);  // reply's payload type: XYZ
    for (int i = 0; i < 6; ++i) {
      const float want = with != 0 ? 1000.0f * q[i] + static_cast<float>(i) : 0.0f;
      LIEACT_CHECK(std::fabs(q_of(out.data(), 8 + 4 * static_cast<std::size_t>(i)) - want) <= 1e-3f);  // the command's pose
    }
    for (std::size_t off = 40; off < 48; ++off) LIEACT_CHECK(out[off] == 0);  // structure flags
    LIEACT_CHECK(out[64] == 4 && out[108] == 7);
    for (int i = 0; i < 6; ++i) {
      // The filter and the encoders lag behind the command but stay at or between start and q.
      const float lo = with != 0 ? 1000.0f * std::min(q[i], m.ready(i)) + static_cast<float>(i) : 0.0f;
      const float hi = with != 0 ? 1000.0f * std::max(q[i], m.ready(i)) + static_cast<float>(i) : 0.0f;
      for (const std::size_t base : {std::size_t{68}, std::size_t{112}}) {
        const float v = q_of(out.data(), base + 4 * static_cast<std::size_t>(i));
        LIEACT_CHECK(v >= lo - 1e-3f && v <= hi + 1e-3f);
      }
    }
  }
}

// The backend against the model

constexpr lieact::TimeNs kPeriod = 7'110'000;
using Arm = MxtArm<float, 6>;

struct Rig {
  SimDatagramNetwork<2, 8> net;
  SimClock clock{1'000'000'000};
  SimPeer<> peer;
  Arm arm;
  explicit Rig(Arm::Config c = config(), std::uint64_t seed = 1)
      : peer(net.socket(1), controller(), seed), arm(net.socket(0), clock, c) {
    LIEACT_CHECK(peer.open() == HalStatus::Ok);
  }
  static ControllerConfig controller() {
    const auto m = lieact::models::rv6s<float>();
    return controller_config(m.limits, m.ready, kPeriod);
  }
  static Arm::Config config() {
    Arm::Config c;
    c.period_ns = kPeriod;
    return c;
  }
  /// One controller cycle: the peer answers what arrived, time moves one period.
  void cycle() {
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
  }
  /// cycle + read + command hold q (what the control loop does each period).
  HalStatus loop(const Arm::Vector& q, JointFeedback<float, 6>& fb) {
    cycle();
    const HalStatus s = arm.read_feedback(fb);
    (void)arm.command(q, clock.now());
    return s;
  }
};

LIEACT_TEST(mxt_arm_handshake_seeds_the_command) {
  Rig r;
  const auto ready = lieact::models::rv6s<float>().ready;
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  LIEACT_CHECK(r.arm.state() == LinkState::Up);
  LIEACT_CHECK(!r.arm.handshaken());
  // Only nulls go out: a command before the first reply repeats the null (never a move);
  // its set-point becomes the target once the reply seeded the position.
  LIEACT_CHECK(r.arm.command(ready, r.clock.now()) == HalStatus::Ok);
  r.peer.pump(r.clock.now());
  LIEACT_CHECK(r.peer.counters().received == 2u);
  LIEACT_CHECK(r.peer.model().counters().nulls == 2u && r.peer.model().counters().moves == 0u);
  (void)r.clock.advance(kPeriod);
  JointFeedback<float, 6> fb;
  LIEACT_CHECK(r.arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(r.arm.handshaken());
  for (int i = 0; i < 6; ++i) {
    LIEACT_CHECK(r.arm.setpoint()(i) == ready(i));
    LIEACT_CHECK(fb.q(i) == ready(i));
  }
  // A cycle without a command: after 1.5 periods of silence the next read sends the held
  // set-point, a move of the seeded joints.
  (void)r.clock.advance(kPeriod);
  LIEACT_CHECK(r.arm.read_feedback(fb) == HalStatus::WouldBlock);
  r.peer.pump(r.clock.now());
  const Datagram& m = r.peer.last_command();
  LIEACT_CHECK(m.command == 1 && m.send_type == 2);
  for (int i = 0; i < 6; ++i) LIEACT_CHECK(m.payload.real(i) == ready(i));
  LIEACT_CHECK(r.peer.model().error() == ControllerError::None);
}

LIEACT_TEST(mxt_arm_one_move_per_cycle_and_end_on_stop) {
  Rig r;
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  Arm::Vector q = lieact::models::rv6s<float>().ready;
  std::uint64_t before = 0;
  std::uint32_t last_cc = 0;
  int samples = 0;
  for (int k = 0; k < 200; ++k) {
    q(0) += 0.005f;  // 0.7 rad/s: inside the per-cycle limit
    if (r.loop(q, fb) == HalStatus::Ok) ++samples;
    if (k > 0) {
      LIEACT_CHECK(r.peer.counters().received - before == 1u);  // one datagram per cycle
      LIEACT_CHECK(r.peer.last_command().ccount == last_cc + 1u);
    }
    before = r.peer.counters().received;
    last_cc = r.peer.last_command().ccount;
  }
  LIEACT_CHECK(samples == 200);
  // Feedback is the encoder (one cycle behind the commanded joint in the model, no filter).
  LIEACT_CHECK_NEAR(r.arm.last_reply().commanded(0) - r.arm.last_reply().encoder(0), 0.005, 1e-5);
  LIEACT_CHECK_NEAR(fb.qd(0), 0.005 / 7.11e-3, 1e-2);
  LIEACT_CHECK(r.arm.counters().misses == 0u && r.arm.counters().late == 0u);
  r.arm.stop();
  r.peer.pump(r.clock.now());
  LIEACT_CHECK(r.peer.last_command().command == 255);
  LIEACT_CHECK(r.peer.model().session() == Session::Ended);
  LIEACT_CHECK(r.arm.state() == LinkState::Down);
  // start again: a new session from where the arm stands.
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  r.cycle();
  LIEACT_CHECK(r.arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(r.peer.model().session() == Session::Active);
  LIEACT_CHECK_NEAR(fb.q(0), q(0), 1e-6);
}

/// Silence: a datagram is a miss once it waited more than 2 cycles; 3 misses in a row make
/// the link Lost. Replies sent in cycle k are read at cycle k+1: the first unanswered
/// datagram (sent at the end of cycle s) is missed at the read of cycle s+3, so Lost comes
/// at the read of cycle s+5; an answer brings the link back Up in the next cycle.
LIEACT_TEST(mxt_arm_lost_after_consecutive_misses) {
  Arm::Config c = Rig::config();
  c.lost_latches_fault = false;
  Rig r(c);
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  const Arm::Vector q = lieact::models::rv6s<float>().ready;
  for (int k = 0; k < 10; ++k) LIEACT_CHECK(r.loop(q, fb) != HalStatus::LinkDown);
  r.peer.faults.silent = true;  // the datagram of cycle 9 is the first unanswered
  int lost_at = -1;
  for (int k = 10; k < 30 && lost_at < 0; ++k)
    if (r.loop(q, fb) == HalStatus::LinkDown) lost_at = k;
  LIEACT_CHECK(lost_at == 9 + 2 + 3);
  LIEACT_CHECK(r.arm.state() == LinkState::Lost);
  LIEACT_CHECK(r.arm.counters().lost_events == 1u);
  LIEACT_CHECK(r.arm.command(q, r.clock.now()) == HalStatus::LinkDown);
  // While Lost the backend still sends one datagram per cycle (held set-point).
  r.loop(q, fb);
  const std::uint64_t rx = r.peer.counters().received;
  r.loop(q, fb);
  LIEACT_CHECK(r.peer.counters().received == rx + 1u);
  r.peer.faults.silent = false;
  HalStatus s = HalStatus::LinkDown;
  for (int k = 0; k < 3 && s != HalStatus::Ok; ++k) s = r.loop(q, fb);
  LIEACT_CHECK(s == HalStatus::Ok);
  LIEACT_CHECK(r.arm.state() == LinkState::Up);
}

/// A burst of N - 1 = 2 lost replies is survived; a burst of N = 3 (and N + 1) loses the link.
LIEACT_TEST(mxt_arm_drop_bursts) {
  const Arm::Vector q = lieact::models::rv6s<float>().ready;
  for (std::uint32_t burst = 2; burst <= 4; ++burst) {
    Rig r;
    LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
    JointFeedback<float, 6> fb;
    for (int k = 0; k < 10; ++k) (void)r.loop(q, fb);
    r.peer.faults.burst_drop = burst;
    int lost = 0;
    for (int k = 0; k < 30; ++k)
      if (r.loop(q, fb) == HalStatus::LinkDown) ++lost;
    LIEACT_CHECK(r.arm.counters().misses == burst);
    LIEACT_CHECK(r.arm.counters().lost_events == (burst >= 3 ? 1u : 0u));
    if (burst >= 3) {
      // Latched (the default): the replies that come back carry the fault.
      LIEACT_CHECK(r.arm.state() == LinkState::Fault);
      LIEACT_CHECK(fb.fault_code == kFaultLinkLost);
    } else {
      LIEACT_CHECK(lost == 0);
      LIEACT_CHECK(r.arm.state() == LinkState::Up);
    }
  }
}

LIEACT_TEST(mxt_arm_delay_one_cycle_continues_three_is_lost) {
  const Arm::Vector q = lieact::models::rv6s<float>().ready;
  {
    Rig r;
    r.peer.faults.delay_ns = kPeriod;
    LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
    JointFeedback<float, 6> fb;
    int ok = 0;
    for (int k = 0; k < 300; ++k) {
      const HalStatus s = r.loop(q, fb);
      LIEACT_CHECK(s != HalStatus::LinkDown);
      if (s == HalStatus::Ok) ++ok;
    }
    LIEACT_CHECK(ok >= 298);
    LIEACT_CHECK(r.arm.counters().misses == 0u);
  }
  {
    Rig r;
    r.peer.faults.delay_ns = 3 * kPeriod;
    LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
    JointFeedback<float, 6> fb;
    int lost_at = -1;
    for (int k = 0; k < 40 && lost_at < 0; ++k)
      if (r.loop(q, fb) == HalStatus::LinkDown) lost_at = k;
    // Every reply late: the handshake (cycle 0 start) is missed at cycle 2, lost at cycle 4.
    LIEACT_CHECK(lost_at >= 0 && lost_at <= 6);
    LIEACT_CHECK(r.arm.counters().late > 0u);
  }
}

LIEACT_TEST(mxt_arm_duplicates_reorder_and_corruption_resync) {
  const Arm::Vector q0 = lieact::models::rv6s<float>().ready;
  struct Case {
    double dup, reorder, corrupt, drop;
  };
  const Case cases[] = {{0.3, 0, 0, 0}, {0, 0.3, 0, 0}, {0, 0, 0.3, 0}, {0, 0, 0, 0.01}, {0.1, 0.1, 0.1, 0.01}};
  const auto m = lieact::models::rv6s<float>();
  for (const Case& c : cases) {
    // The plausibility checks on (range and rate): corrupted values are dropped.
    Arm::Config cfg = Rig::config();
    cfg.check_limits = cfg.limit_step = true;
    cfg.q_min = m.limits.lower;
    cfg.q_max = m.limits.upper;
    cfg.qd_max = m.limits.velocity;
    Rig r(cfg, 0x5eed);
    r.peer.faults.duplicate = c.dup;
    r.peer.faults.reorder = c.reorder;
    r.peer.faults.corrupt = c.corrupt;
    r.peer.faults.drop = c.drop;
    LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
    JointFeedback<float, 6> fb;
    Arm::Vector q = q0;
    std::uint32_t seq = 0;
    bool monotonic = true;
    int lost = 0, faults = 0;
    for (int k = 0; k < 1000; ++k) {
      q(1) = q0(1) + 0.2f * static_cast<float>(k % 200) / 200.0f;  // a saw: steps of 1 mrad
      const HalStatus s = r.loop(q, fb);
      if (s == HalStatus::LinkDown) ++lost;
      if (s == HalStatus::Fault) ++faults;
      if (s == HalStatus::Ok) {
        monotonic = monotonic && fb.sequence == seq + 1u;
        seq = fb.sequence;
        // What reaches the task is within a corruption of a low mantissa byte of the truth.
        for (int i = 0; i < 6; ++i) LIEACT_CHECK_NEAR(fb.q(i), r.arm.setpoint()(i), 0.05);
      }
    }
    LIEACT_CHECK(monotonic);
    LIEACT_CHECK(lost == 0);
    LIEACT_CHECK(faults == 0);
    LIEACT_CHECK(r.peer.model().error() == ControllerError::None);
    const MxtArmCounters& n = r.arm.counters();
    // Each injected duplicate / reordered reply is recognised as such (the peer's count;
    // with corruption a copy may be refused for another reason first).
    if (c.corrupt == 0) {
      LIEACT_CHECK(n.duplicates == r.peer.counters().duplicated);
      LIEACT_CHECK(n.reordered == r.peer.counters().reordered);
    }
    if (c.dup > 0) LIEACT_CHECK(n.duplicates > 30u);
    if (c.reorder > 0) LIEACT_CHECK(n.reordered > 30u);
    if (c.corrupt > 0) {
      std::uint64_t bad = 0;
      for (std::uint64_t e : n.decode_errors) bad += e;
      // A flipped byte in an unchecked word (payload of a null slot, flags) is not an error.
      LIEACT_CHECK(bad + n.implausible + n.unsolicited + n.reordered > 10u);
    }
    if (c.drop > 0) LIEACT_CHECK(n.misses > 0u);
  }
}

LIEACT_TEST(mxt_arm_controller_refusal_is_a_fault) {
  Rig r;
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  Arm::Vector q = lieact::models::rv6s<float>().ready;
  for (int k = 0; k < 5; ++k) (void)r.loop(q, fb);
  const Arm::Vector held = q;
  q(2) += 0.5f;  // 70 rad/s for one cycle: the controller refuses
  HalStatus s = r.loop(q, fb);
  for (int k = 0; k < 3 && s != HalStatus::Fault; ++k) s = r.loop(q, fb);
  LIEACT_CHECK(s == HalStatus::Fault);
  LIEACT_CHECK(r.peer.model().error() == ControllerError::StepTooLarge);
  LIEACT_CHECK(fb.fault_code == (kFaultControllerError | 1u));
  LIEACT_CHECK(r.arm.state() == LinkState::Fault);
  LIEACT_CHECK(r.arm.command(held, r.clock.now()) == HalStatus::Fault);
  for (int i = 0; i < 6; ++i) LIEACT_CHECK(r.peer.model().commanded()[static_cast<std::size_t>(i)] == held(i));
  r.arm.stop();
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  r.cycle();
  LIEACT_CHECK(r.arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(fb.fault_code == 0u);
}

/// The inverse of the XYZ convention: rotation_translation_of gives back the matrix of the
/// three elementary rotations (rpy_matrix, independent of both) and the translation in m,
/// for random angles and at B = +-pi/2.
LIEACT_TEST(mxt_xyz_abc_inverse) {
  lieact::test::Rng rng = lieact::test::rng_for(1702);
  const double pi = 3.14159265358979323846;
  for (int n = 0; n < 2000; ++n) {
    float v[6] = {static_cast<float>(rng.uniform(-2000, 2000)), static_cast<float>(rng.uniform(-2000, 2000)),
                  static_cast<float>(rng.uniform(-2000, 2000)), static_cast<float>(rng.uniform(-pi, pi)),
                  static_cast<float>(rng.uniform(-pi / 2, pi / 2)), static_cast<float>(rng.uniform(-pi, pi))};
    if (n == 1) v[4] = static_cast<float>(pi / 2);
    if (n == 2) v[4] = static_cast<float>(-pi / 2);
    double R[9], t[3], want[9];
    rotation_translation_of(v, R, t);
    rpy_matrix(v[3], v[4], v[5], want);
    for (int i = 0; i < 9; ++i) LIEACT_CHECK(std::fabs(R[i] - want[i]) <= 1e-12);
    for (int i = 0; i < 3; ++i) LIEACT_CHECK(std::fabs(t[i] - static_cast<double>(v[i]) * 1e-3) <= 1e-15);
    float back[6];
    xyz_abc_of(R, t, back);  // and back: the same pose (angles compared through their matrix)
    double again[9];
    rpy_matrix(back[3], back[4], back[5], again);
    for (int i = 0; i < 9; ++i) LIEACT_CHECK(std::fabs(again[i] - R[i]) <= 2e-6);
    for (int i = 0; i < 3; ++i) LIEACT_CHECK(std::fabs(static_cast<double>(back[i] - v[i])) <= 1e-3);
  }
}

/// ChainPose<double>::joints, the controller side of an XYZ move: for random RV-6S joint
/// values away from the wrist singularity and a seed one cycle's step (<= 0.02 rad per joint)
/// away, the joints of their tool pose (x, y, z, A, B, C as float, what the wire carries) come
/// back within 1e-4 rad and their forward kinematics hits the pose within 0.01 mm; a pose out
/// of the arm's reach (5 m away) is refused.
LIEACT_TEST(mxt_chain_pose_joints_of_a_pose) {
  const auto m = lieact::models::rv6s<double>();
  using CP = ChainPose<double, 6>;
  lieact::test::Rng rng = lieact::test::rng_for(1703);
  for (int n = 0; n < 500; ++n) {
    Eigen::Matrix<double, 6, 1> q;
    for (int i = 0; i < 6; ++i) q(i) = m.ready(i) + rng.uniform(-0.6, 0.6);
    if (std::fabs(std::sin(q(4))) < 0.2) q(4) = 0.5;
    float qf[6], seed[6], pose[6], sol[6];
    for (int i = 0; i < 6; ++i) {
      qf[i] = static_cast<float>(q(i));
      seed[i] = static_cast<float>(q(i) + rng.uniform(-0.02, 0.02));
    }
    CP::pose(qf, pose, &m.chain);
    LIEACT_CHECK(CP::joints(pose, seed, sol, &m.chain));
    for (int i = 0; i < 6; ++i) LIEACT_CHECK(std::fabs(sol[i] - qf[i]) <= 1e-4f);
    float again[6];
    CP::pose(sol, again, &m.chain);
    for (int i = 0; i < 3; ++i) LIEACT_CHECK(std::fabs(again[i] - pose[i]) <= 1e-2f);
  }
  const float seed[6] = {0, 0, 0, 0, 0.5f, 0};
  const float far[6] = {5000.0f, 0, 0, 0, 0, 0};
  float sol[6];
  LIEACT_CHECK(!CP::joints(far, seed, sol, &m.chain));
}

/// XYZ command mode end to end in process: MxtArm<float> (the M4F's scalar) sends each move
/// as send type 1 carrying the tool pose of its joint set-point (read back from the datagram's
/// bytes at the public offsets 8..32 and compared with forward kinematics in double: 0.01 mm,
/// 2e-6 through the recomposed matrix; measured 1.6e-4 mm, 2.6e-7); the model solves the joints (ChainPose<double>)
/// and moves there: over 400 cycles of a target moving every joint, its commanded joints
/// stay within 2e-5 rad of the set-point (measured 1.3e-6), nothing is refused, feedback flows. A step beyond
/// the per-cycle limit is refused as in joint mode (a controller error fault); an unreachable
/// pose is refused Unreachable; Pose mode without a pose callback is not a valid configuration.
LIEACT_TEST(mxt_arm_xyz_mode_against_model) {
  static const auto mf = lieact::models::rv6s<float>();
  static const auto md = lieact::models::rv6s<double>();
  Arm::Config bad = Rig::config();
  bad.command_mode = CommandMode::Pose;
  LIEACT_CHECK(!bad.valid());
  Arm::Config c = bad;
  c.pose = ChainPose<float, 6>::pose;
  c.pose_ctx = &mf.chain;
  LIEACT_CHECK(c.valid());
  ControllerConfig cc = Rig::controller();
  cc.joints = ChainPose<double, 6>::joints;
  cc.joints_ctx = &md.chain;
  SimDatagramNetwork<2, 8> net;
  SimClock clock{1'000'000'000};
  SimPeer<> peer(net.socket(1), cc, 1);
  LIEACT_CHECK(peer.open() == HalStatus::Ok);
  Arm arm(net.socket(0), clock, c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  Arm::Vector q = mf.ready;
  double worst_joint = 0, worst_mm = 0, worst_rot = 0;
  int feedback = 0;
  Arm::Vector sent = q;  // the set-point of the datagram the peer receives next
  for (int k = 0; k < 400; ++k) {
    const float s = std::sin(0.01f * static_cast<float>(k));
    for (int i = 0; i < 6; ++i) q(i) = mf.ready(i) + 0.3f * s * (i % 2 == 0 ? 1.0f : -1.0f);
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
    if (arm.read_feedback(fb) == HalStatus::Ok) ++feedback;
    const Datagram d = peer.last_command();
    const Arm::Vector sp_f = sent;
    LIEACT_CHECK(arm.command(q, clock.now()) == HalStatus::Ok);
    sent = arm.setpoint();
    if (k < 2 || d.command != 1) continue;  // the handshake
    LIEACT_CHECK(d.send_type == 1);
    Bytes b{};
    LIEACT_CHECK(encode(d, b.data(), b.size()) == 196);
    float v[6];
    for (int i = 0; i < 6; ++i) {
      std::uint32_t w = 0;
      for (int j = 3; j >= 0; --j) w = (w << 8) | b[8 + 4 * static_cast<std::size_t>(i) + static_cast<std::size_t>(j)];
      v[i] = std::bit_cast<float>(w);
    }
    Eigen::Matrix<double, 6, 1> sp;
    for (int i = 0; i < 6; ++i) sp(i) = static_cast<double>(sp_f(i));
    const lieact::SE3<double> t = md.chain.forward_tool(sp);
    for (int i = 0; i < 3; ++i) worst_mm = std::max(worst_mm, std::fabs(static_cast<double>(v[i]) - 1e3 * t.translation()(i)));
    double R[9];
    rpy_matrix(v[3], v[4], v[5], R);
    for (int i = 0; i < 9; ++i) worst_rot = std::max(worst_rot, std::fabs(R[i] - t.rotation_matrix()(i / 3, i % 3)));
    for (int i = 0; i < 6; ++i)
      worst_joint = std::max(worst_joint, std::fabs(static_cast<double>(peer.model().commanded()[static_cast<std::size_t>(i)]) - sp(i)));
  }
  peer.pump(clock.now());
  lieact::test::print_value("xyz mode: worst |pose - fk(set-point)| (mm)", worst_mm);
  lieact::test::print_value("xyz mode: worst rotation entry difference", worst_rot);
  lieact::test::print_value("xyz mode: worst |model joints - set-point| (rad)", worst_joint);
  LIEACT_CHECK(worst_mm <= 0.01 && worst_rot <= 2e-6 && worst_joint <= 2e-5);
  LIEACT_CHECK(feedback >= 390);
  LIEACT_CHECK(peer.model().counters().refused == 0u && peer.model().error() == ControllerError::None);
  LIEACT_CHECK(arm.counters().misses == 0u);
  // A jump of 0.5 rad in one cycle: the model's joint solution is refused, as in joint mode.
  q(2) += 0.5f;
  HalStatus st = HalStatus::Ok;
  for (int k = 0; k < 4 && st != HalStatus::Fault; ++k) {
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
    st = arm.read_feedback(fb);
    (void)arm.command(q, clock.now());
  }
  LIEACT_CHECK(st == HalStatus::Fault);
  LIEACT_CHECK(peer.model().error() == ControllerError::StepTooLarge);
  // An XYZ move out of reach, built by hand, into a fresh session of the model.
  ControllerModel model(cc);
  float q0[6];
  for (int i = 0; i < 6; ++i) q0[i] = mf.ready(i);
  const std::array<DataType, kMonitors> mon = {DataType::Joint, DataType::Null, DataType::Null, DataType::Null};
  (void)model.answer(joint_command(Command::Null, q0, 6, 1, mon), 0);
  Datagram far = joint_command(Command::Move, q0, 6, 2, mon);
  far.send_type = 1;
  far.payload = make_pose(Pose{5000.0f, 0, 0, 0, 0, 0});
  const Datagram r = model.answer(far, kPeriod);
  LIEACT_CHECK(model.error() == ControllerError::Unreachable && r.reserved == 5u);
  for (int i = 0; i < 6; ++i) LIEACT_CHECK(model.commanded()[static_cast<std::size_t>(i)] == q0[i]);
}

LIEACT_TEST(mxt_arm_local_limits_never_send_beyond) {
  Arm::Config c = Rig::config();
  const auto m = lieact::models::rv6s<float>();
  c.check_limits = true;
  c.q_min = m.limits.lower;
  c.q_max = m.limits.upper;
  Rig r(c);
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  for (int k = 0; k < 3; ++k) (void)r.loop(m.ready, fb);
  Arm::Vector q = m.ready;
  q(4) = m.limits.upper(4) + 0.001f;
  LIEACT_CHECK(r.arm.command(q, r.clock.now()) == HalStatus::Fault);
  LIEACT_CHECK(r.arm.fault_code() == (kFaultRefusedSetpoint | 4u));
  for (int k = 0; k < 5; ++k) {
    r.cycle();
    (void)r.arm.read_feedback(fb);
    LIEACT_CHECK(r.peer.last_command().payload.real(4) <= m.limits.upper(4));
  }
  LIEACT_CHECK(r.arm.counters().refused_setpoints == 1u);
  LIEACT_CHECK(r.peer.model().error() == ControllerError::None);
}

LIEACT_TEST(mxt_arm_counts_tcount_and_drives_the_hand) {
  Arm::Config c = Rig::config();
  c.hand = true;
  Rig r(c);
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  JointFeedback<float, 6> fb;
  const Arm::Vector q = lieact::models::rv6s<float>().ready;
  r.arm.set_hand(0x1234);
  for (int k = 0; k < 5; ++k) (void)r.loop(q, fb);
  LIEACT_CHECK(r.peer.model().outputs() == 0x0034 && r.peer.model().output_top() == 900);
  LIEACT_CHECK(r.arm.last_reply().io_data == 0x0034);
  // The client is late: 3 periods without a datagram are 2 failed cycles for the controller.
  (void)r.clock.advance(2 * kPeriod);
  for (int k = 0; k < 3; ++k) (void)r.loop(q, fb);
  LIEACT_CHECK(r.peer.model().tcount() == 2u);
  LIEACT_CHECK(r.arm.counters().tcount_changes == 2u);
}

// ------------------------------------------------------------------------------------------
// The control task over the backend: each failure ends in the task's fault with its reason

using Task = lieact::control::ControlTask<float, 6>;

/// The control loop (task + MxtArm + simulated gripper) on the rig's clock; pump() between
/// cycles stands for the network and the controller.
struct TaskRig {
  Rig r;
  lieact::Result<Task, lieact::control::ConfigError> made;
  SimGripper gripper;
  ControlLoop<float, 6> loop;
  explicit TaskRig(Arm::Config c = Rig::config())
      : r(c), made(Task::create(lieact::control::default_config(lieact::models::rv6s<float>(), kPeriod))),
        loop(r.clock, r.arm, gripper, made.value) {
    LIEACT_CHECK(made.ok());
    LIEACT_CHECK(loop.start() == HalStatus::Ok);
  }
  void cycle() {
    r.cycle();
    (void)loop.run_cycle();
  }
  /// Cycles until the task is in state s (at most n); the number of cycles, or -1.
  int until(lieact::control::State s, int n) {
    for (int k = 1; k <= n; ++k) {
      cycle();
      if (made.value.state() == s) return k;
    }
    return -1;
  }
};

LIEACT_TEST(mxt_task_syncs_and_faults_with_the_reason) {
  using lieact::control::Reason;
  using lieact::control::State;
  {
    // A burst of N + 1 = 4 lost replies: Lost is declared, the returning replies carry
    // kFaultLinkLost, and the task faults with LostFeedback within 6 cycles of the burst.
    TaskRig t;
    LIEACT_CHECK(t.until(State::Idle, 5) > 0);
    LIEACT_CHECK(t.made.value.synced());
    for (int k = 0; k < 20; ++k) t.cycle();
    t.r.peer.faults.burst_drop = 4;
    const int n = t.until(State::Fault, 20);
    LIEACT_CHECK(n > 0 && n <= 6);
    LIEACT_CHECK(t.made.value.reason() == Reason::LostFeedback);
    LIEACT_CHECK(t.r.arm.fault_code() == kFaultLinkLost);
  }
  {
    // A burst of N - 1 = 2: the task goes on.
    TaskRig t;
    LIEACT_CHECK(t.until(State::Idle, 5) > 0);
    for (int k = 0; k < 20; ++k) t.cycle();
    t.r.peer.faults.burst_drop = 2;
    LIEACT_CHECK(t.until(State::Fault, 200) < 0);
    LIEACT_CHECK(t.r.arm.counters().misses == 2u);
  }
  {
    // The controller refuses (its per-cycle limit set far below the task's motion): drive
    // fault with the controller's error in the code.
    TaskRig t;
    t.r.peer.model() = ControllerModel([] {
      ControllerConfig c = Rig::controller();
      for (auto& v : c.qd_max) v = 1e-6f;
      return c;
    }());
    LIEACT_CHECK(t.until(State::Idle, 5) > 0);
    // A joint jog at 0.2 rad/s: the first step is beyond the controller's limit.
    lieact::wire::Command<float> m;
    m.kind = lieact::wire::CommandKind::JointJog;
    m.stamp = t.r.clock.now();
    m.joint_count = 6;
    m.joint_velocity[0] = 0.2f;
    m.jog_duration = 500'000'000;
    LIEACT_CHECK(t.made.value.push_command(m, 1));
    const int moving = t.until(State::Following, 5);
    LIEACT_CHECK(moving > 0);
    // The first step is refused; its reply and the next carry the error word (read one cycle
    // later each): the task faults within 3 cycles of the refused move.
    const int n = t.until(State::Fault, 50);
    lieact::test::print_u64("  cycles from the first jog step to the fault", static_cast<std::uint64_t>(n));
    LIEACT_CHECK(n > 0 && n <= 3);
    LIEACT_CHECK(t.made.value.reason() == Reason::DriveFault);
    LIEACT_CHECK(t.r.arm.fault_code() == (kFaultControllerError | static_cast<std::uint32_t>(ControllerError::StepTooLarge)));
  }
}

}  // namespace
