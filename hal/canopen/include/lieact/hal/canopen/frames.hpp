#pragma once
// CANopen (CiA 301) frame layer: COB-IDs of the predefined connection set, encoders for the
// frames a master sends, and decoders that refuse malformed frames with a reason. Header-only,
// allocation-free, exception-free (runs in the firmware).
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>

namespace lieact::hal::canopen {

// ---- COB-IDs (predefined connection set, 11-bit identifiers) ----
inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
constexpr std::uint32_t cob_emcy(std::uint8_t node) noexcept { return 0x080u + node; }
/// n = 1..4
constexpr std::uint32_t cob_tpdo(int n, std::uint8_t node) noexcept {
  return 0x180u + 0x100u * static_cast<std::uint32_t>(n - 1) + node;
}
constexpr std::uint32_t cob_rpdo(int n, std::uint8_t node) noexcept {
  return 0x200u + 0x100u * static_cast<std::uint32_t>(n - 1) + node;
}
/// SDO server -> client (device answers) and client -> server (master requests).
constexpr std::uint32_t cob_sdo_tx(std::uint8_t node) noexcept { return 0x580u + node; }
constexpr std::uint32_t cob_sdo_rx(std::uint8_t node) noexcept { return 0x600u + node; }
constexpr std::uint32_t cob_heartbeat(std::uint8_t node) noexcept { return 0x700u + node; }
constexpr bool node_id_valid(std::uint8_t node) noexcept { return node >= 1 && node <= 127; }

enum class Function : std::uint8_t {
  Nmt, Sync, Emcy, Tpdo1, Tpdo2, Tpdo3, Tpdo4, Rpdo1, Rpdo2, Rpdo3, Rpdo4, SdoTx, SdoRx,
  Heartbeat, Other,
};

struct CobId {
  Function function = Function::Other;
  std::uint8_t node = 0;  ///< 0 for NMT and SYNC
};

/// Splits an 11-bit identifier into function code (bits 10..7) and node id (bits 6..0).
constexpr CobId classify(std::uint32_t id) noexcept {
  if (id > 0x7FF) return {};
  if (id == kCobNmt) return {Function::Nmt, 0};
  if (id == kCobSync) return {Function::Sync, 0};
  const auto node = static_cast<std::uint8_t>(id & 0x7F);
  if (node == 0) return {};
  switch (id >> 7) {
    case 0x1: return {Function::Emcy, node};
    case 0x3: return {Function::Tpdo1, node};
    case 0x4: return {Function::Rpdo1, node};
    case 0x5: return {Function::Tpdo2, node};
    case 0x6: return {Function::Rpdo2, node};
    case 0x7: return {Function::Tpdo3, node};
    case 0x8: return {Function::Rpdo3, node};
    case 0x9: return {Function::Tpdo4, node};
    case 0xA: return {Function::Rpdo4, node};
    case 0xB: return {Function::SdoTx, node};
    case 0xC: return {Function::SdoRx, node};
    case 0xE: return {Function::Heartbeat, node};
    default: return {};
  }
}

/// Why a decoder refused a frame.
enum class FrameError : std::uint8_t {
  None = 0,
  Extended,      ///< 29-bit identifier on a CANopen (11-bit) object
  Remote,        ///< remote frame where data is required
  WrongLength,   ///< DLC not the one the object's layout fixes
  WrongId,       ///< identifier does not belong to this object
  BadNode,       ///< node id outside 0..127 (NMT) / 1..127
  BadValue,      ///< a field holds a value the layout does not define
  BadCommand,    ///< SDO command specifier not defined / not expected here
  Count,
};

constexpr const char* to_string(FrameError e) noexcept {
  switch (e) {
    case FrameError::None: return "none";
    case FrameError::Extended: return "extended identifier";
    case FrameError::Remote: return "remote frame";
    case FrameError::WrongLength: return "wrong length";
    case FrameError::WrongId: return "wrong identifier";
    case FrameError::BadNode: return "bad node id";
    case FrameError::BadValue: return "undefined value";
    case FrameError::BadCommand: return "bad SDO command specifier";
    case FrameError::Count: break;
  }
  return "?";
}

inline constexpr FrameError check_shape(const CanFrame& f, std::uint32_t id, std::uint8_t dlc) noexcept {
  if (f.extended) return FrameError::Extended;
  if (f.id != id) return FrameError::WrongId;
  if (f.remote) return FrameError::Remote;
  if (f.dlc != dlc) return FrameError::WrongLength;
  return FrameError::None;
}

// ---- little-endian helpers ----
constexpr std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
constexpr std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
constexpr void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
constexpr void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
}

