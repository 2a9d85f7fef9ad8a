#pragma once
#include <lieact/config.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <lieact/activation/feature.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/lie/conversions.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/wire/bytes.hpp>
#include <lieact/wire/f32_fixed.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact/wire/detail/fixed_fields.hpp>

/// Codecs of the version-1 payloads: features, commands, status (docs/wire.md has every
/// offset). Conventions on the wire:
///   - geometric values are IEEE 754 binary32 in SI units: rad, m, rad/s, m/s, N;
///   - twists are (w, v): w (rad) at the lower offsets, then v (m), as inside lieact;
///   - a pose is a unit quaternion (w, x, y, z), Hamilton convention, encoded with w >= 0,
///     then the translation (x, y, z) in m: the pose a_T_b maps b-coordinates to a;
///   - times are int64 ns of the controller clock, valid in [0, 2^62].
/// S is the scalar of the decoded values (float, double through ScalarTraits<S>::from_double /
/// to_double; Fixed<F> by integer operations on the binary32 bits, f32_fixed.hpp, with the same
/// values as the double path). Encoders check values with the same predicates
/// as the decoders after rounding to binary32, so an encoded frame always decodes.

namespace lieact::wire {

/// Quaternion norm tolerance of the decoders: ||q| - 1| <= 1e-3 is accepted and normalised.
inline constexpr double kUnitTolerance = 1e-3;
/// Joint slots on the wire (revolute joints, v1).
inline constexpr std::size_t kWireMaxJoints = 8;

// ------------------------------------------------------------------------------------------
// Messages

/// Algebra of a feature on the wire (v1 carries se(3) features only).
enum class WireAlgebra : std::uint8_t { SE3 = 1 };

/// A feature frame: an se(3) activation feature and the id of the module that produced it.
template <typename S>
struct FeatureMessage {
  std::uint16_t source = 0;
  FeatureSE3<S> feature{};
};

enum class CommandKind : std::uint8_t {
  AbsoluteTarget = 1,  ///< move the controlled frame to base_T_target
  RelativeTarget = 2,  ///< move the target by exp(increment), in the frame given
  JointJog = 3,        ///< joint velocities for a duration
  Gripper = 4,         ///< gripper width, speed, force
  Stop = 5,            ///< jerk-limited protective stop
  Reset = 6,           ///< acknowledge faults and leave the stopped state
  Heartbeat = 7,       ///< no action: keeps the command link's deadman alive
};

/// The frame an increment is expressed in (eq. 4.5, corrected: keep the frame of every increment
/// explicit). Base: spatial increment, target' = exp(x) target. Tool: body increment,
/// target' = target exp(x).
enum class IncrementFrame : std::uint8_t { Base = 0, Tool = 1 };

/// A command; only the fields of its kind are meaningful (others are ignored by the encoder
/// and left at their defaults by the decoder).
template <typename S>
struct Command {
  CommandKind kind = CommandKind::Stop;
  TimeNs stamp = 0;  ///< controller time the command was issued at (freshness check)
  SE3<S> target{};   ///< AbsoluteTarget: base_T_target
  Twist<S> increment = Twist<S>::Zero();  ///< RelativeTarget: (w rad, v m)
  IncrementFrame frame = IncrementFrame::Base;  ///< RelativeTarget
  std::uint8_t joint_count = 0;  ///< JointJog: 1..kWireMaxJoints
  std::array<S, kWireMaxJoints> joint_velocity{};  ///< JointJog: rad/s; unused slots 0
  TimeNs jog_duration = 0;  ///< JointJog: ns, in [0, 2^62]
  S gripper_width = S(0);   ///< Gripper: m, >= 0
  S gripper_speed = S(0);   ///< Gripper: m/s, >= 0
  S gripper_force = S(0);   ///< Gripper: N, >= 0
};

/// Payload length of each command kind.
constexpr std::size_t command_payload_size(CommandKind k) noexcept {
  switch (k) {
    case CommandKind::AbsoluteTarget: return kCommandHeader + 28;
    case CommandKind::RelativeTarget: return kCommandHeader + 24;
    case CommandKind::JointJog: return kCommandHeader + 44;
    case CommandKind::Gripper: return kCommandHeader + 12;
    case CommandKind::Stop: return kCommandHeader;
    case CommandKind::Reset: return kCommandHeader;
    case CommandKind::Heartbeat: return kCommandHeader;
  }
  return 0;
}

/// Controller state as reported on the wire (the control task maps its own states to these).
enum class WireState : std::uint8_t {
  Init = 0,
  Idle = 1,
  Moving = 2,
  Stopping = 3,
  Stopped = 4,
  Fault = 5,
};

/// Fault bits of the status frame; bits outside kFaultMask are reserved (zero).
namespace fault {
inline constexpr std::uint32_t kSingularity = 1u << 0;
inline constexpr std::uint32_t kJointLimit = 1u << 1;
inline constexpr std::uint32_t kLinkLost = 1u << 2;
inline constexpr std::uint32_t kLateCycle = 1u << 3;
inline constexpr std::uint32_t kBadInput = 1u << 4;
inline constexpr std::uint32_t kDrive = 1u << 5;
inline constexpr std::uint32_t kGripper = 1u << 6;
/// Input dropped this cycle: the inbox was full, or the serial port lost bytes (per cycle).
inline constexpr std::uint32_t kInputDropped = 1u << 7;
/// A frame was refused by the link layer (wire error, COBS error) since the last status.
inline constexpr std::uint32_t kLinkError = 1u << 8;
/// Command-link deadman expired (latched until Reset).
inline constexpr std::uint32_t kCommandLinkLost = 1u << 9;
/// The arm's feedback repeated its sequence number or stamp (latched until Reset).
inline constexpr std::uint32_t kFrozenFeedback = 1u << 10;
/// Measured and commanded joints apart by more than the stated bound (latched until Reset).
inline constexpr std::uint32_t kFollowingError = 1u << 11;
inline constexpr std::uint32_t kMask = 0xFFFu;
}  // namespace fault

template <typename S>
struct Status {
  TimeNs time = 0;  ///< controller time of the sample
  WireState state = WireState::Init;
  std::uint8_t joint_count = 0;  ///< 0..kWireMaxJoints
  std::uint32_t faults = 0;      ///< fault:: bits
  std::array<S, kWireMaxJoints> q{};   ///< rad; unused slots 0
  std::array<S, kWireMaxJoints> qd{};  ///< rad/s; unused slots 0
  SE3<S> pose{};                       ///< base_T_flange
  S gripper_width = S(0);              ///< m, >= 0
  // Overload counters since start (wrap at 2^32), in every status frame:
  std::uint32_t inbox_dropped = 0;  ///< items the control task's full inbox refused
  std::uint32_t link_errors = 0;    ///< frames the link refused (wire decoder or COBS errors)
  std::uint32_t input_lost = 0;     ///< serial receive overflows (bytes lost before decoding)
  std::uint32_t rejected = 0;       ///< items the control task refused (any Reject reason)
  std::uint32_t last_sequence = 0;  ///< newest frame sequence number the task accepted in order
};

// ------------------------------------------------------------------------------------------
// Field helpers

namespace detail {

template <typename S>
float to_f32(S x) noexcept {
  if constexpr (kIsFixed<S>) return f32_from_fixed(x);
  else return static_cast<float>(ScalarTraits<S>::to_double(x));
}

template <typename S>
S from_f32(float x) noexcept {
  if constexpr (kIsFixed<S>) return fixed_from_f32<S::kFracBits>(x);
  else return ScalarTraits<S>::from_double(static_cast<double>(x));
}

/// On the bits (= __builtin_isfinite; no soft-float comparison on an FPU-less board).
inline bool f32_finite(float x) noexcept { return f32_bits_finite(std::bit_cast<std::uint32_t>(x)); }

/// Keeps the first error seen.
inline void note(WireError& e, WireError now) noexcept {
  if (e == WireError::None) e = now;
}

template <typename S>
void put_f32(ByteWriter& w, S x, WireError& e) noexcept {
  const float f = to_f32(x);
  if (!f32_finite(f)) note(e, WireError::NonFinite);
  w.f32(f);
}

/// f is a value S can hold (every finite binary32 for float and double).
template <typename S>
bool f32_in_range(float f) noexcept {
  if constexpr (kIsFixed<S>) return f32_in_fixed_range<S>(f);
  (void)f;
  return true;
}

template <typename S>
S checked_f32(float f, WireError& e) noexcept {
  if (!f32_finite(f)) {
    note(e, WireError::NonFinite);
    return S(0);
  }
  if (!f32_in_range<S>(f)) {
    note(e, WireError::OutOfRange);
    return S(0);
  }
  return from_f32<S>(f);
}

template <typename S>
S get_f32(ByteReader& r, WireError& e) noexcept {
  return checked_f32<S>(r.f32(), e);
}

inline void put_time(ByteWriter& w, TimeNs t, WireError& e) noexcept {
  if (!time_valid(t)) note(e, WireError::BadTime);
  w.i64(t);
}

inline TimeNs get_time(ByteReader& r, WireError& e) noexcept {
  const TimeNs t = r.i64();
  if (!time_valid(t)) {
    note(e, WireError::BadTime);
    return 0;
  }
  return t;
}

/// ||q| - 1| <= kUnitTolerance for four finite binary32 values. The norm in the scalar's
/// precision (float on a float build: no soft double on an FPU that has none); squares of
/// large finite binary32 values overflow to +inf in float and tiny ones underflow to 0: both
/// fail the test as their exact norm would; the float rounding (a few 1e-8) only moves the
/// +-1e-3 bounds by as much. Fixed point: by integer code (near_unit_bits).
template <typename S>
bool near_unit(const float (&c)[4]) noexcept {
  if constexpr (kIsFixed<S>)
    return near_unit_bits<unit_square_bound_q60(kUnitTolerance, -1.0), unit_square_bound_q60(kUnitTolerance, 1.0)>(c);
  using Norm = std::conditional_t<std::is_same_v<S, float>, float, double>;
  Norm n2 = 0;
  for (float x : c) n2 += static_cast<Norm>(x) * static_cast<Norm>(x);
  Norm n;
  if constexpr (std::is_same_v<Norm, float>) n = __builtin_sqrtf(n2);
  else n = __builtin_sqrt(n2);
  return n >= Norm(1.0 - kUnitTolerance) && n <= Norm(1.0 + kUnitTolerance);
}

/// Pose: quaternion (w, x, y, z) with w >= 0, then translation (x, y, z); 28 bytes.
template <typename S>
void put_pose(ByteWriter& w, const SE3<S>& a_T_b, WireError& e) noexcept {
  const Quaternion<S> q = to_quaternion(a_T_b.rotation()).canonical();
  put_f32(w, q.w(), e);
  put_f32(w, q.x(), e);
  put_f32(w, q.y(), e);
  put_f32(w, q.z(), e);
  for (int i = 0; i < 3; ++i) put_f32(w, a_T_b.translation()(i), e);
}

template <typename S>
SE3<S> get_pose(ByteReader& r, WireError& e) noexcept {
  float c[4];
  for (float& x : c) x = r.f32();
  bool rotation_ok = true;
  for (float x : c)
    if (!f32_finite(x)) rotation_ok = false;
  if (!rotation_ok) {
    note(e, WireError::NonFinite);
  } else {
    const bool unit = near_unit<S>(c);
    if (!unit) {
      note(e, WireError::NotUnit);
      rotation_ok = false;
    }
  }
  Vec3<S> t;
  for (int i = 0; i < 3; ++i) t(i) = get_f32<S>(r, e);
  if (!rotation_ok) return SE3<S>();
  const Quaternion<S> q = Quaternion<S>::from_coeffs_normalized(
      from_f32<S>(c[0]), from_f32<S>(c[1]), from_f32<S>(c[2]), from_f32<S>(c[3]));
  return SE3<S>(to_so3(q), t);
}

template <typename S>
void put_twist(ByteWriter& w, const Twist<S>& x, WireError& e) noexcept {
  for (int i = 0; i < 6; ++i) put_f32(w, x(i), e);
}

template <typename S>
Twist<S> get_twist(ByteReader& r, WireError& e) noexcept {
  Twist<S> x;
  for (int i = 0; i < 6; ++i) x(i) = get_f32<S>(r, e);
  return x;
}

/// Joint slots: count used entries, the rest must be zero (exactly +0.0f on the wire).
template <typename S>
void put_joints(ByteWriter& w, const std::array<S, kWireMaxJoints>& v, std::size_t count,
                WireError& e) noexcept {
  for (std::size_t i = 0; i < kWireMaxJoints; ++i) {
    if (i < count) {
      put_f32(w, v[i], e);
    } else {
      w.f32(0.0f);
    }
  }
}

template <typename S>
std::array<S, kWireMaxJoints> get_joints(ByteReader& r, std::size_t count, WireError& e) noexcept {
  std::array<S, kWireMaxJoints> v{};
  for (std::size_t i = 0; i < kWireMaxJoints; ++i) {
    if (i < count) {
      v[i] = get_f32<S>(r, e);
    } else if (r.u32() != 0u) {
      note(e, WireError::Reserved);
    }
  }
  return v;
}

template <typename S>
bool non_negative(S x) noexcept {
  return x >= S(0);
}

/// A field that must be >= 0 (gripper width, speed, force): read like get_f32, and the sign is
/// judged on the binary32 value itself (-0.0 counts as 0), before any rounding to S, so a
/// fixed-point decoder refuses -2^-30 like the double one does (it would round to 0 first).
template <typename S>
S get_f32_non_negative(ByteReader& r, WireError& e, bool& negative) noexcept {
  const float f = r.f32();
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
  if ((bits & 0x80000000u) != 0u && (bits & 0x7fffffffu) != 0u) negative = true;
  return checked_f32<S>(f, e);
}

inline Encoded close_frame(ByteWriter& w, std::uint8_t* out, WireError e) noexcept {
  if (e != WireError::None) return {0, e};
  const std::size_t n = finish_frame(w, out);
  if (n == 0) return {0, WireError::BufferTooSmall};
  return {n, WireError::None};
}

}  // namespace detail

// ------------------------------------------------------------------------------------------
// Feature frame (type 1), payload 72 bytes:
//   0 u16 source | 2 u8 algebra (1 = se(3)) | 3 u8 reserved (0) | 4 f32[3] s.w rad |
//   16 f32[3] s.v m | 28 f32[4] p quaternion (w, x, y, z) | 44 f32[3] p translation m |
//   56 i64 t.begin ns | 64 i64 t.end ns          (begin <= end)

template <typename S>
Encoded encode_feature(const FeatureMessage<S>& m, std::uint32_t sequence, std::uint8_t* out,
                       std::size_t cap) noexcept {
  ByteWriter w(out, cap);
  WireError e = WireError::None;
  begin_frame(w, FrameType::Feature, sequence);
  w.u16(m.source);
  w.u8(static_cast<std::uint8_t>(WireAlgebra::SE3));
  w.u8(0);
  detail::put_twist(w, m.feature.s, e);
  detail::put_pose(w, m.feature.p, e);
  detail::put_time(w, m.feature.t.begin, e);
  detail::put_time(w, m.feature.t.end, e);
  if (m.feature.t.begin > m.feature.t.end) detail::note(e, WireError::BadTime);
  return detail::close_frame(w, out, e);
}

template <typename S>
Decoded<FeatureMessage<S>> decode_feature(const std::uint8_t* data, std::size_t n) noexcept {
  Decoded<FeatureMessage<S>> d;
  FrameView v;
  if (!open_payload(d, v, data, n, FrameType::Feature, kFeaturePayload)) return d;
  ByteReader r(v.payload, v.header.length);
  WireError e = WireError::None;
  FeatureMessage<S> m;
  m.source = r.u16();
  if (r.u8() != static_cast<std::uint8_t>(WireAlgebra::SE3)) detail::note(e, WireError::BadEnum);
  if (r.u8() != 0) detail::note(e, WireError::Reserved);
  m.feature.s = detail::get_twist<S>(r, e);
  m.feature.p = detail::get_pose<S>(r, e);
  m.feature.t.begin = detail::get_time(r, e);
  m.feature.t.end = detail::get_time(r, e);
  if (e == WireError::None && m.feature.t.begin > m.feature.t.end) e = WireError::BadTime;
  return close_payload(d, m, e);
}

// ------------------------------------------------------------------------------------------
// Command frame (type 2), payload 12 + body:
//   0 u8 kind | 1 u8 frame (RelativeTarget: 0 base, 1 tool; other kinds 0) |
//   2 u16 reserved (0) | 4 i64 stamp ns | body at 12:
//   AbsoluteTarget (40): 12 f32[4] quaternion (w, x, y, z) | 28 f32[3] translation m
//   RelativeTarget (36): 12 f32[3] w rad | 24 f32[3] v m
//   JointJog (56):       12 u8 count (1..8) | 13 u8[3] reserved | 16 f32[8] rad/s |
//                        48 i64 duration ns
//   Gripper (24):        12 f32 width m | 16 f32 speed m/s | 20 f32 force N  (all >= 0)
//   Stop (12), Reset (12), Heartbeat (12): no body

constexpr bool command_kind_known(std::uint8_t k) noexcept { return k >= 1 && k <= 7; }

template <typename S>
Encoded encode_command(const Command<S>& c, std::uint32_t sequence, std::uint8_t* out,
                       std::size_t cap) noexcept {
  ByteWriter w(out, cap);
  WireError e = WireError::None;
  if (!command_kind_known(static_cast<std::uint8_t>(c.kind))) return {0, WireError::BadEnum};
  begin_frame(w, FrameType::Command, sequence);
  w.u8(static_cast<std::uint8_t>(c.kind));
  const bool relative = c.kind == CommandKind::RelativeTarget;
  if (relative && static_cast<std::uint8_t>(c.frame) > 1) detail::note(e, WireError::BadEnum);
  w.u8(relative ? static_cast<std::uint8_t>(c.frame) : std::uint8_t{0});
  w.u16(0);
  detail::put_time(w, c.stamp, e);
  switch (c.kind) {
    case CommandKind::AbsoluteTarget:
      detail::put_pose(w, c.target, e);
      break;
    case CommandKind::RelativeTarget:
      detail::put_twist(w, c.increment, e);
      break;
    case CommandKind::JointJog:
      if (c.joint_count < 1 || c.joint_count > kWireMaxJoints) detail::note(e, WireError::OutOfRange);
      w.u8(c.joint_count);
      w.u8(0);
      w.u16(0);
      detail::put_joints(w, c.joint_velocity, c.joint_count, e);
      detail::put_time(w, c.jog_duration, e);
      break;
    case CommandKind::Gripper:
      detail::put_f32(w, c.gripper_width, e);
      detail::put_f32(w, c.gripper_speed, e);
      detail::put_f32(w, c.gripper_force, e);
      if (e == WireError::None &&
          !(detail::non_negative(c.gripper_width) && detail::non_negative(c.gripper_speed) &&
            detail::non_negative(c.gripper_force)))
        e = WireError::OutOfRange;
      break;
    case CommandKind::Stop:
    case CommandKind::Reset:
    case CommandKind::Heartbeat:
      break;
  }
  return detail::close_frame(w, out, e);
}

template <typename S>
Decoded<Command<S>> decode_command(const std::uint8_t* data, std::size_t n) noexcept {
  Decoded<Command<S>> d;
  FrameView v;
  if (!open_payload(d, v, data, n, FrameType::Command, kCommandHeader, true)) return d;
  ByteReader r(v.payload, v.header.length);
  const std::uint8_t kind = r.u8();
  if (!command_kind_known(kind)) {
    d.error = WireError::BadEnum;
    return d;
  }
  Command<S> c;
  c.kind = static_cast<CommandKind>(kind);
  if (v.header.length != command_payload_size(c.kind)) {
    d.error = WireError::BadLength;
    return d;
  }
  WireError e = WireError::None;
  const std::uint8_t frame = r.u8();
  if (c.kind == CommandKind::RelativeTarget) {
    if (frame > 1) detail::note(e, WireError::BadEnum);
    else c.frame = static_cast<IncrementFrame>(frame);
  } else if (frame != 0) {
    detail::note(e, WireError::Reserved);
  }
  if (r.u16() != 0) detail::note(e, WireError::Reserved);
  c.stamp = detail::get_time(r, e);
  switch (c.kind) {
    case CommandKind::AbsoluteTarget:
      c.target = detail::get_pose<S>(r, e);
      break;
    case CommandKind::RelativeTarget:
      c.increment = detail::get_twist<S>(r, e);
      break;
    case CommandKind::JointJog: {
      const std::uint8_t count = r.u8();
      if (count < 1 || count > kWireMaxJoints) detail::note(e, WireError::OutOfRange);
      if (r.u8() != 0 || r.u16() != 0) detail::note(e, WireError::Reserved);
      const std::size_t used = count <= kWireMaxJoints ? count : kWireMaxJoints;
      c.joint_count = static_cast<std::uint8_t>(used);
      c.joint_velocity = detail::get_joints<S>(r, used, e);
      c.jog_duration = detail::get_time(r, e);
      break;
    }
    case CommandKind::Gripper: {
      bool negative = false;
      c.gripper_width = detail::get_f32_non_negative<S>(r, e, negative);
      c.gripper_speed = detail::get_f32_non_negative<S>(r, e, negative);
      c.gripper_force = detail::get_f32_non_negative<S>(r, e, negative);
      if (e == WireError::None && negative) e = WireError::OutOfRange;
      break;
    }
    case CommandKind::Stop:
    case CommandKind::Reset:
    case CommandKind::Heartbeat:
      break;
  }
  return close_payload(d, c, e);
}

// ------------------------------------------------------------------------------------------
// Status frame (type 3), payload 112 bytes:
//   0 i64 time ns | 8 u8 state (0..5) | 9 u8 joint count (0..8) | 10 u16 reserved (0) |
//   12 u32 faults (bits outside fault::kMask zero) | 16 f32[8] q rad | 48 f32[8] qd rad/s |
//   80 f32[4] base_T_flange quaternion (w, x, y, z) | 96 f32[3] translation m |
//   108 f32 gripper width m (>= 0) | 112 u32 inbox dropped | 116 u32 link errors |
//   120 u32 input lost | 124 u32 rejected | 128 u32 last sequence   (counters, wrap at 2^32)

template <typename S>
Encoded encode_status(const Status<S>& s, std::uint32_t sequence, std::uint8_t* out,
                      std::size_t cap) noexcept {
  ByteWriter w(out, cap);
  WireError e = WireError::None;
  begin_frame(w, FrameType::Status, sequence);
  detail::put_time(w, s.time, e);
  if (static_cast<std::uint8_t>(s.state) > 5) detail::note(e, WireError::BadEnum);
  w.u8(static_cast<std::uint8_t>(s.state));
  if (s.joint_count > kWireMaxJoints) detail::note(e, WireError::OutOfRange);
  w.u8(s.joint_count);
  w.u16(0);
  if ((s.faults & ~fault::kMask) != 0u) detail::note(e, WireError::Reserved);
  w.u32(s.faults);
  const std::size_t used = s.joint_count <= kWireMaxJoints ? s.joint_count : kWireMaxJoints;
  detail::put_joints(w, s.q, used, e);
  detail::put_joints(w, s.qd, used, e);
  detail::put_pose(w, s.pose, e);
  detail::put_f32(w, s.gripper_width, e);
  if (e == WireError::None && !detail::non_negative(s.gripper_width)) e = WireError::OutOfRange;
  w.u32(s.inbox_dropped);
  w.u32(s.link_errors);
  w.u32(s.input_lost);
  w.u32(s.rejected);
  w.u32(s.last_sequence);
  return detail::close_frame(w, out, e);
}

template <typename S>
Decoded<Status<S>> decode_status(const std::uint8_t* data, std::size_t n) noexcept {
  Decoded<Status<S>> d;
  FrameView v;
  if (!open_payload(d, v, data, n, FrameType::Status, kStatusPayload)) return d;
  ByteReader r(v.payload, v.header.length);
  WireError e = WireError::None;
  Status<S> s;
  s.time = detail::get_time(r, e);
  const std::uint8_t state = r.u8();
  if (state > 5) detail::note(e, WireError::BadEnum);
  else s.state = static_cast<WireState>(state);
  const std::uint8_t count = r.u8();
  if (count > kWireMaxJoints) detail::note(e, WireError::OutOfRange);
  const std::size_t used = count <= kWireMaxJoints ? count : kWireMaxJoints;
  s.joint_count = static_cast<std::uint8_t>(used);
  if (r.u16() != 0) detail::note(e, WireError::Reserved);
  s.faults = r.u32();
  if ((s.faults & ~fault::kMask) != 0u) detail::note(e, WireError::Reserved);
  s.q = detail::get_joints<S>(r, used, e);
  s.qd = detail::get_joints<S>(r, used, e);
  s.pose = detail::get_pose<S>(r, e);
  bool negative = false;
  s.gripper_width = detail::get_f32_non_negative<S>(r, e, negative);
  if (e == WireError::None && negative) e = WireError::OutOfRange;
  s.inbox_dropped = r.u32();
  s.link_errors = r.u32();
  s.input_lost = r.u32();
  s.rejected = r.u32();
  s.last_sequence = r.u32();
  return close_payload(d, s, e);
}

}  // namespace lieact::wire
