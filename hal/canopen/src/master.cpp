#include <lieact/hal/canopen/master.hpp>

namespace lieact::hal::canopen {

HalStatus Master::start(TimeNs now) noexcept {
  if (!cfg_.valid()) return HalStatus::BadArgument;
  const HalStatus b = bus_.start(cfg_.bitrate);
  if (b != HalStatus::Ok && b != HalStatus::AlreadyStarted) return b;
  sdo_.attach(&bus_, cfg_.node, cfg_.sdo_timeout);
  running_ = true;
  fault_ = Fault{};
  tpdo_ = {};
  booted_ = false;
  hb_timeout_ = 0;
  expect_set_ = false;
  waiting_boot_ = true;
  boot_deadline_ = now + cfg_.boot_timeout;
  // Whatever is queued was sent before the reset: heartbeats (a power-on boot-up) are dropped,
  // so the boot-up that follows the reset is the one that counts; an EMCY still reports.
  for (std::size_t k = 0; k < kMaxFramesPerPoll; ++k) {
    CanFrame f{};
    const HalStatus s = bus_.poll(f);
    if (s == HalStatus::Overflow) continue;
    if (s != HalStatus::Ok) break;
    if (classify(f.id).function != Function::Heartbeat) dispatch(f, now);
  }
  return nmt(NmtCommand::ResetNode);
}

void Master::stop() noexcept {
  running_ = false;
  waiting_boot_ = false;
  hb_timeout_ = 0;
  sdo_.cancel();
}

HalStatus Master::restart(TimeNs now) noexcept {
  if (bus_.state() == BusState::BusOff) bus_.stop();  // a stop/start recovers the controller
  stop();
  return start(now);
}

HalStatus Master::nmt(NmtCommand c) noexcept {
  if (c == NmtCommand::Start) expect_state(NmtState::Operational);
  else if (c == NmtCommand::Stop) expect_state(NmtState::Stopped);
  else if (c == NmtCommand::PreOperational) expect_state(NmtState::PreOperational);
  return bus_.send(encode_nmt(c, cfg_.node));
}

HalStatus Master::send_sync() noexcept { return bus_.send(encode_sync()); }

HalStatus Master::send_rpdo(int n, const std::uint8_t* data, std::uint8_t len) noexcept {
  if (n < 1 || n > 4 || len > 8 || (len > 0 && data == nullptr)) return HalStatus::BadArgument;
  CanFrame f = make_frame(cob_rpdo(n, cfg_.node), len);
  for (std::size_t k = 0; k < len; ++k) f.data[k] = data[k];
  return bus_.send(f);
}

void Master::arm_heartbeat(std::uint32_t producer_ms, TimeNs now) noexcept {
  hb_timeout_ = producer_ms == 0 ? 0
                                 : static_cast<TimeNs>(producer_ms) * 1'000'000 * cfg_.heartbeat_factor +
                                       cfg_.heartbeat_margin;
  hb_last_ = now;
}

bool Master::take_tpdo(int n, Pdo& out) noexcept {
  Pdo& p = tpdo_[static_cast<std::size_t>(n - 1)];
  if (!p.fresh) return false;
  out = p;
  p.fresh = false;
  return true;
}

void Master::raise(FaultKind k, std::uint32_t detail, TimeNs now) noexcept {
  if (fault_.kind != FaultKind::None) return;
  fault_.kind = k;
  fault_.detail = detail;
  fault_.time = now;
}

void Master::raise_sdo(const SdoOutcome& o, TimeNs now) noexcept {
  if (fault_.kind != FaultKind::None) return;
  raise(FaultKind::SdoAbort, (static_cast<std::uint32_t>(o.index) << 8) | o.sub, now);
  fault_.sdo = o;
}

void Master::receive(TimeNs now) noexcept {
  if (!running_) return;
  for (std::size_t k = 0; k < kMaxFramesPerPoll; ++k) {
    CanFrame f{};
    const HalStatus s = bus_.poll(f);
    if (s == HalStatus::Overflow) {
      ++overflows_;
      continue;
    }
    if (s != HalStatus::Ok) return;
    dispatch(f, now);
  }
}

void Master::dispatch(const CanFrame& f, TimeNs now) noexcept {
  if (f.extended) {
    refused_.count(FrameError::Extended);
    return;
  }
  const CobId c = classify(f.id);
  if (c.node != cfg_.node) return;  // other nodes, NMT/SYNC of another master: not ours
  switch (c.function) {
    case Function::Heartbeat: {
      NmtState s{};
      if (const FrameError e = decode_heartbeat(f, cfg_.node, s); e != FrameError::None) {
        refused_.count(e);
        return;
      }
      hb_last_ = now;
      if (s == NmtState::BootUp) {
        if (waiting_boot_) {
          waiting_boot_ = false;
          booted_ = true;
          node_state_ = NmtState::PreOperational;  // CiA 301: boot-up -> pre-operational
          expect_state(NmtState::PreOperational);
        } else if (booted_) {
          raise(FaultKind::NodeRestarted, 0, now);
        }
        return;
      }
      node_state_ = s;
      if (booted_ && expect_set_ && s != expected_) raise(FaultKind::NodeState, static_cast<std::uint32_t>(s), now);
      return;
    }
    case Function::Emcy: {
      Emcy e{};
      if (const FrameError err = decode_emcy(f, cfg_.node, e); err != FrameError::None) {
        refused_.count(err);
        return;
      }
      ++emcy_count_;
      if (e.code == 0) return;  // error reset: the fault stays latched until the owner clears it
      if (fault_.kind == FaultKind::None) {
        raise(FaultKind::Emcy, (static_cast<std::uint32_t>(e.error_register) << 16) | e.code, now);
        fault_.emcy = e;
      }
      return;
    }
    case Function::SdoTx: {
      const std::uint32_t before = sdo_.refused();
      (void)sdo_.on_frame(f, now);
      if (sdo_.refused() != before) refused_.count(sdo_.last_error());
      return;
    }
    case Function::Tpdo1:
    case Function::Tpdo2:
    case Function::Tpdo3:
    case Function::Tpdo4: {
      const int n = static_cast<int>(c.function) - static_cast<int>(Function::Tpdo1) + 1;
      const std::size_t i = static_cast<std::size_t>(n - 1);
      if (f.remote) {
        refused_.count(FrameError::Remote);
        return;
      }
      if (tpdo_len_[i] == 0 || f.dlc != tpdo_len_[i]) {  // unmapped, or not the mapped length
        refused_.count(FrameError::WrongLength);
        return;
      }
      Pdo& p = tpdo_[i];
      p.data = f.data;
      p.len = f.dlc;
      p.fresh = true;
      p.time = now;
      return;
    }
    default: return;  // RPDOs / SDO requests of our node: sent by us (or another master)
  }
}

void Master::check(TimeNs now) noexcept {
  if (!running_) return;
  if (bus_.state() == BusState::BusOff) raise(FaultKind::BusOff, 0, now);
  if (waiting_boot_ && now >= boot_deadline_) {
    waiting_boot_ = false;
    raise(FaultKind::NoBootUp, 0, now);
  }
  if (hb_timeout_ > 0 && now - hb_last_ > hb_timeout_) {
    raise(FaultKind::HeartbeatLost, static_cast<std::uint32_t>((now - hb_last_) / 1'000'000), now);
    hb_timeout_ = 0;  // reported once; restart() re-arms
  }
  sdo_.tick(now);
}

}  // namespace lieact::hal::canopen
