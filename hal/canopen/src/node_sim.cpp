#include <lieact/hal/canopen/node_sim.hpp>

namespace lieact::hal::canopen {

namespace {

using namespace cia402;

constexpr std::uint32_t le(const std::uint8_t* d, std::size_t n) noexcept {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < n && k < 4; ++k) v |= static_cast<std::uint32_t>(d[k]) << (8 * k);
  return v;
}

constexpr bool is_rpdo_comm(std::uint16_t i) noexcept { return i == 0x1400 || i == 0x1401; }
constexpr bool is_tpdo_comm(std::uint16_t i) noexcept { return i == 0x1800 || i == 0x1801; }
constexpr bool is_mapping(std::uint16_t i) noexcept { return i == 0x1600 || i == 0x1601 || i == 0x1A00 || i == 0x1A01; }

}  // namespace

GripperNodeSim::GripperNodeSim(CanBus& bus, const GripperNodeConfig& c) noexcept : bus_(bus), cfg_(c) {
  stroke_counts_ = static_cast<std::int64_t>(cfg_.stroke) * cfg_.counts_per_mm / 1000;
  opening_ = static_cast<std::int64_t>(cfg_.start_width) * cfg_.counts_per_mm / 1000;
  goal_ = opening_;
  reset_od(false);
}

