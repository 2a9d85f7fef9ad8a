#pragma once
#include <atomic>
#include <cstdint>

#include <lieact/activation/time.hpp>

/// A 64-bit controller time shared between one writer (the timer interrupt, or a thread) and
/// any number of readers, without 64-bit atomics (Cortex-M3/M4 have none; a plain 64-bit
/// load there is two 32-bit loads and can be torn by the interrupt between them).
///
/// Scheme: a sequence lock built from three 32-bit atomics. The writer makes the sequence odd,
/// stores the low and high words, and makes it even again; a reader takes the sequence, the
/// two words and the sequence again, and retries when the sequence was odd or changed.
/// Memory ordering (Boehm's seqlock with fences): writer seq(relaxed) ; fence(release) ;
/// words(relaxed) ; seq(release); reader seq(acquire) ; words(relaxed) ; fence(acquire) ;
/// seq(relaxed). A consistent pair is therefore one the writer stored in one call.
///
/// Progress: the writer never waits. A reader retries only while a write overlaps its read, so
/// it must not preempt the writer (a reader in a higher-priority interrupt than the writer
/// could spin forever on an odd sequence): read from the task or from interrupts of lower or
/// equal priority than the writer, or use try_load with a bounded number of attempts.
/// The sequence wraps after 2^31 writes; a reader is fooled only if exactly a multiple of 2^31
/// writes happen during one of its attempts.

namespace lieact {

class Clock64 {
 public:
  constexpr Clock64() noexcept = default;
  explicit Clock64(TimeNs t0) noexcept { store(t0); }

  /// Writer only (one context).
  void store(TimeNs t) noexcept {
    const auto u = static_cast<std::uint64_t>(t);
    const std::uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1u, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    lo_.store(static_cast<std::uint32_t>(u), std::memory_order_relaxed);
    hi_.store(static_cast<std::uint32_t>(u >> 32), std::memory_order_relaxed);
    seq_.store(s + 2u, std::memory_order_release);
  }

  /// Writer only: adds dt to the stored time (e.g. one tick period per timer interrupt).
  void advance(TimeNs dt) noexcept { store(writer_value() + dt); }

  /// Writer only: the current value, read without retry (nobody else writes).
  TimeNs writer_value() const noexcept {
    return compose(hi_.load(std::memory_order_relaxed), lo_.load(std::memory_order_relaxed));
  }

  /// Reader: one consistent value, retrying while a write overlaps (see progress above).
  TimeNs load() const noexcept {
    TimeNs t = 0;
    while (!attempt(t)) {
    }
    return t;
  }

  /// Reader: at most max_attempts tries; false (out unchanged) when each one overlapped a
  /// write. Safe from any context.
  [[nodiscard]] bool try_load(TimeNs& out, std::uint32_t max_attempts) const noexcept {
    for (std::uint32_t i = 0; i < max_attempts; ++i) {
      TimeNs t = 0;
      if (attempt(t)) {
        out = t;
        return true;
      }
    }
    return false;
  }

 private:
  static TimeNs compose(std::uint32_t hi, std::uint32_t lo) noexcept {
    return static_cast<TimeNs>((static_cast<std::uint64_t>(hi) << 32) | lo);
  }

  bool attempt(TimeNs& out) const noexcept {
    const std::uint32_t s1 = seq_.load(std::memory_order_acquire);
    if ((s1 & 1u) != 0u) return false;
    const std::uint32_t lo = lo_.load(std::memory_order_relaxed);
    const std::uint32_t hi = hi_.load(std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_acquire);
    const std::uint32_t s2 = seq_.load(std::memory_order_relaxed);
    if (s1 != s2) return false;
    out = compose(hi, lo);
    return true;
  }

  static_assert(std::atomic<std::uint32_t>::is_always_lock_free,
                "Clock64 needs lock-free 32-bit atomics");
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint32_t> lo_{0};
  std::atomic<std::uint32_t> hi_{0};
};

}  // namespace lieact
