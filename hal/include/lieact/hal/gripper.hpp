#pragma once
// Gripper: typed commands to a parallel gripper (simulator, CiA 402 over CAN, ...). Integer SI
// sub-units so fixed-point and FPU-less boards use it without floating point.
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

using Micrometres = std::int32_t;       ///< width, um
using MicrometresPerS = std::int32_t;   ///< speed, um/s
using Millinewtons = std::int32_t;      ///< force, mN

enum class GripperState : std::uint8_t {
  Unknown = 0,  ///< stopped, or not yet reported
  Idle = 1,     ///< at rest, no motion requested or motion finished without contact
  Moving = 2,   ///< executing move_to / open / close
  Holding = 3,  ///< grip(): contact made and force held (an object is in the gripper)
  Lost = 4,     ///< grip(): fingers closed past the expected width without contact (nothing held)
  Fault = 5,    ///< device fault; fault_code says which; needs reset()
};

struct GripperStatus {
  GripperState state = GripperState::Unknown;
  Micrometres width = 0;   ///< measured opening
  Millinewtons force = 0;  ///< measured grip force (0 when not in contact)
  std::uint32_t fault_code = 0;
  TimeNs time = 0;         ///< when the status was last updated
};

struct GripperLimits {
  Micrometres min_width = 0;
  Micrometres max_width = 0;
  MicrometresPerS max_speed = 0;
  Millinewtons max_force = 0;
};

/// Contract (control-task context only; no call blocks; commands return once queued)
/// - start(): Ok, AlreadyStarted, LinkDown, IoError. stop(): always succeeds, idempotent; the
///   gripper keeps its last position (a stopped gripper holds, it does not open).
/// - limits(): the device's range; valid after start() returned Ok.
/// - open(), close(): move to max/min width at max speed. move_to(w, v): BadArgument when w is
///   outside [min_width, max_width] or v <= 0 or v > max_speed (nothing is sent).
///   grip(w, f): close towards w until the force f is reached; BadArgument when f <= 0 or
///   f > max_force or w out of range. All: Ok, NotStarted, BadArgument, Fault (device in Fault:
///   reset() first), LinkDown.
/// - reset(): clear a fault; Ok, NotStarted, LinkDown.
/// - poll(now, out): process device traffic up to `now` and fill `out`; Ok, NotStarted, LinkDown.
///   Call once per control cycle.
class Gripper {
 public:
  virtual HalStatus start() noexcept = 0;
  virtual void stop() noexcept = 0;
  virtual RunState run_state() const noexcept = 0;
  virtual GripperLimits limits() const noexcept = 0;
  virtual HalStatus open() noexcept = 0;
  virtual HalStatus close() noexcept = 0;
  virtual HalStatus move_to(Micrometres width, MicrometresPerS speed) noexcept = 0;
  virtual HalStatus grip(Micrometres width, Millinewtons force) noexcept = 0;
  virtual HalStatus reset() noexcept = 0;
  virtual HalStatus poll(TimeNs now, GripperStatus& out) noexcept = 0;

 protected:
  Gripper() = default;
  Gripper(const Gripper&) = default;
  Gripper& operator=(const Gripper&) = default;
  ~Gripper() = default;
};

}  // namespace lieact::hal
