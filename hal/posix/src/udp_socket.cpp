#include <lieact/hal/posix/udp_socket.hpp>

#include <arpa/inet.h>
#include <cerrno>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

namespace lieact::hal {

namespace {
sockaddr_in to_sockaddr(const Endpoint& e) noexcept {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  a.sin_addr.s_addr = htonl(e.address);
  return a;
}
Endpoint from_sockaddr(const sockaddr_in& a) noexcept {
  return Endpoint{ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
}
}  // namespace

UdpSocket::~UdpSocket() { close(); }

HalStatus UdpSocket::open(const Endpoint& local) noexcept {
  if (fd_ >= 0) return HalStatus::AlreadyStarted;
  if (!allowed(local.address)) return HalStatus::BadArgument;
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  sockaddr_in a = to_sockaddr(local);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    errno_ = errno;
    ::close(fd);
    return HalStatus::IoError;
  }
  fd_ = fd;
  local_ = from_sockaddr(a);
  return HalStatus::Ok;
}

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  local_ = Endpoint{};
}

HalStatus UdpSocket::send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept {
  if (fd_ < 0) return HalStatus::NotStarted;
  if (n == 0 || n > kMaxDatagram || data == nullptr || peer.port == 0 || !allowed(peer.address))
    return HalStatus::BadArgument;
  const sockaddr_in a = to_sockaddr(peer);
  for (;;) {
    const ssize_t r = ::sendto(fd_, data, n, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    if (r >= 0) return static_cast<std::size_t>(r) == n ? HalStatus::Ok : HalStatus::IoError;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS) return HalStatus::WouldBlock;
    errno_ = errno;
    return HalStatus::IoError;
  }
}

HalStatus UdpSocket::receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept {
  n_out = 0;
  if (fd_ < 0) return HalStatus::NotStarted;
  for (;;) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    // MSG_TRUNC: the return value is the datagram's real length even when it did not fit.
    const ssize_t r = ::recvfrom(fd_, buf, cap, MSG_DONTWAIT | MSG_TRUNC, reinterpret_cast<sockaddr*>(&a), &len);
    if (r >= 0) {
      from_out = from_sockaddr(a);
      if (static_cast<std::size_t>(r) > cap) return HalStatus::Overflow;
      n_out = static_cast<std::size_t>(r);
      return HalStatus::Ok;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return HalStatus::WouldBlock;
    if (errno == ECONNREFUSED) continue;  // an ICMP error from an earlier send: not data
    errno_ = errno;
    return HalStatus::IoError;
  }
}

}  // namespace lieact::hal
