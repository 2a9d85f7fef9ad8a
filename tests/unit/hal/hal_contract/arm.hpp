#pragma once
/// RobotArm contract (lieact/hal/robot_arm.hpp). Fixture:
///   using S = ...; static constexpr int N; static constexpr const char* kName;
///   RobotArm<S, N>& arm();
///   void cycle();                 // one servo period of the arm passes
///   Eigen::Matrix<S,N,1> q_min(), q_max(), qd_max();
///   int settle_cycles();          // cycles enough to reach any reachable set-point
///   TimeNs now();                 // time to stamp commands with
#include <lieact/hal/robot_arm.hpp>
#include <lieact/scalar/traits.hpp>

#include <limits>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct ArmContract {
  using S = typename F::S;
  static constexpr int N = F::N;
  using Vector = Eigen::Matrix<S, N, 1>;

  static double tol() { return sizeof(S) == 4 ? 1e-4 : 1e-9; }

  static Vector random_inside(F& f, lieact::test::Rng& rng, double margin) {
    Vector q;
    const Vector lo = f.q_min(), hi = f.q_max();
    for (int i = 0; i < N; ++i) {
      const double l = static_cast<double>(lo(i)), h = static_cast<double>(hi(i));
      const double m = margin * (h - l);
      q(i) = static_cast<S>(rng.uniform(l + m, h - m));
    }
    return q;
  }

  /// Cycles until a sample is read (Ok or Fault); returns its status.
  static HalStatus next_sample(F& f, JointFeedback<S, N>& fb) {
    for (int k = 0; k < kSettleAttempts; ++k) {
      f.cycle();
      const HalStatus s = f.arm().read_feedback(fb);
      if (s != HalStatus::WouldBlock) return s;
    }
    return HalStatus::WouldBlock;
  }

  static void lifecycle() {
    F f;
    RobotArm<S, N>& a = f.arm();
    JointFeedback<S, N> fb;
    LIEACT_CHECK(a.state() == LinkState::Down);
    LIEACT_CHECK(a.read_feedback(fb) == HalStatus::NotStarted);
    LIEACT_CHECK(a.command(Vector::Zero(), f.now()) == HalStatus::NotStarted);
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    LIEACT_CHECK(a.state() == LinkState::Up);
    LIEACT_CHECK(a.start() == HalStatus::AlreadyStarted);
    a.stop();
    a.stop();
    LIEACT_CHECK(a.state() == LinkState::Down);
    LIEACT_CHECK(a.read_feedback(fb) == HalStatus::NotStarted);
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    a.stop();
  }

  /// One new sample per read: WouldBlock (out untouched) until the next sample; sequence
  /// numbers rise by one per sample and time stamps increase.
  static void feedback_samples() {
    F f;
    RobotArm<S, N>& a = f.arm();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    JointFeedback<S, N> fb;
    fb.sequence = 12345;
    LIEACT_CHECK(a.read_feedback(fb) == HalStatus::WouldBlock);
    LIEACT_CHECK(fb.sequence == 12345);
    LIEACT_CHECK(next_sample(f, fb) == HalStatus::Ok);
    JointFeedback<S, N> prev = fb;
    LIEACT_CHECK(a.read_feedback(fb) == HalStatus::WouldBlock);
    LIEACT_CHECK(fb.sequence == prev.sequence);
    for (int k = 0; k < 20; ++k) {
      LIEACT_CHECK(next_sample(f, fb) == HalStatus::Ok);
      LIEACT_CHECK(fb.sequence == prev.sequence + 1u);  // read every sample: none skipped
      LIEACT_CHECK(fb.time > prev.time);
      LIEACT_CHECK(fb.fault_code == 0u);
      prev = fb;
    }
    a.stop();
  }

  /// A set-point with a NaN or infinite entry is refused (BadArgument) and nothing moves.
  static void non_finite_command() {
    F f;
    RobotArm<S, N>& a = f.arm();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    JointFeedback<S, N> fb;
    LIEACT_CHECK(next_sample(f, fb) == HalStatus::Ok);
    const Vector rest = fb.q;
    for (int i = 0; i < N; ++i) {
      Vector q = rest;
      q(i) = (i % 2 == 0) ? std::numeric_limits<S>::quiet_NaN() : std::numeric_limits<S>::infinity();
      LIEACT_CHECK(a.command(q, f.now()) == HalStatus::BadArgument);
    }
    for (int k = 0; k < f.settle_cycles(); ++k) {
      f.cycle();
      if (a.read_feedback(fb) == HalStatus::Ok) {
        for (int i = 0; i < N; ++i) LIEACT_CHECK_NEAR(fb.q(i), rest(i), tol());
      }
    }
    LIEACT_CHECK(a.state() == LinkState::Up);
    a.stop();
  }

  /// A reachable set-point is reached; feedback converges to it.
  static void reaches_setpoint() {
    F f;
    RobotArm<S, N>& a = f.arm();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    auto rng = lieact::test::rng_for(0xa4e);
    for (int round = 0; round < 3; ++round) {
      const Vector target = random_inside(f, rng, 0.1);
      LIEACT_CHECK(a.command(target, f.now()) == HalStatus::Ok);
      JointFeedback<S, N> fb;
      for (int k = 0; k < f.settle_cycles(); ++k) {
        f.cycle();
        (void)a.read_feedback(fb);
      }
      for (int i = 0; i < N; ++i) LIEACT_CHECK_NEAR(fb.q(i), target(i), 1e-3);
    }
    a.stop();
  }

  /// Random set-points inside the limits, changing every few cycles: measured positions stay
  /// inside [q_min, q_max] and speeds within qd_max. Seeded (printed by the runner).
  static void limits_hold_under_random_commands() {
    F f;
    RobotArm<S, N>& a = f.arm();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    auto rng = lieact::test::rng_for(0x11a175);
    const Vector lo = f.q_min(), hi = f.q_max(), vmax = f.qd_max();
    Vector target = random_inside(f, rng, 0.0);
    int samples = 0;
    bool inside = true, slow = true;
    for (int k = 0; k < cases(3000, 400); ++k) {
      if (rng.below(4) == 0) target = random_inside(f, rng, 0.0);
      LIEACT_CHECK(a.command(target, f.now()) == HalStatus::Ok);
      f.cycle();
      JointFeedback<S, N> fb;
      const HalStatus s = a.read_feedback(fb);
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::WouldBlock);
      if (s != HalStatus::Ok) continue;
      ++samples;
      for (int i = 0; i < N; ++i) {
        const double q = static_cast<double>(fb.q(i)), qd = static_cast<double>(fb.qd(i));
        inside = inside && q >= static_cast<double>(lo(i)) && q <= static_cast<double>(hi(i));
        slow = slow && qd <= static_cast<double>(vmax(i)) * (1 + tol()) && -qd <= static_cast<double>(vmax(i)) * (1 + tol());
      }
    }
    LIEACT_CHECK(samples > 0);
    LIEACT_CHECK(inside);
    LIEACT_CHECK(slow);
    a.stop();
  }

  /// A set-point outside the limits never moves the arm outside them; the arm reports a Fault
  /// (feedback fault_code != 0, read_feedback Fault, state Fault, further commands Fault), and
  /// stop() + start() clears it.
  static void out_of_range_is_a_fault() {
    F f;
    RobotArm<S, N>& a = f.arm();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    Vector q = f.q_max();
    q(0) = q(0) + S(1);
    const HalStatus c = a.command(q, f.now());
    LIEACT_CHECK(c == HalStatus::Ok || c == HalStatus::Fault);
    JointFeedback<S, N> fb;
    HalStatus s = HalStatus::Ok;
    for (int k = 0; k < f.settle_cycles(); ++k) {
      f.cycle();
      const HalStatus r = a.read_feedback(fb);
      if (r == HalStatus::WouldBlock) continue;
      s = r;
      for (int i = 0; i < N; ++i) LIEACT_CHECK(fb.q(i) <= f.q_max()(i) && fb.q(i) >= f.q_min()(i));
    }
    LIEACT_CHECK(s == HalStatus::Fault);
    LIEACT_CHECK(fb.fault_code != 0u);
    LIEACT_CHECK(a.state() == LinkState::Fault);
    LIEACT_CHECK(a.command(f.q_min(), f.now()) == HalStatus::Fault);
    a.stop();
    LIEACT_CHECK(a.start() == HalStatus::Ok);
    LIEACT_CHECK(a.state() == LinkState::Up);
    LIEACT_CHECK(next_sample(f, fb) == HalStatus::Ok);
    LIEACT_CHECK(fb.fault_code == 0u);
    a.stop();
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_ARM_CONTRACT(prefix, Fixture)                                                        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture, lifecycle)        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture, feedback_samples) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture, non_finite_command) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture, reaches_setpoint) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture,                  \
                           limits_hold_under_random_commands)                                       \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ArmContract, Fixture, out_of_range_is_a_fault)
