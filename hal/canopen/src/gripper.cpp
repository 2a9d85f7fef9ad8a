#include <lieact/hal/canopen/gripper.hpp>

namespace lieact::hal::canopen {

namespace {

constexpr std::int64_t div_round(std::int64_t a, std::int64_t b) noexcept {
  if (b < 0) {
    a = -a;
    b = -b;
  }
  return a >= 0 ? (a + b / 2) / b : -((-a + b / 2) / b);
}

template <typename T>
constexpr T clamp(T v, T lo, T hi) noexcept {
  return v < lo ? lo : (v > hi ? hi : v);
}

/// Faults of the link or the node as a whole: reset() restarts the node from NMT reset.
constexpr bool link_kind(FaultKind k) noexcept {
  return k == FaultKind::HeartbeatLost || k == FaultKind::BusOff || k == FaultKind::NoBootUp ||
         k == FaultKind::NodeRestarted || k == FaultKind::NodeState || k == FaultKind::TxFailed ||
         k == FaultKind::NoFeedback;
}

}  // namespace

CanOpenGripper::CanOpenGripper(CanBus& bus, const CanOpenGripperConfig& c) noexcept
    : cfg_(c), cfg_ok_(c.valid()), master_(bus, c.master) {}

// ---- unit map ----

std::int32_t CanOpenGripper::to_counts(Micrometres w) const noexcept {
  const std::int64_t num = static_cast<std::int64_t>(w - cfg_.limits.min_width) *
                           (static_cast<std::int64_t>(cfg_.count_at_max) - cfg_.count_at_min);
  return static_cast<std::int32_t>(cfg_.count_at_min + div_round(num, cfg_.limits.max_width - cfg_.limits.min_width));
}

Micrometres CanOpenGripper::to_width(std::int32_t counts) const noexcept {
  const std::int64_t num = (static_cast<std::int64_t>(counts) - cfg_.count_at_min) *
                           (cfg_.limits.max_width - cfg_.limits.min_width);
  return static_cast<Micrometres>(
      cfg_.limits.min_width + div_round(num, static_cast<std::int64_t>(cfg_.count_at_max) - cfg_.count_at_min));
}

std::uint32_t CanOpenGripper::to_count_speed(MicrometresPerS v) const noexcept {
  std::int64_t span = static_cast<std::int64_t>(cfg_.count_at_max) - cfg_.count_at_min;
  if (span < 0) span = -span;
  const std::int64_t c = div_round(static_cast<std::int64_t>(v) * span, cfg_.limits.max_width - cfg_.limits.min_width);
  return static_cast<std::uint32_t>(c < 1 ? 1 : c);
}

std::uint16_t CanOpenGripper::to_per_mille(Millinewtons f) const noexcept {
  const std::int64_t pm = div_round(static_cast<std::int64_t>(f) * 1000, cfg_.rated_force);
  return static_cast<std::uint16_t>(clamp<std::int64_t>(pm, 1, 1000));
}

Millinewtons CanOpenGripper::to_force(std::int32_t per_mille) const noexcept {
  const std::int64_t pm = per_mille < 0 ? -static_cast<std::int64_t>(per_mille) : per_mille;
  return static_cast<Millinewtons>(pm * cfg_.rated_force / 1000);
}

// ---- start-up script ----

void CanOpenGripper::build_script() noexcept {
  steps_ = 0;
  auto add = [this](StepKind k, std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value) {
    if (steps_ < script_.size()) script_[steps_++] = Step{k, index, sub, size, value};
  };
  auto write = [&add](std::uint16_t index, std::uint8_t sub, std::uint8_t size, std::uint32_t value) {
    add(StepKind::Write, index, sub, size, value);
  };
  const std::uint8_t node = cfg_.master.node;
  add(StepKind::CheckDeviceType, cia402::kDeviceType, 0, 4, 0);
  add(StepKind::Heartbeat, cia402::kHeartbeatTime, 0, 2, cfg_.heartbeat_ms);
  add(StepKind::Name, cia402::kDeviceName, 0, 0, 0);
  // PDO remap: invalidate, sub0 = 0, entries, sub0 = N, transmission type, validate.
  struct Map {
    std::uint16_t comm;
    std::uint32_t cob;
    std::uint8_t type;
    std::uint32_t e[3];
    std::uint8_t n;
  };
  const Map maps[3] = {
      {0x1400, cob_rpdo(1, node), 0xFF, {pdo_map_entry(cia402::kControlword, 0, 16), pdo_map_entry(cia402::kTargetPosition, 0, 32), 0}, 2},
      {0x1401, cob_rpdo(2, node), 0xFF, {pdo_map_entry(cia402::kProfileVelocity, 0, 32), pdo_map_entry(cia402::kMaxTorque, 0, 16), 0}, 2},
      {0x1800, cob_tpdo(1, node), 0x01,
       {pdo_map_entry(cia402::kStatusword, 0, 16), pdo_map_entry(cia402::kPositionActual, 0, 32),
        pdo_map_entry(cia402::kTorqueActual, 0, 16)},
       3},
  };
  for (const Map& m : maps) {
    const auto mapping = static_cast<std::uint16_t>(m.comm + 0x200);
    write(m.comm, 1, 4, kPdoInvalid | m.cob);
    write(mapping, 0, 1, 0);
    for (std::uint8_t k = 0; k < m.n; ++k) write(mapping, static_cast<std::uint8_t>(k + 1), 4, m.e[k]);
    write(mapping, 0, 1, m.n);
    write(m.comm, 2, 1, m.type);
    write(m.comm, 1, 4, m.cob);
  }
  write(cia402::kProfileAcceleration, 0, 4, cfg_.acceleration);
  write(cia402::kProfileDeceleration, 0, 4, cfg_.acceleration);
  write(cia402::kFollowingWindow, 0, 4, cfg_.following_window);
  write(cia402::kFollowingTimeout, 0, 2, cfg_.following_timeout_ms);
  write(cia402::kMaxProfileVelocity, 0, 4, to_count_speed(cfg_.limits.max_speed));
  write(cia402::kHomingMethod, 0, 1, static_cast<std::uint8_t>(cia402::kHomingOpenEndStop));
  write(cia402::kHomingSpeeds, 1, 4, cfg_.homing_speed);
  write(cia402::kModes, 0, 1, static_cast<std::uint8_t>(cia402::kModeHoming));
  add(StepKind::Start, 0, 0, 0, 0);
  enable_step_ = steps_;
  add(StepKind::Enable, 0, 0, 0, 0);
  add(StepKind::Home, 0, 0, 0, 0);
  write(cia402::kModes, 0, 1, static_cast<std::uint8_t>(cia402::kModeProfilePosition));
  add(StepKind::Expect, cia402::kModesDisplay, 0, 1, static_cast<std::uint8_t>(cia402::kModeProfilePosition));
}

void CanOpenGripper::begin_step(TimeNs now) noexcept {
  const Step& s = script_[step_];
  step_started_ = true;
  step_deadline_ = now + cfg_.transition_timeout;
  SdoClient& sdo = master_.sdo();
  sdo.clear();
  HalStatus r = HalStatus::Ok;
  switch (s.kind) {
    case StepKind::Write: r = sdo.download_value(s.index, s.sub, s.value, s.size, now); break;
    case StepKind::CheckDeviceType:
    case StepKind::Heartbeat:
    case StepKind::Expect: r = sdo.upload(s.index, s.sub, sdo_buf_, 4, now); break;
    case StepKind::Name: r = sdo.upload(s.index, s.sub, sdo_buf_, sizeof sdo_buf_, now); break;
    case StepKind::Start:
      r = master_.nmt(NmtCommand::Start);
      operational_ = true;
      feedback_ = false;
      cw_ = cia402::kCwDisableVoltage;
      break;
    case StepKind::Enable: step_deadline_ = now + 4 * cfg_.transition_timeout; break;
    case StepKind::Home:
      step_deadline_ = now + cfg_.homing_timeout;
      sp_ = SetPoint::Lower;
      rpdo_torque_ = to_per_mille(cfg_.homing_force);
      break;
  }
  if (r != HalStatus::Ok) latch(r == HalStatus::LinkDown ? FaultKind::BusOff : FaultKind::TxFailed, 0, now);
}

void CanOpenGripper::on_sdo_done(TimeNs now) noexcept {
  const Step& s = script_[step_];
  const std::uint32_t v = master_.sdo().value();
  switch (s.kind) {
    case StepKind::CheckDeviceType:
      if ((v & 0xFFFF) != 402) return latch(FaultKind::WrongDevice, v & 0xFFFF, now);
      break;
    case StepKind::Heartbeat:
      if (v == 0 && !heartbeat_write_) {  // producer off: switch it on, then use that time
        heartbeat_write_ = true;
        step_started_ = true;
        master_.sdo().clear();
        if (master_.sdo().download_value(s.index, 0, s.value, 2, now) != HalStatus::Ok)
          latch(FaultKind::TxFailed, 0, now);
        return;
      }
      master_.arm_heartbeat(heartbeat_write_ ? s.value : v, now);
      heartbeat_write_ = false;
      break;
    case StepKind::Name: {
      const std::size_t n = master_.sdo().outcome().size;
      for (std::size_t k = 0; k + 1 < name_.size(); ++k) name_[k] = k < n ? static_cast<char>(sdo_buf_[k]) : '\0';
      name_[name_.size() - 1] = '\0';
      break;
    }
    case StepKind::Expect:
      if (v != s.value) return latch(FaultKind::CommandRefused, v, now);
      break;
    default: break;
  }
  ++step_;
  step_started_ = false;
}

void CanOpenGripper::drive_enable(TimeNs now) noexcept {
  using cia402::State;
  switch (cia402::decode_state(sw_)) {
    case State::OperationEnabled:
      cw_ = cia402::kCwEnableOperation;
      target_ = position_;
      ++step_;
      step_started_ = false;
      return;
    case State::Fault:  // rising edge of bit 7, repeated every other cycle until the drive leaves Fault
      cw_ = (cw_ & cia402::kCwFaultReset) != 0 ? cia402::kCwDisableVoltage : cia402::kCwFaultReset;
      break;
    case State::FaultReactionActive: break;
    case State::ReadyToSwitchOn: cw_ = cia402::kCwSwitchOn; break;
    case State::SwitchedOn: cw_ = cia402::kCwEnableOperation; break;
    case State::QuickStopActive: cw_ = cia402::kCwDisableVoltage; break;
    default: cw_ = cia402::kCwShutdown; break;
  }
  if (now > step_deadline_) latch(FaultKind::CommandRefused, sw_, now);
}

void CanOpenGripper::run_script(TimeNs now) noexcept {
  if (step_ >= steps_) {
    phase_ = Phase::Ready;
    return;
  }
  const Step& s = script_[step_];
  phase_ = step_ < enable_step_ - 1 ? Phase::Configuring
           : s.kind == StepKind::Home ? Phase::Homing
           : step_ <= enable_step_    ? Phase::Enabling
                                      : Phase::Finishing;
  if (!step_started_) {
    if (s.kind == StepKind::Home && homed_) {  // re-enable after a drive fault: homing holds
      ++step_;
      return;
    }
    begin_step(now);
    if (s.kind != StepKind::Enable) return;
  }
  switch (s.kind) {
    case StepKind::Start:
      if (feedback_) {  // the first TPDO proves the node is operational
        ++step_;
        step_started_ = false;
      } else if (now > step_deadline_) {
        latch(FaultKind::NodeState, static_cast<std::uint32_t>(master_.node_state()), now);
      }
      return;
    case StepKind::Enable: return drive_enable(now);
    case StepKind::Home:
      if (sp_ == SetPoint::Lower) {
        cw_ = cia402::kCwEnableOperation;
        sp_ = SetPoint::Raise;
      } else if (sp_ == SetPoint::Raise) {
        cw_ = cia402::kCwEnableOperation | cia402::kCwNewSetPoint;  // homing operation start
        sp_ = SetPoint::WaitReached;
      } else if ((sw_ & cia402::kSwFollowingError) != 0) {
        latch(FaultKind::HomingError, sw_, now);
      } else if ((sw_ & (cia402::kSwSetPointAck | cia402::kSwTargetReached)) ==
                 (cia402::kSwSetPointAck | cia402::kSwTargetReached)) {
        homed_ = true;
        cw_ = cia402::kCwEnableOperation;
        target_ = position_;
        sp_ = SetPoint::None;
        ++step_;
        step_started_ = false;
      } else if (now > step_deadline_) {
        latch(FaultKind::HomingError, sw_, now);
      }
      return;
    default: {
      const SdoClient& sdo = master_.sdo();
      if (sdo.state() == SdoState::Done) {
        on_sdo_done(now);
        // The next SDO request goes out in this cycle (one request per cycle).
        if (!step_started_ && fault_.kind == FaultKind::None && step_ < steps_ && script_[step_].kind != StepKind::Home)
          run_script(now);
      } else if (sdo.state() == SdoState::Failed) {
        master_.raise_sdo(sdo.outcome(), now);
        latch(FaultKind::SdoAbort, 0, now);
      }
      return;
    }
  }
}

// ---- ready: profile position ----

void CanOpenGripper::drive_motion(TimeNs now) noexcept {
  const cia402::State st = cia402::decode_state(sw_);
  if (quick_stop_) {
    cw_ = cia402::kCwQuickStop;
    return;
  }
  if (st != cia402::State::OperationEnabled) return latch(FaultKind::DriveFault, sw_, now);
  constexpr std::uint16_t kRun = cia402::kCwEnableOperation | cia402::kCwChangeImmediately;
  if (has_pending_) {
    active_ = pending_;
    has_pending_ = false;
    target_ = active_.target;
    rpdo_speed_ = active_.speed;
    rpdo_torque_ = active_.torque;
    mstate_ = GripperState::Moving;
    sp_ = (cw_ & cia402::kCwNewSetPoint) != 0 ? SetPoint::Lower : SetPoint::Raise;
  }
  switch (sp_) {
    case SetPoint::None: return;
    case SetPoint::Lower:
      cw_ = kRun;
      sp_ = SetPoint::Raise;
      return;
    case SetPoint::Raise:
      cw_ = kRun | cia402::kCwNewSetPoint;
      sp_ = SetPoint::WaitAck;
      sp_deadline_ = now + cfg_.transition_timeout;
      return;
    case SetPoint::WaitAck:
      if ((sw_ & cia402::kSwSetPointAck) != 0) {
        cw_ = kRun;
        sp_ = SetPoint::WaitReached;
      } else if (now > sp_deadline_) {
        latch(FaultKind::CommandRefused, sw_, now);
      }
      return;
    case SetPoint::WaitReached: break;
  }
  const bool limit = (sw_ & cia402::kSwInternalLimit) != 0 && torque_ != 0;
  if (limit) {  // the fingers push on something with the force limit: an object is held
    mstate_ = GripperState::Holding;
  } else if ((sw_ & cia402::kSwFollowingError) != 0) {
    latch(FaultKind::FollowingError, static_cast<std::uint32_t>(to_width(position_)), now);
  } else if ((sw_ & cia402::kSwTargetReached) != 0) {
    mstate_ = active_.motion == Motion::Grip ? GripperState::Lost : GripperState::Idle;
    sp_ = SetPoint::None;
  } else {
    mstate_ = GripperState::Moving;
  }
}

void CanOpenGripper::send_cycle(TimeNs now) noexcept {
  std::uint8_t a[6];
  put_u16(&a[0], cw_);
  put_u32(&a[2], static_cast<std::uint32_t>(target_));
  std::uint8_t b[6];
  put_u32(&b[0], rpdo_speed_);
  put_u16(&b[4], rpdo_torque_);
  // RPDO2 first: the profile velocity and force limit must be in place when RPDO1's new
  // set-point edge reaches the node.
  const HalStatus r2 = master_.send_rpdo(2, b, 6);
  const HalStatus r1 = master_.send_rpdo(1, a, 6);
  const HalStatus r3 = master_.send_sync();
  if (r1 == HalStatus::WouldBlock || r2 == HalStatus::WouldBlock || r3 == HalStatus::WouldBlock)
    latch(FaultKind::TxFailed, 0, now);
}

void CanOpenGripper::latch(FaultKind k, std::uint32_t detail, TimeNs now) noexcept {
  if (fault_.kind != FaultKind::None) return;
  master_.raise(k, detail, now);
  fault_ = master_.fault();
  active_ = Command{};
  has_pending_ = false;
  sp_ = SetPoint::None;
  // No set-point may stay requested: a drive that starts listening again (after a refused
  // command, a fault reset) must not start an old move. Halt holds the fingers where they are.
  cw_ = static_cast<std::uint16_t>((cw_ & ~cia402::kCwNewSetPoint) | cia402::kCwHalt);
  target_ = position_;
}

bool CanOpenGripper::link_fault() const noexcept { return link_kind(fault_.kind); }

// ---- Gripper interface ----

HalStatus CanOpenGripper::start() noexcept {
  if (running_) return HalStatus::AlreadyStarted;
  if (!cfg_ok_) return HalStatus::IoError;
  const HalStatus b = master_.bus().start(cfg_.master.bitrate);
  if (b != HalStatus::Ok && b != HalStatus::AlreadyStarted) return b == HalStatus::BadArgument ? HalStatus::IoError : b;
  running_ = true;
  boot_pending_ = true;
  phase_ = Phase::Booting;
  fault_ = Fault{};
  homed_ = false;
  has_pending_ = false;
  quick_stop_ = false;
  mstate_ = GripperState::Idle;
  status_ = GripperStatus{};
  return HalStatus::Ok;
}

void CanOpenGripper::stop() noexcept {
  if (!running_) return;
  if (operational_ && fault_.kind == FaultKind::None) {
    cw_ = cia402::kCwEnableOperation | cia402::kCwHalt;  // hold where the fingers are
    std::uint8_t a[6];
    put_u16(&a[0], cw_);
    put_u32(&a[2], static_cast<std::uint32_t>(target_));
    (void)master_.send_rpdo(1, a, 6);
    (void)master_.nmt(NmtCommand::Stop);
  }
  master_.stop();
  running_ = false;
  operational_ = false;
  phase_ = Phase::Stopped;
}

HalStatus CanOpenGripper::command_check() const noexcept {
  if (!running_) return HalStatus::NotStarted;
  if (fault_.kind != FaultKind::None) return link_fault() ? HalStatus::LinkDown : HalStatus::Fault;
  return HalStatus::Ok;
}

HalStatus CanOpenGripper::queue(Motion m, Micrometres w, MicrometresPerS v, Millinewtons f) noexcept {
  pending_ = Command{m, to_counts(w), w, to_count_speed(v), to_per_mille(f)};
  has_pending_ = true;
  return HalStatus::Ok;
}

HalStatus CanOpenGripper::open() noexcept {
  if (const HalStatus s = command_check(); s != HalStatus::Ok) return s;
  return queue(Motion::Move, cfg_.limits.max_width, cfg_.limits.max_speed, cfg_.limits.max_force);
}

HalStatus CanOpenGripper::close() noexcept {
  if (const HalStatus s = command_check(); s != HalStatus::Ok) return s;
  return queue(Motion::Move, cfg_.limits.min_width, cfg_.limits.max_speed, cfg_.limits.max_force);
}

HalStatus CanOpenGripper::move_to(Micrometres width, MicrometresPerS speed) noexcept {
  if (const HalStatus s = command_check(); s != HalStatus::Ok) return s;
  if (width < cfg_.limits.min_width || width > cfg_.limits.max_width || speed <= 0 || speed > cfg_.limits.max_speed)
    return HalStatus::BadArgument;
  return queue(Motion::Move, width, speed, cfg_.limits.max_force);
}

HalStatus CanOpenGripper::grip(Micrometres width, Millinewtons force) noexcept {
  if (const HalStatus s = command_check(); s != HalStatus::Ok) return s;
  if (width < cfg_.limits.min_width || width > cfg_.limits.max_width || force <= 0 || force > cfg_.limits.max_force)
    return HalStatus::BadArgument;
  return queue(Motion::Grip, width, cfg_.limits.max_speed, force);
}

HalStatus CanOpenGripper::quick_stop() noexcept {
  if (const HalStatus s = command_check(); s != HalStatus::Ok) return s;
  quick_stop_ = true;
  active_ = Command{};
  sp_ = SetPoint::None;
  mstate_ = GripperState::Idle;
  return HalStatus::Ok;
}

HalStatus CanOpenGripper::reset() noexcept {
  if (!running_) return HalStatus::NotStarted;
  const bool drive_level = fault_.kind != FaultKind::None && !link_fault() && fault_.kind != FaultKind::SdoAbort &&
                           fault_.kind != FaultKind::HomingError && fault_.kind != FaultKind::WrongDevice && homed_;
  if (fault_.kind == FaultKind::None && !quick_stop_) return HalStatus::Ok;
  active_ = Command{};
  has_pending_ = false;
  sp_ = SetPoint::None;
  mstate_ = GripperState::Idle;
  quick_stop_ = false;
  if (fault_.kind == FaultKind::None || drive_level) {
    // Fault reset edge + shutdown / switch on / enable operation; homing and PDOs are kept.
    master_.clear_fault();
    fault_ = Fault{};
    step_ = enable_step_;
    step_started_ = false;
    phase_ = Phase::Enabling;
    return HalStatus::Ok;
  }
  // The link or the node's configuration is in doubt: restart it from NMT reset node.
  if (master_.bus().state() == BusState::BusOff) {  // stop + start: the controller leaves bus-off
    master_.bus().stop();
    (void)master_.bus().start(cfg_.master.bitrate);
  }
  master_.stop();
  fault_ = Fault{};
  boot_pending_ = true;
  phase_ = Phase::Booting;
  operational_ = false;
  homed_ = false;
  feedback_ = false;
  sw_ = 0;
  return HalStatus::Ok;
}

HalStatus CanOpenGripper::poll(TimeNs now, GripperStatus& out) noexcept {
  if (!running_) return HalStatus::NotStarted;
  now_ = now;
  if (boot_pending_) {
    boot_pending_ = false;
    build_script();
    step_ = 0;
    step_started_ = false;
    operational_ = false;
    feedback_ = false;
    heartbeat_write_ = false;
    master_.expect_tpdo_length(1, 8);
    const HalStatus s = master_.start(now);
    if (s != HalStatus::Ok) latch(s == HalStatus::LinkDown ? FaultKind::BusOff : FaultKind::TxFailed, 0, now);
  }
  master_.receive(now);
  master_.check(now);
  if (master_.faulted() && fault_.kind == FaultKind::None) latch(master_.fault().kind, master_.fault().detail, now);
  Master::Pdo p;
  if (master_.take_tpdo(1, p)) {
    sw_ = get_u16(&p.data[0]);
    position_ = static_cast<std::int32_t>(get_u32(&p.data[2]));
    torque_ = static_cast<std::int16_t>(get_u16(&p.data[6]));
    feedback_ = true;
    feedback_time_ = now;
  } else if (operational_ && feedback_ && fault_.kind == FaultKind::None && now - feedback_time_ > cfg_.feedback_timeout) {
    latch(FaultKind::NoFeedback, static_cast<std::uint32_t>((now - feedback_time_) / 1'000'000), now);
  }
  if (fault_.kind == FaultKind::None) {
    if (phase_ == Phase::Booting && master_.booted()) phase_ = Phase::Configuring;
    if (phase_ != Phase::Booting && phase_ != Phase::Ready) run_script(now);
    if (phase_ == Phase::Ready && fault_.kind == FaultKind::None) drive_motion(now);
  }
  if (operational_) send_cycle(now);

  status_.time = now;
  status_.width = clamp(to_width(position_), cfg_.limits.min_width, cfg_.limits.max_width);
  status_.force = (sw_ & cia402::kSwInternalLimit) != 0 ? to_force(torque_) : 0;
  status_.fault_code = fault_.code();
  if (fault_.kind != FaultKind::None) status_.state = GripperState::Fault;
  else if (has_pending_) status_.state = GripperState::Moving;
  else if (phase_ != Phase::Ready) status_.state = GripperState::Unknown;
  else status_.state = mstate_;
  out = status_;
  return HalStatus::Ok;
}

}  // namespace lieact::hal::canopen
