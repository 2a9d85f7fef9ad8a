// Host ns per cycle of the motion generator (steady_clock): `bench_motion_time [runs]`. Each
// run is a fresh generator stepped 1000 cycles (static target from rest, or a new target every
// cycle); the table gives p50 / p99 / max over the runs of the mean ns per cycle, for double,
// float and fixed point (MotionGenerator<PlanFixed, LieFixed>). run-motion-bench.sh runs it.
#include "motion_scenarios.hpp"
#include "ns_stats.hpp"

#include <cstdio>
#include <cstdlib>

namespace {

volatile double g_sink = 0;  // keeps the runs observable

template <typename In>
void row(const char* scalar, const In& in, int runs) {
  constexpr int kCycles = 1000;
  for (int scenario = 0; scenario < 2; ++scenario) {
    const lieact::bench::NsStats t = lieact::bench::time_batches(
        [&] { g_sink = g_sink + static_cast<double>(lieact::bench::run_motion(in, scenario, kCycles)); },
        runs, kCycles);
    std::printf("| %s | %s | %.0f | %.0f | %.0f |\n", scalar,
                scenario == 0 ? "static target" : "target every cycle", t.p50, t.p99, t.max);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int runs = argc > 1 ? std::atoi(argv[1]) : 200;
  if (runs < 1) {
    std::fprintf(stderr, "usage: %s [runs >= 1]\n", argv[0]);
    return 2;
  }
  static const lieact::bench::MotionInputs<double> in_d(0x5EEDu);
  static const lieact::bench::MotionInputs<float> in_f(0x5EEDu);
  static const lieact::bench::MotionInputsFixed in_fx(0x5EEDu);
  std::printf("| scalar | scenario | p50 ns/cycle | p99 ns/cycle | max ns/cycle |\n|---|---|---:|---:|---:|\n");
  row("double", in_d, runs);
  row("float", in_f, runs);
  row("fixed (Q40 plan, Q28 poses)", in_fx, runs);
  return 0;
}