void GripperNodeSim::reset_od(bool communication_only) noexcept {
  const std::uint8_t n = cfg_.node;
  const Entry table[] = {
      {kDeviceType, 0, 4, kRo, false, 0x00020192},
      {kErrorRegister, 0, 1, kRo, false, 0},
      {kDeviceName, 0, 0, kRo, false, 0},
      {kHeartbeatTime, 0, 2, kRw, false, cfg_.heartbeat_ms},
      {0x1018, 0, 1, kRo, false, 4},
      {0x1018, 1, 4, kRo, false, 0x4C494541},
      {0x1018, 2, 4, kRo, false, 0x47524950},
      {0x1018, 3, 4, kRo, false, 1},
      {0x1018, 4, 4, kRo, false, 1},
      {0x1400, 0, 1, kRo, false, 2},
      {0x1400, 1, 4, kRw, false, cob_rpdo(1, n)},
      {0x1400, 2, 1, kRw, false, 0xFF},
      {0x1401, 0, 1, kRo, false, 2},
      {0x1401, 1, 4, kRw, false, kPdoInvalid | cob_rpdo(2, n)},
      {0x1401, 2, 1, kRw, false, 0xFF},
      {0x1600, 0, 1, kRw, false, 1},
      {0x1600, 1, 4, kRw, false, pdo_map_entry(kControlword, 0, 16)},
      {0x1600, 2, 4, kRw, false, 0},
      {0x1600, 3, 4, kRw, false, 0},
      {0x1600, 4, 4, kRw, false, 0},
      {0x1601, 0, 1, kRw, false, 0},
      {0x1601, 1, 4, kRw, false, 0},
      {0x1601, 2, 4, kRw, false, 0},
      {0x1601, 3, 4, kRw, false, 0},
      {0x1601, 4, 4, kRw, false, 0},
      {0x1800, 0, 1, kRo, false, 5},
      {0x1800, 1, 4, kRw, false, cob_tpdo(1, n)},
      {0x1800, 2, 1, kRw, false, 0xFF},
      {0x1800, 3, 2, kRw, false, 0},
      {0x1800, 5, 2, kRw, false, 0},
      {0x1801, 0, 1, kRo, false, 5},
      {0x1801, 1, 4, kRw, false, kPdoInvalid | cob_tpdo(2, n)},
      {0x1801, 2, 1, kRw, false, 0xFF},
      {0x1801, 3, 2, kRw, false, 0},
      {0x1801, 5, 2, kRw, false, 0},
      {0x1A00, 0, 1, kRw, false, 1},
      {0x1A00, 1, 4, kRw, false, pdo_map_entry(kStatusword, 0, 16)},
      {0x1A00, 2, 4, kRw, false, 0},
      {0x1A00, 3, 4, kRw, false, 0},
      {0x1A00, 4, 4, kRw, false, 0},
      {0x1A01, 0, 1, kRw, false, 0},
      {0x1A01, 1, 4, kRw, false, 0},
      {0x1A01, 2, 4, kRw, false, 0},
      {0x1A01, 3, 4, kRw, false, 0},
      {0x1A01, 4, 4, kRw, false, 0},
      {0x2000, 0, 0, kRw, false, 0},
      {0x2100, 0, 4, kRw, false, 0},  // test hook: fault injection by SDO (GripperNodeSim::kInject*)
      {kErrorCode, 0, 2, kRo, true, 0},
      {kControlword, 0, 2, kRw, true, 0},
      {kStatusword, 0, 2, kRo, true, 0},
      {kModes, 0, 1, kRw, true, 0},
      {kModesDisplay, 0, 1, kRo, true, 0},
      {kPositionActual, 0, 4, kRo, true, 0},
      {kFollowingWindow, 0, 4, kRw, false, 1000},
      {kFollowingTimeout, 0, 2, kRw, false, 100},
      {kMaxTorque, 0, 2, kRw, true, 1000},
      {kTorqueActual, 0, 2, kRo, true, 0},
      {kTargetPosition, 0, 4, kRw, true, 0},
      {kMaxProfileVelocity, 0, 4, kRw, false, cfg_.max_velocity},
      {kProfileVelocity, 0, 4, kRw, true, 10'000},
      {kProfileAcceleration, 0, 4, kRw, false, 100'000},
      {kProfileDeceleration, 0, 4, kRw, false, 100'000},
      {kHomingMethod, 0, 1, kRw, false, 0},
      {kHomingSpeeds, 0, 1, kRo, false, 2},
      {kHomingSpeeds, 1, 4, kRw, false, 10'000},
      {kHomingSpeeds, 2, 4, kRw, false, 1'000},
  };
  static_assert(sizeof table / sizeof table[0] <= 72);
  if (!communication_only) {
    od_size_ = 0;
    for (const Entry& e : table) od_[od_size_++] = e;
    domain_size_ = 0;
    return;
  }
  for (const Entry& e : table)
    if (e.index < 0x2000)
      if (Entry* m = find_mut(e.index, e.sub)) m->value = e.value;
}

GripperNodeSim::Entry* GripperNodeSim::find_mut(std::uint16_t index, std::uint8_t sub) noexcept {
  for (std::size_t k = 0; k < od_size_; ++k)
    if (od_[k].index == index && od_[k].sub == sub) return &od_[k];
  return nullptr;
}

const GripperNodeSim::Entry* GripperNodeSim::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (std::size_t k = 0; k < od_size_; ++k)
    if (od_[k].index == index && od_[k].sub == sub) return &od_[k];
  return nullptr;
}

std::uint32_t GripperNodeSim::get(std::uint16_t index, std::uint8_t sub) const noexcept {
  const Entry* e = find(index, sub);
  return e == nullptr ? 0 : e->value;
}

void GripperNodeSim::set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) noexcept {
  if (Entry* e = find_mut(index, sub)) e->value = v;
}

void GripperNodeSim::send(const CanFrame& f) noexcept { (void)bus_.send(f); }

HalStatus GripperNodeSim::power_on(TimeNs now) noexcept {
  const HalStatus s = bus_.start(cfg_.bitrate);
  if (s != HalStatus::Ok && s != HalStatus::AlreadyStarted) return s;
  powered_ = true;
  last_ = now;
  time_known_ = true;
  reset_od(false);
  boot(now);
  return HalStatus::Ok;
}

void GripperNodeSim::boot(TimeNs now) noexcept {
  nmt_ = NmtState::BootUp;
  send(encode_heartbeat(cfg_.node, NmtState::BootUp));
  nmt_ = NmtState::PreOperational;
  next_heartbeat_ = now + static_cast<TimeNs>(get(kHeartbeatTime)) * 1'000'000;
  sdo_ = Sdo::Idle;
  sync_count_ = {};
  rpdo_pending_ = {};
  update_status();
}

Micrometres GripperNodeSim::width() const noexcept {
  return static_cast<Micrometres>((opening_ * 1000 + cfg_.counts_per_mm / 2) / cfg_.counts_per_mm);
}

Millinewtons GripperNodeSim::force(Millinewtons rated) const noexcept {
  if (!blocked_) return 0;
  const std::uint32_t pm = get(kMaxTorque) > 1000 ? 1000 : get(kMaxTorque);
  return static_cast<Millinewtons>(static_cast<std::int64_t>(pm) * rated / 1000);
}

void GripperNodeSim::place_object(Micrometres w) noexcept {
  if (w <= 0) return;
  object_ = static_cast<std::int64_t>(w) * cfg_.counts_per_mm / 1000;
  has_object_ = true;
  object_fits_ = opening_ >= object_;
}

std::int64_t GripperNodeSim::opening_of(std::int64_t position) const noexcept {
  return cfg_.closing_positive ? stroke_counts_ - position : position;
}

// ---- frames in ----

void GripperNodeSim::step(TimeNs now) noexcept {
  if (!powered_) return;
  const TimeNs dt = time_known_ && now > last_ ? now - last_ : 0;
  last_ = now;
  time_known_ = true;
  advance(dt);
  for (int k = 0; k < 64; ++k) {
    CanFrame f{};
    const HalStatus s = bus_.poll(f);
    if (s == HalStatus::Overflow) continue;
    if (s != HalStatus::Ok) break;
    on_frame(f, now);
  }
  update_status();
  const auto hb = static_cast<TimeNs>(get(kHeartbeatTime)) * 1'000'000;
  if (hb > 0 && now >= next_heartbeat_) {
    if (heartbeat_on_) send(encode_heartbeat(cfg_.node, nmt_));
    next_heartbeat_ = next_heartbeat_ + hb > now ? next_heartbeat_ + hb : now + hb;
  }
  if (nmt_ == NmtState::Operational) {
    for (int n = 1; n <= 2; ++n) {
      const auto comm = static_cast<std::uint16_t>(0x1800 + n - 1);
      const std::uint32_t type = get(comm, 2);
      const auto timer = static_cast<TimeNs>(get(comm, 5)) * 1'000'000;
      TimeNs& next = next_event_[static_cast<std::size_t>(n - 1)];
      if ((type == 0xFE || type == 0xFF) && timer > 0 && now >= next) {
        send_tpdo(n);
        next = now + timer;
      }
    }
  }
  do_babble();
}

void GripperNodeSim::on_frame(const CanFrame& f, TimeNs now) noexcept {
  if (f.extended) {
    ++refused_;
    return;
  }
  if (f.id == kCobNmt) return on_nmt(f, now);
  if (nmt_ == NmtState::Stopped) return;
  if (f.id == kCobSync) {
    std::uint8_t counter = 0;
    if (decode_sync(f, counter) != FrameError::None) {
      ++refused_;
      return;
    }
    if (nmt_ == NmtState::Operational) on_sync();
    return;
  }
  if (f.id == cob_sdo_rx(cfg_.node)) return on_sdo(f);
  if (nmt_ != NmtState::Operational) return;
  for (int n = 1; n <= 2; ++n) {
    const std::uint32_t cob = get(static_cast<std::uint16_t>(0x1400 + n - 1), 1);
    if ((cob & kPdoInvalid) == 0 && f.id == (cob & 0x7FF)) return on_rpdo(n, f);
  }
}

void GripperNodeSim::on_nmt(const CanFrame& f, TimeNs now) noexcept {
  NmtCommand c{};
  std::uint8_t node = 0;
  if (decode_nmt(f, c, node) != FrameError::None) {
    ++refused_;
    return;
  }
  if (node != 0 && node != cfg_.node) return;
  switch (c) {
    case NmtCommand::Start: nmt_ = NmtState::Operational; break;
    case NmtCommand::Stop: nmt_ = NmtState::Stopped; break;
    case NmtCommand::PreOperational: nmt_ = NmtState::PreOperational; break;
    case NmtCommand::ResetNode:
      reset_od(false);
      state_ = State::SwitchOnDisabled;
      cw_ = 0;
      homed_ = homing_ = moving_ = set_point_ack_ = false;
      target_reached_ = true;
      blocked_ = false;
      following_error_ = following_forced_ = false;
      goal_ = opening_;
      boot(now);
      break;
    case NmtCommand::ResetCommunication:
      reset_od(true);
      boot(now);
      break;
  }
}

void GripperNodeSim::on_sync() noexcept {
  for (std::size_t k = 0; k < 2; ++k) {
    if (rpdo_pending_[k]) {
      rpdo_pending_[k] = false;
      on_rpdo(static_cast<int>(k) + 1, rpdo_buffered_[k]);
    }
  }
  update_status();
  for (int n = 1; n <= 2; ++n) {
    const auto comm = static_cast<std::uint16_t>(0x1800 + n - 1);
    if ((get(comm, 1) & kPdoInvalid) != 0) continue;
    const std::uint32_t type = get(comm, 2);
    if (type < 1 || type > 240) continue;
    std::uint32_t& c = sync_count_[static_cast<std::size_t>(n - 1)];
    if (++c >= type) {
      c = 0;
      send_tpdo(n);
    }
  }
}

std::uint8_t GripperNodeSim::mapped_bytes(std::uint16_t map_index) const noexcept {
  std::uint32_t bits = 0;
  const std::uint32_t count = get(map_index, 0);
  for (std::uint32_t k = 1; k <= count && k <= 4; ++k) bits += get(map_index, static_cast<std::uint8_t>(k)) & 0xFF;
  return static_cast<std::uint8_t>((bits + 7) / 8);
}

void GripperNodeSim::send_tpdo(int n) noexcept {
  const auto map = static_cast<std::uint16_t>(0x1A00 + n - 1);
  const std::uint32_t cob = get(static_cast<std::uint16_t>(0x1800 + n - 1), 1);
  CanFrame f = make_frame(cob & 0x7FF, mapped_bytes(map));
  std::size_t at = 0;
  const std::uint32_t count = get(map, 0);
  for (std::uint32_t k = 1; k <= count && k <= 4; ++k) {
    const std::uint32_t e = get(map, static_cast<std::uint8_t>(k));
    const std::uint32_t v = get(static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>(e >> 8));
    const std::size_t bytes = (e & 0xFF) / 8;
    for (std::size_t b = 0; b < bytes && at < 8; ++b) f.data[at++] = static_cast<std::uint8_t>(v >> (8 * b));
  }
  ++tpdo_sent_;
  send(f);
}

void GripperNodeSim::on_rpdo(int n, const CanFrame& f) noexcept {
  const auto k = static_cast<std::size_t>(n - 1);
  const auto map = static_cast<std::uint16_t>(0x1600 + n - 1);
  const std::uint32_t type = get(static_cast<std::uint16_t>(0x1400 + n - 1), 2);
  if (f.remote || f.dlc < mapped_bytes(map)) {  // CiA 301: PDO not processed due to length error
    ++refused_;
    send_emcy(0x8210, 0x11);
    return;
  }
  if (type <= 240 && !rpdo_pending_[k] && &f != &rpdo_buffered_[k]) {  // synchronous: act at the next SYNC
    rpdo_buffered_[k] = f;
    rpdo_pending_[k] = true;
    return;
  }
  // All mapped objects first, then the controlword's effect (it reads the new target).
  std::size_t at = 0;
  bool has_cw = false;
  const std::uint32_t count = get(map, 0);
  for (std::uint32_t m = 1; m <= count && m <= 4; ++m) {
    const std::uint32_t e = get(map, static_cast<std::uint8_t>(m));
    const std::size_t bytes = (e & 0xFF) / 8;
    const std::uint32_t v = le(&f.data[at], bytes);
    at += bytes;
    const auto index = static_cast<std::uint16_t>(e >> 16);
    set(index, static_cast<std::uint8_t>(e >> 8), v);
    has_cw = has_cw || index == kControlword;
  }
  if (has_cw) controlword(static_cast<std::uint16_t>(get(kControlword)));
}

// ---- SDO server ----

void GripperNodeSim::sdo_abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) noexcept {
  sdo_ = Sdo::Idle;
  send(sdo::abort_frame(cob_sdo_tx(cfg_.node), index, sub, code));
}

std::uint32_t GripperNodeSim::check_mapping(std::uint16_t map_index, std::uint8_t count) const noexcept {
  std::uint32_t bits = 0;
  for (std::uint8_t k = 1; k <= count; ++k) {
    const std::uint32_t e = get(map_index, k);
    if (e == 0) return sdo::kAbortIncompatible;
    bits += e & 0xFF;
  }
  return bits > 64 ? sdo::kAbortPdoLength : 0;
}

std::uint32_t GripperNodeSim::write(std::uint16_t index, std::uint8_t sub, const std::uint8_t* d, std::size_t n) noexcept {
  Entry* e = find_mut(index, sub);
  if (e == nullptr) return find(index, 0) == nullptr ? sdo::kAbortNoObject : sdo::kAbortNoSubindex;
  if (e->access == kRo) return sdo::kAbortReadOnly;
  if (e->size == 0) {  // domain 0x2000
    if (n > kDomainSize) return sdo::kAbortLengthHigh;
    for (std::size_t k = 0; k < n; ++k) domain_[k] = d[k];
    domain_size_ = n;
    return 0;
  }
  if (n != e->size) return n > e->size ? sdo::kAbortLengthHigh : sdo::kAbortLengthLow;
  const std::uint32_t v = le(d, n);
  if (is_rpdo_comm(index) || is_tpdo_comm(index)) {
    const std::uint32_t cob = get(index, 1);
    if (sub == 1) {
      if ((v & 0x20000000u) != 0 || (v & 0x1FFFF800u) != 0) return sdo::kAbortRange;  // 11-bit only
      const bool both_valid = (cob & kPdoInvalid) == 0 && (v & kPdoInvalid) == 0;
      if (both_valid && (cob & 0x7FF) != (v & 0x7FF)) return sdo::kAbortRange;  // change only when invalid
    }
    if (sub == 2) {
      const bool ok = is_rpdo_comm(index) ? (v <= 240 || v >= 0xFE) : ((v >= 1 && v <= 240) || v >= 0xFE);
      if (!ok) return sdo::kAbortRange;
    }
  }
  if (is_mapping(index)) {
    const auto comm = static_cast<std::uint16_t>(index - 0x200);
    if ((get(comm, 1) & kPdoInvalid) == 0) return sdo::kAbortIncompatible;  // PDO must be invalid
    if (sub == 0) {
      if (v > 4) return sdo::kAbortRange;
      if (const std::uint32_t c = check_mapping(index, static_cast<std::uint8_t>(v)); c != 0) return c;
    } else {
      if (get(index, 0) != 0) return sdo::kAbortIncompatible;  // sub0 = 0 first
      const Entry* m = find(static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>(v >> 8));
      if (m == nullptr) return sdo::kAbortNoObject;
      if (!m->mappable || (v & 0xFF) != 8u * m->size) return sdo::kAbortNotMappable;
      if (index < 0x1A00 && m->access == kRo) return sdo::kAbortNotMappable;
    }
  }
  if (index == kModes && v != static_cast<std::uint8_t>(kModeProfilePosition) && v != static_cast<std::uint8_t>(kModeHoming))
    return sdo::kAbortRange;
  if (index == kHomingMethod && v != static_cast<std::uint8_t>(kHomingOpenEndStop) && v != 37) return sdo::kAbortRange;
  if (index == kMaxTorque && v > 1000) return sdo::kAbortRange;
  e->value = v;
  if (index == 0x2100) inject(v);
  if (index == kHeartbeatTime) next_heartbeat_ = last_ + static_cast<TimeNs>(v) * 1'000'000;
  if (index == kModes) set(kModesDisplay, 0, v);
  if (index == kControlword) controlword(static_cast<std::uint16_t>(v));
  return 0;
}

void GripperNodeSim::on_sdo(const CanFrame& f) noexcept {
  if (sdo_mute_) return;
  ++sdo_requests_;
  if (f.remote || f.dlc != 8) {
    ++refused_;
    return;
  }
  const std::uint8_t b = f.data[0];
  const std::uint8_t cs = sdo::ccs(f);
  const std::uint16_t index = sdo::index_of(f);
  const std::uint8_t sub = sdo::sub_of(f);
  const std::uint32_t tx = cob_sdo_tx(cfg_.node);
  if (cs == sdo::kCsAbort) {
    sdo_ = Sdo::Idle;
    return;
  }
  if (forced_abort_ != 0) {
    const std::uint32_t code = forced_abort_;
    forced_abort_ = 0;
    return sdo_abort(cs == sdo::kCcsInitiateDownload || cs == sdo::kCcsInitiateUpload ? index : sdo_index_,
                     cs == sdo::kCcsInitiateDownload || cs == sdo::kCcsInitiateUpload ? sub : sdo_sub_, code);
  }
  switch (cs) {
    case sdo::kCcsInitiateDownload: {
      sdo_ = Sdo::Idle;
      const bool e = (b >> 1) & 1;
      const bool s = b & 1;
      if (e) {
        const Entry* en = find(index, sub);
        const std::size_t n = s ? 4 - ((b >> 2) & 3) : (en != nullptr && en->size != 0 ? en->size : 4);
        if (const std::uint32_t code = write(index, sub, &f.data[4], n); code != 0) return sdo_abort(index, sub, code);
        return send(sdo::frame(tx, 0x60, index, sub, 0));
      }
      const Entry* en = find(index, sub);
      if (en == nullptr) return sdo_abort(index, sub, find(index, 0) == nullptr ? sdo::kAbortNoObject : sdo::kAbortNoSubindex);
      if (en->access == kRo) return sdo_abort(index, sub, sdo::kAbortReadOnly);
      sdo_size_ = s ? get_u32(&f.data[4]) : 0;
      if (sdo_size_ > kDomainSize) return sdo_abort(index, sub, sdo::kAbortLengthHigh);
      sdo_ = Sdo::Download;
      sdo_index_ = index;
      sdo_sub_ = sub;
      sdo_offset_ = 0;
      sdo_toggle_ = 0;
      return send(sdo::frame(tx, 0x60, index, sub, 0));
    }
    case sdo::kCcsDownloadSegment: {
      if (sdo_ != Sdo::Download) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortCommand);
      if (((b >> 4) & 1) != sdo_toggle_) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortToggle);
      const std::size_t n = 7 - ((b >> 1) & 7);
      if (sdo_offset_ + n > kDomainSize) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortLengthHigh);
      for (std::size_t k = 0; k < n; ++k) sdo_buf_[sdo_offset_ + k] = f.data[1 + k];
      sdo_offset_ += n;
      const std::uint8_t t = sdo_toggle_;
      sdo_toggle_ ^= 1;
      if (b & 1) {
        sdo_ = Sdo::Idle;
        if (sdo_size_ != 0 && sdo_size_ != sdo_offset_) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortLength);
        if (const std::uint32_t code = write(sdo_index_, sdo_sub_, sdo_buf_.data(), sdo_offset_); code != 0)
          return sdo_abort(sdo_index_, sdo_sub_, code);
      }
      CanFrame r = make_frame(tx, 8);
      r.data[0] = static_cast<std::uint8_t>(0x20 | (t << 4));
      return send(r);
    }
    case sdo::kCcsInitiateUpload: {
      sdo_ = Sdo::Idle;
      const Entry* en = find(index, sub);
      if (en == nullptr) return sdo_abort(index, sub, find(index, 0) == nullptr ? sdo::kAbortNoObject : sdo::kAbortNoSubindex);
      if (en->size != 0) return send(sdo::frame(tx, sdo::expedited_upload_cmd(en->size), index, sub, en->value));
      std::size_t n = 0;
      if (index == kDeviceName) {
        while (cfg_.name != nullptr && cfg_.name[n] != '\0' && n < kDomainSize) {
          sdo_buf_[n] = static_cast<std::uint8_t>(cfg_.name[n]);
          ++n;
        }
      } else {
        for (; n < domain_size_; ++n) sdo_buf_[n] = domain_[n];
      }
      if (n <= 4 && n > 0) {
        return send(sdo::frame(tx, sdo::expedited_upload_cmd(n), index, sub, le(sdo_buf_.data(), n)));
      }
      sdo_ = Sdo::Upload;
      sdo_index_ = index;
      sdo_sub_ = sub;
      sdo_size_ = n;
      sdo_offset_ = 0;
      sdo_toggle_ = 0;
      return send(sdo::frame(tx, 0x41, index, sub, static_cast<std::uint32_t>(n)));
    }
    case sdo::kCcsUploadSegment: {
      if (sdo_ != Sdo::Upload) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortCommand);
      if (((b >> 4) & 1) != sdo_toggle_) return sdo_abort(sdo_index_, sdo_sub_, sdo::kAbortToggle);
      const std::size_t left = sdo_size_ - sdo_offset_;
      const std::size_t n = left < 7 ? left : 7;
      const bool last = sdo_offset_ + n == sdo_size_;
      CanFrame r = make_frame(tx, 8);
      r.data[0] = static_cast<std::uint8_t>((static_cast<unsigned>(sdo_toggle_) << 4) | ((7u - static_cast<unsigned>(n)) << 1) |
                                            (last ? 1u : 0u));
      for (std::size_t k = 0; k < n; ++k) r.data[1 + k] = sdo_buf_[sdo_offset_ + k];
      sdo_offset_ += n;
      sdo_toggle_ ^= 1;
      if (last) sdo_ = Sdo::Idle;
      return send(r);
    }
    default: return sdo_abort(index, sub, sdo::kAbortCommand);  // block transfers: not supported
  }
}

