/// SimArm against closed forms: first-order step response, command latency in whole cycles,
/// velocity and acceleration saturation, feedback loss and injected faults; built from every
/// generated robot model. Seeds fixed and printed by the runner.
#include <lieact/hal/sim/sim_arm.hpp>
#include <lieact/kinematics/models/panda.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::hal;

namespace {

template <typename S>
double tol() {
  return sizeof(S) == 4 ? 2e-5 : 1e-12;
}

template <typename S>
SimArmConfig<S, 2> lag_config(double tau, int latency) {
  Eigen::Matrix<S, 2, 1> lo, hi, v;
  lo << S(-2), S(-2);
  hi << S(2), S(2);
  v << S(100), S(100);  // never binding in these tests
  auto c = SimArmConfig<S, 2>::from_arrays(lo, hi, v, 1'000'000);
  c.q_start.setZero();
  c.tau_s = tau;
  c.latency_cycles = latency;
  return c;
}

/// tau q' = r - q with a step r at t = 0: q_k = r (1 - exp(-k dt / tau)) exactly at the
/// samples (zero-order-hold discretisation), for every k.
template <typename S>
void first_order_step() {
  const double tau = 0.025, dt = 1e-3;
  SimArm<S, 2> arm(lag_config<S>(tau, 0));
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  Eigen::Matrix<S, 2, 1> r;
  r << S(0.5), S(-0.25);
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
  for (int k = 1; k <= 200; ++k) {
    arm.step();
    const double e = std::exp(-k * dt / tau);
    LIEACT_CHECK_NEAR(arm.position()(0), 0.5 * (1 - e), tol<S>());
    LIEACT_CHECK_NEAR(arm.position()(1), -0.25 * (1 - e), tol<S>());
    // Velocity reported = the increment of the cycle / dt = r exp(-(k-1) dt/tau) alpha / dt.
    const double v0 = 0.5 * std::exp(-(k - 1) * dt / tau) * (1 - std::exp(-dt / tau)) / dt;
    LIEACT_CHECK_NEAR(arm.velocity()(0), v0, sizeof(S) == 4 ? 1e-2 : 1e-8);
  }
}

/// With latency k the first k steps after a command keep the arm still; with no lag it
/// reaches the set-point in step k + 1 exactly.
template <typename S>
void latency_cycles() {
  for (int k = 0; k <= 5; ++k) {
    SimArm<S, 2> arm(lag_config<S>(0.0, k));
    LIEACT_CHECK(arm.start() == HalStatus::Ok);
    Eigen::Matrix<S, 2, 1> r;
    r << S(0.05), S(-0.08);  // within one cycle's travel (qd_max dt = 0.1)
    LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
    for (int s = 0; s < k; ++s) {
      arm.step();
      LIEACT_CHECK(arm.position()(0) == S(0) && arm.position()(1) == S(0));
    }
    arm.step();
    LIEACT_CHECK_NEAR(arm.position()(0), 0.05, tol<S>());
    LIEACT_CHECK_NEAR(arm.position()(1), -0.08, tol<S>());
  }
}

/// A step larger than one cycle at qd_max allows: the arm moves at exactly qd_max,
/// q_k = q_0 + k qd_max dt, until the set-point is within one cycle's travel.
template <typename S>
void velocity_saturation() {
  auto c = lag_config<S>(0.0, 0);
  c.qd_max << S(0.5), S(2);
  SimArm<S, 2> arm(c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  Eigen::Matrix<S, 2, 1> r;
  r << S(1), S(-1);
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
  for (int k = 1; k <= 400; ++k) {
    arm.step();
    LIEACT_CHECK_NEAR(arm.position()(0), 0.5e-3 * k, 1e3 * tol<S>());
    LIEACT_CHECK_NEAR(arm.position()(1), k < 500 ? -2e-3 * k : -1.0, 1e3 * tol<S>());
  }
  LIEACT_CHECK_LE(static_cast<double>(arm.peak_velocity()(0)), 0.5 * (1 + tol<S>()));
  LIEACT_CHECK_LE(static_cast<double>(arm.peak_velocity()(1)), 2.0 * (1 + tol<S>()));
  LIEACT_CHECK(arm.position_clamps() == 0u);
}

/// Random set-point jumps with acceleration limits: peaks of |qd| and |qdd| stay within the
/// limits, positions within [q_min, q_max], and the last-resort position clamp never fires.
template <typename S, int N>
void random_jumps(const SimArmConfig<S, N>& cfg, std::uint64_t salt, int n) {
  SimArm<S, N> arm(cfg);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  auto rng = test::rng_for(salt);
  Eigen::Matrix<S, N, 1> r = cfg.q_start;
  bool inside = true;
  for (int k = 0; k < n; ++k) {
    if (rng.below(25) == 0) {
      for (int i = 0; i < N; ++i) {
        const double u = rng.uniform();
        r(i) = u < 0.1 ? cfg.q_min(i) : u > 0.9 ? cfg.q_max(i)
                                                : static_cast<S>(rng.uniform(static_cast<double>(cfg.q_min(i)),
                                                                             static_cast<double>(cfg.q_max(i))));
      }
    }
    LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
    arm.step();
    for (int i = 0; i < N; ++i)
      inside = inside && arm.position()(i) >= cfg.q_min(i) && arm.position()(i) <= cfg.q_max(i);
  }
  LIEACT_CHECK(inside);
  if (arm.position_clamps() != 0u) test::print_u64("position clamps", arm.position_clamps());
  LIEACT_CHECK(arm.position_clamps() == 0u);
  LIEACT_CHECK(!arm.command_exceeded_limits());
  for (int i = 0; i < N; ++i) {
    LIEACT_CHECK_LE(static_cast<double>(arm.peak_velocity()(i)), static_cast<double>(cfg.qd_max(i)) * (1 + 1e-4));
    if (cfg.qdd_max(i) > S(0))
      LIEACT_CHECK_LE(static_cast<double>(arm.peak_acceleration()(i)), static_cast<double>(cfg.qdd_max(i)) * (1 + 1e-3));
  }
}

using lieact::test::cases;

}  // namespace

LIEACT_TEST(hal_sim_arm_first_order_step_double) { first_order_step<double>(); }
LIEACT_TEST(hal_sim_arm_first_order_step_float) { first_order_step<float>(); }
LIEACT_TEST(hal_sim_arm_latency_double) { latency_cycles<double>(); }
LIEACT_TEST(hal_sim_arm_latency_float) { latency_cycles<float>(); }
LIEACT_TEST(hal_sim_arm_velocity_saturation_double) { velocity_saturation<double>(); }
LIEACT_TEST(hal_sim_arm_velocity_saturation_float) { velocity_saturation<float>(); }

LIEACT_TEST(hal_sim_arm_models_random_jumps) {
  const TimeNs dt = 4'000'000;
  {
    auto c = SimArmConfig<double, 6>::from_model(models::rv6s<double>(), dt);
    c.tau_s = 0.03;
    c.latency_cycles = 2;
    random_jumps<double, 6>(c, 1, cases(20000, 2000));
  }
  {
    auto c = SimArmConfig<float, 6>::from_model(models::ur5<float>(), dt);
    random_jumps<float, 6>(c, 2, cases(20000, 2000));
  }
  {
    auto c = SimArmConfig<double, 7>::from_model(models::panda<double>(), 1'000'000);
    c.tau_s = 0.005;
    random_jumps<double, 7>(c, 3, cases(20000, 2000));
  }
}

/// The fixed-point arm (LieFixed positions, the law in Q40, alpha by integer code; its qdd_max
/// is Q28, which saturates the RV-6S wrist's 11.5
/// rad/s^2 at 8): alpha within 1e-9 of 1 - exp(-dt / tau) for lags from 0 to 20 periods,
/// random_jumps' invariants with the acceleration limits, and without them (lag, latency,
/// velocity clamp) positions within 2e-7 rad of double on the same random jumps.
LIEACT_TEST(hal_sim_arm_fixed_matches_double) {
  using Q = LieFixed;
  for (const TimeNs tau : {TimeNs{0}, TimeNs{100'000}, TimeNs{1'000'000}, TimeNs{4'000'000}, TimeNs{20'000'000}, TimeNs{142'200'000}}) {
    const double want = tau == 0 ? 1.0 : 1.0 - std::exp(-7.11e-3 / (static_cast<double>(tau) * 1e-9));
    const double got = static_cast<double>(SimArm<Q, 6>::lag_alpha(7'110'000, tau));
    LIEACT_CHECK_NEAR(got, want, 1e-9);
  }
  const TimeNs dt = 7'110'000;
  auto cq = SimArmConfig<Q, 6>::from_model(models::rv6s<Q>(), dt);
  cq.tau_ns = 4'000'000;
  cq.latency_cycles = 1;
  auto cd = SimArmConfig<double, 6>::from_model(models::rv6s<double>(), dt);
  cd.tau_s = 0.004;
  cd.latency_cycles = 1;
  random_jumps<Q, 6>(cq, 4, cases(20000, 2000));
  // Against double: without acceleration limits (the braking law and the acceleration clamp
  // are bang-bang: a decision taken one cycle apart moves a joint by up to a dt^2 until the
  // lag closes it; random_jumps above checks the limits of that law).
  cq.qdd_max.setZero();
  cd.qdd_max.setZero();
  SimArm<Q, 6> aq(cq);
  SimArm<double, 6> ad(cd);
  LIEACT_CHECK(aq.start() == HalStatus::Ok);
  LIEACT_CHECK(ad.start() == HalStatus::Ok);
  auto rng = test::rng_for(5);
  Eigen::Matrix<double, 6, 1> r = cd.q_start;
  double worst = 0;
  for (int k = 0; k < cases(5000, 500); ++k) {
    if (rng.below(25) == 0)
      for (int i = 0; i < 6; ++i) r(i) = Q(rng.uniform(cd.q_min(i), cd.q_max(i))).to_double();
    JointVector<Q, 6> rq;
    for (int i = 0; i < 6; ++i) rq(i) = Q(r(i));
    LIEACT_CHECK(aq.command(rq, aq.now()) == HalStatus::Ok);
    LIEACT_CHECK(ad.command(r, ad.now()) == HalStatus::Ok);
    aq.step();
    ad.step();
    for (int i = 0; i < 6; ++i) worst = std::fmax(worst, std::fabs(aq.position()(i).to_double() - ad.position()(i)));
  }
  test::print_value("fixed arm vs double (lag and velocity clamp), max |q| difference (rad)", worst);
  LIEACT_CHECK_LE(worst, 2e-7);
}

/// Dropped feedback: WouldBlock while the silence is within the timeout, LinkDown (state
/// Lost) once it exceeds it, commands refused; the next sample brings the link back Up.
LIEACT_TEST(hal_sim_arm_feedback_loss) {
  auto c = SimArmConfig<double, 6>::from_model(models::rv6s<double>(), 4'000'000);
  c.feedback_timeout_ns = 10'000'000;  // 2.5 periods
  SimArm<double, 6> arm(c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  JointFeedback<double, 6> fb;
  arm.step();
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::Ok);
  const std::uint32_t seq = fb.sequence;
  arm.set_feedback_dropped(true);
  arm.step();  // 4 ms silent
  LIEACT_CHECK(arm.state() == LinkState::Up);
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::WouldBlock);
  arm.step();  // 8 ms
  LIEACT_CHECK(arm.state() == LinkState::Up);
  arm.step();  // 12 ms > 10 ms
  LIEACT_CHECK(arm.state() == LinkState::Lost);
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::LinkDown);
  LIEACT_CHECK(arm.command(c.q_start, arm.now()) == HalStatus::LinkDown);
  arm.set_feedback_dropped(false);
  arm.step();
  LIEACT_CHECK(arm.state() == LinkState::Up);
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(fb.sequence == seq + 1u);  // samples not taken are not numbered
  LIEACT_CHECK(fb.time == arm.now());
}

/// Injected drive fault: the arm stops, feedback carries the code, commands return Fault;
/// clear_fault() resumes from where it stopped. Unreachable arm: start() LinkDown.
LIEACT_TEST(hal_sim_arm_injected_faults) {
  auto c = SimArmConfig<float, 6>::from_model(models::ur5<float>(), 2'000'000);
  SimArm<float, 6> arm(c);
  arm.set_reachable(false);
  LIEACT_CHECK(arm.start() == HalStatus::LinkDown);
  arm.set_reachable(true);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  Eigen::Matrix<float, 6, 1> r = c.q_start;
  r(0) += 0.5f;
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
  for (int k = 0; k < 20; ++k) arm.step();
  arm.inject_fault(0x4242);
  LIEACT_CHECK(arm.state() == LinkState::Fault);
  const float stopped_at = arm.position()(0);
  JointFeedback<float, 6> fb;
  arm.step();
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::Fault);
  LIEACT_CHECK(fb.fault_code == 0x4242u);
  LIEACT_CHECK(fb.qd.isZero());
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Fault);
  for (int k = 0; k < 20; ++k) arm.step();
  LIEACT_CHECK(arm.position()(0) == stopped_at);
  arm.clear_fault();
  LIEACT_CHECK(arm.state() == LinkState::Up);
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
  for (int k = 0; k < 2000; ++k) arm.step();
  LIEACT_CHECK_NEAR(arm.position()(0), r(0), 1e-5);
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(fb.fault_code == 0u);
}

