// Host ns per call of the kinematics ops (steady_clock; p50 / p99 / max over 200 batches of
// 64 calls): `bench_kinematics_time`.
#include "kinematics_ops.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

template <typename S>
void table(const char* scalar) {
  static const lieact::bench::KinInputs<S> in(0x4B1Eu);
  using lieact::bench::KinOp;
  for (int k = 1; k < static_cast<int>(KinOp::count); ++k) {
    const auto op = static_cast<KinOp>(k);
    std::vector<double> ns;
    for (int b = 0; b < 200; ++b) {
      const auto t0 = std::chrono::steady_clock::now();
      lieact::bench::run_kin(op, in, 64);
      const auto t1 = std::chrono::steady_clock::now();
      ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / 64.0);
    }
    std::sort(ns.begin(), ns.end());
    std::printf("| %s | %s | %.0f | %.0f | %.0f |\n", lieact::bench::kin_op_name(op), scalar, ns[ns.size() / 2],
                ns[ns.size() * 99 / 100], ns.back());
  }
}

int main() {
  std::printf("| operation | scalar | p50 ns | p99 ns | max ns |\n|---|---|---:|---:|---:|\n");
  table<double>("double");
  table<float>("float");
  table<lieact::LieFixed>("fixed Q28");
  return 0;
}
