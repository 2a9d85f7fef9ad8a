#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

/// Fixed-capacity ring buffer: the sequential feature buffer of thesis section 3.2 (item 2:
/// features are listed in a one-dimensional buffer instead of an absolute spatial structure).
///
/// Storage is N elements of T inside the object (no heap). Elements are indexed from the
/// oldest (0) to the newest (size() - 1). Not thread-safe: one owner (use SpscQueue between an
/// interrupt and the task).

namespace lieact {

template <typename T, std::size_t N>
class RingBuffer {
  static_assert(N >= 1, "RingBuffer needs a capacity of at least 1");

 public:
  static constexpr std::size_t capacity() noexcept { return N; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == N; }
  void clear() noexcept { head_ = 0; size_ = 0; }

  /// Appends v; when full, the oldest element is overwritten. Returns true when an element
  /// was dropped that way (a history buffer keeps the newest N features).
  bool push(const T& v) noexcept {
    const bool dropped = full();
    if (dropped) {
      items_[head_] = v;
      head_ = wrap(head_ + 1);
    } else {
      items_[wrap(head_ + size_)] = v;
      ++size_;
    }
    return dropped;
  }

  /// Appends v only if there is room; returns false (and changes nothing) when full.
  [[nodiscard]] bool try_push(const T& v) noexcept {
    if (full()) return false;
    items_[wrap(head_ + size_)] = v;
    ++size_;
    return true;
  }

  /// Removes the oldest element into out; false when empty.
  [[nodiscard]] bool pop_front(T& out) noexcept {
    if (empty()) return false;
    out = items_[head_];
    head_ = wrap(head_ + 1);
    --size_;
    return true;
  }

  /// Removes the newest element into out; false when empty.
  [[nodiscard]] bool pop_back(T& out) noexcept {
    if (empty()) return false;
    --size_;
    out = items_[wrap(head_ + size_)];
    return true;
  }

  /// Element i counted from the oldest. Precondition: i < size().
  const T& operator[](std::size_t i) const noexcept { return items_[wrap(head_ + i)]; }
  T& operator[](std::size_t i) noexcept { return items_[wrap(head_ + i)]; }
  /// Preconditions: !empty().
  const T& front() const noexcept { return (*this)[0]; }
  const T& back() const noexcept { return (*this)[size_ - 1]; }

 private:
  /// i mod N for i < 2N (all callers stay below that).
  static constexpr std::size_t wrap(std::size_t i) noexcept { return i >= N ? i - N : i; }

  std::array<T, N> items_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace lieact
