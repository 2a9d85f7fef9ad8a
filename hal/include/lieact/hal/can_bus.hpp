#pragma once
// CanBus: classic CAN 2.0 frames (11- and 29-bit identifiers, up to 8 data bytes).
#include <array>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

struct CanFrame {
  static constexpr std::uint32_t kMaxStandardId = 0x7FFu;
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFFu;
  std::uint32_t id = 0;
  bool extended = false;  ///< 29-bit identifier
  bool remote = false;    ///< remote transmission request (no data)
  std::uint8_t dlc = 0;   ///< 0..8
  std::array<std::uint8_t, 8> data{};
  TimeNs time = 0;        ///< receive time stamp (backend clock); ignored on send

  constexpr bool valid() const noexcept {
    return dlc <= 8 && id <= (extended ? kMaxExtendedId : kMaxStandardId);
  }
};

enum class BusState : std::uint8_t { Stopped = 0, Active = 1, Passive = 2, BusOff = 3 };

struct CanCounters {
  std::uint32_t sent = 0;
  std::uint32_t received = 0;
  std::uint32_t rx_overflow = 0;  ///< frames dropped because the receive queue was full
  std::uint32_t tx_refused = 0;   ///< send() calls that returned WouldBlock
};

/// Contract
/// - start(bitrate): Ok, AlreadyStarted, BadArgument (bitrate 0 or unsupported), IoError.
///   stop(): always succeeds, idempotent; queued frames are discarded.
/// - send(frame): never blocks; Ok once queued; WouldBlock when the transmit queue is full
///   (counted); BadArgument for !frame.valid(); NotStarted; LinkDown in BusOff.
///   Callable from the control task; not from an ISR.
/// - poll(out): never blocks; Ok with the oldest received frame, WouldBlock when none,
///   Overflow once after frames were dropped (then Ok/WouldBlock again), NotStarted.
/// - state(), counters(): callable any time.
class CanBus {
 public:
  virtual HalStatus start(std::uint32_t bitrate) noexcept = 0;
  virtual void stop() noexcept = 0;
  virtual BusState state() const noexcept = 0;
  virtual HalStatus send(const CanFrame& frame) noexcept = 0;
  virtual HalStatus poll(CanFrame& out) noexcept = 0;
  virtual CanCounters counters() const noexcept = 0;

 protected:
  CanBus() = default;
  CanBus(const CanBus&) = default;
  CanBus& operator=(const CanBus&) = default;
  ~CanBus() = default;
};

}  // namespace lieact::hal
