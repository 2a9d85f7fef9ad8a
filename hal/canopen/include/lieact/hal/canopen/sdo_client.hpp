#pragma once
// SDO client (CiA 301 7.2.4.3): expedited and segmented upload/download to one server, one
// transfer at a time, with a response timeout and abort codes in both directions. The caller
// owns the data buffer (it must outlive the transfer). Allocation-free, exception-free.
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/canopen/frames.hpp>

namespace lieact::hal::canopen {

enum class SdoState : std::uint8_t { Idle = 0, Busy, Done, Failed };

/// How a finished transfer ended. status: Ok; Fault (the server aborted: abort_code);
/// Timeout (no answer within the timeout: the client sent abort 0x05040000); BadArgument
/// (the client aborted a malformed / unexpected answer or a too-large upload: abort_code
/// says which); LinkDown / IoError / WouldBlock (a request could not be sent).
struct SdoOutcome {
  HalStatus status = HalStatus::Ok;
  std::uint32_t abort_code = 0;
  bool server_abort = false;
  std::size_t size = 0;  ///< bytes transferred
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
};

class SdoClient {
 public:
  /// Frames go to `bus` for server `node` (1..127).
  void attach(CanBus* bus, std::uint8_t node, TimeNs timeout) noexcept {
    bus_ = bus;
    node_ = node;
    timeout_ = timeout;
    state_ = SdoState::Idle;
  }
  SdoState state() const noexcept { return state_; }
  bool busy() const noexcept { return state_ == SdoState::Busy; }
  const SdoOutcome& outcome() const noexcept { return out_; }
  /// Forget a finished transfer (Done/Failed -> Idle). A busy transfer is not touched.
  void clear() noexcept {
    if (state_ != SdoState::Busy) state_ = SdoState::Idle;
  }
  /// Drop any transfer without a frame (the bus or the node went away).
  void cancel() noexcept { state_ = SdoState::Idle; }

  /// Writes n bytes (1..4 expedited unless `segmented`; > 4 always segmented).
  /// BadArgument: busy, n == 0, null data. Otherwise the send status of the first frame.
  HalStatus download(std::uint16_t index, std::uint8_t sub, const std::uint8_t* data, std::size_t n,
                     TimeNs now, bool segmented = false) noexcept;
  /// Convenience: little-endian value of n (1, 2, 4) bytes, expedited.
  HalStatus download_value(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::size_t n,
                           TimeNs now) noexcept;
  /// Reads into buf (capacity cap >= 1). The answer decides expedited or segmented.
  HalStatus upload(std::uint16_t index, std::uint8_t sub, std::uint8_t* buf, std::size_t cap, TimeNs now) noexcept;
  /// Value of a finished upload of up to 4 bytes, little-endian, zero-extended.
  std::uint32_t value() const noexcept;

  /// Offers a received frame. Returns true when it was on this server's SDO response
  /// identifier (consumed, even when refused: refused() counts it, last_error() says why).
  bool on_frame(const CanFrame& f, TimeNs now) noexcept;
  /// Ends a busy transfer whose answer is overdue (sends abort 0x05040000).
  void tick(TimeNs now) noexcept;

  FrameError last_error() const noexcept { return last_error_; }
  std::uint32_t refused() const noexcept { return refused_; }

 private:
  enum class Phase : std::uint8_t { InitDownload, DownloadSegment, InitUpload, UploadSegment };
  HalStatus send(const CanFrame& f, TimeNs now) noexcept;
  /// Starts a transfer of (index, sub) in phase p with its initiate request f: on a send
  /// failure the transfer ends at once (Failed, that status), else it is Busy.
  HalStatus initiate(std::uint16_t index, std::uint8_t sub, Phase p, const CanFrame& f, TimeNs now) noexcept;
  HalStatus send_segment(TimeNs now) noexcept;
  void finish(HalStatus s, std::uint32_t code, bool server) noexcept;
  void client_abort(std::uint32_t code, HalStatus s, TimeNs now) noexcept;

  CanBus* bus_ = nullptr;
  std::uint8_t node_ = 1;
  TimeNs timeout_ = 100'000'000;
  SdoState state_ = SdoState::Idle;
  Phase phase_ = Phase::InitDownload;
  bool expedited_ = false;
  bool last_sent_ = false;
  std::uint8_t toggle_ = 0;
  const std::uint8_t* tx_ = nullptr;
  std::uint8_t* rx_ = nullptr;
  std::size_t cap_ = 0;
  std::size_t total_ = 0;     ///< download size / indicated upload size (0 = not indicated)
  bool size_known_ = false;
  std::size_t offset_ = 0;
  std::size_t seg_len_ = 0;   ///< bytes in the segment in flight
  std::uint8_t scratch_[4]{};
  TimeNs deadline_ = 0;
  SdoOutcome out_{};
  FrameError last_error_ = FrameError::None;
  std::uint32_t refused_ = 0;
};

}  // namespace lieact::hal::canopen
