#pragma once
// CANopen master for one node (CiA 301): NMT, boot-up and heartbeat consumer, SYNC producer,
// EMCY consumer, SDO client, PDO transmit/receive buffers. The owner (e.g. CanOpenGripper)
// calls receive() and check() once per control cycle and sends RPDOs and SYNC after them.
// Allocation-free, exception-free, no OS; callable from the control task only.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/canopen/frames.hpp>
#include <lieact/hal/canopen/sdo_client.hpp>

namespace lieact::hal::canopen {

/// Why the master (or the device behind it) stopped being usable. The gripper backend adds
/// its own kinds after these; every kind is reported as GripperStatus::fault_code =
/// kind << 24 | detail (24 bits), see docs/gripper.md.
enum class FaultKind : std::uint8_t {
  None = 0,
  HeartbeatLost = 1,   ///< no heartbeat within the consumer timeout
  Emcy = 2,            ///< EMCY with a non-zero code; detail = register << 16 | code
  SdoAbort = 3,        ///< an SDO transfer aborted (either side) or timed out; detail = index << 8 | sub
  BusOff = 4,          ///< the controller went bus-off
  NoBootUp = 5,        ///< no boot-up message after NMT reset node
  NodeRestarted = 6,   ///< unexpected boot-up (the node reset itself)
  NodeState = 7,       ///< heartbeat reports another NMT state than commanded; detail = state
  FollowingError = 8,  ///< statusword bit 13 during a position move
  CommandRefused = 9,  ///< a CiA 402 transition or set-point not acknowledged in time; detail = statusword
  DriveFault = 10,     ///< statusword Fault without EMCY; detail = 0x603F error code when known
  WrongDevice = 11,    ///< 0x1000 is not a CiA 402 device; detail = low 16 bits of 0x1000
  HomingError = 12,    ///< homing reported an error (statusword bit 13 in mode 6)
  BadConfig = 13,      ///< the backend's configuration is invalid
  TxFailed = 14,       ///< a frame could not be queued (transmit queue full)
  NoFeedback = 15,     ///< operational, but no TPDO1 answered the SYNCs for the feedback timeout
};

constexpr const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::None: return "none";
    case FaultKind::HeartbeatLost: return "heartbeat lost";
    case FaultKind::Emcy: return "emergency";
    case FaultKind::SdoAbort: return "SDO abort";
    case FaultKind::BusOff: return "bus-off";
    case FaultKind::NoBootUp: return "no boot-up";
    case FaultKind::NodeRestarted: return "node restarted";
    case FaultKind::NodeState: return "unexpected NMT state";
    case FaultKind::FollowingError: return "following error";
    case FaultKind::CommandRefused: return "command refused";
    case FaultKind::DriveFault: return "drive fault";
    case FaultKind::WrongDevice: return "wrong device type";
    case FaultKind::HomingError: return "homing error";
    case FaultKind::BadConfig: return "bad configuration";
    case FaultKind::TxFailed: return "transmit refused";
    case FaultKind::NoFeedback: return "no PDO feedback";
  }
  return "?";
}

struct Fault {
  FaultKind kind = FaultKind::None;
  std::uint32_t detail = 0;     ///< see FaultKind
  Emcy emcy{};                  ///< the EMCY (kind Emcy)
  SdoOutcome sdo{};             ///< the failed transfer (kind SdoAbort): abort code, side, object
  TimeNs time = 0;
  constexpr std::uint32_t code() const noexcept {
    return kind == FaultKind::None ? 0u : (static_cast<std::uint32_t>(kind) << 24) | (detail & 0xFFFFFFu);
  }
};

struct MasterConfig {
  std::uint8_t node = 1;
  std::uint32_t bitrate = 500'000;
  TimeNs sdo_timeout = 100'000'000;   ///< answer of each SDO request
  TimeNs boot_timeout = 1'000'000'000; ///< boot-up after NMT reset node
  /// Heartbeat consumer timeout = factor x producer time (0x1017) + margin.
  std::uint32_t heartbeat_factor = 2;
  TimeNs heartbeat_margin = 10'000'000;
  constexpr bool valid() const noexcept {
    return node_id_valid(node) && sdo_timeout > 0 && boot_timeout > 0 && heartbeat_factor >= 1 &&
           heartbeat_margin >= 0;
  }
};

