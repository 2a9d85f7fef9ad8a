#pragma once
// The MXT socket wrapper that times the round trip (send -> the reply's arrival) of the
// controllers driving a robot controller: the Linux controller (controller_linux.cpp) and the
// M4F HIL image (controller_mps2_mxt_test.cpp). Allocation-free.
#include <lieact/control/timing.hpp>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/mxt/protocol.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace lieact::app {

/// The MXT socket with arrival stamps: between two cycles the loop's wait (the controller's
/// clock wrapper) calls collect() as replies arrive, so the round-trip time is measured to the
/// reply's arrival, not to the next cycle's read. The backend reads them from here in order.
/// Inner: the socket it wraps (the POSIX UdpSocket on Linux, lwIP's on the M4F HIL image).
template <class Inner>
class MxtStampedSocket final : public hal::DatagramSocket {
 public:
  MxtStampedSocket(Inner& s, const hal::Clock& c) noexcept : s_(s), clock_(c) {}
  Inner& inner() noexcept { return s_; }
  hal::HalStatus open(const hal::Endpoint& e) noexcept override { return s_.open(e); }
  void close() noexcept override {
    s_.close();
    n_ = head_ = 0;
  }
  hal::RunState run_state() const noexcept override { return s_.run_state(); }
  hal::Endpoint local_endpoint() const noexcept override { return s_.local_endpoint(); }
  hal::HalStatus send_to(const hal::Endpoint& p, const std::uint8_t* d, std::size_t n) noexcept override {
    if (n == hal::mxt::kDatagramSize) {
      const std::uint32_t cc = ccount(d);
      sent_[cc % kRing] = Sent{cc, clock_.now()};
    }
    return s_.send_to(p, d, n);
  }
  hal::HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out,
                                 hal::Endpoint& from) noexcept override {
    collect();
    n_out = 0;
    if (n_ == 0) return s_.run_state() == hal::RunState::Started ? hal::HalStatus::WouldBlock
                                                                         : hal::HalStatus::NotStarted;
    Slot& q = q_[head_];
    head_ = (head_ + 1) % kRing;
    --n_;
    from = q.from;
    if (q.n > cap) return hal::HalStatus::Overflow;
    std::memcpy(buf, q.data, q.n);
    n_out = q.n;
    return hal::HalStatus::Ok;
  }
  /// Takes every datagram waiting in the OS into the queue, stamped now.
  void collect() noexcept {
    while (n_ < kRing) {
      Slot& q = q_[(head_ + n_) % kRing];
      std::size_t n = 0;
      if (s_.receive(q.data, sizeof q.data, n, q.from) != hal::HalStatus::Ok) return;
      q.n = n;
      ++n_;
      if (n != hal::mxt::kDatagramSize) continue;
      const std::uint32_t cc = ccount(q.data);
      const Sent& s = sent_[cc % kRing];
      if (s.ccount == cc && s.time > 0 && cc != last_timed_) {
        rtt_.add(clock_.now() - s.time);
        last_timed_ = cc;
      }
    }
  }
  const control::TimingStats<>& rtt() const noexcept { return rtt_; }

 private:
  static constexpr std::size_t kRing = 16;
  static std::uint32_t ccount(const std::uint8_t* d) noexcept {
    // ccount at offset 60 (protocol.hpp asserts it), little-endian.
    return static_cast<std::uint32_t>(d[60]) | (static_cast<std::uint32_t>(d[61]) << 8) |
           (static_cast<std::uint32_t>(d[62]) << 16) | (static_cast<std::uint32_t>(d[63]) << 24);
  }
  struct Slot {
    std::uint8_t data[hal::mxt::kDatagramSize + 1];
    std::size_t n = 0;
    hal::Endpoint from{};
  };
  struct Sent {
    std::uint32_t ccount = 0;
    lieact::TimeNs time = 0;
  };
  Inner& s_;
  const hal::Clock& clock_;
  Slot q_[kRing];
  std::size_t head_ = 0, n_ = 0;
  Sent sent_[kRing];
  std::uint32_t last_timed_ = 0;
  control::TimingStats<> rtt_;
};

}  // namespace lieact::app
