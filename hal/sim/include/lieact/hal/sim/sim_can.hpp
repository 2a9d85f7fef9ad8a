#pragma once
// SimCanNetwork: an in-memory CAN bus joining up to MaxNodes CanBus endpoints, with
// fixed-capacity transmit and receive queues, arbitration by identifier, overflow counting
// and bus-off injection. No heap, no OS.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/can_bus.hpp>

namespace lieact::hal {

namespace sim_detail {

/// Fixed-capacity FIFO of trivially copyable values.
template <typename T, std::size_t Capacity>
class Fifo {
 public:
  static_assert(Capacity > 0);
  bool push(const T& v) noexcept {
    if (size_ == Capacity) return false;
    items_[(head_ + size_) % Capacity] = v;
    ++size_;
    return true;
  }
  bool pop(T& out) noexcept {
    if (size_ == 0) return false;
    out = items_[head_];
    head_ = (head_ + 1) % Capacity;
    --size_;
    return true;
  }
  const T* front() const noexcept { return size_ == 0 ? nullptr : &items_[head_]; }
  std::size_t size() const noexcept { return size_; }
  bool full() const noexcept { return size_ == Capacity; }
  void clear() noexcept { head_ = size_ = 0; }

 private:
  std::array<T, Capacity> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// True when a wins arbitration against b: the lower identifier on the wire wins; a standard
/// frame beats an extended one with the same 11 base bits, a data frame beats a remote one.
constexpr bool can_wins(const CanFrame& a, const CanFrame& b) noexcept {
  const std::uint32_t base_a = a.extended ? a.id >> 18 : a.id;
  const std::uint32_t base_b = b.extended ? b.id >> 18 : b.id;
  if (base_a != base_b) return base_a < base_b;
  if (a.extended != b.extended) return !a.extended;
  if (a.extended && a.id != b.id) return a.id < b.id;
  return !a.remote && b.remote;
}

constexpr bool can_bitrate_supported(std::uint32_t b) noexcept {
  return b == 10'000 || b == 20'000 || b == 50'000 || b == 125'000 || b == 250'000 || b == 500'000 ||
         b == 800'000 || b == 1'000'000;
}

}  // namespace sim_detail

template <std::size_t MaxNodes = 4, std::size_t Depth = 16>
class SimCanNetwork;

/// One node on a SimCanNetwork (get it with network.endpoint(i)). send() queues into this
/// node's transmit queue (Depth frames); network.deliver(now) puts every queued frame on the
/// bus in arbitration order and copies it into the receive queue (Depth frames) of every other
/// started endpoint with the same bitrate, stamped `now`; a full receive queue drops the frame
/// and counts rx_overflow there. A node never receives its own frames.
/// Bitrates: 10k, 20k, 50k, 125k, 250k, 500k, 800k, 1M (others: BadArgument).
/// Fault injection: inject_bus_off() (send -> LinkDown, until stop() + start() or recover()),
/// inject_error_passive().
template <std::size_t MaxNodes, std::size_t Depth>
class SimCanEndpoint final : public CanBus {
 public:
  HalStatus start(std::uint32_t bitrate) noexcept override {
    if (state_ != BusState::Stopped) return HalStatus::AlreadyStarted;
    if (!sim_detail::can_bitrate_supported(bitrate)) return HalStatus::BadArgument;
    bitrate_ = bitrate;
    state_ = BusState::Active;
    overflow_pending_ = false;
    return HalStatus::Ok;
  }
  void stop() noexcept override {
    state_ = BusState::Stopped;
    tx_.clear();
    rx_.clear();
    overflow_pending_ = false;
  }
  BusState state() const noexcept override { return state_; }
  HalStatus send(const CanFrame& frame) noexcept override {
    if (state_ == BusState::Stopped) return HalStatus::NotStarted;
    if (!frame.valid()) return HalStatus::BadArgument;
    if (state_ == BusState::BusOff) return HalStatus::LinkDown;
    CanFrame f = frame;
    if (f.remote) f.data = {};
    if (!tx_.push(f)) {
      ++counters_.tx_refused;
      return HalStatus::WouldBlock;
    }
    return HalStatus::Ok;
  }
  HalStatus poll(CanFrame& out) noexcept override {
    if (state_ == BusState::Stopped) return HalStatus::NotStarted;
    if (overflow_pending_) {
      overflow_pending_ = false;
      return HalStatus::Overflow;
    }
    return rx_.pop(out) ? HalStatus::Ok : HalStatus::WouldBlock;
  }
  CanCounters counters() const noexcept override { return counters_; }

