#pragma once
// SimDatagramNetwork: in-memory datagram sockets (UDP-like: unreliable, message boundaries
// kept), fixed-capacity receive queues, no heap, no OS.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/datagram_socket.hpp>

namespace lieact::hal {

template <std::size_t MaxSockets = 2, std::size_t Depth = 4>
class SimDatagramNetwork;

/// One socket of a SimDatagramNetwork (network.socket(i)). open(local) binds (port 0: the
/// network picks a free port from 49152 up; address 0 means 127.0.0.1); a port already bound
/// by another socket of the network gives IoError (address in use). send_to() delivers at once
/// into the receive queue (Depth datagrams) of the open socket bound to the peer endpoint; like
/// UDP, a datagram to nobody or to a full queue is lost (counted: dropped() of the network,
/// rx_dropped() of the receiver), and send_to still returns Ok. Never WouldBlock.
template <std::size_t MaxSockets, std::size_t Depth>
class SimDatagramSocket final : public DatagramSocket {
 public:
  HalStatus open(const Endpoint& local) noexcept override;
  void close() noexcept override {
    open_ = false;
    size_ = head_ = 0;
  }
  RunState run_state() const noexcept override { return open_ ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return open_ ? local_ : Endpoint{}; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept override;
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override {
    n_out = 0;
    if (!open_) return HalStatus::NotStarted;
    if (size_ == 0) return HalStatus::WouldBlock;
    Slot& s = q_[head_];
    head_ = (head_ + 1) % Depth;
    --size_;
    from_out = s.from;
    if (s.n > cap || (cap > 0 && buf == nullptr)) return HalStatus::Overflow;
    for (std::size_t k = 0; k < s.n; ++k) buf[k] = s.data[k];
    n_out = s.n;
    return HalStatus::Ok;
  }

  std::uint32_t rx_dropped() const noexcept { return rx_dropped_; }
  std::size_t rx_pending() const noexcept { return size_; }

 private:
  friend class SimDatagramNetwork<MaxSockets, Depth>;
  struct Slot {
    std::array<std::uint8_t, kMaxDatagram> data{};
    std::size_t n = 0;
    Endpoint from{};
  };
  bool accept(const Endpoint& from, const std::uint8_t* d, std::size_t n) noexcept {
    if (size_ == Depth) {
      ++rx_dropped_;
      return false;
    }
    Slot& s = q_[(head_ + size_) % Depth];
    for (std::size_t k = 0; k < n; ++k) s.data[k] = d[k];
    s.n = n;
    s.from = from;
    ++size_;
    return true;
  }

  SimDatagramNetwork<MaxSockets, Depth>* net_ = nullptr;
  bool open_ = false;
  Endpoint local_{};
  std::array<Slot, Depth> q_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::uint32_t rx_dropped_ = 0;
};

template <std::size_t MaxSockets, std::size_t Depth>
class SimDatagramNetwork {
 public:
  using Socket = SimDatagramSocket<MaxSockets, Depth>;
  SimDatagramNetwork() noexcept {
    for (auto& s : sockets_) s.net_ = this;
  }
  SimDatagramNetwork(const SimDatagramNetwork&) = delete;
  SimDatagramNetwork& operator=(const SimDatagramNetwork&) = delete;

  Socket& socket(std::size_t i) noexcept { return sockets_[i < MaxSockets ? i : MaxSockets - 1]; }
  std::uint32_t dropped() const noexcept { return dropped_; }
  std::uint32_t delivered() const noexcept { return delivered_; }

 private:
  friend class SimDatagramSocket<MaxSockets, Depth>;
  bool port_in_use(std::uint16_t port, const Socket* except) const noexcept {
    for (const auto& s : sockets_)
      if (&s != except && s.open_ && s.local_.port == port) return true;
    return false;
  }
  std::uint16_t free_port(const Socket* except) noexcept {
    for (std::uint32_t k = 0; k < 16384u; ++k) {
      const auto p = static_cast<std::uint16_t>(49152u + (next_ephemeral_ + k) % 16384u);
      if (!port_in_use(p, except)) {
        next_ephemeral_ = (next_ephemeral_ + k + 1) % 16384u;
        return p;
      }
    }
    return 0;
  }
  void route(const Endpoint& from, const Endpoint& to, const std::uint8_t* d, std::size_t n) noexcept {
    for (auto& s : sockets_) {
      if (s.open_ && s.local_ == to) {
        if (s.accept(from, d, n)) {
          ++delivered_;
        } else {
          ++dropped_;
        }
        return;
      }
    }
    ++dropped_;
  }

  std::array<Socket, MaxSockets> sockets_{};
  std::uint32_t next_ephemeral_ = 0;
  std::uint32_t dropped_ = 0;
  std::uint32_t delivered_ = 0;
};

template <std::size_t MaxSockets, std::size_t Depth>
HalStatus SimDatagramSocket<MaxSockets, Depth>::open(const Endpoint& local) noexcept {
  if (open_) return HalStatus::AlreadyStarted;
  if (net_ == nullptr) return HalStatus::IoError;
  Endpoint e = local;
  if (e.address == 0) e.address = Endpoint::loopback(0).address;
  if (e.port == 0) {
    e.port = net_->free_port(this);
    if (e.port == 0) return HalStatus::IoError;
  } else if (net_->port_in_use(e.port, this)) {
    return HalStatus::IoError;
  }
  local_ = e;
  size_ = head_ = 0;
  open_ = true;
  return HalStatus::Ok;
}

template <std::size_t MaxSockets, std::size_t Depth>
HalStatus SimDatagramSocket<MaxSockets, Depth>::send_to(const Endpoint& peer, const std::uint8_t* data,
                                                        std::size_t n) noexcept {
  if (!open_) return HalStatus::NotStarted;
  if (n == 0 || n > kMaxDatagram || data == nullptr || peer.port == 0) return HalStatus::BadArgument;
  net_->route(local_, peer, data, n);
  return HalStatus::Ok;
}

}  // namespace lieact::hal
