#include <lieact/hal/posix/serial.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

namespace lieact::hal {

namespace {
speed_t speed_for(std::uint32_t baud) noexcept {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return B0;
  }
}
bool make_raw(int fd, std::uint32_t baud) noexcept {
  termios t{};
  if (tcgetattr(fd, &t) != 0) return false;
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t s = speed_for(baud);
  if (s != B0) {
    cfsetispeed(&t, s);
    cfsetospeed(&t, s);
  }
  return tcsetattr(fd, TCSANOW, &t) == 0;
}
}  // namespace

FdSerialPort::~FdSerialPort() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

int FdSerialPort::open_path(const char* path) noexcept {
  if (path == nullptr || path[0] == '\0') return -1;
  return ::open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
}

HalStatus FdSerialPort::start(std::uint32_t baud) noexcept {
  if (running_) return HalStatus::AlreadyStarted;
  if (baud == 0) return HalStatus::BadArgument;
  if (fd_ < 0) return HalStatus::IoError;
  const int flags = fcntl(fd_, F_GETFL);
  if (flags < 0 || fcntl(fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  if (isatty(fd_) && !make_raw(fd_, baud)) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  running_ = true;
  return HalStatus::Ok;
}

void FdSerialPort::stop() noexcept {
  if (running_ && fd_ >= 0 && isatty(fd_)) tcflush(fd_, TCIFLUSH);
  running_ = false;
}

HalStatus FdSerialPort::write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept {
  written = 0;
  if (!running_) return HalStatus::NotStarted;
  if (n == 0) return HalStatus::Ok;
  if (data == nullptr) return HalStatus::BadArgument;
  while (written < n) {
    const ssize_t r = ::write(fd_, data + written, n - written);
    if (r > 0) {
      written += static_cast<std::size_t>(r);
      continue;
    }
    if (r < 0 && errno == EINTR) continue;
    if (r == 0 || errno == EAGAIN || errno == EWOULDBLOCK) break;
    errno_ = errno;
    counters_.tx_bytes += static_cast<std::uint32_t>(written);
    return HalStatus::IoError;
  }
  counters_.tx_bytes += static_cast<std::uint32_t>(written);
  return written == n ? HalStatus::Ok : HalStatus::WouldBlock;
}

HalStatus FdSerialPort::read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept {
  got = 0;
  if (!running_) return HalStatus::NotStarted;
  if (cap == 0) return HalStatus::WouldBlock;
  if (buf == nullptr) return HalStatus::BadArgument;
  for (;;) {
    const ssize_t r = ::read(fd_, buf, cap);
    if (r > 0) {
      got = static_cast<std::size_t>(r);
      counters_.rx_bytes += static_cast<std::uint32_t>(got);
      return HalStatus::Ok;
    }
    if (r == 0) return HalStatus::WouldBlock;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return HalStatus::WouldBlock;
    errno_ = errno;
    return HalStatus::IoError;
  }
}

PtySerialPort::PtySerialPort() noexcept : FdSerialPort(-1, true) {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0) {
    errno_ = errno;
    return;
  }
  if (grantpt(fd) != 0 || unlockpt(fd) != 0 || ptsname_r(fd, slave_, sizeof slave_) != 0 ||
      fcntl(fd, F_SETFD, FD_CLOEXEC) != 0 || !make_raw(fd, 115200)) {
    errno_ = errno;
    ::close(fd);
    slave_[0] = '\0';
    return;
  }
  fd_ = fd;
}

}  // namespace lieact::hal
