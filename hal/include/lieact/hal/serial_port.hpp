#pragma once
// SerialPort: a byte stream (UART, pseudo-terminal). Framing is the caller's (wire/cobs.hpp).
#include <cstddef>
#include <cstdint>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

struct SerialCounters {
  std::uint32_t rx_bytes = 0;
  std::uint32_t tx_bytes = 0;
  std::uint32_t rx_overflow = 0;  ///< bytes dropped because the receive buffer was full
  /// Frames a layer inside the port refused before they reached the caller (the wire v2
  /// SessionPort: raw v1, forged, replayed, reordered, broken framing); 0 for a plain port.
  std::uint32_t rx_refused = 0;
};

/// Contract
/// - start(baud): Ok, AlreadyStarted, BadArgument (baud 0), IoError. stop(): always succeeds.
/// - write(data, n, written): never blocks; queues as many bytes as fit, sets `written`; Ok when
///   all n were queued, WouldBlock when fewer (possibly 0) were; NotStarted. Control task only.
/// - read(buf, cap, got): never blocks; copies up to cap received bytes in order; Ok when
///   got > 0, WouldBlock when none; Overflow once after received bytes were dropped (got may be
///   > 0: the bytes returned follow the gap); NotStarted. Control task only; a board's receive
///   ISR feeds the buffer behind read().
class SerialPort {
 public:
  virtual HalStatus start(std::uint32_t baud) noexcept = 0;
  virtual void stop() noexcept = 0;
  virtual RunState run_state() const noexcept = 0;
  virtual HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept = 0;
  virtual HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept = 0;
  virtual SerialCounters counters() const noexcept = 0;

 protected:
  SerialPort() = default;
  SerialPort(const SerialPort&) = default;
  SerialPort& operator=(const SerialPort&) = default;
  ~SerialPort() = default;
};

/// Writes one delimited frame (wire::cobs_frame) whole, or reports it cut short: a frame cut
/// short by a full transmit buffer is ended with a delimiter so the peer drops the fragment
/// instead of merging it into the next frame. True if all of it was written.
inline bool write_frame(SerialPort& port, const std::uint8_t* frame, std::size_t n) noexcept {
  std::size_t written = 0;
  const HalStatus s = port.write(frame, n, written);
  if (s == HalStatus::Ok && written == n) return true;
  if (written > 0 && written < n) {
    const std::uint8_t zero = 0;
    std::size_t w2 = 0;
    static_cast<void>(port.write(&zero, 1, w2));
  }
  return false;
}

}  // namespace lieact::hal
