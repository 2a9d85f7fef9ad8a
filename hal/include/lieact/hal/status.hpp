#pragma once
// Result codes shared by every HAL interface. Each operation's contract lists the subset it may
// return and the contexts it may be called from.
#include <cstdint>

namespace lieact::hal {

enum class HalStatus : std::uint8_t {
  Ok = 0,
  NotStarted,   ///< the device is stopped: call start() first
  AlreadyStarted,
  WouldBlock,   ///< nothing to read, or no room to queue right now (non-blocking calls)
  Timeout,      ///< a bounded wait expired
  BadArgument,  ///< the call's input is outside the documented range (nothing was done)
  Overflow,     ///< data was lost (receive queue full, buffer too small); counted by the backend
  LinkDown,     ///< the peer or the bus is not reachable (bus-off, no feedback, cable)
  Fault,        ///< the device reports a fault; its status says which
  Unsupported,  ///< the backend does not implement this operation (contract suites skip it)
  IoError,      ///< the OS or the driver refused the operation
};

constexpr const char* to_string(HalStatus s) noexcept {
  switch (s) {
    case HalStatus::Ok: return "ok";
    case HalStatus::NotStarted: return "not started";
    case HalStatus::AlreadyStarted: return "already started";
    case HalStatus::WouldBlock: return "would block";
    case HalStatus::Timeout: return "timeout";
    case HalStatus::BadArgument: return "bad argument";
    case HalStatus::Overflow: return "overflow";
    case HalStatus::LinkDown: return "link down";
    case HalStatus::Fault: return "fault";
    case HalStatus::Unsupported: return "unsupported";
    case HalStatus::IoError: return "i/o error";
  }
  return "?";
}

/// Started/stopped state every device exposes (STYLE 6).
enum class RunState : std::uint8_t { Stopped = 0, Started = 1 };

}  // namespace lieact::hal