constexpr CanFrame make_frame(std::uint32_t id, std::uint8_t dlc) noexcept {
  CanFrame f{};
  f.id = id;
  f.dlc = dlc;
  return f;
}

// ---- NMT: [command, node] on 0x000 ----
enum class NmtCommand : std::uint8_t {
  Start = 0x01, Stop = 0x02, PreOperational = 0x80, ResetNode = 0x81, ResetCommunication = 0x82,
};

constexpr CanFrame encode_nmt(NmtCommand c, std::uint8_t node) noexcept {
  CanFrame f = make_frame(kCobNmt, 2);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = node;
  return f;
}

constexpr FrameError decode_nmt(const CanFrame& f, NmtCommand& c, std::uint8_t& node) noexcept {
  if (const FrameError e = check_shape(f, kCobNmt, 2); e != FrameError::None) return e;
  const std::uint8_t cmd = f.data[0];
  if (cmd != 0x01 && cmd != 0x02 && cmd != 0x80 && cmd != 0x81 && cmd != 0x82) return FrameError::BadValue;
  if (f.data[1] > 127) return FrameError::BadNode;
  c = static_cast<NmtCommand>(cmd);
  node = f.data[1];
  return FrameError::None;
}

// ---- Heartbeat / boot-up: [state] on 0x700 + node ----
enum class NmtState : std::uint8_t { BootUp = 0x00, Stopped = 0x04, Operational = 0x05, PreOperational = 0x7F };

constexpr const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp: return "boot-up";
    case NmtState::Stopped: return "stopped";
    case NmtState::Operational: return "operational";
    case NmtState::PreOperational: return "pre-operational";
  }
  return "?";
}

