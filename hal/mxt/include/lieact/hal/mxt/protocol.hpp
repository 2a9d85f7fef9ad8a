#pragma once
// The MXT datagram of Mitsubishi CR controllers ("Ethernet real-time external control"):
// one fixed 196-byte UDP datagram in both directions, little-endian, IEEE-754 binary32
// (docs/mxt.md has the layout). Allocation-free, exception-free; the codec works byte by byte,
// so it gives the same bytes on hosts of either byte order.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace lieact::hal::mxt {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4,
              "the MXT codec needs IEEE-754 binary32 floats");

inline constexpr std::size_t kDatagramSize = 196;
inline constexpr int kAxes = 8;       ///< axis slots per payload (6 joints + 2 additional)
inline constexpr int kMonitors = 4;   ///< monitor slots per datagram (0 is payload 0)
inline constexpr std::uint16_t kDefaultPort = 10000;

/// Command field (offset 0).
enum class Command : std::uint16_t { Null = 0, Move = 1, End = 255 };

/// Data type of a payload (send type, reply type of each monitor slot).
enum class DataType : std::uint16_t {
  Null = 0,
  Pose = 1,            ///< XYZ: x, y, z (mm), a, b, c (rad), 2 additional axes; 2 structure flags
  Joint = 2,           ///< 8 joint angles (rad)
  Pulse = 3,           ///< 8 motor encoder pulses (i32)
  FilteredPose = 4,    ///< the same after the Mxt filter
  FilteredJoint = 5,
  FilteredPulse = 6,
  EncoderPose = 7,     ///< the same from the encoders (feedback)
  EncoderJoint = 8,
  EncoderPulse = 9,
  CommandCurrent = 10, ///< motor current command, % of rated (i32 per axis)
  FeedbackCurrent = 11,///< motor current feedback, % of rated (i32 per axis)
};
inline constexpr std::uint16_t kMaxDataType = 11;

/// I/O type fields (offsets 48 and 50).
enum class IoType : std::uint16_t { Null = 0, Output = 1, Input = 2 };

/// The base kind of a data type: how its 32-bit words are read.
enum class Layout : std::uint8_t { None, Pose, Joint, Integer };

constexpr bool known_type(std::uint16_t t) noexcept { return t <= kMaxDataType; }
constexpr Layout layout_of(std::uint16_t t) noexcept {
  switch (t) {
    case 1: case 4: case 7: return Layout::Pose;
    case 2: case 5: case 8: return Layout::Joint;
    case 3: case 6: case 9: case 10: case 11: return Layout::Integer;
    default: return Layout::None;
  }
}

/// One 40-byte payload: 8 axis words (binary32 bit patterns for poses and joints, two's
/// complement for pulses and currents) and the two structure-flag words of a pose (zero for
/// the other types). The typed accessors below give the values.
struct Payload {
  std::array<std::uint32_t, kAxes> axis{};
  std::uint32_t flags1 = 0;  ///< pose: structure flag 1 (FL1); unused otherwise
  std::uint32_t flags2 = 0;  ///< pose: structure flag 2 (FL2, multi-rotation); unused otherwise

  float real(int i) const noexcept { return std::bit_cast<float>(axis[static_cast<std::size_t>(i)]); }
  void set_real(int i, float v) noexcept { axis[static_cast<std::size_t>(i)] = std::bit_cast<std::uint32_t>(v); }
  std::int32_t integer(int i) const noexcept { return std::bit_cast<std::int32_t>(axis[static_cast<std::size_t>(i)]); }
  void set_integer(int i, std::int32_t v) noexcept { axis[static_cast<std::size_t>(i)] = std::bit_cast<std::uint32_t>(v); }
  friend bool operator==(const Payload&, const Payload&) = default;
};

/// A pose payload as values: x, y, z in mm, a, b, c in rad, two additional axes.
struct Pose {
  float x = 0, y = 0, z = 0, a = 0, b = 0, c = 0, l1 = 0, l2 = 0;
  std::uint32_t flags1 = 0, flags2 = 0;
};
inline Payload make_pose(const Pose& p) noexcept {
  Payload d;
  const float v[kAxes] = {p.x, p.y, p.z, p.a, p.b, p.c, p.l1, p.l2};
  for (int i = 0; i < kAxes; ++i) d.set_real(i, v[i]);
  d.flags1 = p.flags1;
  d.flags2 = p.flags2;
  return d;
}
inline Pose pose_of(const Payload& d) noexcept {
  return Pose{d.real(0), d.real(1), d.real(2), d.real(3), d.real(4), d.real(5), d.real(6), d.real(7), d.flags1, d.flags2};
}

