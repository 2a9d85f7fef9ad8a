/// Wire frames of protocol version 1: golden byte vectors written out field by field from
/// the layout in docs/wire.md (the trailing CRC-32C of each vector was computed with an
/// independent bitwise reference implementation of the catalogue algorithm, not with lieact),
/// seeded round trips for float and double, and every rejection reason of every decoder.

#include <lieact/lie/lie.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/random_lie.hpp>
#include <lieact_test/test.hpp>

#include "wire_support.hpp"

#include <cstdint>
#include <cstring>

using namespace lieact;
using namespace lieact::wire;
using lieact::test::Rng;
using lieact::test::rng_for;

namespace {

using lieact::test::cases;
using lieact::test::bytes_equal;

using lieact::wire_test::refresh_crc;

void put_f32_at(std::uint8_t* f, std::size_t at, float v) {
  std::uint32_t u = 0;
  std::memcpy(&u, &v, 4);
  for (int k = 0; k < 4; ++k) f[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(u >> (8 * k));
}

// Feature frame, sequence 7, source 0x0102, s = (w 0.5 0 0, v 0 0.25 -2), identity rotation,
// translation (1, -2, 0.5), t = [1000, 2000] ns.
const std::uint8_t kFeatureGolden[] = {
    0x01, 0x01, 0x48, 0x00, 0x07, 0x00, 0x00, 0x00,  // version 1, type 1, length 72, seq 7
    0x02, 0x01, 0x01, 0x00,                          // source 0x0102, algebra se(3), reserved
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // w = 0.5 0 0
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x00, 0xC0,  // v = 0 0.25 -2
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00,  // q = (1, 0,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //      0, 0)
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xC0, 0x00, 0x00, 0x00, 0x3F,  // t = 1 -2 0.5
    0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // begin 1000 ns
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // end 2000 ns
    0xAB, 0x5E, 0x45, 0x7A,                          // CRC-32C
};

// Command Stop, sequence 0x12345678, stamp 1 s.
const std::uint8_t kStopGolden[] = {
    0x01, 0x02, 0x0C, 0x00, 0x78, 0x56, 0x34, 0x12,  // version 1, type 2, length 12, seq
    0x05, 0x00, 0x00, 0x00,                          // kind Stop, frame 0, reserved
    0x00, 0xCA, 0x9A, 0x3B, 0x00, 0x00, 0x00, 0x00,  // stamp 1 000 000 000 ns
    0x4D, 0xEF, 0x73, 0xAC,                          // CRC-32C
};

// Command RelativeTarget in the tool frame, sequence 9, stamp 2000 ns,
// increment (w 0.5 0 0, v 0 0.25 -2).
const std::uint8_t kRelativeGolden[] = {
    0x01, 0x02, 0x24, 0x00, 0x09, 0x00, 0x00, 0x00,  // version 1, type 2, length 36, seq 9
    0x02, 0x01, 0x00, 0x00,                          // kind RelativeTarget, frame Tool
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // stamp 2000 ns
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // w
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x00, 0xC0,  // v
    0x86, 0xC6, 0xD8, 0xEC,                          // CRC-32C
};

template <typename S>
Twist<S> golden_twist() {
  Twist<S> x;
  x << S(0.5), S(0), S(0), S(0), S(0.25), S(-2);
  return x;
}

using lieact::test::random_twist;

template <typename S>
double pose_error(const SE3<S>& a, const SE3<S>& b) {
  return static_cast<double>((a.matrix() - b.matrix()).cwiseAbs().maxCoeff());
}

template <typename S>
double twist_error(const Twist<S>& a, const Twist<S>& b) {
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

/// float32 rounding on the wire: relative 2^-24 per value, a few ulps after the pose round trip.
constexpr double kWireTol = 1e-6;

}  // namespace

LIEACT_TEST(wire_feature_golden_bytes) {
  FeatureMessage<double> m;
  m.source = 0x0102;
  m.feature.s = golden_twist<double>();
  m.feature.p = SE3<double>(SO3<double>(), Vec3<double>(1.0, -2.0, 0.5));
  m.feature.t = TimeSpan{1000, 2000};
  std::uint8_t out[kMaxFrameSize];
  const Encoded e = encode_feature(m, 7, out, sizeof out);
  LIEACT_CHECK(e.ok());
  LIEACT_CHECK(bytes_equal(out, e.size, kFeatureGolden, sizeof kFeatureGolden));
  const auto d = decode_feature<float>(kFeatureGolden, sizeof kFeatureGolden);
  LIEACT_CHECK(d.ok() && d.sequence == 7 && d.value.source == 0x0102);
  LIEACT_CHECK(twist_error(d.value.feature.s, golden_twist<float>()) == 0.0);
  LIEACT_CHECK(d.value.feature.p.translation()(1) == -2.0f);
  LIEACT_CHECK(d.value.feature.t == (TimeSpan{1000, 2000}));
}

LIEACT_TEST(wire_command_golden_bytes) {
  Command<float> stop;
  stop.kind = CommandKind::Stop;
  stop.stamp = 1000000000;
  std::uint8_t out[kMaxFrameSize];
  Encoded e = encode_command(stop, 0x12345678u, out, sizeof out);
  LIEACT_CHECK(e.ok() && bytes_equal(out, e.size, kStopGolden, sizeof kStopGolden));
  Command<double> rel;
  rel.kind = CommandKind::RelativeTarget;
  rel.frame = IncrementFrame::Tool;
  rel.stamp = 2000;
  rel.increment = golden_twist<double>();
  e = encode_command(rel, 9, out, sizeof out);
  LIEACT_CHECK(e.ok() && bytes_equal(out, e.size, kRelativeGolden, sizeof kRelativeGolden));
  const auto d = decode_command<double>(kRelativeGolden, sizeof kRelativeGolden);
  LIEACT_CHECK(d.ok() && d.value.kind == CommandKind::RelativeTarget);
  LIEACT_CHECK(d.value.frame == IncrementFrame::Tool && d.value.stamp == 2000);
  LIEACT_CHECK(twist_error(d.value.increment, golden_twist<double>()) == 0.0);
  const auto s = decode_command<float>(kStopGolden, sizeof kStopGolden);
  LIEACT_CHECK(s.ok() && s.value.kind == CommandKind::Stop && s.sequence == 0x12345678u);
}

LIEACT_TEST(wire_status_layout_offsets) {
  Status<double> st;
  st.time = 0x0102030405060708ll;
  st.state = WireState::Moving;
  st.joint_count = 2;
  st.faults = fault::kJointLimit | fault::kLateCycle;
  st.q[0] = 0.5;
  st.q[1] = -2.0;
  st.qd[1] = 0.25;
  st.pose = SE3<double>(SO3<double>(), Vec3<double>(0.0, 1.0, 0.0));
  st.gripper_width = 0.5;
  st.inbox_dropped = 0x11223344u;
  st.link_errors = 5u;
  st.input_lost = 6u;
  st.rejected = 7u;
  st.last_sequence = 0xA0B0C0D0u;
  std::uint8_t out[kMaxFrameSize];
  const Encoded e = encode_status(st, 3, out, sizeof out);
  LIEACT_CHECK(e.ok() && e.size == 144);
  const std::uint8_t* p = out + kHeaderSize;
  const std::uint8_t time_le[] = {0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01};
  LIEACT_CHECK(std::memcmp(p, time_le, 8) == 0);
  LIEACT_CHECK(p[8] == 2 && p[9] == 2 && p[10] == 0 && p[11] == 0);
  LIEACT_CHECK(p[12] == 0x0A && p[13] == 0 && p[14] == 0 && p[15] == 0);  // faults
  const std::uint8_t q0[] = {0x00, 0x00, 0x00, 0x3F};
  const std::uint8_t q1[] = {0x00, 0x00, 0x00, 0xC0};
  const std::uint8_t qd1[] = {0x00, 0x00, 0x80, 0x3E};
  const std::uint8_t one[] = {0x00, 0x00, 0x80, 0x3F};
  LIEACT_CHECK(std::memcmp(p + 16, q0, 4) == 0 && std::memcmp(p + 20, q1, 4) == 0);
  for (std::size_t i = 24; i < 48; ++i) LIEACT_CHECK(p[i] == 0);  // unused joint slots
  LIEACT_CHECK(std::memcmp(p + 52, qd1, 4) == 0);
  LIEACT_CHECK(std::memcmp(p + 80, one, 4) == 0);   // quaternion w
  LIEACT_CHECK(std::memcmp(p + 100, one, 4) == 0);  // translation y
  LIEACT_CHECK(std::memcmp(p + 108, q0, 4) == 0);   // gripper width 0.5
  const std::uint8_t counters[] = {0x44, 0x33, 0x22, 0x11, 5, 0, 0, 0, 6, 0, 0, 0, 7, 0, 0, 0, 0xD0, 0xC0, 0xB0, 0xA0};
  LIEACT_CHECK(std::memcmp(p + 112, counters, sizeof counters) == 0);
  const auto d = decode_status<float>(out, e.size);
  LIEACT_CHECK(d.value.inbox_dropped == 0x11223344u && d.value.link_errors == 5u && d.value.input_lost == 6u &&
               d.value.rejected == 7u && d.value.last_sequence == 0xA0B0C0D0u);
  LIEACT_CHECK(d.ok() && d.value.state == WireState::Moving && d.value.joint_count == 2);
  LIEACT_CHECK(d.value.faults == (fault::kJointLimit | fault::kLateCycle));
  LIEACT_CHECK(d.value.q[1] == -2.0f && d.value.qd[1] == 0.25f && d.value.gripper_width == 0.5f);
  LIEACT_CHECK(d.value.time == 0x0102030405060708ll);
}

namespace {

template <typename S>
void round_trips() {
  Rng rng = rng_for(400 + sizeof(S));
  const int n = cases(500, 40);
  double e_feat = 0.0;
  double e_cmd = 0.0;
  double e_stat = 0.0;
  bool ok = true;
  std::uint8_t out[kMaxFrameSize];
  for (int i = 0; i < n; ++i) {
    FeatureMessage<S> m;
    m.source = static_cast<std::uint16_t>(rng.below(65536));
    m.feature.s = random_twist<S>(rng, 3.0, 5.0);
    m.feature.p = SE3<S>::exp(random_twist<S>(rng, 3.0, 5.0));
    const TimeNs b = static_cast<TimeNs>(rng.next_u64() >> 3);
    m.feature.t = TimeSpan{b, b + static_cast<TimeNs>(rng.below(1000000))};
    const std::uint32_t seq = static_cast<std::uint32_t>(rng.next_u64());
    Encoded e = encode_feature(m, seq, out, sizeof out);
    ok = ok && e.ok() && e.size == kFeaturePayload + kFrameOverhead;
    const auto d = decode_feature<S>(out, e.size);
    ok = ok && d.ok() && d.sequence == seq && d.value.source == m.source &&
         d.value.feature.t == m.feature.t;
    const double ef = twist_error(d.value.feature.s, m.feature.s) / 5.0 +
                      pose_error(d.value.feature.p, m.feature.p) / 5.0;
    if (ef > e_feat) e_feat = ef;

    Command<S> c;
    c.kind = static_cast<CommandKind>(1 + rng.below(7));
    c.stamp = static_cast<TimeNs>(rng.next_u64() >> 2);
    c.target = SE3<S>::exp(random_twist<S>(rng, 3.0, 2.0));
    c.increment = random_twist<S>(rng, 0.1, 0.01);
    c.frame = rng.below(2) == 0 ? IncrementFrame::Base : IncrementFrame::Tool;
    c.joint_count = static_cast<std::uint8_t>(1 + rng.below(8));
    for (std::size_t k = 0; k < c.joint_count; ++k) c.joint_velocity[k] = static_cast<S>(rng.uniform(-2, 2));
    c.jog_duration = static_cast<TimeNs>(rng.below(1000000000));
    c.gripper_width = static_cast<S>(rng.uniform(0, 0.1));
    c.gripper_speed = static_cast<S>(rng.uniform(0, 0.2));
    c.gripper_force = static_cast<S>(rng.uniform(0, 100));
    e = encode_command(c, seq, out, sizeof out);
    ok = ok && e.ok() && e.size == command_payload_size(c.kind) + kFrameOverhead;
    const auto dc = decode_command<S>(out, e.size);
    ok = ok && dc.ok() && dc.value.kind == c.kind && dc.value.stamp == c.stamp;
    double ec = 0.0;
    switch (c.kind) {
      case CommandKind::AbsoluteTarget: ec = pose_error(dc.value.target, c.target) / 2.0; break;
      case CommandKind::RelativeTarget:
        ec = twist_error(dc.value.increment, c.increment);
        ok = ok && dc.value.frame == c.frame;
        break;
      case CommandKind::JointJog:
        ok = ok && dc.value.joint_count == c.joint_count && dc.value.jog_duration == c.jog_duration;
        for (std::size_t k = 0; k < kWireMaxJoints; ++k) {
          const double dk = static_cast<double>(dc.value.joint_velocity[k] - c.joint_velocity[k]) / 2.0;
          ec = dk > ec ? dk : (-dk > ec ? -dk : ec);
        }
        break;
      case CommandKind::Gripper: {
        const double dw = static_cast<double>(dc.value.gripper_force - c.gripper_force) / 100.0;
        ec = dw < 0 ? -dw : dw;
        break;
      }
      case CommandKind::Stop:
      case CommandKind::Reset:
      case CommandKind::Heartbeat: break;
    }
    if (ec > e_cmd) e_cmd = ec;

    Status<S> s;
    s.time = static_cast<TimeNs>(rng.next_u64() >> 2);
    s.state = static_cast<WireState>(rng.below(6));
    s.joint_count = static_cast<std::uint8_t>(rng.below(9));
    s.faults = static_cast<std::uint32_t>(rng.next_u64()) & fault::kMask;
    for (std::size_t k = 0; k < s.joint_count; ++k) {
      s.q[k] = static_cast<S>(rng.uniform(-3, 3));
      s.qd[k] = static_cast<S>(rng.uniform(-3, 3));
    }
    s.pose = SE3<S>::exp(random_twist<S>(rng, 3.0, 1.0));
    s.gripper_width = static_cast<S>(rng.uniform(0, 0.1));
    s.inbox_dropped = static_cast<std::uint32_t>(rng.next_u64());
    s.link_errors = static_cast<std::uint32_t>(rng.next_u64());
    s.input_lost = static_cast<std::uint32_t>(rng.next_u64());
    s.rejected = static_cast<std::uint32_t>(rng.next_u64());
    s.last_sequence = static_cast<std::uint32_t>(rng.next_u64());
    e = encode_status(s, seq, out, sizeof out);
    ok = ok && e.ok() && e.size == kStatusPayload + kFrameOverhead;
    const auto ds = decode_status<S>(out, e.size);
    ok = ok && ds.ok() && ds.value.time == s.time && ds.value.state == s.state &&
         ds.value.joint_count == s.joint_count && ds.value.faults == s.faults &&
         ds.value.inbox_dropped == s.inbox_dropped && ds.value.link_errors == s.link_errors &&
         ds.value.input_lost == s.input_lost && ds.value.rejected == s.rejected &&
         ds.value.last_sequence == s.last_sequence;
    double es = pose_error(ds.value.pose, s.pose);
    for (std::size_t k = 0; k < kWireMaxJoints; ++k) {
      const double dq = static_cast<double>(ds.value.q[k] - s.q[k]) / 3.0;
      es = dq > es ? dq : (-dq > es ? -dq : es);
    }
    if (es > e_stat) e_stat = es;
  }
  LIEACT_CHECK(ok);
  LIEACT_CHECK_LE(e_feat, kWireTol);
  LIEACT_CHECK_LE(e_cmd, kWireTol);
  LIEACT_CHECK_LE(e_stat, kWireTol);
  lieact::test::print_value("  feature round trip max relative error", e_feat);
  lieact::test::print_value("  status round trip max relative error", e_stat);
}

}  // namespace

LIEACT_TEST(wire_round_trips_double) { round_trips<double>(); }
LIEACT_TEST(wire_round_trips_float) { round_trips<float>(); }

LIEACT_TEST(wire_envelope_rejections) {
  std::uint8_t f[kMaxFrameSize + 8];
  const std::size_t n = sizeof kFeatureGolden;
  std::memcpy(f, kFeatureGolden, n);
  LIEACT_CHECK(decode_feature<float>(f, n).ok());
  // Truncated: shorter than the header, and shorter than the announced frame.
  LIEACT_CHECK(decode_feature<float>(f, 0).error == WireError::Truncated);
  LIEACT_CHECK(decode_feature<float>(f, 7).error == WireError::Truncated);
  LIEACT_CHECK(decode_feature<float>(f, n - 1).error == WireError::Truncated);
  LIEACT_CHECK(decode_feature<float>(f, 8).error == WireError::Truncated);
  // Oversized: trailing bytes, or a length above kMaxPayload.
  f[n] = 0;
  LIEACT_CHECK(decode_feature<float>(f, n + 1).error == WireError::Oversized);
  f[2] = static_cast<std::uint8_t>(kMaxPayload + 1);
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::Oversized);
  f[2] = 0x48;
  f[3] = 0x01;  // length 0x148
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::Oversized);
  f[3] = 0x00;
  // Wrong version (checked before the CRC: version 2 is not misreported as corruption).
  f[0] = 2;
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::WrongVersion);
  f[0] = 0;
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::WrongVersion);
  f[0] = 1;
  // Bad CRC: any flipped bit in the body or the CRC itself.
  for (std::size_t byte : {std::size_t{1}, std::size_t{4}, std::size_t{40}, n - 5, n - 1}) {
    f[byte] ^= 0x10;
    LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::BadCrc);
    f[byte] ^= 0x10;
  }
  // Unknown type (with a valid CRC), then a valid frame of another type.
  f[1] = 9;
  refresh_crc(f, n);
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::UnknownType);
  f[1] = 0;
  refresh_crc(f, n);
  LIEACT_CHECK(decode_feature<float>(f, n).error == WireError::UnknownType);
  LIEACT_CHECK(decode_feature<float>(kStopGolden, sizeof kStopGolden).error == WireError::WrongType);
  LIEACT_CHECK(decode_command<float>(kFeatureGolden, n).error == WireError::WrongType);
  LIEACT_CHECK(decode_status<float>(kFeatureGolden, n).error == WireError::WrongType);
  LIEACT_CHECK(decode_clock_request(kFeatureGolden, n).error == WireError::WrongType);
  LIEACT_CHECK(decode_clock_response(kFeatureGolden, n).error == WireError::WrongType);
  // The sequence number is reported even on payload errors.
  LIEACT_CHECK(decode_status<float>(kFeatureGolden, n).sequence == 7);
  LIEACT_CHECK(std::strcmp(to_string(WireError::BadCrc), "bad crc") == 0);
}

