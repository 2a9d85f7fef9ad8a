#pragma once
#include <cstddef>
#include <cstdint>

#include <lieact/wire/bytes.hpp>
#include <lieact/wire/crc.hpp>

/// The frame envelope of protocol version 1 (docs/wire.md is the normative description).
///
/// Every frame, little-endian:
///   offset 0  u8   version       = kWireVersion (1)
///   offset 1  u8   type          FrameType
///   offset 2  u16  length        payload bytes L (0 <= L <= kMaxPayload)
///   offset 4  u32  sequence      sender's counter; a clock-sync response echoes the request's
///   offset 8  L    payload       layout per type (codec.hpp)
///   offset 8+L u32 crc           CRC-32C (crc.hpp) of bytes [0, 8 + L)
/// Total size 12 + L. On a datagram link one frame is one datagram; on a byte stream each
/// frame is COBS-encoded and followed by 0x00 (cobs.hpp). The version byte and the length
/// field stay at these offsets in every future version, so any decoder can say "wrong
/// version" instead of "bad CRC".

namespace lieact::wire {

inline constexpr std::uint8_t kWireVersion = 1;
inline constexpr std::size_t kHeaderSize = 8;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kFrameOverhead = kHeaderSize + kCrcSize;

enum class FrameType : std::uint8_t {
  Feature = 1,
  Command = 2,
  Status = 3,
  ClockSyncRequest = 4,
  ClockSyncResponse = 5,
};

/// Payload sizes of version 1 (a command's size depends on its kind, see codec.hpp).
inline constexpr std::size_t kFeaturePayload = 72;
inline constexpr std::size_t kCommandHeader = 12;
inline constexpr std::size_t kStatusPayload = 132;
inline constexpr std::size_t kClockRequestPayload = 8;
inline constexpr std::size_t kClockResponsePayload = 24;
inline constexpr std::size_t kMaxPayload = 132;
inline constexpr std::size_t kMaxFrameSize = kMaxPayload + kFrameOverhead;  // 144

/// Why a decoder refused a frame (or an encoder its input). Checks run in this order:
/// Truncated (< 8 bytes), WrongVersion, Oversized (length > kMaxPayload), Truncated
/// (< 12 + length bytes), Oversized (> 12 + length bytes), BadCrc, UnknownType, WrongType,
/// then the payload checks (BadLength first, then the fields in offset order).
enum class WireError : std::uint8_t {
  None = 0,
  Truncated,       ///< fewer bytes than the header, or than the header's length announces
  Oversized,       ///< length above kMaxPayload, or bytes beyond the announced frame
  WrongVersion,    ///< version byte is not kWireVersion
  BadCrc,          ///< CRC-32C mismatch
  UnknownType,     ///< type byte not a FrameType
  WrongType,       ///< a valid frame, but not of the type this decoder reads
  BadLength,       ///< payload length differs from the one its type (and kind) defines
  BadEnum,         ///< an enumerated field (algebra, command kind, frame, state) is unknown
  Reserved,        ///< a reserved byte or bit is not zero
  NonFinite,       ///< a float field is NaN or infinite (after rounding to binary32)
  NotUnit,         ///< a quaternion's norm differs from 1 by more than kUnitTolerance
  BadTime,         ///< a time outside [0, 2^62] ns, a span with begin > end, a negative
                   ///< duration, or clock-sync stamps out of order
  OutOfRange,      ///< a count or magnitude outside its documented range
  BufferTooSmall,  ///< encoder: the output buffer cannot hold the frame
};

constexpr const char* to_string(WireError e) noexcept {
  switch (e) {
    case WireError::None: return "none";
    case WireError::Truncated: return "truncated";
    case WireError::Oversized: return "oversized";
    case WireError::WrongVersion: return "wrong version";
    case WireError::BadCrc: return "bad crc";
    case WireError::UnknownType: return "unknown type";
    case WireError::WrongType: return "wrong type";
    case WireError::BadLength: return "bad length";
    case WireError::BadEnum: return "bad enum";
    case WireError::Reserved: return "reserved field not zero";
    case WireError::NonFinite: return "non-finite value";
    case WireError::NotUnit: return "quaternion not unit";
    case WireError::BadTime: return "bad time";
    case WireError::OutOfRange: return "out of range";
    case WireError::BufferTooSmall: return "buffer too small";
  }
  return "unknown";
}

/// Result of a decoder: value is defined (default) on error; sequence is the frame's.
template <typename T>
struct [[nodiscard]] Decoded {
  T value{};
  WireError error = WireError::None;
  std::uint32_t sequence = 0;
  constexpr bool ok() const noexcept { return error == WireError::None; }
};

/// Result of an encoder: size bytes written to the output, or 0 and the reason.
struct [[nodiscard]] Encoded {
  std::size_t size = 0;
  WireError error = WireError::None;
  constexpr bool ok() const noexcept { return error == WireError::None; }
};

struct FrameHeader {
  std::uint8_t version = kWireVersion;
  FrameType type = FrameType::Feature;
  std::uint16_t length = 0;
  std::uint32_t sequence = 0;
};

/// A checked envelope: header and a pointer to its payload inside the caller's buffer.
struct [[nodiscard]] FrameView {
  WireError error = WireError::None;
  FrameHeader header{};
  const std::uint8_t* payload = nullptr;
  constexpr bool ok() const noexcept { return error == WireError::None; }
};

constexpr bool frame_type_known(std::uint8_t t) noexcept { return t >= 1 && t <= 5; }

/// Checks the envelope of the n bytes at data (exactly one frame) in the documented order,
/// up to and including UnknownType. Reads nothing beyond data + n.
inline FrameView check_frame(const std::uint8_t* data, std::size_t n) noexcept {
  FrameView v;
  if (n < kHeaderSize) {
    v.error = WireError::Truncated;
    return v;
  }
  ByteReader r(data, n);
  v.header.version = r.u8();
  const std::uint8_t type = r.u8();
  v.header.length = r.u16();
  v.header.sequence = r.u32();
  if (v.header.version != kWireVersion) {
    v.error = WireError::WrongVersion;
  } else if (v.header.length > kMaxPayload) {
    v.error = WireError::Oversized;
  } else if (n < kFrameOverhead + v.header.length) {
    v.error = WireError::Truncated;
  } else if (n > kFrameOverhead + v.header.length) {
    v.error = WireError::Oversized;
  } else {
    const std::size_t body = kHeaderSize + v.header.length;
    ByteReader c(data + body, kCrcSize);
    if (c.u32() != crc32c(data, body)) {
      v.error = WireError::BadCrc;
    } else if (!frame_type_known(type)) {
      v.error = WireError::UnknownType;
    } else {
      v.header.type = static_cast<FrameType>(type);
      v.payload = data + kHeaderSize;
    }
  }
  return v;
}

/// The common first step of every decoder: checks the envelope and the frame type, copies the
/// sequence number into d, and checks the payload length (exactly `length`, or at least it
/// when `at_least`). On failure sets d.error and returns false; on success `v` holds the view.
template <typename T>
bool open_payload(Decoded<T>& d, FrameView& v, const std::uint8_t* data, std::size_t n,
                  FrameType want, std::size_t length, bool at_least = false) noexcept {
  v = check_frame(data, n);
  if (v.ok() && v.header.type != want) v.error = WireError::WrongType;
  d.sequence = v.header.sequence;
  if (!v.ok()) {
    d.error = v.error;
    return false;
  }
  if (at_least ? v.header.length < length : v.header.length != length) {
    d.error = WireError::BadLength;
    return false;
  }
  return true;
}

/// The common last step: the decoded value if no field check failed, else the first error.
template <typename T>
Decoded<T> close_payload(Decoded<T>& d, const T& value, WireError e) noexcept {
  if (e != WireError::None) d.error = e;
  else d.value = value;
  return d;
}

/// Writes a header with a zero length placeholder; finish_frame fills length and CRC.
inline void begin_frame(ByteWriter& w, FrameType type, std::uint32_t sequence) noexcept {
  w.u8(kWireVersion);
  w.u8(static_cast<std::uint8_t>(type));
  w.u16(0);
  w.u32(sequence);
}

/// Completes a frame begun with begin_frame at the start of w: patches the length, appends
/// the CRC. Returns the frame size, or 0 when the buffer was too small.
inline std::size_t finish_frame(ByteWriter& w, std::uint8_t* out) noexcept {
  if (w.overflow() || w.size() < kHeaderSize) return 0;
  const std::size_t length = w.size() - kHeaderSize;
  out[2] = static_cast<std::uint8_t>(length & 0xFFu);
  out[3] = static_cast<std::uint8_t>(length >> 8);
  w.u32(crc32c(out, w.size()));
  return w.overflow() ? 0 : w.size();
}

}  // namespace lieact::wire
