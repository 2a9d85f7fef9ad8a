#pragma once
// CanOpenGripper: the Gripper HAL over a CiA 402 CANopen node (profile position mode, force
// limit through max torque 0x6072, homing at start-up). Allocation-free, exception-free, no OS:
// runs in the firmware on any CanBus backend (in-memory bus, SocketCAN, bxCAN).
//
// Start-up (docs/gripper.md): NMT reset node -> boot-up -> SDO in pre-operational: 0x1000
// (CiA 402?), 0x1017 (heartbeat producer time; consumer timeout = factor x time + margin),
// 0x1008 (segmented upload), RPDO1/RPDO2/TPDO1 remap (invalidate, sub0 = 0, entries, sub0 = N,
// validate), profile parameters, homing mode -> NMT start -> CiA 402 shutdown, switch on,
// enable operation -> homing -> profile position -> ready. Every cycle in operational:
// RPDO1 (controlword, target), RPDO2 (profile velocity, max torque), SYNC; the node answers
// TPDO1 (statusword, position actual, torque actual) on each SYNC.
#include <array>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/canopen/cia402.hpp>
#include <lieact/hal/canopen/master.hpp>
#include <lieact/hal/gripper.hpp>

namespace lieact::hal::canopen {

struct CanOpenGripperConfig {
  MasterConfig master{};
  GripperLimits limits{0, 85'000, 150'000, 140'000};
  /// Node position units (0x607A / 0x6064) at the two ends of the stroke: the width map is the
  /// straight line through (min_width, count_at_min) and (max_width, count_at_max).
  std::int32_t count_at_min = 0;
  std::int32_t count_at_max = 85'000;
  Millinewtons rated_force = 140'000;   ///< force at 1000 per mille of 0x6072 / 0x6077
  std::uint32_t acceleration = 2'000'000;  ///< 0x6083 / 0x6084, node units / s^2
  std::uint32_t following_window = 2'000;  ///< 0x6065, node units
  std::uint16_t following_timeout_ms = 50; ///< 0x6066
  std::uint32_t homing_speed = 50'000;     ///< 0x6099:1, node units / s
  Millinewtons homing_force = 20'000;      ///< torque limit while homing
  std::uint16_t heartbeat_ms = 50;         ///< written to 0x1017 only when the node reports 0
  TimeNs transition_timeout = 200'000'000; ///< CiA 402 state change / set-point acknowledge
  TimeNs homing_timeout = 5'000'000'000;
  /// Operational: a TPDO1 must answer the SYNCs at least this often (else NoFeedback).
  TimeNs feedback_timeout = 100'000'000;
  /// Width error (um) above which a finished move counts as not reached (following error).
  Micrometres reach_tolerance = 500;

  constexpr bool valid() const noexcept {
    return master.valid() && limits.min_width >= 0 && limits.min_width < limits.max_width &&
           limits.max_speed > 0 && limits.max_force > 0 && count_at_min != count_at_max && rated_force > 0 &&
           limits.max_force <= rated_force && acceleration > 0 && homing_speed > 0 && homing_force > 0 &&
           homing_force <= rated_force && transition_timeout > 0 && homing_timeout > 0 && feedback_timeout > 0 && reach_tolerance >= 0;
  }
};

class CanOpenGripper final : public Gripper {
 public:
  /// Frames go through `bus` (started by start() at config.master.bitrate, or already started).
  CanOpenGripper(CanBus& bus, const CanOpenGripperConfig& c = CanOpenGripperConfig{}) noexcept;

  HalStatus start() noexcept override;
  void stop() noexcept override;
  RunState run_state() const noexcept override { return running_ ? RunState::Started : RunState::Stopped; }
  GripperLimits limits() const noexcept override { return cfg_.limits; }
  HalStatus open() noexcept override;
  HalStatus close() noexcept override;
  HalStatus move_to(Micrometres width, MicrometresPerS speed) noexcept override;
  HalStatus grip(Micrometres width, Millinewtons force) noexcept override;
  HalStatus reset() noexcept override;
  HalStatus poll(TimeNs now, GripperStatus& out) noexcept override;

  /// CiA 402 quick stop (controlword 0x0002): the fingers stop where they are; reset() enables
  /// operation again.
  HalStatus quick_stop() noexcept;

