// Host wall-clock cost (ns per call) with Google Benchmark; reported, never asserted.
#include <benchmark/benchmark.h>

#include "lie_ops.hpp"

namespace {
template <typename S>
void BM_lie(benchmark::State& state) {
  static const lieact::bench::LieInputs<S> in(0x11EAC7u);
  const auto op = static_cast<lieact::bench::Op>(state.range(0));
  state.SetLabel(lieact::bench::op_name(op));
  for (auto _ : state) lieact::bench::run(op, in, 64);
  // Time per call (not per 64-call iteration).
  state.counters["per_call"] = benchmark::Counter(static_cast<double>(state.iterations()) * 64.0,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
}  // namespace

BENCHMARK(BM_lie<double>)->DenseRange(0, static_cast<int>(lieact::bench::Op::count) - 1);
BENCHMARK(BM_lie<float>)->DenseRange(0, static_cast<int>(lieact::bench::Op::count) - 1);
BENCHMARK_MAIN();
