// Host instruction counting: `bench_lie_count <float|double|fixed> <op-index> <calls>` runs one op;
// tests/bench/run-bench.sh runs it under callgrind at two call counts and divides the
// difference, so start-up and input preparation cancel out.
#include "lie_ops.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <float|double|fixed> <op-index 0..%d> <calls>\n", argv[0],
                 static_cast<int>(lieact::bench::Op::count) - 1);
    return 2;
  }
  const auto op = static_cast<lieact::bench::Op>(std::atoi(argv[2]));
  const int calls = std::atoi(argv[3]);
  if (std::strcmp(argv[1], "double") == 0) {
    static const lieact::bench::LieInputs<double> in(0x11EAC7u);
    lieact::bench::run(op, in, calls);
  } else if (std::strcmp(argv[1], "fixed") == 0) {
    static const lieact::bench::LieInputs<lieact::LieFixed> in(0x11EAC7u);
    lieact::bench::run(op, in, calls);
  } else {
    static const lieact::bench::LieInputs<float> in(0x11EAC7u);
    lieact::bench::run(op, in, calls);
  }
  return 0;
}
