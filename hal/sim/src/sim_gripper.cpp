#include <lieact/hal/sim/sim_gripper.hpp>

namespace lieact::hal {

namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;
}

SimGripper::SimGripper(const SimGripperConfig& c) noexcept
    : cfg_(c), config_ok_(c.valid()), width_(c.start_width), target_(c.start_width) {
  if (cfg_.grip_speed == 0) cfg_.grip_speed = cfg_.limits.max_speed;
  if (cfg_.blocked_force == 0) cfg_.blocked_force = cfg_.limits.max_force;
}

HalStatus SimGripper::start() noexcept {
  if (running_) return HalStatus::AlreadyStarted;
  if (!link_up_) return HalStatus::LinkDown;
  if (!config_ok_) return HalStatus::IoError;
  running_ = true;
  mode_ = Mode::None;
  target_ = width_;
  state_ = fault_code_ != 0 ? GripperState::Fault : (contact_ ? GripperState::Holding : GripperState::Idle);
  time_known_ = false;
  residual_ = 0;
  return HalStatus::Ok;
}

void SimGripper::stop() noexcept {
  running_ = false;
  mode_ = Mode::None;
  target_ = width_;
  if (state_ == GripperState::Moving) state_ = GripperState::Idle;
}

HalStatus SimGripper::precheck() const noexcept {
  if (!running_) return HalStatus::NotStarted;
  if (!link_up_) return HalStatus::LinkDown;
  if (state_ == GripperState::Fault) return HalStatus::Fault;
  return HalStatus::Ok;
}

HalStatus SimGripper::begin_move(Micrometres w, MicrometresPerS v, Mode mode, Millinewtons f) noexcept {
  ++commands_;
  mode_ = mode;
  target_ = w;
  speed_ = v;
  grip_force_ = f;
  residual_ = 0;
  // Opening releases a contact; closing onto a held object keeps it.
  if (contact_ && w > width_) {
    contact_ = false;
    force_ = 0;
  }
  if (contact_ && w <= width_) {
    force_ = mode == Mode::Grip ? f : cfg_.blocked_force;
    state_ = GripperState::Holding;
    return HalStatus::Ok;
  }
  state_ = width_ == w && mode == Mode::Position ? GripperState::Idle : GripperState::Moving;
  if (width_ == w && mode == Mode::Grip) state_ = GripperState::Lost;
  return HalStatus::Ok;
}

HalStatus SimGripper::open() noexcept {
  const HalStatus s = precheck();
  if (s != HalStatus::Ok) return s;
  return begin_move(cfg_.limits.max_width, cfg_.limits.max_speed, Mode::Position, 0);
}

HalStatus SimGripper::close() noexcept {
  const HalStatus s = precheck();
  if (s != HalStatus::Ok) return s;
  return begin_move(cfg_.limits.min_width, cfg_.limits.max_speed, Mode::Position, 0);
}

HalStatus SimGripper::move_to(Micrometres width, MicrometresPerS speed) noexcept {
  const HalStatus s = precheck();
  if (s != HalStatus::Ok) return s;
  if (width < cfg_.limits.min_width || width > cfg_.limits.max_width || speed <= 0 ||
      speed > cfg_.limits.max_speed)
    return HalStatus::BadArgument;
  return begin_move(width, speed, Mode::Position, 0);
}

HalStatus SimGripper::grip(Micrometres width, Millinewtons force) noexcept {
  const HalStatus s = precheck();
  if (s != HalStatus::Ok) return s;
  if (width < cfg_.limits.min_width || width > cfg_.limits.max_width || force <= 0 ||
      force > cfg_.limits.max_force)
    return HalStatus::BadArgument;
  return begin_move(width, cfg_.grip_speed, Mode::Grip, force);
}

HalStatus SimGripper::reset() noexcept {
  if (!running_) return HalStatus::NotStarted;
  if (!link_up_) return HalStatus::LinkDown;
  fault_code_ = 0;
  if (state_ == GripperState::Fault) {
    mode_ = Mode::None;
    target_ = width_;
    state_ = contact_ ? GripperState::Holding : GripperState::Idle;
  }
  return HalStatus::Ok;
}

void SimGripper::place_object(Micrometres w) noexcept {
  if (w <= 0) return;
  has_object_ = true;
  object_width_ = w;
  object_fits_ = width_ >= w;
}

void SimGripper::remove_object() noexcept {
  has_object_ = false;
  object_fits_ = false;
  if (contact_) {
    contact_ = false;
    force_ = 0;
    // Fingers that were pressing close on to their target.
    if (running_ && state_ == GripperState::Holding && mode_ != Mode::None && target_ < width_)
      state_ = GripperState::Moving;
    else if (state_ == GripperState::Holding)
      state_ = GripperState::Idle;
  }
}

void SimGripper::inject_fault(std::uint32_t code) noexcept {
  if (code == 0) return;
  fault_code_ = code;
  mode_ = Mode::None;
  target_ = width_;
  if (running_) state_ = GripperState::Fault;
}

void SimGripper::update_object_fit() noexcept {
  if (has_object_ && width_ >= object_width_) object_fits_ = true;
}

void SimGripper::advance(TimeNs dt) noexcept {
  if (state_ != GripperState::Moving || dt <= 0 || speed_ <= 0) return;
  const std::int64_t remaining = target_ > width_ ? std::int64_t{target_} - width_ : std::int64_t{width_} - target_;
  // distance = floor((v dt + residual) / 1 s), computed without overflow: whole seconds first.
  const std::int64_t v = speed_;
  const std::int64_t secs = dt / kNsPerS;
  const std::int64_t frac = dt % kNsPerS;
  std::int64_t dist = 0;
  if (secs > remaining / v + 1) {
    dist = remaining;
  } else {
    const std::int64_t acc = v * frac + residual_;
    dist = v * secs + acc / kNsPerS;
    residual_ = acc % kNsPerS;
  }
  const bool closing = target_ < width_;
  if (dist >= remaining) {
    dist = remaining;
    residual_ = 0;
  }
  Micrometres next = closing ? static_cast<Micrometres>(width_ - dist) : static_cast<Micrometres>(width_ + dist);
  if (closing && has_object_ && object_fits_ && next <= object_width_ && target_ < object_width_) {
    width_ = object_width_;
    contact_ = true;
    force_ = mode_ == Mode::Grip ? grip_force_ : cfg_.blocked_force;
    state_ = GripperState::Holding;
    residual_ = 0;
    return;
  }
  width_ = next;
  update_object_fit();
  if (width_ == target_) {
    residual_ = 0;
    state_ = mode_ == Mode::Grip ? GripperState::Lost : GripperState::Idle;
  }
}

HalStatus SimGripper::poll(TimeNs now, GripperStatus& out) noexcept {
  if (!running_) return HalStatus::NotStarted;
  if (!link_up_) return HalStatus::LinkDown;
  if (!time_known_) {
    time_known_ = true;
    last_time_ = now;
  }
  if (now > last_time_) {
    advance(now - last_time_);
    last_time_ = now;
  }
  out.state = state_;
  out.width = width_;
  out.force = contact_ ? force_ : 0;
  out.fault_code = fault_code_;
  out.time = last_time_;
  return HalStatus::Ok;
}

}  // namespace lieact::hal
