#pragma once
// SimGripper: a parallel gripper with width dynamics and an optional object between the
// fingers, behind the Gripper interface. Integer arithmetic only (runs on FPU-less boards).
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/gripper.hpp>

namespace lieact::hal {

struct SimGripperConfig {
  GripperLimits limits{0, 85'000, 150'000, 140'000};  ///< 0..85 mm, 150 mm/s, 140 N
  Micrometres start_width = 85'000;
  MicrometresPerS grip_speed = 0;  ///< speed of grip(); 0 = limits.max_speed
  /// Force reported when a position move (open/close/move_to) is stopped by the object;
  /// 0 = limits.max_force.
  Millinewtons blocked_force = 0;

  constexpr bool valid() const noexcept {
    return limits.min_width >= 0 && limits.min_width < limits.max_width && limits.max_speed > 0 &&
           limits.max_force > 0 && start_width >= limits.min_width && start_width <= limits.max_width &&
           grip_speed >= 0 && grip_speed <= limits.max_speed && blocked_force >= 0 &&
           blocked_force <= limits.max_force;
  }
};

/// Simulated gripper. Between polls the opening w moves towards the commanded width at the
/// commanded speed (exactly: the distance after a total time t is floor(v t / 1 s) um).
/// An object of width w_obj (place_object) stops closing fingers at w = w_obj:
///   grip(w, f) with w < w_obj   -> Holding, force f;
///   a position move through it  -> Holding, force blocked_force (the position loop pushes);
///   grip(w, f) reaching w without touching anything -> Lost (closed past the expected width).
/// Opening or remove_object() releases the contact. A move that ends without contact is Idle.
/// The object only counts when it fits, i.e. the fingers are at least w_obj apart when it is
/// placed or when they later open past it.
/// Fault injection: inject_fault(code) (Fault until reset()), set_link(false) (every call
/// LinkDown). Status time is the `now` of the last poll.
class SimGripper final : public Gripper {
 public:
  /// Precondition: c.valid(); otherwise start() returns IoError.
  explicit SimGripper(const SimGripperConfig& c = SimGripperConfig{}) noexcept;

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

  // Simulation controls.
  /// An object of width w (> 0) between the fingers; it only counts once it fits.
  void place_object(Micrometres w) noexcept;
  void remove_object() noexcept;
  void inject_fault(std::uint32_t code) noexcept;
  void set_link(bool up) noexcept { link_up_ = up; }

  // Inspection.
  Micrometres width() const noexcept { return width_; }
  Micrometres target() const noexcept { return target_; }
  GripperState state() const noexcept { return state_; }
  bool in_contact() const noexcept { return contact_; }
  std::uint32_t commands() const noexcept { return commands_; }

 private:
  enum class Mode : std::uint8_t { None, Position, Grip };
  HalStatus precheck() const noexcept;
  HalStatus begin_move(Micrometres w, MicrometresPerS v, Mode mode, Millinewtons f) noexcept;
  void advance(TimeNs dt) noexcept;
  void update_object_fit() noexcept;

  SimGripperConfig cfg_;
  bool config_ok_;
  bool running_ = false;
  bool link_up_ = true;
  GripperState state_ = GripperState::Unknown;
  Mode mode_ = Mode::None;
  Micrometres width_;
  Micrometres target_;
  MicrometresPerS speed_ = 0;
  Millinewtons grip_force_ = 0;
  Millinewtons force_ = 0;
  bool contact_ = false;
  bool has_object_ = false;
  bool object_fits_ = false;
  Micrometres object_width_ = 0;
  std::uint32_t fault_code_ = 0;
  TimeNs last_time_ = 0;
  bool time_known_ = false;
  std::int64_t residual_ = 0;  ///< um * ns not yet turned into whole micrometres
  std::uint32_t commands_ = 0;
};

}  // namespace lieact::hal