LIEACT_TEST(wire_feature_payload_rejections) {
  std::uint8_t f[kMaxFrameSize];
  const std::size_t n = sizeof kFeatureGolden;
  auto fresh = [&] { std::memcpy(f, kFeatureGolden, n); };
  auto decode = [&](std::size_t len) {
    refresh_crc(f, len);
    return decode_feature<double>(f, len).error;
  };
  // Bad length: a frame one byte short, consistent in itself.
  fresh();
  f[2] = 71;
  LIEACT_CHECK(decode(n - 1) == WireError::BadLength);
  fresh();
  f[10] = 2;  // algebra
  LIEACT_CHECK(decode(n) == WireError::BadEnum);
  fresh();
  f[11] = 1;  // reserved
  LIEACT_CHECK(decode(n) == WireError::Reserved);
  fresh();
  put_f32_at(f, 8 + 4, __builtin_nanf(""));  // s.w[0]
  LIEACT_CHECK(decode(n) == WireError::NonFinite);
  fresh();
  put_f32_at(f, 8 + 48, __builtin_inff());  // p translation x
  LIEACT_CHECK(decode(n) == WireError::NonFinite);
  fresh();
  put_f32_at(f, 8 + 28, 2.0f);  // quaternion w
  LIEACT_CHECK(decode(n) == WireError::NotUnit);
  fresh();
  put_f32_at(f, 8 + 28, 0.0f);  // zero quaternion
  LIEACT_CHECK(decode(n) == WireError::NotUnit);
  fresh();
  put_f32_at(f, 8 + 28, 1.0009f);  // within the tolerance: accepted and normalised
  LIEACT_CHECK(decode(n) == WireError::None);
  fresh();
  put_f32_at(f, 8 + 28, 3e38f);  // huge but finite: no float overflow in the norm
  LIEACT_CHECK(decode(n) == WireError::NotUnit);
  fresh();
  f[8 + 56] = 0xD1;  // begin 2001 > end 2000
  f[8 + 57] = 0x07;
  LIEACT_CHECK(decode(n) == WireError::BadTime);
  fresh();
  f[8 + 71] = 0x80;  // end negative
  LIEACT_CHECK(decode(n) == WireError::BadTime);
  fresh();
  f[8 + 63] = 0x40;  // begin = 2^62 + 1000 > kTimeMax
  LIEACT_CHECK(decode(n) == WireError::BadTime);
  // First error in offset order wins.
  fresh();
  f[11] = 1;
  put_f32_at(f, 8 + 28, 2.0f);
  LIEACT_CHECK(decode(n) == WireError::Reserved);
}

