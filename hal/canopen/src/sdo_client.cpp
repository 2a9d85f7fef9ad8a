#include <lieact/hal/canopen/sdo_client.hpp>

namespace lieact::hal::canopen {

HalStatus SdoClient::send(const CanFrame& f, TimeNs now) noexcept {
  if (bus_ == nullptr) return HalStatus::NotStarted;
  deadline_ = now + timeout_;
  return bus_->send(f);
}

void SdoClient::finish(HalStatus s, std::uint32_t code, bool server) noexcept {
  out_.status = s;
  out_.abort_code = code;
  out_.server_abort = server;
  out_.size = offset_;
  state_ = s == HalStatus::Ok ? SdoState::Done : SdoState::Failed;
}

void SdoClient::client_abort(std::uint32_t code, HalStatus s, TimeNs now) noexcept {
  (void)send(sdo::abort_frame(cob_sdo_rx(node_), out_.index, out_.sub, code), now);
  finish(s, code, false);
}

HalStatus SdoClient::initiate(std::uint16_t index, std::uint8_t sub, Phase p, const CanFrame& f,
                              TimeNs now) noexcept {
  out_ = SdoOutcome{};
  out_.index = index;
  out_.sub = sub;
  offset_ = 0;
  toggle_ = 0;
  phase_ = p;
  const HalStatus s = send(f, now);
  if (s != HalStatus::Ok) {
    finish(s, 0, false);
    return s;
  }
  state_ = SdoState::Busy;
  return s;
}

HalStatus SdoClient::download(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t n,
                              TimeNs now, bool segmented) noexcept {
  if (busy() || data == nullptr || n == 0) return HalStatus::BadArgument;
  tx_ = data;
  total_ = n;
  expedited_ = n <= 4 && !segmented;
  CanFrame f{};
  if (expedited_) {
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint32_t>(data[k]) << (8 * k);
    f = sdo::frame(cob_sdo_rx(node_), sdo::expedited_download_cmd(n), index, sub, v);
  } else {
    f = sdo::frame(cob_sdo_rx(node_), 0x21, index, sub, static_cast<std::uint32_t>(n));  // size indicated
  }
  return initiate(index, sub, Phase::InitDownload, f, now);
}

HalStatus SdoClient::download_value(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::size_t n,
                                    TimeNs now) noexcept {
  if (n != 1 && n != 2 && n != 4) return HalStatus::BadArgument;
  put_u32(scratch_, value);
  return download(index, sub, scratch_, n, now);
}

HalStatus SdoClient::upload(std::uint16_t index, std::uint8_t sub, std::uint8_t* buf, std::size_t cap,
                            TimeNs now) noexcept {
  if (busy() || buf == nullptr || cap == 0) return HalStatus::BadArgument;
  rx_ = buf;
  cap_ = cap;
  total_ = 0;
  size_known_ = false;
  return initiate(index, sub, Phase::InitUpload, sdo::frame(cob_sdo_rx(node_), 0x40, index, sub, 0), now);
}

std::uint32_t SdoClient::value() const noexcept {
  std::uint32_t v = 0;
  if (rx_ == nullptr) return 0;
  for (std::size_t k = 0; k < out_.size && k < 4; ++k) v |= static_cast<std::uint32_t>(rx_[k]) << (8 * k);
  return v;
}

HalStatus SdoClient::send_segment(TimeNs now) noexcept {
  const std::size_t left = total_ - offset_;
  seg_len_ = left < 7 ? left : 7;
  last_sent_ = offset_ + seg_len_ == total_;
  CanFrame f = make_frame(cob_sdo_rx(node_), 8);
  f.data[0] = static_cast<std::uint8_t>((static_cast<unsigned>(toggle_) << 4) | ((7u - static_cast<unsigned>(seg_len_)) << 1) |
                                        (last_sent_ ? 1u : 0u));
  for (std::size_t k = 0; k < seg_len_; ++k) f.data[1 + k] = tx_[offset_ + k];
  return send(f, now);
}

bool SdoClient::on_frame(const CanFrame& f, TimeNs now) noexcept {
  if (f.extended || f.id != cob_sdo_tx(node_)) return false;
  const FrameError shape = sdo::check(f, cob_sdo_tx(node_));
  if (shape != FrameError::None) {
    last_error_ = shape;
    ++refused_;
    return true;
  }
  if (!busy()) {  // an answer nobody asked for (late, duplicated, babbling)
    last_error_ = FrameError::BadCommand;
    ++refused_;
    return true;
  }
  const std::uint8_t b = f.data[0];
  const std::uint8_t cs = sdo::ccs(f);
  if (cs == sdo::kCsAbort) {
    finish(HalStatus::Fault, get_u32(&f.data[4]), true);
    return true;
  }
  const bool initiate = phase_ == Phase::InitDownload || phase_ == Phase::InitUpload;
  if (initiate && (sdo::index_of(f) != out_.index || sdo::sub_of(f) != out_.sub)) {
    last_error_ = FrameError::BadValue;
    ++refused_;
    client_abort(sdo::kAbortGeneral, HalStatus::BadArgument, now);
    return true;
  }
  switch (phase_) {
    case Phase::InitDownload:
      if (cs != sdo::kScsInitiateDownload) break;
      if (expedited_) {
        offset_ = total_;
        finish(HalStatus::Ok, 0, false);
        return true;
      }
      phase_ = Phase::DownloadSegment;
      if (const HalStatus s = send_segment(now); s != HalStatus::Ok) finish(s, 0, false);
      return true;
    case Phase::DownloadSegment:
      if (cs != sdo::kScsDownloadSegment) break;
      if (((b >> 4) & 1) != toggle_) {
        last_error_ = FrameError::BadValue;
        ++refused_;
        client_abort(sdo::kAbortToggle, HalStatus::BadArgument, now);
        return true;
      }
      offset_ += seg_len_;
      if (last_sent_) {
        finish(HalStatus::Ok, 0, false);
        return true;
      }
      toggle_ ^= 1;
      if (const HalStatus s = send_segment(now); s != HalStatus::Ok) finish(s, 0, false);
      return true;
    case Phase::InitUpload: {
      if (cs != sdo::kScsInitiateUpload) break;
      const bool e = (b >> 1) & 1;
      const bool s = b & 1;
      if (e) {
        const std::size_t n = s ? 4 - ((b >> 2) & 3) : 4;
        if (n > cap_) {
          client_abort(sdo::kAbortOutOfMemory, HalStatus::BadArgument, now);
          return true;
        }
        for (std::size_t k = 0; k < n; ++k) rx_[k] = f.data[4 + k];
        offset_ = n;
        finish(HalStatus::Ok, 0, false);
        return true;
      }
      if (s) {
        total_ = get_u32(&f.data[4]);
        size_known_ = true;
        if (total_ > cap_) {
          client_abort(sdo::kAbortOutOfMemory, HalStatus::BadArgument, now);
          return true;
        }
      }
      phase_ = Phase::UploadSegment;
      if (const HalStatus st = send(sdo::frame(cob_sdo_rx(node_), 0x60, 0, 0, 0), now); st != HalStatus::Ok)
        finish(st, 0, false);
      return true;
    }
    case Phase::UploadSegment: {
      if (cs != sdo::kScsUploadSegment) break;
      if (((b >> 4) & 1) != toggle_) {
        last_error_ = FrameError::BadValue;
        ++refused_;
        client_abort(sdo::kAbortToggle, HalStatus::BadArgument, now);
        return true;
      }
      const std::size_t n = 7 - ((b >> 1) & 7);
      const bool last = b & 1;
      if (offset_ + n > cap_ || (size_known_ && offset_ + n > total_)) {
        client_abort(sdo::kAbortOutOfMemory, HalStatus::BadArgument, now);
        return true;
      }
      for (std::size_t k = 0; k < n; ++k) rx_[offset_ + k] = f.data[1 + k];
      offset_ += n;
      if (last) {
        if (size_known_ && offset_ != total_) client_abort(sdo::kAbortLength, HalStatus::BadArgument, now);
        else finish(HalStatus::Ok, 0, false);
        return true;
      }
      toggle_ ^= 1;
      if (const HalStatus st = send(sdo::frame(cob_sdo_rx(node_), static_cast<std::uint8_t>(0x60 | (toggle_ << 4)), 0, 0, 0), now);
          st != HalStatus::Ok)
        finish(st, 0, false);  // bytes 1..7 of a segment request are reserved (0)
      return true;
    }
  }
  // A server command specifier that does not fit the phase.
  last_error_ = FrameError::BadCommand;
  ++refused_;
  client_abort(sdo::kAbortCommand, HalStatus::BadArgument, now);
  return true;
}

void SdoClient::tick(TimeNs now) noexcept {
  if (busy() && now >= deadline_) client_abort(sdo::kAbortTimeout, HalStatus::Timeout, now);
}

}  // namespace lieact::hal::canopen
