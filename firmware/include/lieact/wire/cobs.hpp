#pragma once
#include <cstddef>
#include <cstdint>

/// Consistent Overhead Byte Stuffing (Cheshire and Baker, 1999) for byte streams (serial,
/// pty): a frame is COBS-encoded, so it contains no 0x00, and followed by one 0x00 delimiter.
///
/// Encoding: the data is cut at every zero byte and after every run of 254 non-zero bytes;
/// each block is written as a code byte c (1..255) followed by c - 1 data bytes. A code below
/// 255 stands for its data plus one zero byte, except for the last block, whose zero is
/// implicit; code 255 stands for 254 data bytes and no zero. The encoder starts a block after
/// a 254-byte run only when more data follows (so 254 non-zero bytes encode to 0xFF + data,
/// without a trailing 0x01); the decoder accepts both forms. Overhead: at most one byte per
/// 254 bytes plus one: cobs_max_encoded_size(n) = n + n / 254 + 1.

namespace lieact::wire {

enum class CobsError : std::uint8_t {
  None = 0,
  Empty,         ///< no encoded bytes (an empty input encodes to the single byte 0x01)
  ZeroByte,      ///< a 0x00 inside the encoded data (the delimiter must not be passed in)
  Truncated,     ///< a code byte announces more data bytes than remain
  Overflow,      ///< the output buffer is too small
};

constexpr const char* to_string(CobsError e) noexcept {
  switch (e) {
    case CobsError::None: return "none";
    case CobsError::Empty: return "empty";
    case CobsError::ZeroByte: return "zero byte in encoded data";
    case CobsError::Truncated: return "truncated block";
    case CobsError::Overflow: return "output overflow";
  }
  return "unknown";
}

struct [[nodiscard]] CobsResult {
  std::size_t size;  ///< bytes written to the output (0 on error)
  CobsError error;
  constexpr bool ok() const noexcept { return error == CobsError::None; }
};

constexpr std::size_t cobs_max_encoded_size(std::size_t n) noexcept { return n + n / 254 + 1; }

/// Encodes n bytes into out (capacity cap; cobs_max_encoded_size(n) always suffices). The
/// delimiter is not written. out must not overlap src.
constexpr CobsResult cobs_encode(const std::uint8_t* src, std::size_t n, std::uint8_t* out,
                                 std::size_t cap) noexcept {
  if (cap < 1) return {0, CobsError::Overflow};
  std::size_t code_at = 0;
  std::size_t o = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t b = src[i];
    if (b == 0) {
      out[code_at] = code;
      if (o >= cap) return {0, CobsError::Overflow};
      code_at = o++;
      code = 1;
      continue;
    }
    if (o >= cap) return {0, CobsError::Overflow};
    out[o++] = b;
    ++code;
    if (code == 0xFF && i + 1 < n) {
      out[code_at] = code;
      if (o >= cap) return {0, CobsError::Overflow};
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  return {o, CobsError::None};
}

/// A whole frame on a byte stream: delimiter, COBS encoding of the n bytes, delimiter, into
/// out (capacity cap; cobs_max_encoded_size(n) + 2 always suffices); size is the total. The
/// leading delimiter ends whatever the peer received before (line noise, a fragment), so the
/// frame is never merged into it.
constexpr CobsResult cobs_frame(const std::uint8_t* src, std::size_t n, std::uint8_t* out,
                                std::size_t cap) noexcept {
  if (cap < 3) return {0, CobsError::Overflow};
  out[0] = 0;
  const CobsResult r = cobs_encode(src, n, out + 1, cap - 2);
  if (!r.ok()) return r;
  out[1 + r.size] = 0;
  return {r.size + 2, CobsError::None};
}

/// Decodes n encoded bytes (without the delimiter) into out (capacity cap; n - 1 always
/// suffices). out may equal src (in-place decoding: the write position never passes the read
/// position); any other overlap is not allowed.
constexpr CobsResult cobs_decode(const std::uint8_t* src, std::size_t n, std::uint8_t* out,
                                 std::size_t cap) noexcept {
  if (n == 0) return {0, CobsError::Empty};
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < n) {
    const std::uint8_t code = src[i];
    if (code == 0) return {0, CobsError::ZeroByte};
    const std::size_t len = static_cast<std::size_t>(code) - 1;
    if (len > n - i - 1) return {0, CobsError::Truncated};
    ++i;
    if (len > cap - o) return {0, CobsError::Overflow};
    for (std::size_t k = 0; k < len; ++k) {
      const std::uint8_t b = src[i++];
      if (b == 0) return {0, CobsError::ZeroByte};
      out[o++] = b;
    }
    if (code != 0xFF && i < n) {
      if (o >= cap) return {0, CobsError::Overflow};
      out[o++] = 0;
    }
  }
  return {o, CobsError::None};
}

/// Reassembles COBS frames from a byte stream, one byte at a time (e.g. from a UART interrupt
/// or a read() loop), into a buffer of Capacity encoded bytes held in the object.
/// A 0x00 ends a frame: it is decoded in place and offered as frame()/frame_size(). Empty
/// frames (repeated delimiters) are skipped. A frame longer than Capacity is dropped up to the
/// next delimiter and reported once as Overflow. Not thread-safe: one reader.
template <std::size_t Capacity>
class CobsStreamDecoder {
 public:
  enum class Event : std::uint8_t { None, Frame, Error };

  /// Feeds one byte. Event::Frame: frame() holds frame_size() decoded bytes until the next
  /// call. Event::Error: error() says why the frame just ended was dropped.
  Event feed(std::uint8_t b) noexcept {
    if (b != 0) {
      if (overflowed_) return Event::None;
      if (fill_ == Capacity) {
        overflowed_ = true;
        return Event::None;
      }
      buf_[fill_++] = b;
      return Event::None;
    }
    const std::size_t n = fill_;
    const bool over = overflowed_;
    fill_ = 0;
    overflowed_ = false;
    size_ = 0;
    if (over) {
      error_ = CobsError::Overflow;
      return Event::Error;
    }
    if (n == 0) return Event::None;
    const CobsResult r = cobs_decode(buf_, n, buf_, Capacity);
    error_ = r.error;
    if (!r.ok()) return Event::Error;
    size_ = r.size;
    return Event::Frame;
  }

  const std::uint8_t* frame() const noexcept { return buf_; }
  std::size_t frame_size() const noexcept { return size_; }
  CobsError error() const noexcept { return error_; }
  void reset() noexcept {
    fill_ = 0;
    size_ = 0;
    overflowed_ = false;
    error_ = CobsError::None;
  }

 private:
  std::uint8_t buf_[Capacity]{};
  std::size_t fill_ = 0;
  std::size_t size_ = 0;
  bool overflowed_ = false;
  CobsError error_ = CobsError::None;
};

}  // namespace lieact::wire