LIEACT_TEST(wire_command_payload_rejections) {
  std::uint8_t f[kMaxFrameSize];
  auto decode = [&](std::size_t len) {
    refresh_crc(f, len);
    return decode_command<float>(f, len).error;
  };
  const std::size_t ns = sizeof kStopGolden;
  std::memcpy(f, kStopGolden, ns);
  f[8] = 8;  // kind
  LIEACT_CHECK(decode(ns) == WireError::BadEnum);
  f[8] = 0;
  LIEACT_CHECK(decode(ns) == WireError::BadEnum);
  f[8] = 1;  // AbsoluteTarget needs 40 bytes
  LIEACT_CHECK(decode(ns) == WireError::BadLength);
  f[8] = 5;
  f[9] = 1;  // frame byte on a Stop
  LIEACT_CHECK(decode(ns) == WireError::Reserved);
  f[9] = 0;
  f[10] = 1;
  LIEACT_CHECK(decode(ns) == WireError::Reserved);
  f[10] = 0;
  f[19] = 0xFF;  // stamp negative
  LIEACT_CHECK(decode(ns) == WireError::BadTime);
  // A header shorter than the command header.
  std::memcpy(f, kStopGolden, ns);
  f[2] = 4;
  LIEACT_CHECK(decode(16) == WireError::BadLength);
  // Relative target: unknown frame, non-finite increment.
  const std::size_t nr = sizeof kRelativeGolden;
  std::memcpy(f, kRelativeGolden, nr);
  f[9] = 2;
  LIEACT_CHECK(decode(nr) == WireError::BadEnum);
  std::memcpy(f, kRelativeGolden, nr);
  put_f32_at(f, 8 + 24, __builtin_inff());
  LIEACT_CHECK(decode(nr) == WireError::NonFinite);

  // Jog: count 0 and 9, unused slot nonzero, reserved bytes, negative duration.
  Command<float> jog;
  jog.kind = CommandKind::JointJog;
  jog.joint_count = 2;
  jog.joint_velocity[0] = 0.1f;
  jog.joint_velocity[1] = -0.1f;
  jog.jog_duration = 5000;
  const Encoded ej = encode_command(jog, 1, f, sizeof f);
  LIEACT_CHECK(ej.ok() && ej.size == 68);
  std::uint8_t base[kMaxFrameSize];
  std::memcpy(base, f, ej.size);
  LIEACT_CHECK(decode(ej.size) == WireError::None);
  f[8 + 12] = 0;
  LIEACT_CHECK(decode(ej.size) == WireError::OutOfRange);
  f[8 + 12] = 9;
  LIEACT_CHECK(decode(ej.size) == WireError::OutOfRange);
  std::memcpy(f, base, ej.size);
  f[8 + 13] = 1;
  LIEACT_CHECK(decode(ej.size) == WireError::Reserved);
  std::memcpy(f, base, ej.size);
  put_f32_at(f, 8 + 16 + 4 * 2, 1.0f);  // slot 2 unused
  LIEACT_CHECK(decode(ej.size) == WireError::Reserved);
  std::memcpy(f, base, ej.size);
  put_f32_at(f, 8 + 16 + 4 * 2, -0.0f);  // -0 is not the +0 the layout requires
  LIEACT_CHECK(decode(ej.size) == WireError::Reserved);
  std::memcpy(f, base, ej.size);
  f[8 + 55] = 0x80;
  LIEACT_CHECK(decode(ej.size) == WireError::BadTime);

  // Gripper: negative values are out of range.
  Command<double> g;
  g.kind = CommandKind::Gripper;
  g.gripper_width = 0.05;
  g.gripper_speed = 0.1;
  g.gripper_force = 20.0;
  const Encoded eg = encode_command(g, 1, f, sizeof f);
  LIEACT_CHECK(eg.ok() && eg.size == 36);
  put_f32_at(f, 8 + 20, -1.0f);
  LIEACT_CHECK(decode(eg.size) == WireError::OutOfRange);
  // Absolute target: quaternion not unit.
  Command<double> a;
  a.kind = CommandKind::AbsoluteTarget;
  const Encoded ea = encode_command(a, 1, f, sizeof f);
  LIEACT_CHECK(ea.ok() && ea.size == 52);
  put_f32_at(f, 8 + 12, 0.5f);
  LIEACT_CHECK(decode(ea.size) == WireError::NotUnit);
}