/// Counters of frames refused by the decoders, by reason (FrameError index).
struct RefusedFrames {
  std::array<std::uint32_t, static_cast<std::size_t>(FrameError::Count)> by_reason{};
  std::uint32_t total = 0;
  FrameError last = FrameError::None;
  void count(FrameError e) noexcept {
    ++by_reason[static_cast<std::size_t>(e)];
    ++total;
    last = e;
  }
};

class Master {
 public:
  static constexpr std::size_t kMaxFramesPerPoll = 64;

  explicit Master(CanBus& bus, const MasterConfig& c = MasterConfig{}) noexcept : bus_(bus), cfg_(c) {}

  /// Starts the bus (AlreadyStarted is fine: it may be shared), sends NMT reset node and waits
  /// for the boot-up. Ok, BadArgument (config), or the bus's start/send status.
  HalStatus start(TimeNs now) noexcept;
  /// Stops talking (the bus keeps running).
  void stop() noexcept;
  /// Restart after a fault: bus-off -> restart the controller; then NMT reset node, boot-up.
  HalStatus restart(TimeNs now) noexcept;

  /// Drains received frames (at most kMaxFramesPerPoll) and dispatches them.
  void receive(TimeNs now) noexcept;
  /// Timeouts: boot-up, heartbeat consumer, SDO, bus-off.
  void check(TimeNs now) noexcept;

  HalStatus nmt(NmtCommand c) noexcept;
  HalStatus send_sync() noexcept;
  /// n = 1..4, len <= 8 bytes.
  HalStatus send_rpdo(int n, const std::uint8_t* data, std::uint8_t len) noexcept;

  /// Arms the heartbeat consumer for a producer time (ms) read from 0x1017 (0 disarms).
  void arm_heartbeat(std::uint32_t producer_ms, TimeNs now) noexcept;
  TimeNs heartbeat_timeout() const noexcept { return hb_timeout_; }
  /// The NMT state the node must report; another state in its heartbeat is a fault.
  void expect_state(NmtState s) noexcept { expected_ = s; expect_set_ = true; }

  bool booted() const noexcept { return booted_; }
  NmtState node_state() const noexcept { return node_state_; }
  SdoClient& sdo() noexcept { return sdo_; }
  const MasterConfig& config() const noexcept { return cfg_; }
  CanBus& bus() noexcept { return bus_; }

  /// Latest TPDO1..4 payload; fresh is set on receipt, cleared by take_tpdo().
  struct Pdo {
    std::array<std::uint8_t, 8> data{};
    std::uint8_t len = 0;
    bool fresh = false;
    TimeNs time = 0;
  };
  /// Expected TPDO length in bytes (from the mapping written); frames of another length are refused.
  void expect_tpdo_length(int n, std::uint8_t len) noexcept { tpdo_len_[static_cast<std::size_t>(n - 1)] = len; }
  const Pdo& tpdo(int n) const noexcept { return tpdo_[static_cast<std::size_t>(n - 1)]; }
  bool take_tpdo(int n, Pdo& out) noexcept;

  /// The first fault since the last clear_fault() (later ones do not overwrite it).
  const Fault& fault() const noexcept { return fault_; }
  bool faulted() const noexcept { return fault_.kind != FaultKind::None; }
  void raise(FaultKind k, std::uint32_t detail, TimeNs now) noexcept;
  void raise_sdo(const SdoOutcome& o, TimeNs now) noexcept;
  void clear_fault() noexcept { fault_ = Fault{}; }

  const RefusedFrames& refused() const noexcept { return refused_; }
  std::uint32_t emcy_count() const noexcept { return emcy_count_; }
  std::uint32_t overflows() const noexcept { return overflows_; }

 private:
  void dispatch(const CanFrame& f, TimeNs now) noexcept;

  CanBus& bus_;
  MasterConfig cfg_;
  bool running_ = false;
  bool booted_ = false;
  bool waiting_boot_ = false;
  TimeNs boot_deadline_ = 0;
  NmtState node_state_ = NmtState::BootUp;
  NmtState expected_ = NmtState::PreOperational;
  bool expect_set_ = false;
  TimeNs hb_timeout_ = 0;  ///< 0 = not monitoring
  TimeNs hb_last_ = 0;
  SdoClient sdo_{};
  std::array<Pdo, 4> tpdo_{};
  std::array<std::uint8_t, 4> tpdo_len_{};
  Fault fault_{};
  RefusedFrames refused_{};
  std::uint32_t emcy_count_ = 0;
  std::uint32_t overflows_ = 0;
};

}  // namespace lieact::hal::canopen