// ---- CiA 402 ----

void GripperNodeSim::send_emcy(std::uint16_t code, std::uint8_t reg, std::uint8_t m0) noexcept {
  if (nmt_ == NmtState::Stopped) return;
  Emcy e{};
  e.code = code;
  e.error_register = reg;
  e.manufacturer[0] = m0;
  ++emcy_sent_;
  send(encode_emcy(cfg_.node, e));
}

void GripperNodeSim::go_fault(std::uint16_t code) noexcept {
  set(kErrorCode, 0, code);
  const std::uint8_t reg = static_cast<std::uint8_t>(0x01 | ((code & 0xF000) == 0x2000 ? 0x02 : 0) |
                                                     ((code & 0xFF00) == 0xFF00 ? 0x80 : 0));
  set(kErrorRegister, 0, reg);
  send_emcy(code, reg);
  state_ = State::Fault;
  moving_ = homing_ = false;
  goal_ = opening_;
  update_status();
}

void GripperNodeSim::inject_fault(std::uint16_t code) noexcept { go_fault(code == 0 ? 0xFF01 : code); }

void GripperNodeSim::inject(std::uint32_t what) noexcept {
  switch (what) {
    case kInjectClear:
      heartbeat_on_ = true;
      babble_ = 0;
      refuse_commands_ = false;
      following_forced_ = false;
      break;
    case kInjectHeartbeatStop: heartbeat_on_ = false; break;
    case kInjectDriveFault: inject_fault(0x2310); break;
    case kInjectSdoAbort: forced_abort_ = sdo::kAbortDeviceState; break;
    case kInjectFollowingError: following_forced_ = true; break;
    case kInjectBabble: babble(2, rng_ | 0x9E37); break;
    case kInjectRefuse: refuse_commands_ = true; break;
    default: break;
  }
}