LIEACT_TEST(wire_status_payload_rejections) {
  Status<float> s;
  s.joint_count = 1;
  s.q[0] = 1.0f;
  std::uint8_t base[kMaxFrameSize];
  const Encoded e = encode_status(s, 1, base, sizeof base);
  LIEACT_CHECK(e.ok());
  std::uint8_t f[kMaxFrameSize];
  auto decode = [&](std::size_t len) {
    refresh_crc(f, len);
    return decode_status<double>(f, len).error;
  };
  std::memcpy(f, base, e.size);
  LIEACT_CHECK(decode(e.size) == WireError::None);
  f[8 + 7] = 0x80;  // time negative
  LIEACT_CHECK(decode(e.size) == WireError::BadTime);
  std::memcpy(f, base, e.size);
  f[8 + 8] = 6;  // state
  LIEACT_CHECK(decode(e.size) == WireError::BadEnum);
  std::memcpy(f, base, e.size);
  f[8 + 9] = 9;  // joint count
  LIEACT_CHECK(decode(e.size) == WireError::OutOfRange);
  std::memcpy(f, base, e.size);
  f[8 + 11] = 1;
  LIEACT_CHECK(decode(e.size) == WireError::Reserved);
  std::memcpy(f, base, e.size);
  f[8 + 15] = 0x80;  // fault bit 31 is reserved
  LIEACT_CHECK(decode(e.size) == WireError::Reserved);
  std::memcpy(f, base, e.size);
  put_f32_at(f, 8 + 16 + 4, 0.5f);  // q slot 1 unused
  LIEACT_CHECK(decode(e.size) == WireError::Reserved);
  std::memcpy(f, base, e.size);
  put_f32_at(f, 8 + 48, __builtin_nanf(""));  // qd[0]
  LIEACT_CHECK(decode(e.size) == WireError::NonFinite);
  std::memcpy(f, base, e.size);
  put_f32_at(f, 8 + 84, 1.0f);  // quaternion (1, 1, 0, 0)
  LIEACT_CHECK(decode(e.size) == WireError::NotUnit);
  std::memcpy(f, base, e.size);
  put_f32_at(f, 8 + 108, -0.01f);
  LIEACT_CHECK(decode(e.size) == WireError::OutOfRange);
  std::memcpy(f, base, e.size);
  f[2] = 131;
  LIEACT_CHECK(decode(e.size - 1) == WireError::BadLength);
}

