#pragma once
// DatagramSocket: unreliable datagrams (UDP) between the controller and a peer.
#include <cstddef>
#include <cstdint>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

/// IPv4 endpoint, host byte order. Tests use 127.0.0.0/8 only.
struct Endpoint {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  static constexpr Endpoint loopback(std::uint16_t p) noexcept { return Endpoint{0x7F000001u, p}; }
  friend constexpr bool operator==(const Endpoint&, const Endpoint&) = default;
};

/// Contract (control-task context; never blocks)
/// - open(local): bind to `local` (port 0 = any free port; local_endpoint() tells which).
///   Ok, AlreadyStarted, BadArgument, IoError. close(): always succeeds, idempotent.
/// - send_to(peer, data, n): Ok when the whole datagram was handed to the network; WouldBlock
///   when the send buffer is full; BadArgument for n == 0 or n > kMaxDatagram; NotStarted; IoError.
/// - receive(buf, cap, n_out, from_out): Ok with one datagram; WouldBlock when none; Overflow
///   when the datagram was larger than cap (it is dropped, n_out = 0); NotStarted; IoError.
class DatagramSocket {
 public:
  static constexpr std::size_t kMaxDatagram = 1472;  ///< fits one Ethernet frame unfragmented
  virtual HalStatus open(const Endpoint& local) noexcept = 0;
  virtual void close() noexcept = 0;
  virtual RunState run_state() const noexcept = 0;
  virtual Endpoint local_endpoint() const noexcept = 0;
  virtual HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept = 0;
  virtual HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out,
                            Endpoint& from_out) noexcept = 0;

 protected:
  DatagramSocket() = default;
  DatagramSocket(const DatagramSocket&) = default;
  DatagramSocket& operator=(const DatagramSocket&) = default;
  ~DatagramSocket() = default;
};

}  // namespace lieact::hal