void GripperNodeSim::controlword(std::uint16_t cw) noexcept {
  if (refuse_commands_) return;
  const std::uint16_t prev = cw_;
  cw_ = cw;
  if (state_ == State::Fault) {
    if ((prev & kCwFaultReset) == 0 && (cw & kCwFaultReset) != 0) {
      state_ = State::SwitchOnDisabled;
      set(kErrorCode, 0, 0);
      set(kErrorRegister, 0, 0);
      following_forced_ = following_error_ = false;
      send_emcy(0x0000, 0);  // error reset
    }
    return;
  }
  const Command c = decode_command(cw);
  const State before = state_;
  switch (state_) {
    case State::NotReadyToSwitchOn:
    case State::SwitchOnDisabled:
      if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;
      break;
    case State::ReadyToSwitchOn:
      if (c == Command::SwitchOn) state_ = State::SwitchedOn;
      else if (c == Command::DisableVoltage || c == Command::QuickStop) state_ = State::SwitchOnDisabled;
      break;
    case State::SwitchedOn:
      if (c == Command::EnableOperation) state_ = State::OperationEnabled;
      else if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;
      else if (c == Command::DisableVoltage || c == Command::QuickStop) state_ = State::SwitchOnDisabled;
      break;
    case State::OperationEnabled:
      if (c == Command::SwitchOn) state_ = State::SwitchedOn;
      else if (c == Command::Shutdown) state_ = State::ReadyToSwitchOn;
      else if (c == Command::DisableVoltage) state_ = State::SwitchOnDisabled;
      else if (c == Command::QuickStop) state_ = State::QuickStopActive;
      break;
    case State::QuickStopActive:
      if (c == Command::EnableOperation) state_ = State::OperationEnabled;
      else if (c == Command::DisableVoltage) state_ = State::SwitchOnDisabled;
      break;
    default: break;
  }
  if (state_ != State::OperationEnabled) {
    if (before == State::OperationEnabled) {
      moving_ = homing_ = false;
      goal_ = opening_;
    }
    return;
  }
  const bool edge = (prev & kCwNewSetPoint) == 0 && (cw & kCwNewSetPoint) != 0;
  const auto mode = static_cast<std::int8_t>(get(kModes));
  if (mode == kModeHoming) {
    if (edge && !homing_) {
      homing_ = true;
      homed_ = false;
      moving_ = true;
      target_reached_ = false;
      goal_ = stroke_counts_;
      speed_ = get(kHomingSpeeds, 1);
      residual_ = 0;
    }
    return;
  }
  if (mode != kModeProfilePosition) return;
  if ((cw & kCwHalt) != 0) {
    goal_ = opening_;
    moving_ = false;
    target_reached_ = true;
  } else if (edge) {
    std::int64_t g = opening_of(static_cast<std::int32_t>(get(kTargetPosition)));
    goal_ = g < 0 ? 0 : (g > stroke_counts_ ? stroke_counts_ : g);
    const std::uint32_t vmax = get(kMaxProfileVelocity);
    const std::uint32_t v = get(kProfileVelocity);
    speed_ = v < vmax ? v : vmax;
    residual_ = 0;
    moving_ = goal_ != opening_;
    target_reached_ = !moving_;
    set_point_ack_ = true;
    following_error_ = false;
    if (goal_ >= opening_) blocked_ = false;
    blocked_time_ = 0;
  }
  if ((cw & kCwNewSetPoint) == 0) set_point_ack_ = false;
}

