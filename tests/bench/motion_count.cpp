// Host instruction counting of the motion generator: `bench_motion_count <float|double|fixed>
// <scenario 0|1> <cycles>`; run-motion-bench.sh runs it under callgrind at two cycle counts
// and divides the difference (start-up cancels).
#include "motion_scenarios.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <float|double|fixed> <scenario 0 static|1 target every cycle> <cycles>\n", argv[0]);
    return 2;
  }
  const int scenario = std::atoi(argv[2]);
  const int cycles = std::atoi(argv[3]);
  double r = 0;
  if (std::strcmp(argv[1], "double") == 0) {
    static const lieact::bench::MotionInputs<double> in(0x5EEDu);
    r = lieact::bench::run_motion(in, scenario, cycles);
  } else if (std::strcmp(argv[1], "fixed") == 0) {  // MotionGenerator<PlanFixed, LieFixed>
    static const lieact::bench::MotionInputsFixed in(0x5EEDu);
    r = static_cast<double>(lieact::bench::run_motion(in, scenario, cycles));
  } else {
    static const lieact::bench::MotionInputs<float> in(0x5EEDu);
    r = static_cast<double>(lieact::bench::run_motion(in, scenario, cycles));
  }
  std::printf("%.17g\n", r);
  return 0;
}
