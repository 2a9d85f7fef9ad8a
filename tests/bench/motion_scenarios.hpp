#pragma once
/// Inputs shared by the motion cost benchmarks (host callgrind counter, board SysTick table):
/// the SE(3) generator with a target that changes every cycle (the worst case for cost: every
/// cycle re-plans both parts, including root finding on the stop surface), precomputed so the
/// measured loop only calls set_target + step.
#include <lieact/motion/generator.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

#include <array>
#include <cstdint>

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

/// The same inputs for the fixed-point generator MotionGenerator<PlanFixed, LieFixed>:
/// targets built in double and converted to SE3fx, limits in PlanFixed (Q40).
struct MotionInputsFixed {
  static constexpr int kTargets = MotionInputs<double>::kTargets;
  std::array<SE3fx, kTargets> targets;
  MotionLimits<PlanFixed> limits{PlanFixed(1), PlanFixed(4), PlanFixed(40), PlanFixed(2), PlanFixed(8), PlanFixed(80)};
  explicit MotionInputsFixed(std::uint64_t seed) noexcept {
    const MotionInputs<double> d(seed);
    for (int k = 0; k < kTargets; ++k) {
      const SE3d& t = d.targets[static_cast<std::size_t>(k)];
      targets[static_cast<std::size_t>(k)] = SE3fx::from_rotation_translation_unchecked(
          t.rotation_matrix().cast<LieFixed>(), t.translation().cast<LieFixed>());
    }
  }
};

/// run_motion for the fixed-point generator; the checksum is the sum of raw x translations.
inline std::int64_t run_motion(const MotionInputsFixed& in, int scenario, int cycles) noexcept {
  MotionGenerator<PlanFixed, LieFixed> g(in.limits, PlanFixed(0.001), SE3fx());
  g.set_target(in.targets[0]);
  std::int64_t sum = 0;
  for (int k = 0; k < cycles; ++k) {
    if (scenario == 1) g.set_target(in.targets[static_cast<std::size_t>(k % MotionInputsFixed::kTargets)]);
    const MotionSample<LieFixed> s = g.step();
    sum += s.pose.translation()(0).raw();
  }
  return sum;
}

}  // namespace lieact::bench
