// SysTickClock on the Cortex-M boards under QEMU: monotonic across many reloads, correct while
// the SysTick interrupt is held pending, wait_until semantics, and (run with `icount=1` under
// -icount shift=0) time proportional to executed instructions.
#include <lieact/board/board.hpp>
#include <lieact/board/cortex_m.hpp>
#include <lieact/board/systick_clock.hpp>
#include <lieact_test/test.hpp>

#include <cstring>

namespace {

using lieact::TimeNs;
using lieact::hal::HalStatus;
namespace cm = lieact::board::cortex_m;

// 10 kHz: short periods, so a test sees many reloads quickly.
lieact::board::SysTickClock g_clock(LIEACT_BOARD_CPU_HZ, 10000u);

void ensure_started() {
  if (g_clock.wraps() == 0 && g_clock.now() == 0) {
    const HalStatus s = g_clock.start();
    LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::AlreadyStarted);
  }
}

__attribute__((noinline)) void known_loop(std::uint32_t n) {
  asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(n)
      :
      : "cc");
}

bool cmdline_has(const char* word) {
  char cmd[128];
  if (lieact_board_cmdline(cmd, sizeof cmd) < 0) return false;
  return std::strstr(cmd, word) != nullptr;
}

}  // namespace

// test_systick_clock_icount runs the image with icount=1 (the runner refuses other words).
LIEACT_TEST_WORDS("icount=1");

LIEACT_TEST(systick_clock_start_and_arguments) {
  lieact::board::SysTickClock not_started(LIEACT_BOARD_CPU_HZ, 1000u);
  LIEACT_CHECK(not_started.now() == 0);
  LIEACT_CHECK(not_started.wait_until(1) == HalStatus::Unsupported);
  lieact::board::SysTickClock too_slow(LIEACT_BOARD_CPU_HZ, 1u);  // reload beyond 24 bits
  LIEACT_CHECK(too_slow.start() == HalStatus::BadArgument);
  ensure_started();
  LIEACT_CHECK(not_started.start() == HalStatus::AlreadyStarted);  // SysTick has one owner
  LIEACT_CHECK(g_clock.reload() == LIEACT_BOARD_CPU_HZ / 10000u - 1u);
  LIEACT_CHECK(g_clock.wait_until(-1) == HalStatus::BadArgument);
  LIEACT_CHECK(g_clock.wait_until(lieact::kTimeMax + 1) == HalStatus::BadArgument);
}

LIEACT_TEST(systick_clock_is_monotonic_across_reloads) {
  ensure_started();
  const std::uint32_t w0 = g_clock.wraps();
  TimeNs prev = g_clock.now();
  std::uint32_t reads = 0;
  std::uint32_t backwards = 0;
  while (g_clock.wraps() - w0 < 50u) {
    const TimeNs t = g_clock.now();
    if (t < prev) ++backwards;
    prev = t;
    ++reads;
  }
  lieact::test::print_u64("reads across 50 reloads ", reads);
  LIEACT_CHECK(backwards == 0);
  LIEACT_CHECK(reads > 50u);
}

LIEACT_TEST(systick_clock_counts_a_pending_reload) {
  ensure_started();
  // With interrupts masked the reload's interrupt stays pending: now() must add the period
  // itself, and agree with the value after the interrupt has run.
  for (int round = 0; round < 20; ++round) {
    const TimeNs before = g_clock.now();
    TimeNs masked = 0;
    std::uint32_t w_masked = 0;
    {
      cm::InterruptLock lock;
      w_masked = g_clock.wraps();
      while ((cm::reg32(cm::kScbIcsr) & cm::kIcsrPendStSet) == 0u) {
      }
      masked = g_clock.now();
    }
    const TimeNs after = g_clock.now();
    LIEACT_CHECK(masked >= before);
    LIEACT_CHECK(after >= masked);
    // At least the pending one; more when the emulator's host delayed us past another period.
    LIEACT_CHECK(g_clock.wraps() >= w_masked + 1u);
  }
}

LIEACT_TEST(systick_clock_wait_until_reaches_the_deadline) {
  ensure_started();
  LIEACT_CHECK(g_clock.wait_until(0) == HalStatus::Ok);  // past: at once
  TimeNs deadline = g_clock.now();
  for (int i = 0; i < 20; ++i) {
    deadline += 250'000;  // 0.25 ms: WFI part then polling part
    LIEACT_CHECK(g_clock.wait_until(deadline) == HalStatus::Ok);
    LIEACT_CHECK(g_clock.now() >= deadline);
  }
}

LIEACT_TEST(systick_clock_follows_instructions_under_icount) {
  if (!cmdline_has("icount=1")) {
    lieact::test::print("  (skipped: run with icount=1 under -icount shift=0)\n");
    return;
  }
  ensure_started();
  // Under -icount shift=0 each instruction is 1 ns of virtual time: a loop of 2 n
  // instructions takes about 2 n ns; twice the loop, twice the time.
  const std::uint32_t n = 200000u;
  const std::uint64_t t0 = g_clock.ticks();
  known_loop(n);
  const std::uint64_t t1 = g_clock.ticks();
  known_loop(2u * n);
  const std::uint64_t t2 = g_clock.ticks();
  const double a = static_cast<double>(t1 - t0);
  const double b = static_cast<double>(t2 - t1);
  lieact::test::print_u64("ticks for n iterations ", t1 - t0);
  lieact::test::print_u64("ticks for 2n iterations ", t2 - t1);
  LIEACT_CHECK(a > 0.0);
  LIEACT_CHECK_NEAR(b / a, 2.0, 0.02);
  const double ns_per_iteration = static_cast<double>(g_clock.now() >= 0 ? (t1 - t0) : 0) *
                                  (1e9 / static_cast<double>(LIEACT_BOARD_CPU_HZ)) / static_cast<double>(n);
  lieact::test::print_value("ns per loop iteration (2 instructions)", ns_per_iteration);
  LIEACT_CHECK_NEAR(ns_per_iteration, 2.0, 0.1);
}