/// A monitor slot 1-3: its requested reply type, a reserved word, its payload.
struct MonitorSlot {
  std::uint16_t type = 0;
  std::uint16_t reserved = 0;
  Payload data{};
  friend bool operator==(const MonitorSlot&, const MonitorSlot&) = default;
};

/// The datagram, field by field in wire order. Every field is naturally aligned at its wire
/// offset, so the struct has no implicit padding: the asserts below check each offset against
/// the public layout. The codec still encodes field by field (byte order independent).
struct Datagram {
  std::uint16_t command = 0;       ///< Command
  std::uint16_t send_type = 0;     ///< DataType of payload (in a command: what is commanded)
  std::uint16_t reply_type = 0;    ///< DataType requested for monitor slot 0
  std::uint16_t reserved = 0;
  Payload payload{};               ///< command: the target; reply: monitor slot 0
  std::uint16_t send_io_type = 0;  ///< IoType of io_data sent (Output: write general outputs)
  std::uint16_t reply_io_type = 0; ///< IoType to read back
  std::uint16_t bit_top = 0;       ///< first signal number of the 16-bit I/O window
  std::uint16_t bit_mask = 0;      ///< bits of io_data to write (commanding only)
  std::uint16_t io_data = 0;       ///< 16 signal bits
  std::uint16_t tcount = 0;        ///< controller: count of failed cycles (client late)
  std::uint32_t ccount = 0;        ///< sender's counter (a reply echoes the command's)
  MonitorSlot slot1{};
  MonitorSlot slot2{};
  MonitorSlot slot3{};

  /// Monitor slot k (0-3): its type and payload.
  std::uint16_t monitor_type(int k) const noexcept {
    return k == 0 ? reply_type : k == 1 ? slot1.type : k == 2 ? slot2.type : slot3.type;
  }
  const Payload& monitor(int k) const noexcept {
    return k == 0 ? payload : k == 1 ? slot1.data : k == 2 ? slot2.data : slot3.data;
  }
  Payload& monitor(int k) noexcept {
    return k == 0 ? payload : k == 1 ? slot1.data : k == 2 ? slot2.data : slot3.data;
  }
  void set_monitor_type(int k, DataType t) noexcept {
    const auto v = static_cast<std::uint16_t>(t);
    (k == 0 ? reply_type : k == 1 ? slot1.type : k == 2 ? slot2.type : slot3.type) = v;
  }
  friend bool operator==(const Datagram&, const Datagram&) = default;
};

static_assert(sizeof(Payload) == 40 && sizeof(MonitorSlot) == 44);
static_assert(sizeof(Datagram) == kDatagramSize, "MXT datagram is 196 bytes");
static_assert(offsetof(Datagram, command) == 0 && offsetof(Datagram, send_type) == 2 &&
              offsetof(Datagram, reply_type) == 4 && offsetof(Datagram, reserved) == 6 &&
              offsetof(Datagram, payload) == 8 && offsetof(Datagram, send_io_type) == 48 &&
              offsetof(Datagram, reply_io_type) == 50 && offsetof(Datagram, bit_top) == 52 &&
              offsetof(Datagram, bit_mask) == 54 && offsetof(Datagram, io_data) == 56 &&
              offsetof(Datagram, tcount) == 58 && offsetof(Datagram, ccount) == 60 &&
              offsetof(Datagram, slot1) == 64 && offsetof(Datagram, slot2) == 108 &&
              offsetof(Datagram, slot3) == 152,
              "MXT field offsets (public layout)");
static_assert(offsetof(MonitorSlot, type) == 0 && offsetof(MonitorSlot, reserved) == 2 &&
              offsetof(MonitorSlot, data) == 4);
static_assert(offsetof(Payload, axis) == 0 && offsetof(Payload, flags1) == 32 && offsetof(Payload, flags2) == 36);

