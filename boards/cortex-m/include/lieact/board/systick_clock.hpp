#pragma once
/// lieact::hal::Clock on the Cortex-M SysTick timer: 64-bit nanoseconds from boot of the
/// clock, built from the reloads counted by the SysTick interrupt plus the current count.
///
/// time_ticks = base + (R - CVR), where R is the reload value, CVR the 24-bit down-counter and
/// base the number of completed periods times (R + 1), kept in a Clock64 (sequence lock on
/// 32-bit atomics: the SysTick ISR is its only writer). A reader takes base, CVR, the
/// SysTick pending bit and base again and retries when base changed; when the wrap already
/// happened but its interrupt is pending (a reader with interrupts masked, or in an ISR),
/// it adds the period itself. ns = ticks * 10^9 / cpu_hz (exact integer arithmetic).
///
/// - SysTick runs on the processor clock; its interrupt gets priority 0 (the most urgent) so
///   no reader can preempt the writer mid-update (Clock64's progress rule).
/// - Right after it is enabled the counter reads 0 until its first reload; that reload is not
///   a wrap: start() waits for it before the clock is published.
/// - A reader that keeps interrupts masked for more than one period loses a period
///   (unavoidable with one pending bit): keep masked sections shorter than 1 / tick_hz.
/// - Under QEMU the count follows the emulated clock; with -icount shift=N it follows executed
///   instructions (2^N ns per instruction), so time is repeatable.
///
/// Contract (hal::Clock): now() from any context, monotonic; wait_until() from the task:
/// sleeps with WFI while more than one tick period remains, then polls, so it returns within
/// a few instructions of the deadline; Ok, BadArgument (invalid time), Unsupported (start()
/// was not called: nothing would wake the core).

#include <cstdint>

#include <lieact/activation/clock64.hpp>
#include <lieact/hal/clock.hpp>

namespace lieact::board {

class SysTickClock final : public hal::Clock {
 public:
  /// cpu_hz: SysTick input (processor) clock; tick_hz: interrupt rate (reload = cpu_hz /
  /// tick_hz - 1 must fit 24 bits and be at least 255).
  constexpr SysTickClock(std::uint32_t cpu_hz, std::uint32_t tick_hz) noexcept
      : cpu_hz_(cpu_hz), reload_(tick_hz == 0 ? 0u : cpu_hz / tick_hz - 1u) {}

  /// Programs and starts SysTick and makes this instance the SysTick handler's clock.
  /// Ok, AlreadyStarted (another SysTickClock owns SysTick), BadArgument (reload out of range).
  hal::HalStatus start() noexcept;
  void stop() noexcept;

  TimeNs now() const noexcept override;
  hal::HalStatus wait_until(TimeNs deadline) noexcept override;

  /// Raw processor-clock ticks since start() (the value now() converts).
  std::uint64_t ticks() const noexcept;
  std::uint32_t reload() const noexcept { return reload_; }
  std::uint32_t cpu_hz() const noexcept { return cpu_hz_; }
  /// SysTick interrupts handled since start().
  std::uint32_t wraps() const noexcept { return wraps_.load(std::memory_order_relaxed); }

  void on_systick_interrupt() noexcept;  ///< SysTick ISR only

 private:
  TimeNs to_ns(std::uint64_t ticks) const noexcept;

  std::uint32_t cpu_hz_;
  std::uint32_t reload_;
  Clock64 base_;
  std::atomic<std::uint32_t> wraps_{0};
  std::atomic<bool> started_{false};
  /// Largest tick count returned so far (updated with interrupts masked): keeps now()
  /// monotonic when an emulator shows a reloaded counter before it sets the pending bit.
  mutable std::uint64_t last_ticks_ = 0;
};

}  // namespace lieact::board
