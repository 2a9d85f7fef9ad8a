// Board cost table: instructions per call of one control cycle's kinematics (RV-6S), float,
// double and fixed Q28 (LieFixed), measured
// with SysTick under QEMU -icount (ticks are proportional to executed instructions there; the
// ratio is calibrated against a loop of known length). Run through
// `LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh <machine> bench_kinematics_target.elf [calls=N]`.
#include <lieact/board/board.hpp>
#include <lieact/util/format.hpp>


#include "board_ticks.hpp"

#include "kinematics_ops.hpp"

namespace {

namespace board_ticks = lieact::bench::board_ticks;
using board_ticks::ticks;

void put(const char* s) { lieact::board::write(s); }
using board_ticks::put_fixed;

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
lieact::bench::KinInputs<lieact::LieFixed>* g_in_fx = nullptr;

}  // namespace

int main() {
  const int calls = board_ticks::cmdline_count("calls=", 200);
  const std::uint64_t calibration = board_ticks::calibrate();
  const double ticks_per_instruction = static_cast<double>(calibration) / (2.0 * board_ticks::kCalibrationLoop);

  static lieact::bench::KinInputs<float> in_f(0x4B1Eu);
  static lieact::bench::KinInputs<double> in_d(0x4B1Eu);
  static lieact::bench::KinInputs<lieact::LieFixed> in_fx(0x4B1Eu);
  g_in_f = &in_f;
  g_in_d = &in_d;
  g_in_fx = &in_fx;
  put("lieact kinematics cost on ");
  put(lieact_board_name());
  put(" (instructions per call, QEMU -icount, baseline loop subtracted)\n");
  {
    char buf[24];
    put("calibration: ");
    lieact::fmt::put_u64(buf, sizeof buf, calibration);
    put(buf);
    put(" SysTick ticks for 400000 instructions\n\n");
  }
  put("| operation | float | double | fixed Q28 |\n|---|---:|---:|---:|\n");
  using lieact::bench::KinOp;
  const double base_f = instructions_per_call(KinOp::baseline, *g_in_f, calls, ticks_per_instruction);
  const double base_d = instructions_per_call(KinOp::baseline, *g_in_d, calls, ticks_per_instruction);
  const double base_fx = instructions_per_call(KinOp::baseline, *g_in_fx, calls, ticks_per_instruction);
  for (int k = 1; k < static_cast<int>(KinOp::count); ++k) {
    const auto op = static_cast<KinOp>(k);
    const double f = instructions_per_call(op, *g_in_f, calls, ticks_per_instruction) - base_f;
    const double d = instructions_per_call(op, *g_in_d, calls, ticks_per_instruction) - base_d;
    const double fq = instructions_per_call(op, *g_in_fx, calls, ticks_per_instruction) - base_fx;
    put("| ");
    put(lieact::bench::kin_op_name(op));
    put(" | ");
    put_fixed(f);
    put(" | ");
    put_fixed(d);
    put(" | ");
    put_fixed(fq);
    put(" |\n");
  }
  put("\n");
  return 0;
}
