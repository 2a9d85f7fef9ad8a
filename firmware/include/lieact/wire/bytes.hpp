#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>

/// Explicit little-endian packing of wire fields (never a memcpy of a struct, so the layout
/// does not depend on the compiler's padding or the core's byte order).
///
/// Integers are two's complement, least significant byte first. f32 is IEEE 754 binary32,
/// its bit pattern packed as a u32.

namespace lieact::wire {

/// Writes into a fixed buffer; a write past the end sets overflow() and writes nothing.
class ByteWriter {
 public:
  ByteWriter(std::uint8_t* out, std::size_t cap) noexcept : out_(out), cap_(cap) {}

  void u8(std::uint8_t v) noexcept {
    if (!room(1)) return;
    out_[pos_++] = v;
  }
  void u16(std::uint16_t v) noexcept { le(v, 2); }
  void u32(std::uint32_t v) noexcept { le(v, 4); }
  void u64(std::uint64_t v) noexcept { le(v, 8); }
  void i64(std::int64_t v) noexcept { le(static_cast<std::uint64_t>(v), 8); }
  void f32(float v) noexcept { le(std::bit_cast<std::uint32_t>(v), 4); }
  /// Overwrites 4 bytes at offset at (already written), e.g. a CRC placeholder.
  void patch_u32(std::size_t at, std::uint32_t v) noexcept {
    if (at > pos_ || pos_ - at < 4) return;
    for (int k = 0; k < 4; ++k) out_[at + static_cast<std::size_t>(k)] =
        static_cast<std::uint8_t>(v >> (8 * k));
  }

  std::size_t size() const noexcept { return pos_; }
  bool overflow() const noexcept { return overflow_; }
  const std::uint8_t* data() const noexcept { return out_; }

 private:
  bool room(std::size_t n) noexcept {
    if (overflow_ || cap_ - pos_ < n) {
      overflow_ = true;
      return false;
    }
    return true;
  }
  void le(std::uint64_t v, std::size_t n) noexcept {
    if (!room(n)) return;
    for (std::size_t k = 0; k < n; ++k) out_[pos_++] = static_cast<std::uint8_t>(v >> (8 * k));
  }

  std::uint8_t* out_;
  std::size_t cap_;
  std::size_t pos_ = 0;
  bool overflow_ = false;
};

/// Reads from a buffer whose length the caller has already validated; reads past the end
/// return 0 and set overrun() (a decoder bug guard, never expected on a checked frame).
class ByteReader {
 public:
  ByteReader(const std::uint8_t* in, std::size_t n) noexcept : in_(in), n_(n) {}

  std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() noexcept { return le(8); }
  std::int64_t i64() noexcept { return static_cast<std::int64_t>(le(8)); }
  float f32() noexcept { return std::bit_cast<float>(static_cast<std::uint32_t>(le(4))); }

  std::size_t position() const noexcept { return pos_; }
  bool overrun() const noexcept { return overrun_; }

 private:
  std::uint64_t le(std::size_t n) noexcept {
    if (n_ - pos_ < n) {
      overrun_ = true;
      pos_ = n_;
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * k);
    return v;
  }

  const std::uint8_t* in_;
  std::size_t n_;
  std::size_t pos_ = 0;
  bool overrun_ = false;
};

}  // namespace lieact::wire