constexpr CanFrame encode_heartbeat(std::uint8_t node, NmtState s) noexcept {
  CanFrame f = make_frame(cob_heartbeat(node), 1);
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

/// Bit 7 is the (node guarding) toggle bit and must be 0 in a heartbeat.
constexpr FrameError decode_heartbeat(const CanFrame& f, std::uint8_t node, NmtState& s) noexcept {
  if (const FrameError e = check_shape(f, cob_heartbeat(node), 1); e != FrameError::None) return e;
  const std::uint8_t v = f.data[0];
  if (v != 0x00 && v != 0x04 && v != 0x05 && v != 0x7F) return FrameError::BadValue;
  s = static_cast<NmtState>(v);
  return FrameError::None;
}

// ---- SYNC: empty frame on 0x080 (or one counter byte 1..240, CiA 301 v4.2) ----
constexpr CanFrame encode_sync() noexcept { return make_frame(kCobSync, 0); }

constexpr FrameError decode_sync(const CanFrame& f, std::uint8_t& counter) noexcept {
  if (f.extended) return FrameError::Extended;
  if (f.id != kCobSync) return FrameError::WrongId;
  if (f.remote) return FrameError::Remote;
  if (f.dlc == 0) {
    counter = 0;
    return FrameError::None;
  }
  if (f.dlc != 1) return FrameError::WrongLength;
  if (f.data[0] < 1 || f.data[0] > 240) return FrameError::BadValue;
  counter = f.data[0];
  return FrameError::None;
}

// ---- EMCY: [code LE16, error register (0x1001), 5 manufacturer bytes] on 0x080 + node ----
struct Emcy {
  std::uint16_t code = 0;            ///< 0x0000 = error reset / no error
  std::uint8_t error_register = 0;   ///< copy of object 0x1001
  std::array<std::uint8_t, 5> manufacturer{};
};

constexpr CanFrame encode_emcy(std::uint8_t node, const Emcy& e) noexcept {
  CanFrame f = make_frame(cob_emcy(node), 8);
  put_u16(&f.data[0], e.code);
  f.data[2] = e.error_register;
  for (std::size_t k = 0; k < 5; ++k) f.data[3 + k] = e.manufacturer[k];
  return f;
}

/// An error code with a non-zero value needs bit 0 (generic error) of the error register set;
/// a reset (code 0) may carry any register value (the errors still pending).
constexpr FrameError decode_emcy(const CanFrame& f, std::uint8_t node, Emcy& out) noexcept {
  if (const FrameError e = check_shape(f, cob_emcy(node), 8); e != FrameError::None) return e;
  Emcy e{};
  e.code = get_u16(&f.data[0]);
  e.error_register = f.data[2];
  for (std::size_t k = 0; k < 5; ++k) e.manufacturer[k] = f.data[3 + k];
  if (e.code != 0 && (e.error_register & 0x01) == 0) return FrameError::BadValue;
  out = e;
  return FrameError::None;
}

// ---- SDO (CiA 301 7.2.4.3): 8 data bytes, byte 0 = command specifier ----
namespace sdo {
// Client -> server command specifiers (bits 7..5).
inline constexpr std::uint8_t kCcsDownloadSegment = 0;
inline constexpr std::uint8_t kCcsInitiateDownload = 1;
inline constexpr std::uint8_t kCcsInitiateUpload = 2;
inline constexpr std::uint8_t kCcsUploadSegment = 3;
inline constexpr std::uint8_t kCsAbort = 4;
// Server -> client.
inline constexpr std::uint8_t kScsUploadSegment = 0;
inline constexpr std::uint8_t kScsDownloadSegment = 1;
inline constexpr std::uint8_t kScsInitiateUpload = 2;
inline constexpr std::uint8_t kScsInitiateDownload = 3;

// Abort codes (CiA 301 table 22).
inline constexpr std::uint32_t kAbortToggle = 0x05030000;
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortCommand = 0x05040001;
inline constexpr std::uint32_t kAbortOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kAbortUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kAbortWriteOnly = 0x06010001;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortNotMappable = 0x06040041;
inline constexpr std::uint32_t kAbortPdoLength = 0x06040042;
inline constexpr std::uint32_t kAbortIncompatible = 0x06040043;
inline constexpr std::uint32_t kAbortLength = 0x06070010;
inline constexpr std::uint32_t kAbortLengthHigh = 0x06070012;
inline constexpr std::uint32_t kAbortLengthLow = 0x06070013;
inline constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kAbortRange = 0x06090030;
inline constexpr std::uint32_t kAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kAbortDeviceState = 0x08000022;

constexpr std::uint8_t ccs(const CanFrame& f) noexcept { return static_cast<std::uint8_t>(f.data[0] >> 5); }

constexpr CanFrame frame(std::uint32_t id, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub,
                         std::uint32_t data) noexcept {
  CanFrame f = make_frame(id, 8);
  f.data[0] = cmd;
  put_u16(&f.data[1], index);
  f.data[3] = sub;
  put_u32(&f.data[4], data);
  return f;
}

constexpr CanFrame abort_frame(std::uint32_t id, std::uint16_t index, std::uint8_t sub, std::uint32_t code) noexcept {
  return frame(id, 0x80, index, sub, code);
}

/// Expedited download command for 1..4 bytes: 0x2F, 0x2B, 0x27, 0x23.
constexpr std::uint8_t expedited_download_cmd(std::size_t n) noexcept {
  return static_cast<std::uint8_t>(0x23 | ((4 - n) << 2));
}
/// Expedited upload response command for 1..4 bytes: 0x4F, 0x4B, 0x47, 0x43.
constexpr std::uint8_t expedited_upload_cmd(std::size_t n) noexcept {
  return static_cast<std::uint8_t>(0x43 | ((4 - n) << 2));
}

/// Shape check every SDO frame must pass: standard id, data frame, DLC 8.
constexpr FrameError check(const CanFrame& f, std::uint32_t id) noexcept { return check_shape(f, id, 8); }

constexpr std::uint16_t index_of(const CanFrame& f) noexcept { return get_u16(&f.data[1]); }
constexpr std::uint8_t sub_of(const CanFrame& f) noexcept { return f.data[3]; }
}  // namespace sdo

// ---- PDO mapping entries: index << 16 | subindex << 8 | bit length ----
constexpr std::uint32_t pdo_map_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
inline constexpr std::uint32_t kPdoInvalid = 0x80000000u;  ///< COB-ID bit 31: PDO does not exist

}  // namespace lieact::hal::canopen
