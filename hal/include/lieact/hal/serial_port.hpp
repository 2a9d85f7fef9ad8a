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

}  // namespace lieact::hal
