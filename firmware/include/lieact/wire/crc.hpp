#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

/// CRC-32C (Castagnoli), the checksum of every wire frame.
///
/// Catalogue parameters (Rocksoft model, "CRC-32/ISCSI"): width 32, poly 0x1EDC6F41,
/// init 0xFFFFFFFF, refin true, refout true, xorout 0xFFFFFFFF, check 0xE3069283 (the CRC of
/// the nine ASCII bytes "123456789"), residue 0xB798B438. Reflected, so the table is built from
/// the bit-reversed polynomial 0x82F63B78 and bytes enter least significant bit first.
/// Chosen over CRC-32/ISO-HDLC for its better Hamming distance at our frame lengths (HD 6 up
/// to 5243 bits). Table-driven, one 1 KiB table in flash, computed at compile time; a
/// size-bound image defines LIEACT_WIRE_CRC32C_NIBBLE for a 64-byte table read twice per byte
/// (the same CRC: crc32c_update_nibble, tested against the byte table).

namespace lieact::wire {

inline constexpr std::uint32_t kCrc32cPolyReflected = 0x82F63B78u;
inline constexpr std::uint32_t kCrc32cInit = 0xFFFFFFFFu;
inline constexpr std::uint32_t kCrc32cXorOut = 0xFFFFFFFFu;
inline constexpr std::uint32_t kCrc32cCheck = 0xE3069283u;

namespace detail {

/// The register's change for each value of its low `Bits` bits: `Bits` reflected steps
/// (8: the byte table; 4: the 16-entry table of LIEACT_WIRE_CRC32C_NIBBLE).
template <int Bits>
constexpr std::array<std::uint32_t, (1u << Bits)> make_crc32c_table() noexcept {
  std::array<std::uint32_t, (1u << Bits)> t{};
  for (std::uint32_t i = 0; i < (1u << Bits); ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < Bits; ++k) c = (c & 1u) != 0u ? (c >> 1) ^ kCrc32cPolyReflected : c >> 1;
    t[i] = c;
  }
  return t;
}

inline constexpr std::array<std::uint32_t, 256> kCrc32cTable = make_crc32c_table<8>();
inline constexpr std::array<std::uint32_t, 16> kCrc32cNibbleTable = make_crc32c_table<4>();

}  // namespace detail

/// crc32c_update four bits at a time (64-byte table): the same register for the same bytes.
constexpr std::uint32_t crc32c_update_nibble(std::uint32_t reg, const std::uint8_t* data,
                                             std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    reg ^= data[i];
    reg = (reg >> 4) ^ detail::kCrc32cNibbleTable[reg & 0x0Fu];
    reg = (reg >> 4) ^ detail::kCrc32cNibbleTable[reg & 0x0Fu];
  }
  return reg;
}

/// Incremental form on the raw (not yet inverted) register: start with kCrc32cInit, feed any
/// number of chunks, finish with crc32c_finish. crc32c(a ++ b) == finish(update(update(init,
/// a), b)).
constexpr std::uint32_t crc32c_update(std::uint32_t reg, const std::uint8_t* data,
                                      std::size_t n) noexcept {
#if defined(LIEACT_WIRE_CRC32C_NIBBLE)
  return crc32c_update_nibble(reg, data, n);
#else
  for (std::size_t i = 0; i < n; ++i)
    reg = (reg >> 8) ^ detail::kCrc32cTable[(reg ^ data[i]) & 0xFFu];
  return reg;
#endif
}

constexpr std::uint32_t crc32c_finish(std::uint32_t reg) noexcept { return reg ^ kCrc32cXorOut; }

/// CRC-32C of n bytes.
constexpr std::uint32_t crc32c(const std::uint8_t* data, std::size_t n) noexcept {
  return crc32c_finish(crc32c_update(kCrc32cInit, data, n));
}

}  // namespace lieact::wire