  // Fault injection.
  void inject_bus_off() noexcept {
    if (state_ == BusState::Stopped) return;
    state_ = BusState::BusOff;
    tx_.clear();
  }
  void inject_error_passive() noexcept {
    if (state_ == BusState::Active) state_ = BusState::Passive;
  }
  /// Back to Active after bus-off or error-passive (the 128 x 11 recessive bits seen).
  void recover() noexcept {
    if (state_ == BusState::BusOff || state_ == BusState::Passive) state_ = BusState::Active;
  }
  std::size_t tx_pending() const noexcept { return tx_.size(); }
  std::size_t rx_pending() const noexcept { return rx_.size(); }
  std::uint32_t bitrate() const noexcept { return bitrate_; }

 private:
  friend class SimCanNetwork<MaxNodes, Depth>;
  bool receiving(std::uint32_t bitrate) const noexcept {
    return state_ != BusState::Stopped && state_ != BusState::BusOff && bitrate_ == bitrate;
  }
  void receive(const CanFrame& f) noexcept {
    if (!rx_.push(f)) {
      ++counters_.rx_overflow;
      overflow_pending_ = true;
      return;
    }
    ++counters_.received;
  }

  sim_detail::Fifo<CanFrame, Depth> tx_;
  sim_detail::Fifo<CanFrame, Depth> rx_;
  BusState state_ = BusState::Stopped;
  std::uint32_t bitrate_ = 0;
  bool overflow_pending_ = false;
  CanCounters counters_{};
};

template <std::size_t MaxNodes, std::size_t Depth>
class SimCanNetwork {
 public:
  using Endpoint = SimCanEndpoint<MaxNodes, Depth>;
  static_assert(MaxNodes >= 2);

  /// Endpoint i in [0, MaxNodes); the same object on every call.
  Endpoint& endpoint(std::size_t i) noexcept { return nodes_[i < MaxNodes ? i : MaxNodes - 1]; }

  /// Transmits every queued frame of every sending node, stamping receive time `now`. Each
  /// node sends its queue in order (one transmit FIFO, no priority mailboxes); among the
  /// nodes' queue heads the lowest identifier wins arbitration. Returns the frames sent.
  std::size_t deliver(TimeNs now) noexcept {
    std::size_t n = 0;
    for (;;) {
      Endpoint* winner = nullptr;
      for (auto& e : nodes_) {
        const CanFrame* f = e.tx_.front();
        if (f == nullptr || e.state_ == BusState::Stopped || e.state_ == BusState::BusOff) continue;
        if (winner == nullptr || sim_detail::can_wins(*f, *winner->tx_.front())) winner = &e;
      }
      if (winner == nullptr) return n;
      CanFrame f{};
      winner->tx_.pop(f);
      f.time = now;
      ++winner->counters_.sent;
      ++frames_;
      ++n;
      for (auto& e : nodes_)
        if (&e != winner && e.receiving(winner->bitrate_)) e.receive(f);
    }
  }

  std::uint64_t frames_on_bus() const noexcept { return frames_; }

 private:
  std::array<Endpoint, MaxNodes> nodes_{};
  std::uint64_t frames_ = 0;
};

}  // namespace lieact::hal
