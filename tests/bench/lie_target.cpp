// Board cost table: instructions per call of the Lie operations, float, double and the
// fixed-point SE3fx/SO3fx (Fixed<28>, integer only), measured
// with SysTick under QEMU -icount (ticks are proportional to executed instructions there; the
// ratio is calibrated against a loop of known length). Run through
// `LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh <machine> bench_lie_target.elf [calls=N]`.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>


#include "board_ticks.hpp"

#include "lie_ops.hpp"

namespace {

namespace board_ticks = lieact::bench::board_ticks;
using board_ticks::ticks;

void put(const char* s) { lieact::board::write(s); }
using board_ticks::put_fixed;

template <typename S>
double instructions_per_call(lieact::bench::Op op, const lieact::bench::LieInputs<S>& in, int calls,
                             double ticks_per_instruction) {
  const std::uint64_t t0 = ticks();
  lieact::bench::run(op, in, calls);
  const std::uint64_t t1 = ticks();
  return static_cast<double>(t1 - t0) / ticks_per_instruction / calls;
}

lieact::bench::LieInputs<float> g_in_f(0x11EAC7u);
lieact::bench::LieInputs<double> g_in_d(0x11EAC7u);
lieact::bench::LieInputs<lieact::LieFixed> g_in_fx(0x11EAC7u);

}  // namespace

int main() {
  const int calls = board_ticks::cmdline_count("calls=", 2000);
  const std::uint64_t calibration = board_ticks::calibrate();
  const double ticks_per_instruction = static_cast<double>(calibration) / (2.0 * board_ticks::kCalibrationLoop);

  put("lieact Lie-group cost on ");
  put(lieact_board_name());
  put(" (instructions per call, QEMU -icount, baseline loop subtracted)\n");
  {
    char buf[24];
    put("calibration: ");
    lieact::fmt::put_u64(buf, sizeof buf, calibration);
    put(buf);
    put(" SysTick ticks for 400000 instructions\n\n");
  }
  put("| operation | float | double | fixed Q28 | float / fixed |\n|---|---:|---:|---:|---:|\n");
  using lieact::bench::Op;
  const double base_f = instructions_per_call(Op::baseline, g_in_f, calls, ticks_per_instruction);
  const double base_d = instructions_per_call(Op::baseline, g_in_d, calls, ticks_per_instruction);
  const double base_fx = instructions_per_call(Op::baseline, g_in_fx, calls, ticks_per_instruction);
  for (int k = 1; k < static_cast<int>(Op::count); ++k) {
    const auto op = static_cast<Op>(k);
    const double f = instructions_per_call(op, g_in_f, calls, ticks_per_instruction) - base_f;
    const double d = instructions_per_call(op, g_in_d, calls, ticks_per_instruction) - base_d;
    const double q = instructions_per_call(op, g_in_fx, calls, ticks_per_instruction) - base_fx;
    put("| ");
    put(lieact::bench::op_name(op));
    put(" | ");
    put_fixed(f);
    put(" | ");
    put_fixed(d);
    put(" | ");
    put_fixed(q);
    put(" | ");
    put_fixed(q > 0 ? f / q : 0.0);
    put(" |\n");
  }
  put("\n");
  return 0;
}
