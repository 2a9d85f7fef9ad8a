#pragma once
/// ApbTimerClock: a hal::Clock from a free-running CMSDK APB timer (MPS2 boards). The 32-bit
/// down counter runs at the APB clock (25 MHz: 40 ns resolution, one wrap every 171 s) and is
/// extended to 64 bits in software on every read, so time cannot be lost to late or coalesced
/// interrupts (which a SysTick-reload count suffers under an emulator whose host is busy).
/// Contract: now() from any context (the extension runs with interrupts masked for a few
/// instructions); now() must be called at least once per counter wrap (the control task reads
/// it every cycle). wait_until() sleeps with WFI and needs a periodic interrupt to wake it
/// (the board keeps SysTick running for that); returns Ok, BadArgument for an invalid deadline,
/// Unsupported before start(). SpinningApbTimerClock can idle in a delay loop instead (set_spin).
#include <cstdint>
#include <lieact/board/cortex_m.hpp>
#include <lieact/board/spin_pacer.hpp>
#include <lieact/hal/clock.hpp>
#include <lieact/util/divide.hpp>

namespace lieact::board {

/// Spin: wait_until can idle in a delay loop instead of WFI (set_spin; the HIL's instruction
/// clock, SpinningApbTimerClock); the images that never spin (the production MXT images) leave
/// the loop and its pacer out (ApbTimerClock: WFI only, flash).
template <bool Spin>
class BasicApbTimerClock final : public hal::Clock {
  using InterruptLock = cortex_m::InterruptLock;
  static volatile std::uint32_t& reg32(std::uintptr_t a) noexcept { return cortex_m::reg32(a); }
 public:
  constexpr BasicApbTimerClock(std::uintptr_t base, std::uint32_t hz) noexcept : base_(base), hz_(hz) {}

  /// Starts the counter from 0xFFFFFFFF, no interrupt. Ok, AlreadyStarted, BadArgument (hz 0).
  hal::HalStatus start() noexcept {
    if (started_) return hal::HalStatus::AlreadyStarted;
    if (hz_ == 0) return hal::HalStatus::BadArgument;
    reg32(base_ + kCtrl) = 0;
    reg32(base_ + kReload) = 0xFFFFFFFFu;
    reg32(base_ + kValue) = 0xFFFFFFFFu;
    last_ = 0xFFFFFFFFu;
    ticks_ = 0;
    reg32(base_ + kCtrl) = 1u;  // enable
    started_ = true;
    return hal::HalStatus::Ok;
  }

  TimeNs now() const noexcept override {
    if (!started_) return 0;
    std::uint64_t t = 0;
    {
      InterruptLock lock;
      const std::uint32_t v = reg32(base_ + kValue);
      ticks_ += static_cast<std::uint32_t>(last_ - v);  // down counter, modulo 2^32
      last_ = v;
      t = ticks_;
    }
    return static_cast<TimeNs>(util::ticks_to_ns(t, hz_));  // t 40 at 25 MHz, no 64-bit divide
  }

  hal::HalStatus wait_until(TimeNs deadline) noexcept override {
    if (!time_valid(deadline)) return hal::HalStatus::BadArgument;
    if (!started_) return hal::HalStatus::Unsupported;
    if constexpr (!Spin) {
      while (now() < deadline) cortex_m::wait_for_interrupt();
      return hal::HalStatus::Ok;
    }
    for (TimeNs t = now(); t < deadline;) {
      if (spin_.min_iterations() == 0) {
        cortex_m::wait_for_interrupt();
        t = now();
        continue;
      }
      const std::uint32_t n = spin_.chunk(static_cast<std::uint64_t>(deadline - t));
      for (std::uint32_t i = 0; i < n; ++i) asm volatile("" ::: "memory");
      const TimeNs after = now();
      spin_.learn(static_cast<std::uint64_t>(after - t), n);
      t = after;
    }
    return hal::HalStatus::Ok;
  }

  /// Idle by spinning instead of WFI (0 = WFI, the default): for QEMU's -icount with
  /// sleep=off, where a guest that never sleeps keeps an instruction-driven clock, so a starved
  /// emulator slows the board's time instead of warping it by host time (docs/hil.md, "Under
  /// load"). `iterations` of a register-free delay loop is the shortest spin between two reads
  /// of the counter; longer waits spin in chunks sized from the loop's measured rate
  /// (SpinPacer), so a wait reads the counter a few times, not once per `iterations`.
  void set_spin(std::uint32_t iterations) noexcept
    requires Spin
  {
    spin_ = SpinPacer(iterations);
  }

 private:
  static constexpr std::uintptr_t kCtrl = 0x0, kValue = 0x4, kReload = 0x8;
  std::uintptr_t base_;
  std::uint32_t hz_;
  bool started_ = false;
  SpinPacer spin_;
  mutable std::uint32_t last_ = 0xFFFFFFFFu;
  mutable std::uint64_t ticks_ = 0;
};

using ApbTimerClock = BasicApbTimerClock<false>;
using SpinningApbTimerClock = BasicApbTimerClock<true>;

}  // namespace lieact::board
