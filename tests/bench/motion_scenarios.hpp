#pragma once
/// Inputs shared by the motion cost benchmarks (host callgrind counter, board SysTick table):
/// the SE(3) generator with a target that changes every cycle (the worst case for cost: every
/// cycle re-plans both parts, including root finding on the stop surface), precomputed so the
/// measured loop only calls set_target + step.
#include <lieact/motion/generator.hpp>

#include <array>

namespace lieact::bench {

template <typename S>
struct MotionInputs {
  static constexpr int kTargets = 64;
  std::array<SE3<S>, kTargets> targets;
  MotionLimits<S> limits{S(1), S(4), S(40), S(2), S(8), S(80)};
  explicit MotionInputs(std::uint64_t seed) noexcept {
    std::uint64_t x = seed;
    auto next = [&x]() {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      return static_cast<double>(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
    };
    for (auto& t : targets) {
      Twist<S> tw;
      for (int i = 0; i < 6; ++i) tw(i) = static_cast<S>(next());
      t = SE3<S>::exp(tw);
    }
  }
};

/// Runs `cycles` cycles; scenario 0: static target (after the first), 1: new target every
/// cycle. Returns a checksum so the work cannot be optimised away.
template <typename S>
S run_motion(const MotionInputs<S>& in, int scenario, int cycles) noexcept {
  MotionGenerator<S> g(in.limits, static_cast<S>(0.001), SE3<S>());
  g.set_target(in.targets[0]);
  S sum = S(0);
  for (int k = 0; k < cycles; ++k) {
    if (scenario == 1) g.set_target(in.targets[static_cast<std::size_t>(k % MotionInputs<S>::kTargets)]);
    const MotionSample<S> s = g.step();
    sum += s.pose.translation()(0);
  }
  return sum;
}

}  // namespace lieact::bench
