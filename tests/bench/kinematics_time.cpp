// Host ns per call of the kinematics ops (steady_clock; p50 / p99 / max over 200 batches of
// 64 calls): `bench_kinematics_time`.
#include "kinematics_ops.hpp"
#include "ns_stats.hpp"

#include <cstdio>

template <typename S>
void table(const char* scalar) {
  static const lieact::bench::KinInputs<S> in(0x4B1Eu);
  using lieact::bench::KinOp;
  for (int k = 1; k < static_cast<int>(KinOp::count); ++k) {
    const auto op = static_cast<KinOp>(k);
    const lieact::bench::NsStats t =
        lieact::bench::time_batches([&] { lieact::bench::run_kin(op, in, 64); }, 200, 64);
    std::printf("| %s | %s | %.0f | %.0f | %.0f |\n", lieact::bench::kin_op_name(op), scalar, t.p50, t.p99, t.max);
  }
}

int main() {
  std::printf("| operation | scalar | p50 ns | p99 ns | max ns |\n|---|---|---:|---:|---:|\n");
  table<double>("double");
  table<float>("float");
  table<lieact::LieFixed>("fixed Q28");
  return 0;
}