void GripperNodeSim::advance(TimeNs dt) noexcept {
  if (has_object_ && !object_fits_ && opening_ >= object_) object_fits_ = true;
  if (state_ != State::OperationEnabled) return;
  if (blocked_) {
    blocked_time_ += dt;
    const std::int64_t err = object_ - goal_;
    if (err > static_cast<std::int64_t>(get(kFollowingWindow)) &&
        blocked_time_ > static_cast<TimeNs>(get(kFollowingTimeout)) * 1'000'000)
      following_error_ = true;
  }
  if (following_forced_ && moving_ && !homing_) following_error_ = true;
  if (!moving_ || speed_ <= 0) return;
  residual_ += speed_ * dt;
  const std::int64_t d = residual_ / 1'000'000'000;
  residual_ %= 1'000'000'000;
  if (goal_ > opening_) {
    opening_ = opening_ + d > goal_ ? goal_ : opening_ + d;
    blocked_ = false;
  } else {
    std::int64_t next = opening_ - d < goal_ ? goal_ : opening_ - d;
    if (has_object_ && object_fits_ && next <= object_ && goal_ < object_) {
      next = object_;
      if (!blocked_) blocked_time_ = 0;
      blocked_ = true;
      moving_ = false;  // the fingers stand on the object; the position loop keeps pushing
    }
    opening_ = next;
  }
  if (opening_ == goal_) {
    moving_ = false;
    target_reached_ = true;
    if (homing_) {
      homing_ = false;
      homed_ = true;
    }
  }
}

