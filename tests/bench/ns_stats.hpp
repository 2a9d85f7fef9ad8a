#pragma once
// Host wall-clock statistics for the benchmarks (steady_clock): the mean ns per call of each
// batch, then p50 / p99 / max over the batches. Benchmarks only: never asserted.
#include <algorithm>
#include <chrono>
#include <vector>

namespace lieact::bench {

struct NsStats {
  double p50 = 0;
  double p99 = 0;
  double max = 0;
};

/// Runs `batch()` `batches` times; each run counts as `per_batch` calls.
template <typename F>
NsStats time_batches(F&& batch, int batches, int per_batch) {
  std::vector<double> ns;
  ns.reserve(static_cast<std::size_t>(batches));
  for (int b = 0; b < batches; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    batch();
    const auto t1 = std::chrono::steady_clock::now();
    ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / per_batch);
  }
  std::sort(ns.begin(), ns.end());
  return {ns[ns.size() / 2], ns[ns.size() * 99 / 100], ns.back()};
}

}  // namespace lieact::bench