// ------------------------------------------------------------------------------------------
// Codec

/// Why a datagram was refused.
enum class DecodeError : std::uint8_t {
  None = 0,
  WrongSize,         ///< not exactly 196 bytes
  UnknownCommand,    ///< command not 0, 1 or 255
  UnknownType,       ///< send type or a monitor type above 11, or a move with send type 0
  UnknownIoType,     ///< an I/O type above 2
  NonFinite,         ///< a pose or joint value (commanded or monitored) is NaN or infinite
  CounterBackwards,  ///< ccount older than the previous one accepted (serial-number order)
  CounterRepeated,   ///< ccount equal to the previous one accepted (a duplicate)
  Count_,
};
inline constexpr std::size_t kDecodeErrorCount = static_cast<std::size_t>(DecodeError::Count_);

constexpr const char* to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::None: return "none";
    case DecodeError::WrongSize: return "wrong size";
    case DecodeError::UnknownCommand: return "unknown command";
    case DecodeError::UnknownType: return "unknown type";
    case DecodeError::UnknownIoType: return "unknown i/o type";
    case DecodeError::NonFinite: return "non-finite value";
    case DecodeError::CounterBackwards: return "counter backwards";
    case DecodeError::CounterRepeated: return "counter repeated";
    case DecodeError::Count_: break;
  }
  return "?";
}

/// Counter rule of a decode: with `have_previous`, ccount must come after `previous` in
/// serial-number order (the signed 32-bit difference is > 0), so the counter may wrap.
struct CounterRule {
  bool have_previous = false;
  std::uint32_t previous = 0;
};

struct Decoded {
  Datagram value{};
  DecodeError error = DecodeError::None;
  bool ok() const noexcept { return error == DecodeError::None; }
};

namespace detail {
inline void put16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}
inline std::uint16_t get16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void put_payload(std::uint8_t* p, const Payload& d) noexcept {
  for (int i = 0; i < kAxes; ++i) put32(p + 4 * i, d.axis[static_cast<std::size_t>(i)]);
  put32(p + 32, d.flags1);
  put32(p + 36, d.flags2);
}
inline Payload get_payload(const std::uint8_t* p) noexcept {
  Payload d;
  for (int i = 0; i < kAxes; ++i) d.axis[static_cast<std::size_t>(i)] = get32(p + 4 * i);
  d.flags1 = get32(p + 32);
  d.flags2 = get32(p + 36);
  return d;
}
inline void put_slot(std::uint8_t* p, const MonitorSlot& s) noexcept {
  put16(p, s.type);
  put16(p + 2, s.reserved);
  put_payload(p + 4, s.data);
}
inline MonitorSlot get_slot(const std::uint8_t* p) noexcept {
  MonitorSlot s;
  s.type = get16(p);
  s.reserved = get16(p + 2);
  s.data = get_payload(p + 4);
  return s;
}
/// binary32 with all exponent bits set is NaN or infinity.
constexpr bool word_finite(std::uint32_t w) noexcept { return (w & 0x7F800000u) != 0x7F800000u; }
/// The real-valued words of a payload of type t are finite (integer layouts always are).
inline bool payload_finite(std::uint16_t t, const Payload& d) noexcept {
  const Layout l = layout_of(t);
  if (l != Layout::Pose && l != Layout::Joint) return true;
  for (const std::uint32_t w : d.axis)
    if (!word_finite(w)) return false;
  return true;
}
}  // namespace detail

/// Writes the 196 bytes of d into out (cap >= 196). Returns the size written, 0 when cap is
/// too small. Encodes any field values (the encoder does not judge them; decode does).
inline std::size_t encode(const Datagram& d, std::uint8_t* out, std::size_t cap) noexcept {
  using namespace detail;
  if (out == nullptr || cap < kDatagramSize) return 0;
  put16(out + 0, d.command);
  put16(out + 2, d.send_type);
  put16(out + 4, d.reply_type);
  put16(out + 6, d.reserved);
  put_payload(out + 8, d.payload);
  put16(out + 48, d.send_io_type);
  put16(out + 50, d.reply_io_type);
  put16(out + 52, d.bit_top);
  put16(out + 54, d.bit_mask);
  put16(out + 56, d.io_data);
  put16(out + 58, d.tcount);
  put32(out + 60, d.ccount);
  put_slot(out + 64, d.slot1);
  put_slot(out + 108, d.slot2);
  put_slot(out + 152, d.slot3);
  return kDatagramSize;
}

