#pragma once
/// Instruction counting on the QEMU Cortex-M boards for the board benchmarks: SysTick runs on
/// the processor clock, and under `-icount shift=N` its ticks are proportional to executed
/// instructions; `known_loop` (two instructions per iteration) calibrates the ratio.
/// Include in exactly one translation unit of a bench image (it defines the SysTick handler).
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>

#include <cstddef>
#include <cstdint>

namespace lieact::bench::board_ticks {

inline volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
inline constexpr std::uint32_t kCsr = 0xE000E010u;
inline constexpr std::uint32_t kRvr = 0xE000E014u;
inline constexpr std::uint32_t kCvr = 0xE000E018u;
inline constexpr std::uint32_t kReload = 0x00FFFFFFu;

inline volatile std::uint32_t g_wraps = 0;

/// Monotonic tick count: wraps counted by the SysTick interrupt, re-read on a race.
inline std::uint64_t ticks() {
  for (;;) {
    const std::uint32_t w0 = g_wraps;
    const std::uint32_t cv = reg(kCvr);
    const std::uint32_t w1 = g_wraps;
    if (w0 == w1) return static_cast<std::uint64_t>(w0) * (kReload + 1u) + (kReload - cv);
  }
}

inline void start() {
  reg(kRvr) = kReload;
  reg(kCvr) = 0u;
  reg(kCsr) = 0x7u;  // processor clock, interrupt on wrap, enable
  // The counter reads 0 until its first reload; that reload is not a wrap.
  while (reg(kCvr) == 0u) {
  }
}

__attribute__((noinline)) inline void known_loop(std::uint32_t n) {
  asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(n)
      :
      : "cc");
}

/// Starts SysTick and measures the loop of known length: returns the ticks it took for
/// 2 * kCalibrationLoop instructions.
inline constexpr std::uint32_t kCalibrationLoop = 200000u;
inline std::uint64_t calibrate() {
  start();
  const std::uint64_t c0 = ticks();
  known_loop(kCalibrationLoop);
  return ticks() - c0;
}

/// The value of a "word=N" on the image's command line (N > 0), or `fallback`.
inline int cmdline_count(const char* word, int fallback) {
  char cmd[128];
  if (lieact_board_cmdline(cmd, sizeof cmd) < 0) return fallback;
  std::size_t len = 0;
  while (word[len] != '\0') ++len;
  for (const char* p = cmd; *p != '\0'; ++p) {
    std::size_t k = 0;
    while (k < len && p[k] == word[k]) ++k;
    if (k != len) continue;
    int v = 0;
    for (const char* q = p + len; *q >= '0' && *q <= '9'; ++q) v = v * 10 + (*q - '0');
    return v > 0 ? v : fallback;
  }
  return fallback;
}

/// Writes v with one decimal.
inline void put_fixed(double v) {
  char buf[24];
  const auto whole = static_cast<std::uint64_t>(v);
  lieact::fmt::put_u64(buf, sizeof buf, whole);
  lieact::board::write(buf);
  lieact::board::write(".");
  lieact::fmt::put_u64(buf, sizeof buf, static_cast<std::uint64_t>((v - static_cast<double>(whole)) * 10.0));
  lieact::board::write(buf);
}

}  // namespace lieact::bench::board_ticks

extern "C" void lieact_systick_handler() {
  lieact::bench::board_ticks::g_wraps = lieact::bench::board_ticks::g_wraps + 1u;
}
