#pragma once
// CiA 402 drive profile: controlword commands, statusword states and bits, object indices.
#include <cstdint>

namespace lieact::hal::canopen::cia402 {

// Objects.
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kDeviceName = 0x1008;
inline constexpr std::uint16_t kHeartbeatTime = 0x1017;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModes = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kFollowingWindow = 0x6065;
inline constexpr std::uint16_t kFollowingTimeout = 0x6066;
inline constexpr std::uint16_t kMaxTorque = 0x6072;       ///< per mille of rated torque (force)
inline constexpr std::uint16_t kTorqueActual = 0x6077;    ///< per mille of rated torque
inline constexpr std::uint16_t kTargetPosition = 0x607A;
inline constexpr std::uint16_t kMaxProfileVelocity = 0x607F;
inline constexpr std::uint16_t kProfileVelocity = 0x6081;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kHomingMethod = 0x6098;
inline constexpr std::uint16_t kHomingSpeeds = 0x6099;

inline constexpr std::int8_t kModeProfilePosition = 1;
inline constexpr std::int8_t kModeHoming = 6;
/// Homing method -1 (manufacturer specific, used by lieact_gripper_sim): drive towards the open
/// end stop at 0x6099:1 until the torque limit, take that as the open-end position.
inline constexpr std::int8_t kHomingOpenEndStop = -1;

// Controlword (0x6040).
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;      ///< acts on the rising edge
inline constexpr std::uint16_t kCwNewSetPoint = 0x0010;     ///< bit 4 (homing: start)
inline constexpr std::uint16_t kCwChangeImmediately = 0x0020;
inline constexpr std::uint16_t kCwRelative = 0x0040;
inline constexpr std::uint16_t kCwHalt = 0x0100;

// Statusword (0x6041) bits.
inline constexpr std::uint16_t kSwFault = 0x0008;
inline constexpr std::uint16_t kSwRemote = 0x0200;
inline constexpr std::uint16_t kSwTargetReached = 0x0400;
inline constexpr std::uint16_t kSwInternalLimit = 0x0800;
inline constexpr std::uint16_t kSwSetPointAck = 0x1000;     ///< homing: homing attained
inline constexpr std::uint16_t kSwFollowingError = 0x2000;  ///< homing: homing error

enum class State : std::uint8_t {
  NotReadyToSwitchOn, SwitchOnDisabled, ReadyToSwitchOn, SwitchedOn, OperationEnabled,
  QuickStopActive, FaultReactionActive, Fault, Unknown,
};

constexpr const char* to_string(State s) noexcept {
  switch (s) {
    case State::NotReadyToSwitchOn: return "not ready to switch on";
    case State::SwitchOnDisabled: return "switch on disabled";
    case State::ReadyToSwitchOn: return "ready to switch on";
    case State::SwitchedOn: return "switched on";
    case State::OperationEnabled: return "operation enabled";
    case State::QuickStopActive: return "quick stop active";
    case State::FaultReactionActive: return "fault reaction active";
    case State::Fault: return "fault";
    case State::Unknown: break;
  }
  return "unknown";
}

/// The state a statusword shows (CiA 402 table: sw & 0x4F / sw & 0x6F).
constexpr State decode_state(std::uint16_t sw) noexcept {
  switch (sw & 0x4F) {
    case 0x00: return State::NotReadyToSwitchOn;
    case 0x40: return State::SwitchOnDisabled;
    case 0x08: return State::Fault;
    case 0x0F: return State::FaultReactionActive;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return State::ReadyToSwitchOn;
    case 0x23: return State::SwitchedOn;
    case 0x27: return State::OperationEnabled;
    case 0x07: return State::QuickStopActive;
    default: break;
  }
  return State::Unknown;
}

/// Statusword state bits for a state (voltage-enabled bit 4 set from ReadyToSwitchOn on).
constexpr std::uint16_t encode_state(State s) noexcept {
  switch (s) {
    case State::NotReadyToSwitchOn: return 0x0000;
    case State::SwitchOnDisabled: return 0x0040;
    case State::ReadyToSwitchOn: return 0x0031;
    case State::SwitchedOn: return 0x0033;
    case State::OperationEnabled: return 0x0037;
    case State::QuickStopActive: return 0x0017;
    case State::FaultReactionActive: return 0x001F;
    case State::Fault: return 0x0018;
    case State::Unknown: break;
  }
  return 0;
}

/// Controlword command recognised by the device state machine (bit 7 handled separately).
enum class Command : std::uint8_t { None, Shutdown, SwitchOn, EnableOperation, DisableVoltage, QuickStop };

constexpr Command decode_command(std::uint16_t cw) noexcept {
  if ((cw & 0x82) == 0x00) return Command::DisableVoltage;
  if ((cw & 0x86) == 0x02) return Command::QuickStop;
  if ((cw & 0x87) == 0x06) return Command::Shutdown;
  if ((cw & 0x8F) == 0x07) return Command::SwitchOn;
  if ((cw & 0x8F) == 0x0F) return Command::EnableOperation;
  return Command::None;
}

}  // namespace lieact::hal::canopen::cia402
