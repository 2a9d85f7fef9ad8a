// Links of the host streaming library (include/lieact/host/stream/link.hpp).
#include <lieact/host/stream/link.hpp>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace lieact::host::stream {
namespace {

[[noreturn]] void fail(const std::string& what) { throw LinkError(what + ": " + std::strerror(errno)); }

sockaddr_un unix_addr(const std::string& path) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof a.sun_path) throw LinkError("unix socket path too long: " + path);
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  return a;
}

sockaddr_in loopback(int port) {
  if (port <= 0 || port > 65535) throw LinkError("bad port " + std::to_string(port));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

int accept_one(int srv, const std::string& what) {
  const int fd = ::accept(srv, nullptr, nullptr);
  const int e = errno;
  ::close(srv);
  errno = e;
  if (fd < 0) fail("accept " + what);
  return fd;
}

}  // namespace

std::vector<std::uint8_t> cobs_frame(const std::uint8_t* frame, std::size_t n) {
  // A leading delimiter too (as the controller's own sender): whatever noise or fragment came
  // before ends there, so the frame is never merged into it.
  std::vector<std::uint8_t> out(wire::cobs_max_encoded_size(n) + 2);
  const wire::CobsResult r = wire::cobs_frame(frame, n, out.data(), out.size());
  if (!r.ok()) throw LinkError(std::string("cobs encode: ") + wire::to_string(r.error));
  out.resize(r.size);
  return out;
}

void Deframer::feed(const std::uint8_t* data, std::size_t n, const FrameFn& on_frame, const ErrorFn& on_error) {
  for (std::size_t i = 0; i < n; ++i) {
    switch (dec_.feed(data[i])) {
      case decltype(dec_)::Event::Frame: on_frame(dec_.frame(), dec_.frame_size()); break;
      case decltype(dec_)::Event::Error: on_error(dec_.error()); break;
      case decltype(dec_)::Event::None: break;
    }
  }
}

Link::Link(int fd, bool datagram, std::string description, bool cobs_datagrams)
    : fd_(fd), datagram_(datagram), cobs_datagrams_(cobs_datagrams && !datagram), desc_(std::move(description)) {}
Link::~Link() {
  if (fd_ >= 0) ::close(fd_);
}

void Link::write_all(const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd pf{fd_, POLLOUT, 0};
        ::poll(&pf, 1, 100);
        continue;
      }
      fail("write " + desc_);
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    sent_ += static_cast<std::uint64_t>(w);
  }
}

void Link::send_frame(const std::uint8_t* frame, std::size_t n) {
  if (datagram_) {
    send_raw(frame, n);
    return;
  }
  const auto enc = cobs_frame(frame, n);
  if (cobs_datagrams_) send_datagram(enc.data(), enc.size());
  else write_all(enc.data(), enc.size());
}

void Link::send_raw(const std::uint8_t* data, std::size_t n) {
  if (cobs_datagrams_) {  // one datagram per piece (a frame from send_frame is one piece)
    for (std::size_t at = 0; at < n; at += kMaxRawDatagram) send_datagram(data + at, std::min(kMaxRawDatagram, n - at));
    if (n == 0) send_datagram(data, 0);
    return;
  }
  if (!datagram_) {
    write_all(data, n);
    return;
  }
  send_datagram(data, n);
}

void Link::send_datagram(const std::uint8_t* data, std::size_t n) {
  for (;;) {
    const ssize_t w = ::send(fd_, data, n, 0);
    if (w >= 0) {
      sent_ += static_cast<std::uint64_t>(w);
      return;
    }
    if (errno == EINTR) continue;
    if (errno == ECONNREFUSED) return;  // nobody listening yet: a lost datagram
    fail("send " + desc_);
  }
}