/// Out-of-range set-point: clamped, recorded, Fault with kSimArmFaultPositionLimit; an
/// invalid configuration refuses to start.
LIEACT_TEST(hal_sim_arm_limit_fault_and_bad_config) {
  auto c = SimArmConfig<double, 6>::from_model(models::rv6s<double>(), 4'000'000);
  SimArm<double, 6> arm(c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  Eigen::Matrix<double, 6, 1> r = c.q_max;
  r(3) += 0.1;
  LIEACT_CHECK(arm.command(r, arm.now()) == HalStatus::Ok);
  LIEACT_CHECK(arm.command_exceeded_limits());
  LIEACT_CHECK(arm.clamped_commands() == 1u);
  LIEACT_CHECK(arm.setpoint()(3) == c.q_max(3));
  LIEACT_CHECK(arm.fault_code() == kSimArmFaultPositionLimit);
  LIEACT_CHECK(arm.state() == LinkState::Fault);

  auto bad = c;
  bad.q_min(2) = bad.q_max(2);
  SimArm<double, 6> b1(bad);
  LIEACT_CHECK(b1.start() == HalStatus::IoError);
  bad = c;
  bad.latency_cycles = SimArm<double, 6>::kMaxLatency + 1;
  SimArm<double, 6> b2(bad);
  LIEACT_CHECK(b2.start() == HalStatus::IoError);
  bad = c;
  bad.period_ns = 0;
  SimArm<double, 6> b3(bad);
  LIEACT_CHECK(b3.start() == HalStatus::IoError);
}

/// A set-point moving within the arm's limits (RV-6S joint 5: 3.93 rad/s, 7.85 rad/s^2;
/// ramped up at 5 rad/s^2 to 2.7 rad/s, then constant) is tracked with the lag of the latency
/// only: |r_sent - q| <= u dt (latency + 1) (issue 13: without the set-point's velocity fed
/// forward, braking toward the set-point as toward a point made the lag u^2 / (2 a) = 0.46
/// rad, which tripped the controller's 0.2 rad following-error bound with every command within
/// its limits).
LIEACT_TEST(hal_sim_arm_tracks_a_moving_setpoint_with_latency_lag) {
  const double dt = 0.00711, vmax = 3.93, amax = 7.85, v_end = 2.7, a_ramp = 5.0;
  Eigen::Matrix<double, 1, 1> lo, hi, v;
  lo << -20.0;
  hi << 20.0;
  v << vmax;
  auto c = SimArmConfig<double, 1>::from_arrays(lo, hi, v, 7'110'000);
  c.qdd_max << amax;
  c.q_start << -15.0;
  c.tau_s = 0.004;
  c.latency_cycles = 1;
  SimArm<double, 1> arm(c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  double r = -15.0, u = 0.0, worst = 0.0, worst_steady = 0.0;
  for (int k = 0; k < 1000; ++k) {
    u = u + a_ramp * dt < v_end ? u + a_ramp * dt : v_end;
    r += u * dt;
    Eigen::Matrix<double, 1, 1> rv;
    rv << r;
    LIEACT_CHECK(arm.command(rv, arm.now()) == HalStatus::Ok);
    arm.step();
    const double lag = std::fabs(r - arm.position()(0));
    worst = lag > worst ? lag : worst;
    if (k > 200) worst_steady = lag > worst_steady ? lag : worst_steady;
  }
  test::print_value("worst lag (rad)", worst);
  test::print_value("steady lag (rad)", worst_steady);
  LIEACT_CHECK_LE(worst_steady, v_end * dt * 2 * 1.01);
  LIEACT_CHECK_LE(worst, 0.1);
  LIEACT_CHECK(arm.position_clamps() == 0u);
  LIEACT_CHECK_LE(static_cast<double>(arm.peak_acceleration()(0)), amax * (1 + 1e-3));
}
