// Board cost of the motion generator: instructions per cycle, float, double and fixed point
// (MotionGenerator<PlanFixed, LieFixed>), static target
// and a target that changes every cycle, measured with SysTick under QEMU -icount (ticks are
// proportional to executed instructions there; calibrated against a loop of known length;
// the counter reads 0 until its first reload, so timing starts after it). Run through
// `LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh <machine> bench_motion_target.elf [cycles=N]`.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>


#include "board_ticks.hpp"

#include "motion_scenarios.hpp"

namespace {

namespace board_ticks = lieact::bench::board_ticks;
using board_ticks::ticks;

void put(const char* s) { lieact::board::write(s); }
void put_u(std::uint64_t v) {
  char buf[24];
  lieact::fmt::put_u64(buf, sizeof buf, v);
  put(buf);
}

volatile float g_sink_f = 0;
volatile double g_sink_d = 0;
volatile std::int64_t g_sink_fx = 0;

template <typename S>
double per_cycle(const lieact::bench::MotionInputs<S>& in, int scenario, int cycles, double tpi) {
  const std::uint64_t t0 = ticks();
  const S a = lieact::bench::run_motion(in, scenario, cycles);
  const std::uint64_t t1 = ticks();
  const S b = lieact::bench::run_motion(in, scenario, 2 * cycles);
  const std::uint64_t t2 = ticks();
  if (sizeof(S) == 4) g_sink_f = static_cast<float>(a + b); else g_sink_d = static_cast<double>(a + b);
  // Difference of two runs: construction and the first cycles cancel.
  return (static_cast<double>(t2 - t1) - static_cast<double>(t1 - t0)) / tpi / cycles;
}

double per_cycle_fixed(const lieact::bench::MotionInputsFixed& in, int scenario, int cycles, double tpi) {
  const std::uint64_t t0 = ticks();
  const std::int64_t a = lieact::bench::run_motion(in, scenario, cycles);
  const std::uint64_t t1 = ticks();
  const std::int64_t b = lieact::bench::run_motion(in, scenario, 2 * cycles);
  const std::uint64_t t2 = ticks();
  g_sink_fx = a + b;
  return (static_cast<double>(t2 - t1) - static_cast<double>(t1 - t0)) / tpi / cycles;
}

lieact::bench::MotionInputs<float> g_in_f(0x5EEDu);
lieact::bench::MotionInputsFixed g_in_fx(0x5EEDu);
lieact::bench::MotionInputs<double> g_in_d(0x5EEDu);

}  // namespace

int main() {
  const int cycles = board_ticks::cmdline_count("cycles=", 400);
  const std::uint64_t calibration = board_ticks::calibrate();
  const double tpi = static_cast<double>(calibration) / (2.0 * board_ticks::kCalibrationLoop);
  put("lieact motion generator cost on ");
  put(lieact_board_name());
  put(" (instructions per cycle, QEMU -icount)\n\n| scenario | float | double | fixed (Q40 plan, Q28 poses) |\n|---|---:|---:|---:|\n");
  const char* names[2] = {"static target", "target changes every cycle"};
  for (int s = 0; s < 2; ++s) {
    put("| ");
    put(names[s]);
    put(" | ");
    put_u(static_cast<std::uint64_t>(per_cycle(g_in_f, s, cycles, tpi)));
    put(" | ");
    put_u(static_cast<std::uint64_t>(per_cycle(g_in_d, s, cycles, tpi)));
    put(" | ");
    put_u(static_cast<std::uint64_t>(per_cycle_fixed(g_in_fx, s, cycles, tpi)));
    put(" |\n");
  }
  put("\n");
  return 0;
}
