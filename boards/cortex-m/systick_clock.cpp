// SysTickClock (include/lieact/board/systick_clock.hpp) and the SysTick interrupt entry. The
// entry replaces the weak default only in images that use SysTickClock (static library).
#include <lieact/board/cortex_m.hpp>
#include <lieact/board/systick_clock.hpp>
#include <lieact/util/divide.hpp>

namespace lieact::board {
namespace {

using cortex_m::reg32;
constexpr std::uintptr_t kCsr = 0xE000E010u;
constexpr std::uintptr_t kRvr = 0xE000E014u;
constexpr std::uintptr_t kCvr = 0xE000E018u;
constexpr std::uint32_t kCsrEnable = 1u << 0;
constexpr std::uint32_t kCsrTickInt = 1u << 1;
constexpr std::uint32_t kCsrClkSource = 1u << 2;  // processor clock
constexpr std::uint32_t kMaxReload = 0x00FFFFFFu;
constexpr std::uint32_t kMinReload = 255u;

std::atomic<SysTickClock*> g_clock{nullptr};

}  // namespace

hal::HalStatus SysTickClock::start() noexcept {
  if (started_.load(std::memory_order_relaxed)) return hal::HalStatus::AlreadyStarted;
  if (cpu_hz_ == 0 || reload_ < kMinReload || reload_ > kMaxReload) return hal::HalStatus::BadArgument;
  SysTickClock* expected = nullptr;
  if (!g_clock.compare_exchange_strong(expected, this)) return hal::HalStatus::AlreadyStarted;
  reg32(kCsr) = 0u;
  base_.store(0);
  last_ticks_ = 0;
  wraps_.store(0, std::memory_order_relaxed);
  cortex_m::systick_set_priority(0u);
  reg32(kRvr) = reload_;
  reg32(kCvr) = 0u;  // any write clears the counter (and COUNTFLAG)
  reg32(kCsr) = kCsrClkSource | kCsrTickInt | kCsrEnable;
  // The counter reads 0 until its first reload, which is not a wrap.
  while (reg32(kCvr) == 0u) {
  }
  started_.store(true, std::memory_order_release);
  return hal::HalStatus::Ok;
}

void SysTickClock::stop() noexcept {
  if (!started_.load(std::memory_order_relaxed)) return;
  reg32(kCsr) = 0u;
  started_.store(false, std::memory_order_release);
  g_clock.store(nullptr, std::memory_order_release);
}

void SysTickClock::on_systick_interrupt() noexcept {
  base_.advance(static_cast<TimeNs>(reload_) + 1);
  wraps_.store(wraps_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
}

std::uint64_t SysTickClock::ticks() const noexcept {
  if (!started_.load(std::memory_order_acquire)) return 0;
  const std::uint32_t r = reload_;
  for (;;) {
    const TimeNs b1 = base_.load();
    std::uint32_t cv = reg32(kCvr);
    const bool pending = (reg32(cortex_m::kScbIcsr) & cortex_m::kIcsrPendStSet) != 0u;
    std::uint64_t elapsed = r - cv;
    if (pending) {
      // The wrap happened and its interrupt has not run: count the period here. Re-read the
      // counter, which now certainly shows the new period (or 0, just before the reload).
      cv = reg32(kCvr);
      elapsed = cv == 0u ? r : static_cast<std::uint64_t>(r) + 1u + (r - cv);
    }
    const TimeNs b2 = base_.load();
    if (b1 == b2) return static_cast<std::uint64_t>(b1) + elapsed;
  }
}

TimeNs SysTickClock::to_ns(std::uint64_t t) const noexcept {
  return static_cast<TimeNs>(util::ticks_to_ns(t, cpu_hz_));  // no 64-bit divide (util/divide.hpp)
}

TimeNs SysTickClock::now() const noexcept {
  // QEMU may show the reloaded counter before its timer callback sets the SysTick pending bit;
  // ticks() then reads one period short. Never report less than before (the clock then holds
  // for at most one period instead of stepping back).
  const std::uint64_t t = ticks();
  std::uint64_t r = 0;
  {
    cortex_m::InterruptLock lock;
    if (t > last_ticks_) last_ticks_ = t;
    r = last_ticks_;
  }
  return to_ns(r);
}

hal::HalStatus SysTickClock::wait_until(TimeNs deadline) noexcept {
  if (!time_valid(deadline)) return hal::HalStatus::BadArgument;
  if (!started_.load(std::memory_order_acquire)) return hal::HalStatus::Unsupported;
  const TimeNs period_ns = to_ns(static_cast<std::uint64_t>(reload_) + 1u);
  for (;;) {
    const TimeNs t = now();
    if (t >= deadline) return hal::HalStatus::Ok;
    if (deadline - t > period_ns) cortex_m::wait_for_interrupt();
  }
}

}  // namespace lieact::board

extern "C" void lieact_systick_handler() {
  lieact::board::SysTickClock* c = lieact::board::g_clock.load(std::memory_order_acquire);
  if (c != nullptr) c->on_systick_interrupt();
}
