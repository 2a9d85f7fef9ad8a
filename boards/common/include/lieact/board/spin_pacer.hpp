#pragma once
/// SpinPacer: sizes the chunks of a delay-loop idle (a clock's wait_until without WFI) from the
/// rate the loop was measured to run at, so one wait reads its counter a few times instead of
/// once per short spin. Pure integer arithmetic, no hardware: the boards' clocks own the
/// counter and the loop; the host tests drive it with a simulated one (tests/unit/boards).
/// Why: under QEMU's -icount with sleep=off (the HIL's instruction clock, docs/hil.md "Under
/// load") every counter read is an MMIO access under the emulator's global lock, and a read
/// every microsecond kept the emulator's main loop, the thread that moves the UART's bytes,
/// from that lock.
/// Contract: chunk(left) is at least `min_iterations` (the wake-up's resolution); once a rate
/// is measured, about 7/8 of `left` (at most 4 ms of it) at the slowest rate seen recently, so
/// a wait whose loop keeps its rate ends within one minimum chunk (plus the interrupts taken
/// during it) after its deadline, after about log8(left / minimum chunk) reads. learn(ns, n): a
/// chunk of n iterations took ns (its counter read and interrupts included: the estimate errs
/// long, which only shortens later chunks). Only the first chunk, and then chunks of at least
/// kLearnIterations, are learnt: a short chunk's time is mostly its counter read.
#include <cstdint>

namespace lieact::board {

class SpinPacer {
 public:
  constexpr explicit SpinPacer(std::uint32_t min_iterations = 0) noexcept : min_(min_iterations) {}

  constexpr std::uint32_t min_iterations() const noexcept { return min_; }
  /// ns * 2^6 of one iteration as measured (0: nothing measured yet).
  constexpr std::uint32_t ns_q6() const noexcept { return ns_q6_; }

  constexpr std::uint32_t chunk(std::uint64_t left) const noexcept {
    if (ns_q6_ == 0) return min_;
    const std::uint32_t l = left > kMaxChunkNs ? kMaxChunkNs : static_cast<std::uint32_t>(left);
    const std::uint32_t k = ((l - l / 8u) << 6) / ns_q6_;  // < 2^28: 7/8 of at most 4 ms, in ns * 2^6
    return k > min_ ? k : min_;
  }

  constexpr void learn(std::uint64_t ns, std::uint32_t n) noexcept {
    if (n == 0 || ns > 2u * kMaxChunkNs) return;  // a chunk that long was interrupted at length: no rate
    if (ns_q6_ != 0 && n < kLearnIterations) return;
    std::uint32_t per = (static_cast<std::uint32_t>(ns) << 6) / n;  // ns < 2^23: fits
    if (per == 0) per = 1;
    const std::uint32_t decayed = ns_q6_ - ns_q6_ / 8u;  // an older, slower rate fades by 1/8 per chunk
    ns_q6_ = per > decayed ? per : decayed;
  }

 private:
  static constexpr std::uint32_t kMaxChunkNs = 4'000'000u;
  static constexpr std::uint32_t kLearnIterations = 256;  ///< a read over 256 iterations: < 1/256 of the estimate per ns it costs
  std::uint32_t min_;
  std::uint32_t ns_q6_ = 0;
};

}  // namespace lieact::board