void GripperNodeSim::update_status() noexcept {
  const bool homing_mode = static_cast<std::int8_t>(get(kModes)) == kModeHoming;
  std::uint16_t sw = static_cast<std::uint16_t>(encode_state(state_) | kSwRemote);
  if (homing_mode) {
    if (!homing_ && homed_) sw = static_cast<std::uint16_t>(sw | kSwSetPointAck | kSwTargetReached);
  } else {
    if (target_reached_ && !blocked_) sw = static_cast<std::uint16_t>(sw | kSwTargetReached);
    if (set_point_ack_) sw = static_cast<std::uint16_t>(sw | kSwSetPointAck);
    if (following_error_) sw = static_cast<std::uint16_t>(sw | kSwFollowingError);
  }
  if (blocked_) sw = static_cast<std::uint16_t>(sw | kSwInternalLimit);
  sw_ = sw;
  set(kStatusword, 0, sw);
  const std::int64_t pos = cfg_.closing_positive ? stroke_counts_ - opening_ : opening_;
  set(kPositionActual, 0, static_cast<std::uint32_t>(static_cast<std::int32_t>(pos + (homed_ ? 0 : cfg_.unhomed_offset))));
  const std::uint32_t pm = get(kMaxTorque) > 1000 ? 1000 : get(kMaxTorque);
  set(kTorqueActual, 0, blocked_ ? pm : 0);
}

