#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

/// Fixed-capacity priority queue (binary heap in the object, no heap allocation): sorting
/// features by relevance (thesis section 3.2, item 2).
///
/// Compare is a strict weak order "a is less relevant than b"; top() is the most relevant
/// element. Equal elements leave in insertion order (FIFO): each slot carries a 32-bit
/// insertion stamp, compared modulo 2^32, which is exact while the elements held were inserted
/// fewer than 2^31 pushes apart. Not thread-safe.

namespace lieact {

/// Default order: operator<.
struct Less {
  template <typename T>
  constexpr bool operator()(const T& a, const T& b) const noexcept {
    return a < b;
  }
};

template <typename T, std::size_t N, typename Compare = Less>
class PriorityQueue {
  static_assert(N >= 1, "PriorityQueue needs a capacity of at least 1");

 public:
  PriorityQueue() noexcept = default;
  explicit PriorityQueue(const Compare& c) noexcept : less_(c) {}

  static constexpr std::size_t capacity() noexcept { return N; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == N; }
  void clear() noexcept { size_ = 0; }

  /// Inserts v; false (nothing changed) when full. O(log N).
  [[nodiscard]] bool try_push(const T& v) noexcept {
    if (full()) return false;
    slots_[size_] = Slot{v, stamp_++};
    sift_up(size_);
    ++size_;
    return true;
  }

  /// Inserts v; when full, the least relevant element (the newest among equals) is evicted
  /// if v is more relevant than it, otherwise v is refused. Returns true when v was stored.
  /// O(N) when full (the minimum of a max-heap is among the leaves), O(log N) otherwise.
  bool push_evict(const T& v) noexcept {
    if (!full()) {
      slots_[size_] = Slot{v, stamp_++};
      sift_up(size_);
      ++size_;
      return true;
    }
    // Only leaves (indices N/2 .. N-1) can be minimal; pick the one that would leave last.
    std::size_t worst = N / 2;
    for (std::size_t i = N / 2 + 1; i < N; ++i)
      if (before(slots_[i], slots_[worst])) worst = i;
    if (!less_(slots_[worst].value, v)) return false;
    slots_[worst] = Slot{v, stamp_++};
    sift_up(worst);
    return true;
  }

  /// Most relevant element. Precondition: !empty().
  const T& top() const noexcept { return slots_[0].value; }

  /// Removes the most relevant element into out; false when empty. O(log N).
  [[nodiscard]] bool pop(T& out) noexcept {
    if (empty()) return false;
    out = slots_[0].value;
    --size_;
    if (size_ > 0) {
      slots_[0] = slots_[size_];
      sift_down(0);
    }
    return true;
  }

 private:
  struct Slot {
    T value{};
    std::uint32_t stamp = 0;
  };

  /// True when a must leave after b: a less relevant, or equal and inserted later.
  bool before(const Slot& a, const Slot& b) const noexcept {
    if (less_(a.value, b.value)) return true;
    if (less_(b.value, a.value)) return false;
    return static_cast<std::int32_t>(b.stamp - a.stamp) < 0;
  }

  void sift_up(std::size_t i) noexcept {
    while (i > 0) {
      const std::size_t parent = (i - 1) / 2;
      if (!before(slots_[parent], slots_[i])) break;
      swap_slots(parent, i);
      i = parent;
    }
  }

  void sift_down(std::size_t i) noexcept {
    for (;;) {
      const std::size_t l = 2 * i + 1;
      if (l >= size_) break;
      std::size_t best = l;
      if (l + 1 < size_ && before(slots_[l], slots_[l + 1])) best = l + 1;
      if (!before(slots_[i], slots_[best])) break;
      swap_slots(i, best);
      i = best;
    }
  }

  void swap_slots(std::size_t a, std::size_t b) noexcept {
    Slot tmp = slots_[a];
    slots_[a] = slots_[b];
    slots_[b] = tmp;
  }

  std::array<Slot, N> slots_{};
  std::size_t size_ = 0;
  std::uint32_t stamp_ = 0;
  [[no_unique_address]] Compare less_{};
};

}  // namespace lieact