  // Inspection (tests, diagnostics).
  enum class Phase : std::uint8_t { Stopped, Booting, Configuring, Enabling, Homing, Finishing, Ready, Failed };
  Phase phase() const noexcept { return phase_; }
  const Fault& fault() const noexcept { return fault_; }
  const Master& master() const noexcept { return master_; }
  cia402::State drive_state() const noexcept { return cia402::decode_state(sw_); }
  std::uint16_t statusword() const noexcept { return sw_; }
  std::uint16_t controlword() const noexcept { return cw_; }
  bool homed() const noexcept { return homed_; }
  /// Device name read from 0x1008 (segmented upload), NUL-terminated.
  const char* device_name() const noexcept { return name_.data(); }

  // Unit conversions of the configured map (rounded to nearest).
  std::int32_t to_counts(Micrometres w) const noexcept;
  Micrometres to_width(std::int32_t counts) const noexcept;
  std::uint32_t to_count_speed(MicrometresPerS v) const noexcept;
  std::uint16_t to_per_mille(Millinewtons f) const noexcept;
  Millinewtons to_force(std::int32_t per_mille) const noexcept;

 private:
  enum class StepKind : std::uint8_t { Write, CheckDeviceType, Heartbeat, Name, Start, Enable, Home, Expect };
  struct Step {
    StepKind kind = StepKind::Write;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint8_t size = 0;
    std::uint32_t value = 0;
  };
  enum class Motion : std::uint8_t { None, Move, Grip };
  enum class SetPoint : std::uint8_t { None, Lower, Raise, WaitAck, WaitReached };
  struct Command {
    Motion motion = Motion::None;
    std::int32_t target = 0;
    Micrometres width = 0;
    std::uint32_t speed = 0;
    std::uint16_t torque = 0;
  };

  void build_script() noexcept;
  void run_script(TimeNs now) noexcept;
  void begin_step(TimeNs now) noexcept;
  void on_sdo_done(TimeNs now) noexcept;
  void on_feedback(TimeNs now) noexcept;
  void drive_enable(TimeNs now) noexcept;
  void drive_motion(TimeNs now) noexcept;
  void send_cycle(TimeNs now) noexcept;
  void latch(FaultKind k, std::uint32_t detail, TimeNs now) noexcept;
  HalStatus command_check() const noexcept;
  HalStatus queue(Motion m, Micrometres w, MicrometresPerS v, Millinewtons f) noexcept;
  bool link_fault() const noexcept;

  CanOpenGripperConfig cfg_;
  bool cfg_ok_;
  Master master_;
  bool running_ = false;
  bool boot_pending_ = false;  ///< master start deferred to the first poll (needs its time)
  std::size_t enable_step_ = 0;
  Phase phase_ = Phase::Stopped;
  std::array<Step, 40> script_{};
  std::size_t steps_ = 0;
  std::size_t step_ = 0;
  bool step_started_ = false;
  TimeNs step_deadline_ = 0;
  std::uint8_t sdo_buf_[32]{};
  std::array<char, 33> name_{};
  bool heartbeat_write_ = false;

  // Drive feedback (TPDO1) and command (RPDO1/2).
  std::uint16_t sw_ = 0;
  std::int32_t position_ = 0;
  std::int16_t torque_ = 0;
  bool feedback_ = false;
  TimeNs feedback_time_ = 0;  ///< when the last TPDO1 arrived (operational, after the first)
  bool homed_ = false;
  std::uint16_t cw_ = 0;
  std::int32_t target_ = 0;
  std::uint32_t rpdo_speed_ = 0;
  std::uint16_t rpdo_torque_ = 0;
  bool operational_ = false;

  Command pending_{};
  bool has_pending_ = false;
  Command active_{};
  SetPoint sp_ = SetPoint::None;
  TimeNs sp_deadline_ = 0;
  GripperState mstate_ = GripperState::Idle;
  bool quick_stop_ = false;
  bool fault_reset_ = false;  ///< Enabling after a drive fault (no homing again)

  Fault fault_{};
  TimeNs now_ = 0;
  GripperStatus status_{};
};

}  // namespace lieact::hal::canopen
