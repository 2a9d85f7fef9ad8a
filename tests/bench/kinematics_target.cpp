// Board cost table: instructions per call of one control cycle's kinematics (RV-6S), float and
// double, measured
// with SysTick under QEMU -icount (ticks are proportional to executed instructions there; the
// ratio is calibrated against a loop of known length). Run through
// `LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh <machine> bench_kinematics_target.elf [calls=N]`.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>

#include <cstring>

#include "kinematics_ops.hpp"

namespace {

volatile std::uint32_t& reg(std::uint32_t addr) { return *reinterpret_cast<volatile std::uint32_t*>(addr); }
constexpr std::uint32_t kSysTickCsr = 0xE000E010u;
constexpr std::uint32_t kSysTickRvr = 0xE000E014u;
constexpr std::uint32_t kSysTickCvr = 0xE000E018u;
constexpr std::uint32_t kReload = 0x00FFFFFFu;

volatile std::uint32_t g_wraps = 0;

/// Monotonic tick count: wraps counted by the SysTick interrupt, re-read on a race.
std::uint64_t ticks() {
  for (;;) {
    const std::uint32_t w0 = g_wraps;
    const std::uint32_t cv = reg(kSysTickCvr);
    const std::uint32_t w1 = g_wraps;
    if (w0 == w1) return static_cast<std::uint64_t>(w0) * (kReload + 1u) + (kReload - cv);
  }
}

void start_systick() {
  reg(kSysTickRvr) = kReload;
  reg(kSysTickCvr) = 0u;
  reg(kSysTickCsr) = 0x7u;  // processor clock, interrupt on wrap, enable
  // The counter reads 0 until its first reload; that reload is not a wrap.
  while (reg(kSysTickCvr) == 0u) {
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

void put(const char* s) { lieact::board::write(s); }
void put_fixed(double v) {  // one decimal
  char buf[24];
  const auto whole = static_cast<std::uint64_t>(v);
  lieact::fmt::put_u64(buf, sizeof buf, whole);
  put(buf);
  put(".");
  lieact::fmt::put_u64(buf, sizeof buf, static_cast<std::uint64_t>((v - static_cast<double>(whole)) * 10.0));
  put(buf);
}

template <typename S>
double instructions_per_call(lieact::bench::KinOp op, const lieact::bench::KinInputs<S>& in, int calls,
                             double ticks_per_instruction) {
  const std::uint64_t t0 = ticks();
  lieact::bench::run_kin(op, in, calls);
  const std::uint64_t t1 = ticks();
  return static_cast<double>(t1 - t0) / ticks_per_instruction / calls;
}

lieact::bench::KinInputs<float>* g_in_f = nullptr;
lieact::bench::KinInputs<double>* g_in_d = nullptr;

}  // namespace

extern "C" void lieact_systick_handler() { g_wraps = g_wraps + 1u; }

int main() {
  int calls = 200;
  char cmd[128];
  if (lieact_board_cmdline(cmd, sizeof cmd) >= 0) {
    if (const char* p = std::strstr(cmd, "calls=")) {
      int v = 0;
      for (p += 6; *p >= '0' && *p <= '9'; ++p) v = v * 10 + (*p - '0');
      if (v > 0) calls = v;
    }
  }
  start_systick();
  constexpr std::uint32_t kLoop = 200000u;
  const std::uint64_t c0 = ticks();
  known_loop(kLoop);
  const std::uint64_t c1 = ticks();
  const double ticks_per_instruction = static_cast<double>(c1 - c0) / (2.0 * kLoop);

  static lieact::bench::KinInputs<float> in_f(0x4B1Eu);
  static lieact::bench::KinInputs<double> in_d(0x4B1Eu);
  g_in_f = &in_f;
  g_in_d = &in_d;
  put("lieact kinematics cost on ");
  put(lieact_board_name());
  put(" (instructions per call, QEMU -icount, baseline loop subtracted)\n");
  {
    char buf[24];
    put("calibration: ");
    lieact::fmt::put_u64(buf, sizeof buf, c1 - c0);
    put(buf);
    put(" SysTick ticks for 400000 instructions\n\n");
  }
  put("| operation | float | double |\n|---|---:|---:|\n");
  using lieact::bench::KinOp;
  const double base_f = instructions_per_call(KinOp::baseline, *g_in_f, calls, ticks_per_instruction);
  const double base_d = instructions_per_call(KinOp::baseline, *g_in_d, calls, ticks_per_instruction);
  for (int k = 1; k < static_cast<int>(KinOp::count); ++k) {
    const auto op = static_cast<KinOp>(k);
    const double f = instructions_per_call(op, *g_in_f, calls, ticks_per_instruction) - base_f;
    const double d = instructions_per_call(op, *g_in_d, calls, ticks_per_instruction) - base_d;
    put("| ");
    put(lieact::bench::kin_op_name(op));
    put(" | ");
    put_fixed(f);
    put(" | ");
    put_fixed(d);
    put(" |\n");
  }
  put("\n");
  return 0;
}
