#pragma once
#include <lieact/config.hpp>

#include <cstdint>

#include <lieact/activation/time.hpp>
#include <lieact/control/types.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/control/detail/gripper_bounded.hpp>

/// The control task's gripper state machine (docs/control.md, "Gripper"): a wire Gripper
/// command becomes one typed request (integer um, um/s, mN of lieact/hal/gripper.hpp), the
/// device's status moves the phase (Requested -> Moving / Holding / Lost / Idle), a device
/// fault or no reaction within GripperConfig::timeout_ns latches Fault until a reset.
/// Every phase change is reported to the caller's sink (from, to, device fault code), which the task turns into
/// GripperTransition events.

namespace lieact::control {

/// A Gripper command checked and converted: `ok`, or the reason it was refused.
struct GripperDecision {
  bool ok = false;
  Reject reject = Reject::OutOfRange;
  GripperRequest request{};
};

/// The command's width, speed and force in integer units and the range check (the same
/// decisions on every scalar: the double products here, the exact raw ones on fixed point; float
/// products with LIEACT_NO_SOFT_DOUBLE, detail::gripper_units_float).
template <typename S>
detail::GripperUnits gripper_units(const wire::Command<S>& c, const GripperConfig& g) noexcept {
  if constexpr (ScalarTraits<S>::bounded) return detail::gripper_units_bounded(c, g);
#ifdef LIEACT_NO_SOFT_DOUBLE
  if constexpr (std::is_same_v<S, float>) return detail::gripper_units_float(c, g);
#endif
  using T = ScalarTraits<S>;
  detail::GripperUnits u;
  const double w = T::to_double(c.gripper_width) * 1e6;
  const double v = T::to_double(c.gripper_speed) * 1e6;
  const double f = T::to_double(c.gripper_force) * 1e3;
  u.in_range = w >= static_cast<double>(g.min_width_um) - 0.5 && w <= static_cast<double>(g.max_width_um) + 0.5 &&
               v >= 0.0 && v <= static_cast<double>(g.max_speed_um_s) + 0.5 && f >= 0.0 &&
               f <= static_cast<double>(g.max_force_mN) + 0.5;
  auto round = [](double x) { return static_cast<std::int32_t>(x + 0.5); };
  detail::set_units(u, w, v, f, round);
  return u;
}

/// Width, speed and force of a Gripper command in um, um/s and mN, rounded half up; refused
/// when not finite (NonFinite) or outside the configured ranges (OutOfRange). The range checks
/// come before the integer conversion (no overflow for huge values).
template <typename S>
GripperDecision decide_gripper_request(const wire::Command<S>& c, const GripperConfig& g) noexcept {
  using T = ScalarTraits<S>;
  GripperDecision d;
  if (!T::isfinite(c.gripper_width) || !T::isfinite(c.gripper_speed) || !T::isfinite(c.gripper_force)) {
    d.reject = Reject::NonFinite;
    return d;
  }
  const detail::GripperUnits u = gripper_units(c, g);
  const bool in_range = u.in_range;
  const std::int32_t w_um = u.w_um, v_um = u.v_um, f_mN = u.f_mN;
  const bool v_pos = u.v_pos, f_pos = u.f_pos;
  if (!in_range) {
    d.reject = Reject::OutOfRange;
    return d;
  }
  GripperRequest& r = d.request;
  r.width_um = w_um;
  if (r.width_um < g.min_width_um) r.width_um = g.min_width_um;
  if (r.width_um > g.max_width_um) r.width_um = g.max_width_um;
  if (f_pos) {
    r.action = GripperAction::Grip;
    r.force_mN = f_mN > 0 ? f_mN : 1;
  } else if (v_pos) {
    r.action = GripperAction::Move;
    r.speed_um_s = v_um > 0 ? v_um : 1;
  } else if (r.width_um >= g.max_width_um) {
    r.action = GripperAction::Open;
  } else if (r.width_um <= g.min_width_um) {
    r.action = GripperAction::Close;
  } else {
    r.action = GripperAction::Move;
    r.speed_um_s = g.max_speed_um_s;
  }
  if (r.action == GripperAction::Open) r.width_um = g.max_width_um;
  if (r.action == GripperAction::Close) r.width_um = g.min_width_um;
  d.ok = true;
  return d;
}

/// The phase of the gripper as the task sees it, and the request in force.
class GripperMachine {
 public:
  GripperPhase phase() const noexcept { return phase_; }
  const GripperRequest& request() const noexcept { return req_; }

