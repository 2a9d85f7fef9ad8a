#pragma once
// SimSerialLink: two SerialPort endpoints joined by a simulated wire, each with fixed-size
// transmit and receive rings. No heap, no OS.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/serial_port.hpp>

namespace lieact::hal {

template <std::size_t TxCapacity = 256, std::size_t RxCapacity = 256>
class SimSerialLink;

/// A byte ring of fixed capacity.
template <std::size_t Capacity>
class ByteRing {
 public:
  static_assert(Capacity > 0);
  std::size_t push(const std::uint8_t* d, std::size_t n) noexcept {
    std::size_t k = 0;
    for (; k < n && size_ < Capacity; ++k) {
      buf_[(head_ + size_) % Capacity] = d[k];
      ++size_;
    }
    return k;
  }
  bool push1(std::uint8_t b) noexcept { return push(&b, 1) == 1; }
  std::size_t pop(std::uint8_t* d, std::size_t n) noexcept {
    std::size_t k = 0;
    for (; k < n && size_ > 0; ++k) {
      d[k] = buf_[head_];
      head_ = (head_ + 1) % Capacity;
      --size_;
    }
    return k;
  }
  std::size_t size() const noexcept { return size_; }
  std::size_t free() const noexcept { return Capacity - size_; }
  void clear() noexcept { head_ = size_ = 0; }

 private:
  std::array<std::uint8_t, Capacity> buf_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// One end of a SimSerialLink (link.a() or link.b()). write() fills this end's transmit ring;
/// the link moves bytes across the wire (transfer() or advance()) into the other end's receive
/// ring; a byte arriving at a full receive ring is dropped and counted there (rx_overflow).
/// read() first returns the bytes that arrived before the gap (Ok), then once Overflow with
/// the bytes that follow it; gaps that occur before the first is reported are reported as one. Bytes sent
/// towards a stopped end are lost on the wire (not counted by anyone).
template <std::size_t TxCapacity, std::size_t RxCapacity>
class SimSerialEnd final : public SerialPort {
 public:
  HalStatus start(std::uint32_t baud) noexcept override {
    if (running_) return HalStatus::AlreadyStarted;
    if (baud == 0) return HalStatus::BadArgument;
    baud_ = baud;
    running_ = true;
    overflow_pending_ = false;
    return HalStatus::Ok;
  }
  void stop() noexcept override {
    running_ = false;
    tx_.clear();
    rx_.clear();
    overflow_pending_ = false;
  }
  RunState run_state() const noexcept override { return running_ ? RunState::Started : RunState::Stopped; }
  HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept override {
    written = 0;
    if (!running_) return HalStatus::NotStarted;
    if (n > 0 && data == nullptr) return HalStatus::BadArgument;
    written = tx_.push(data, n);
    counters_.tx_bytes += static_cast<std::uint32_t>(written);
    return written == n ? HalStatus::Ok : HalStatus::WouldBlock;
  }
  HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override {
    got = 0;
    if (!running_) return HalStatus::NotStarted;
    if (cap > 0 && buf == nullptr) return HalStatus::BadArgument;
    if (overflow_pending_ && before_gap_ > 0) {
      // Bytes that arrived before the first dropped one are delivered first, normally.
      got = rx_.pop(buf, cap < before_gap_ ? cap : before_gap_);
      before_gap_ -= got;
      counters_.rx_bytes += static_cast<std::uint32_t>(got);
      return got > 0 ? HalStatus::Ok : HalStatus::WouldBlock;
    }
    got = rx_.pop(buf, cap);
    counters_.rx_bytes += static_cast<std::uint32_t>(got);
    if (overflow_pending_) {
      overflow_pending_ = false;
      return HalStatus::Overflow;
    }
    return got > 0 ? HalStatus::Ok : HalStatus::WouldBlock;
  }
  SerialCounters counters() const noexcept override { return counters_; }

  std::size_t tx_pending() const noexcept { return tx_.size(); }
  std::size_t rx_pending() const noexcept { return rx_.size(); }
  std::uint32_t baud() const noexcept { return baud_; }

 private:
  friend class SimSerialLink<TxCapacity, RxCapacity>;
  void arrive(std::uint8_t b) noexcept {
    if (!running_) return;
    if (!rx_.push1(b)) {
      ++counters_.rx_overflow;
      if (!overflow_pending_) before_gap_ = rx_.size();
      overflow_pending_ = true;
    }
  }

  ByteRing<TxCapacity> tx_;
  ByteRing<RxCapacity> rx_;
  bool running_ = false;
  bool overflow_pending_ = false;
  std::size_t before_gap_ = 0;  ///< bytes in rx_ ahead of the first unreported gap
  std::uint32_t baud_ = 0;
  SerialCounters counters_{};
};

/// A null-modem pair: a()'s transmit line is b()'s receive line and vice versa.
template <std::size_t TxCapacity, std::size_t RxCapacity>
class SimSerialLink {
 public:
  using End = SimSerialEnd<TxCapacity, RxCapacity>;
  End& a() noexcept { return a_; }
  End& b() noexcept { return b_; }

  /// Moves up to max_bytes waiting bytes in each direction across the wire; returns the total.
  std::size_t transfer(std::size_t max_bytes = static_cast<std::size_t>(-1)) noexcept {
    return move(a_, b_, max_bytes) + move(b_, a_, max_bytes);
  }

  /// Moves what the wire carries in dt at each sender's baud rate (10 bits per byte: start,
  /// 8 data, stop); fractions of a byte carry over to the next call. Returns the total.
  std::size_t advance(TimeNs dt) noexcept {
    if (dt <= 0) return 0;
    return budget(a_, budget_a_, dt, b_) + budget(b_, budget_b_, dt, a_);
  }

 private:
  static std::size_t move(End& from, End& to, std::size_t max_bytes) noexcept {
    std::size_t k = 0;
    std::uint8_t byte = 0;
    while (k < max_bytes && from.tx_.pop(&byte, 1) == 1) {
      to.arrive(byte);
      ++k;
    }
    return k;
  }
  static std::size_t budget(End& from, std::int64_t& acc, TimeNs dt, End& to) noexcept {
    if (!from.running_ || from.tx_.size() == 0) {
      acc = 0;
      return 0;
    }
    // bits (x 1e9) accumulated; 10 bits per byte. dt is capped at 1 s per call so the product
    // stays far inside int64.
    const std::int64_t d = dt > 1'000'000'000 ? 1'000'000'000 : dt;
    acc += static_cast<std::int64_t>(from.baud_) * d;
    const std::int64_t per_byte = 10LL * 1'000'000'000LL;
    const std::int64_t n = acc / per_byte;
    acc %= per_byte;
    return move(from, to, static_cast<std::size_t>(n));
  }

  End a_;
  End b_;
  std::int64_t budget_a_ = 0;
  std::int64_t budget_b_ = 0;
};

}  // namespace lieact::hal