bool Link::poll(std::int64_t timeout_ns, const Deframer::FrameFn& on_frame, const Deframer::ErrorFn& on_error) {
  pollfd pf{fd_, POLLIN, 0};
  // ppoll: the caller's wait to the nanosecond (poll's milliseconds turned a 100 us wait into 1 ms).
  const std::int64_t wait = timeout_ns <= 0 ? 0 : timeout_ns;
  const timespec ts{static_cast<time_t>(wait / 1'000'000'000), static_cast<long>(wait % 1'000'000'000)};
  const int r = ::ppoll(&pf, 1, &ts, nullptr);
  if (r < 0) {
    if (errno == EINTR) return true;
    fail("poll " + desc_);
  }
  if (r == 0) return true;
  std::uint8_t buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n < 0 && errno == ENOTSOCK) {
      const ssize_t m = ::read(fd_, buf, sizeof buf);  // terminals
      if (m < 0 && (errno == EAGAIN || errno == EINTR)) return true;
      if (m < 0 && errno == EIO) return false;  // pty peer closed
      if (m < 0) fail("read " + desc_);
      if (m == 0) return false;
      received_ += static_cast<std::uint64_t>(m);
      deframer_.feed(buf, static_cast<std::size_t>(m), on_frame, on_error);
      return true;
    }
    if (n < 0) {
      if (errno == EAGAIN || errno == EINTR) return true;
      if (errno == ECONNREFUSED) return true;  // UDP: peer port closed
      // Stream peer gone: a controller that exits with our frames still unread in its socket
      // resets the connection instead of closing it. The same as an orderly close (n == 0):
      // the caller decides whether it came early (StreamSession::closed_early).
      if (errno == ECONNRESET && !datagram_ && !cobs_datagrams_) return false;
      fail("recv " + desc_);
    }
    if (n == 0 && !datagram_ && !cobs_datagrams_) return false;
    received_ += static_cast<std::uint64_t>(n);
    if (datagram_) on_frame(buf, static_cast<std::size_t>(n));
    else deframer_.feed(buf, static_cast<std::size_t>(n), on_frame, on_error);
    if (datagram_ || cobs_datagrams_) continue;  // drain queued datagrams
    return true;
  }
}

std::unique_ptr<Link> open_link(const std::string& spec) {
  const auto colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? "" : spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? spec : spec.substr(colon + 1);
  if (kind == "unix" || kind == "unix-listen") {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) fail("socket");
    const sockaddr_un a = unix_addr(arg);
    if (kind == "unix") {
      if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
        const int e = errno;
        ::close(fd);
        errno = e;
        fail("connect " + spec);
      }
      return std::make_unique<Link>(fd, false, spec);
    }
    ::unlink(arg.c_str());
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) fail("listen " + spec);
    return std::make_unique<Link>(accept_one(fd, spec), false, spec);
  }
  if (kind == "tcp" || kind == "tcp-listen" || kind == "udp" || kind == "udp-cobs") {
    const bool udp = kind == "udp" || kind == "udp-cobs";
    const sockaddr_in a = loopback(std::stoi(arg));
    const int fd = ::socket(AF_INET, (udp ? SOCK_DGRAM : SOCK_STREAM) | SOCK_CLOEXEC, 0);
    if (fd < 0) fail("socket");
    if (kind == "tcp-listen") {
      const int one = 1;
      ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
      if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 1) != 0) fail("listen " + spec);
      return std::make_unique<Link>(accept_one(fd, spec), false, spec);
    }
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd);
      errno = e;
      fail("connect " + spec);
    }
    return std::make_unique<Link>(fd, kind == "udp", spec, kind == "udp-cobs");
  }
  if (kind == "pty" || spec.rfind("/dev/", 0) == 0) {
    const std::string path = kind == "pty" ? arg : spec;
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (fd < 0) fail("open " + path);
    termios t{};
    if (::tcgetattr(fd, &t) == 0) {
      ::cfmakeraw(&t);
      ::tcsetattr(fd, TCSANOW, &t);
    }
    return std::make_unique<Link>(fd, false, path);
  }
  throw LinkError("unknown link spec '" + spec + "' (unix:, unix-listen:, tcp:, tcp-listen:, udp:, udp-cobs:, pty:)");
}

}  // namespace lieact::host::stream