/// The fields of 196 bytes, unjudged (for logs and tools that show what was refused).
inline Datagram parse(const std::uint8_t* p) noexcept {
  using namespace detail;
  Datagram d;
  d.command = get16(p + 0);
  d.send_type = get16(p + 2);
  d.reply_type = get16(p + 4);
  d.reserved = get16(p + 6);
  d.payload = get_payload(p + 8);
  d.send_io_type = get16(p + 48);
  d.reply_io_type = get16(p + 50);
  d.bit_top = get16(p + 52);
  d.bit_mask = get16(p + 54);
  d.io_data = get16(p + 56);
  d.tcount = get16(p + 58);
  d.ccount = get32(p + 60);
  d.slot1 = get_slot(p + 64);
  d.slot2 = get_slot(p + 108);
  d.slot3 = get_slot(p + 152);
  return d;
}

/// The judgement of a parsed datagram (see DecodeError). A command's payload is read as its
/// send type; a reply's payload 0 as the reply type (monitor slot 0), slots 1-3 as theirs.
/// `is_reply` selects which of the two reads payload 0. Checks in the order of DecodeError.
inline DecodeError check(const Datagram& d, bool is_reply, const CounterRule& rule = {}) noexcept {
  using namespace detail;
  if (d.command != 0 && d.command != 1 && d.command != 255) return DecodeError::UnknownCommand;
  for (int k = 0; k < kMonitors; ++k)
    if (!known_type(d.monitor_type(k))) return DecodeError::UnknownType;
  if (!known_type(d.send_type)) return DecodeError::UnknownType;
  // A move must say what it commands, and only poses, joints or pulses are commanded.
  if (!is_reply && d.command == 1 && (d.send_type < 1 || d.send_type > 3)) return DecodeError::UnknownType;
  if (d.send_io_type > 2 || d.reply_io_type > 2) return DecodeError::UnknownIoType;
  const std::uint16_t t0 = is_reply ? d.reply_type : (d.command == 1 ? d.send_type : 0);
  if (!payload_finite(t0, d.payload)) return DecodeError::NonFinite;
  for (int k = 1; k < kMonitors; ++k)
    if (!payload_finite(d.monitor_type(k), d.monitor(k))) return DecodeError::NonFinite;
  if (rule.have_previous) {
    const auto diff = static_cast<std::int32_t>(d.ccount - rule.previous);
    if (diff == 0) return DecodeError::CounterRepeated;
    if (diff < 0) return DecodeError::CounterBackwards;
  }
  return DecodeError::None;
}

/// Decodes n bytes: WrongSize unless n == 196, then check(). On error the value holds the
/// parsed fields where the size was right (zeros otherwise).
inline Decoded decode(const std::uint8_t* p, std::size_t n, bool is_reply, const CounterRule& rule = {}) noexcept {
  Decoded r;
  if (p == nullptr || n != kDatagramSize) {
    r.error = DecodeError::WrongSize;
    return r;
  }
  r.value = parse(p);
  r.error = check(r.value, is_reply, rule);
  return r;
}

// ------------------------------------------------------------------------------------------
// Builders used by both ends

/// A command datagram: `cmd` with joint target q (rad, first n axes; the rest 0) and monitor
/// slots 0-3 requesting `monitors` (Null for unused slots).
inline Datagram joint_command(Command cmd, const float* q, int n, std::uint32_t ccount,
                              const std::array<DataType, kMonitors>& monitors) noexcept {
  Datagram d;
  d.command = static_cast<std::uint16_t>(cmd);
  d.send_type = static_cast<std::uint16_t>(cmd == Command::Move ? DataType::Joint : DataType::Null);
  for (int k = 0; k < kMonitors; ++k) d.set_monitor_type(k, monitors[static_cast<std::size_t>(k)]);
  if (cmd == Command::Move)
    for (int i = 0; i < n && i < kAxes; ++i) d.payload.set_real(i, q[i]);
  d.ccount = ccount;
  return d;
}

}  // namespace lieact::hal::mxt
