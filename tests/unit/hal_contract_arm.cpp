/// RobotArm contract on SimArm: built from the RV-6S model (double) and from plain limit
/// arrays with servo lag, latency and acceleration limits (float).
#include <lieact/hal/sim/sim_arm.hpp>
#include <lieact/kinematics/models/rv6s.hpp>

#include "hal_contract/arm.hpp"

namespace {

using lieact::TimeNs;

struct SimArmModelFixture {
  using S = double;
  static constexpr int N = 6;
  static constexpr const char* kName = "SimArm<double,6> rv6s";
  using Arm = lieact::hal::SimArm<S, N>;
  static Arm::Config config() {
    auto c = Arm::Config::from_model(lieact::models::rv6s<double>(), 4'000'000);
    c.tau_s = 0.02;
    c.latency_cycles = 2;
    return c;
  }
  Arm a{config()};
  lieact::hal::RobotArm<S, N>& arm() { return a; }
  void cycle() { a.step(); }
  Arm::Vector q_min() { return a.config().q_min; }
  Arm::Vector q_max() { return a.config().q_max; }
  Arm::Vector qd_max() { return a.config().qd_max; }
  int settle_cycles() { return 1200; }
  TimeNs now() { return a.now(); }
};

struct SimArmFloatFixture {
  using S = float;
  static constexpr int N = 6;
  static constexpr const char* kName = "SimArm<float,6>";
  using Arm = lieact::hal::SimArm<S, N>;
  static Arm::Config config() {
    Arm::Vector lo, hi, v;
    lo << -2.0f, -1.0f, -2.5f, -3.0f, -2.0f, -3.1f;
    hi << 2.0f, 1.5f, 0.5f, 3.0f, 2.0f, 3.1f;
    v << 2.0f, 2.0f, 2.5f, 3.0f, 4.0f, 5.0f;
    auto c = Arm::Config::from_arrays(lo, hi, v, 2'000'000);
    c.qdd_max = Arm::Vector::Constant(10.0f);
    c.tau_s = 0.01;
    c.latency_cycles = 3;
    return c;
  }
  Arm a{config()};
  lieact::hal::RobotArm<S, N>& arm() { return a; }
  void cycle() { a.step(); }
  Arm::Vector q_min() { return a.config().q_min; }
  Arm::Vector q_max() { return a.config().q_max; }
  Arm::Vector qd_max() { return a.config().qd_max; }
  int settle_cycles() { return 2000; }
  TimeNs now() { return a.now(); }
};

}  // namespace

LIEACT_ARM_CONTRACT(hal_arm_sim_rv6s, SimArmModelFixture)
LIEACT_ARM_CONTRACT(hal_arm_sim_float, SimArmFloatFixture)
