#pragma once
// SerialPort on POSIX file descriptors: FdSerialPort for an open fd (a UART device, the slave
// side of a pty), PtySerialPort for a pseudo-terminal master created on construction.
#include <cstddef>
#include <cstdint>
#include <lieact/hal/serial_port.hpp>

namespace lieact::hal {

/// A byte stream on a file descriptor. start(baud) puts a terminal into raw mode (no echo,
/// no line editing, 8N1) at `baud` where the OS knows the rate (a pty ignores the rate) and
/// makes the fd non-blocking. stop() drops unread input and keeps the fd open; the destructor
/// closes an owned fd. The kernel applies flow control instead of dropping bytes, so
/// rx_overflow stays 0. read()/write() may also return IoError (e.g. the peer of a pty hung
/// up), which the SerialPort contract leaves to the backend.
class FdSerialPort : public SerialPort {
 public:
  /// Takes fd (may be -1: start() then returns IoError); closes it on destruction if `owns`.
  explicit FdSerialPort(int fd, bool owns = true) noexcept : fd_(fd), owns_(owns) {}
  virtual ~FdSerialPort();
  FdSerialPort(const FdSerialPort&) = delete;
  FdSerialPort& operator=(const FdSerialPort&) = delete;

  /// open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC); -1 on failure.
  static int open_path(const char* path) noexcept;

  HalStatus start(std::uint32_t baud) noexcept override;
  void stop() noexcept override;
  RunState run_state() const noexcept override { return running_ ? RunState::Started : RunState::Stopped; }
  HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept override;
  HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override;
  SerialCounters counters() const noexcept override { return counters_; }

  int fd() const noexcept { return fd_; }
  int last_errno() const noexcept { return errno_; }

 protected:
  int fd_;
  bool owns_;
  bool running_ = false;
  int errno_ = 0;
  SerialCounters counters_{};
};

/// A pseudo-terminal master (posix_openpt, grantpt, unlockpt) in raw mode; a peer opens
/// slave_name() (for instance with FdSerialPort::open_path). The slave's termios is set raw
/// through the master, so bytes pass unchanged in both directions.
class PtySerialPort final : public FdSerialPort {
 public:
  PtySerialPort() noexcept;
  /// Path of the slave device ("/dev/pts/N"), or "" when creating the pty failed.
  const char* slave_name() const noexcept { return slave_; }

 private:
  char slave_[64] = {};
};

}  // namespace lieact::hal