  /// A request was sent at `now`: phase Requested until the device reacts.
  template <class Sink>
  void requested(const GripperRequest& r, TimeNs now, Sink&& on_phase) noexcept {
    req_ = r;
    req_time_ = now;
    set(GripperPhase::Requested, on_phase);
  }

  /// After a Fault: the Reset request to send (phase Idle). Action None when not in Fault.
  template <class Sink>
  GripperRequest reset(TimeNs now, Sink&& on_phase) noexcept {
    GripperRequest r;
    if (phase_ != GripperPhase::Fault) return r;
    r.action = GripperAction::Reset;
    req_ = r;
    req_time_ = now;
    set(GripperPhase::Idle, on_phase);
    return r;
  }

  /// One cycle with the device status `g`; true when a gripper fault was raised this cycle
  /// (device fault out of a non-fault phase, or a request without reaction for timeout_ns).
  template <class Sink>
  bool step(const GripperFeedback& g, TimeNs now, const GripperConfig& cfg, Sink&& on_phase) noexcept {
    bool raised = false;
    if (g.valid) {
      const GripperDeviceState d = g.state;
      // The device still reports the fault it is reset from in the cycle the Reset goes out.
      const bool resetting = req_.action == GripperAction::Reset && req_time_ == now;
      if (d == GripperDeviceState::Fault && !resetting) {
        if (phase_ != GripperPhase::Fault) raised = true;
        set(GripperPhase::Fault, on_phase, g.fault_code);
      } else if (d == GripperDeviceState::Fault) {
        // reset requested this cycle: judged on the next status
      } else if (phase_ == GripperPhase::Fault) {
        // latched until reset()
      } else if (phase_ == GripperPhase::Requested) {
        if (d == GripperDeviceState::Moving) set(GripperPhase::Moving, on_phase);
        else if (d == GripperDeviceState::Holding) set(GripperPhase::Holding, on_phase);
        else if (d == GripperDeviceState::Lost) set(GripperPhase::Lost, on_phase);
        else if (d == GripperDeviceState::Idle && req_.action != GripperAction::Grip &&
                 req_.action != GripperAction::Reset) {
          const std::int32_t e = g.width_um - req_.width_um;
          if (e <= 1000 && e >= -1000) set(GripperPhase::Idle, on_phase);  // done within a cycle
        } else if (d == GripperDeviceState::Idle && req_.action == GripperAction::Reset) {
          set(GripperPhase::Idle, on_phase);
        }
      } else {
        switch (d) {
          case GripperDeviceState::Idle: set(GripperPhase::Idle, on_phase); break;
          case GripperDeviceState::Moving: set(GripperPhase::Moving, on_phase); break;
          case GripperDeviceState::Holding: set(GripperPhase::Holding, on_phase); break;
          case GripperDeviceState::Lost: set(GripperPhase::Lost, on_phase); break;
          default: break;
        }
      }
    }
    if (phase_ == GripperPhase::Requested && now - req_time_ > cfg.timeout_ns) {
      raised = true;
      set(GripperPhase::Fault, on_phase);
    }
    return raised;
  }

 private:
  template <class Sink>
  void set(GripperPhase p, Sink& on_phase, std::uint32_t fault_code = 0) noexcept {
    if (p == phase_) return;
    const GripperPhase from = phase_;
    phase_ = p;
    on_phase(from, p, fault_code);
  }

  GripperPhase phase_ = GripperPhase::Unknown;
  GripperRequest req_{};
  TimeNs req_time_ = 0;
};

}  // namespace lieact::control
