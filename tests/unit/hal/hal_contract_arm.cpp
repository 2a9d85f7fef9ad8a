/// RobotArm contract on SimArm: built from the RV-6S model (double) and from plain limit
/// arrays with servo lag, latency and acceleration limits (float); and on MxtArm (the MXT
/// backend) against the controller model over the in-memory datagram network.
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/hal/mxt/sim_peer.hpp>
#include <lieact/hal/sim/sim_arm.hpp>
#include <lieact/hal/sim/sim_clock.hpp>
#include <lieact/hal/sim/sim_datagram.hpp>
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

/// MxtArm<float, 6> with the RV-6S limits checked locally and the step per cycle limited (a
/// CR controller refuses longer steps), the Mxt filter at 10 ms; the peer answers each cycle.
struct MxtArmFixture {
  using S = float;
  static constexpr int N = 6;
  static constexpr const char* kName = "MxtArm<float,6> rv6s";
  static constexpr TimeNs kPeriod = 7'110'000;
  using Arm = lieact::hal::mxt::MxtArm<S, N>;
  static Arm::Config config() {
    const auto m = lieact::models::rv6s<float>();
    Arm::Config c;
    c.period_ns = kPeriod;
    c.check_limits = true;
    c.limit_step = true;
    c.q_min = m.limits.lower;
    c.q_max = m.limits.upper;
    // Just below the limit: the finite-difference speed of float joints stays inside it.
    c.qd_max = m.limits.velocity * 0.999f;
    return c;
  }
  static lieact::hal::mxt::ControllerConfig controller() {
    const auto m = lieact::models::rv6s<float>();
    return lieact::hal::mxt::controller_config(m.limits, m.ready, kPeriod, 10.0f);
  }
  lieact::hal::SimDatagramNetwork<2, 8> net;
  lieact::hal::SimClock clock{1'000'000'000};
  lieact::hal::mxt::SimPeer<> peer{net.socket(1), controller(), 7};
  Arm a{net.socket(0), clock, config()};
  MxtArmFixture() { (void)peer.open(); }
  lieact::hal::RobotArm<S, N>& arm() { return a; }
  void cycle() {
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
  }
  Arm::Vector q_min() { return a.config().q_min; }
  Arm::Vector q_max() { return a.config().q_max; }
  Arm::Vector qd_max() { return lieact::models::rv6s<float>().limits.velocity; }
  int settle_cycles() { return 1200; }
  TimeNs now() { return clock.now(); }
};

}  // namespace

LIEACT_ARM_CONTRACT(hal_arm_mxt, MxtArmFixture)
LIEACT_ARM_CONTRACT(hal_arm_sim_rv6s, SimArmModelFixture)
LIEACT_ARM_CONTRACT(hal_arm_sim_float, SimArmFloatFixture)
