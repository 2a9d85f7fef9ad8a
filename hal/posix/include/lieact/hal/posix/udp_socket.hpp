#pragma once
// UdpSocket: a non-blocking IPv4 UDP socket behind DatagramSocket (host, Linux board).
#include <lieact/hal/datagram_socket.hpp>

namespace lieact::hal {

/// Loopback guard: unless constructed with allow_non_loopback = true, open() refuses to bind
/// and send_to() refuses to send anywhere outside 127.0.0.0/8 (BadArgument), so a test or a
/// misconfigured tool cannot reach a real network. open() binds with SO_REUSEADDR off; port 0
/// picks a free port (local_endpoint() tells which). IoError carries no errno: last_errno().
class UdpSocket final : public DatagramSocket {
 public:
  explicit UdpSocket(bool allow_non_loopback = false) noexcept : allow_any_(allow_non_loopback) {}
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  HalStatus open(const Endpoint& local) noexcept override;
  void close() noexcept override;
  RunState run_state() const noexcept override { return fd_ >= 0 ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return local_; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept override;
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override;

  static constexpr bool is_loopback(std::uint32_t address) noexcept { return (address >> 24) == 127u; }
  int last_errno() const noexcept { return errno_; }
  int fd() const noexcept { return fd_; }

 private:
  bool allowed(std::uint32_t address) const noexcept { return allow_any_ || is_loopback(address); }
  bool allow_any_;
  int fd_ = -1;
  int errno_ = 0;
  Endpoint local_{};
};

}  // namespace lieact::hal
