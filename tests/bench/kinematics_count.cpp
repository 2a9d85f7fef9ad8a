// Host instruction counting: `bench_kinematics_count <float|double|fixed> <op-index> <calls>`;
// tests/bench/run-kinematics-bench.sh runs it under callgrind at two call counts and divides
// the difference.
#include "kinematics_ops.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <float|double|fixed> <op-index 0..%d> <calls>\n", argv[0],
                 static_cast<int>(lieact::bench::KinOp::count) - 1);
    return 2;
  }
  const auto op = static_cast<lieact::bench::KinOp>(std::atoi(argv[2]));
  const int calls = std::atoi(argv[3]);
  if (std::strcmp(argv[1], "double") == 0) {
    static const lieact::bench::KinInputs<double> in(0x4B1Eu);
    lieact::bench::run_kin(op, in, calls);
  } else if (std::strcmp(argv[1], "fixed") == 0) {
    static const lieact::bench::KinInputs<lieact::LieFixed> in(0x4B1Eu);
    lieact::bench::run_kin(op, in, calls);
  } else {
    static const lieact::bench::KinInputs<float> in(0x4B1Eu);
    lieact::bench::run_kin(op, in, calls);
  }
  return 0;
}