LIEACT_TEST(wire_encoder_refusals) {
  std::uint8_t out[kMaxFrameSize];
  FeatureMessage<float> m;
  LIEACT_CHECK(encode_feature(m, 1, out, sizeof out).ok());
  LIEACT_CHECK(encode_feature(m, 1, out, kFeaturePayload + kFrameOverhead - 1).error == WireError::BufferTooSmall);
  LIEACT_CHECK(encode_feature(m, 1, out, 0).error == WireError::BufferTooSmall);
  m.feature.t = TimeSpan{5, 4};
  LIEACT_CHECK(encode_feature(m, 1, out, sizeof out).error == WireError::BadTime);
  m.feature.t = TimeSpan{-1, 4};
  LIEACT_CHECK(encode_feature(m, 1, out, sizeof out).error == WireError::BadTime);
  m.feature.t = TimeSpan{};
  m.feature.s(2) = __builtin_nanf("");
  LIEACT_CHECK(encode_feature(m, 1, out, sizeof out).error == WireError::NonFinite);
  FeatureMessage<double> big;
  big.feature.s(4) = 1e300;  // finite in double, infinite in binary32
  LIEACT_CHECK(encode_feature(big, 1, out, sizeof out).error == WireError::NonFinite);
  Command<float> c;
  c.kind = CommandKind::JointJog;
  c.joint_count = 0;
  LIEACT_CHECK(encode_command(c, 1, out, sizeof out).error == WireError::OutOfRange);
  c.kind = static_cast<CommandKind>(0);
  LIEACT_CHECK(encode_command(c, 1, out, sizeof out).error == WireError::BadEnum);
  c.kind = CommandKind::Gripper;
  c.gripper_force = -1.0f;
  LIEACT_CHECK(encode_command(c, 1, out, sizeof out).error == WireError::OutOfRange);
  Status<float> s;
  s.faults = fault::kMask + 1u;  // the first reserved bit
  LIEACT_CHECK(encode_status(s, 1, out, sizeof out).error == WireError::Reserved);
  s.faults = 0;
  s.joint_count = 9;
  LIEACT_CHECK(encode_status(s, 1, out, sizeof out).error == WireError::OutOfRange);
}
