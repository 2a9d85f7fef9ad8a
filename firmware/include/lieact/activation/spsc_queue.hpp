#pragma once
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

/// Lock-free single-producer / single-consumer queue of fixed capacity, for passing commands
/// and features from a communication interrupt (or thread) to the control task and back.
///
/// Only 32-bit atomics are used (lock-free on every supported core; arm-none-eabi has no
/// libatomic). Two free-running uint32 indices: tail_ is written only by the producer, head_
/// only by the consumer; size = tail - head modulo 2^32, which is exact because N divides
/// 2^32. The producer publishes an element with a release store of tail_, which the consumer
/// reads with acquire before touching the slot, and symmetrically for head_, so a slot is never
/// read while being written. Both sides are wait-free: a full or empty queue fails at once.
/// Exactly one context may call try_push and exactly one (possibly another) try_pop; the
/// queue is not safe for several producers or consumers.

namespace lieact {

template <typename T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscQueue capacity must be a power of two >= 2");
  static_assert(N <= (std::size_t{1} << 31), "SpscQueue capacity must be at most 2^31");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free,
                "SpscQueue needs lock-free 32-bit atomics");

 public:
  static constexpr std::size_t capacity() noexcept { return N; }

  /// Producer side: copies v into the queue; false (nothing changed) when full.
  [[nodiscard]] bool try_push(const T& v) noexcept {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    const std::uint32_t h = head_.load(std::memory_order_acquire);
    if (t - h == static_cast<std::uint32_t>(N)) return false;
    items_[t & kMask] = v;
    tail_.store(t + 1u, std::memory_order_release);
    return true;
  }

  /// Consumer side: moves the oldest element into out; false when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    const std::uint32_t t = tail_.load(std::memory_order_acquire);
    if (t == h) return false;
    out = items_[h & kMask];
    head_.store(h + 1u, std::memory_order_release);
    return true;
  }

  /// Number of elements; exact from either side when the other side is idle, otherwise a
  /// snapshot between the true values before and after the concurrent operation.
  std::size_t size() const noexcept {
    const std::uint32_t h = head_.load(std::memory_order_acquire);
    const std::uint32_t t = tail_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(t - h);
  }
  bool empty() const noexcept { return size() == 0; }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(N - 1);

  std::array<T, N> items_{};
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace lieact