// ---- babbling ----

std::uint64_t GripperNodeSim::next_random() noexcept {
  rng_ ^= rng_ << 13;
  rng_ ^= rng_ >> 7;
  rng_ ^= rng_ << 17;
  return rng_;
}

void GripperNodeSim::do_babble() noexcept {
  const std::uint8_t n = cfg_.node;
  for (std::uint32_t k = 0; k < babble_; ++k) {
    const std::uint64_t r = next_random();
    CanFrame f{};
    const auto dlc_not = [&](std::uint8_t bad) { return static_cast<std::uint8_t>((bad + 1 + (r >> 20) % 8) % 9); };
    switch (r % 7) {
      case 0: f = make_frame(cob_sdo_tx(n), dlc_not(8)); break;   // SDO answer, DLC != 8
      case 1:
        f = make_frame(cob_heartbeat(n), 1);
        f.data[0] = static_cast<std::uint8_t>(0x01 + (r >> 24) % 3);  // undefined NMT state
        break;
      case 2: f = make_frame(cob_emcy(n), dlc_not(8)); break;
      case 3: f = make_frame(cob_tpdo(1, n), dlc_not(8)); break;
      case 4:
        f = make_frame(static_cast<std::uint32_t>((r >> 8) & CanFrame::kMaxExtendedId), 8);
        f.extended = true;
        break;
      case 5:
        f = make_frame(cob_tpdo(1, n), 8);
        f.remote = true;
        break;
      default: {
        std::uint32_t id = 0x081 + static_cast<std::uint32_t>((r >> 8) % (0x7FF - 0x081));
        if ((id & 0x7F) == n) id ^= 0x01;
        f = make_frame(id, static_cast<std::uint8_t>((r >> 32) % 9));
        break;
      }
    }
    if (!f.remote)
      for (std::size_t b = 0; b < f.dlc; ++b) f.data[b] = static_cast<std::uint8_t>(next_random());
    if (f.id == cob_heartbeat(n)) f.data[0] = static_cast<std::uint8_t>(0x01 + (r >> 24) % 3);  // never a real state
    send(f);
  }
}

}  // namespace lieact::hal::canopen
