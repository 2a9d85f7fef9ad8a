#pragma once
// SimArm: a kinematic joint-position arm behind the RobotArm interface, for tests, host
// simulations and firmware running without a robot (no heap, no exceptions, fixed size).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/robot_arm.hpp>
#include <lieact/control/types.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>
#include <type_traits>

namespace lieact::hal {

/// Fault code the simulated arm reports after clamping an out-of-range set-point.
inline constexpr std::uint32_t kSimArmFaultPositionLimit = 0x0100u;

/// Parameters of a SimArm. q_min < q_max, qd_max > 0 and qdd_max >= 0 per joint (0 = that
/// joint has no acceleration limit); period_ns > 0; tau_s >= 0 (0 = no servo lag);
/// 0 <= latency_cycles <= MaxLatency of the arm; feedback_timeout_ns > 0. On fixed point
/// (bounded S) the lag is tau_ns (integer, >= 0) and tau_s is not read: no floating point.
template <typename S, int N>
struct SimArmConfig {
  using Vector = Eigen::Matrix<S, N, 1>;
  Vector q_min = Vector::Constant(S(-1));
  Vector q_max = Vector::Constant(S(1));
  Vector qd_max = Vector::Constant(S(1));
  Vector qdd_max = Vector::Zero();
  Vector q_start = Vector::Zero();   ///< initial position (clamped into the limits)
  TimeNs period_ns = 4'000'000;      ///< servo period
  double tau_s = 0.0;                ///< first-order lag time constant of the joint servos
  TimeNs tau_ns = 0;                 ///< the same for fixed-point S (tau_s for float / double)
  int latency_cycles = 0;            ///< cycles between a command and its first effect
  TimeNs feedback_timeout_ns = 20'000'000;  ///< silence after which the link is Lost
  TimeNs start_time = 0;             ///< the arm's clock at construction

  /// From position and velocity limit arrays (no acceleration limit, no lag, no latency).
  static SimArmConfig from_arrays(const Vector& lo, const Vector& hi, const Vector& vmax,
                                  TimeNs period) noexcept {
    SimArmConfig c;
    c.q_min = lo;
    c.q_max = hi;
    c.qd_max = vmax;
    c.period_ns = period;
    for (int i = 0; i < N; ++i) c.q_start(i) = lo(i) + (hi(i) - lo(i)) / S(2);
    return c;
  }
  /// From the joint limits of a kinematic model (position, velocity, acceleration).
  static SimArmConfig from_limits(const JointLimits<S, N>& l, TimeNs period) noexcept {
    SimArmConfig c = from_arrays(l.lower, l.upper, l.velocity, period);
    c.qdd_max = l.acceleration;
    return c;
  }
  /// From a generated robot model (lieact/kinematics/models/*.hpp): its limits, starting at
  /// the model's ready configuration.
  template <typename Model>
  static SimArmConfig from_model(const Model& m, TimeNs period) noexcept {
    SimArmConfig c = from_limits(m.limits, period);
    c.q_start = m.ready;
    return c;
  }

  bool valid(int max_latency) const noexcept {
    using T = ScalarTraits<S>;
    for (int i = 0; i < N; ++i) {
      if (!T::isfinite(q_min(i)) || !T::isfinite(q_max(i)) || !T::isfinite(qd_max(i)) ||
          !T::isfinite(qdd_max(i)) || !T::isfinite(q_start(i)))
        return false;
      if (!(q_min(i) < q_max(i)) || !(qd_max(i) > S(0)) || !(qdd_max(i) >= S(0))) return false;
    }
    bool tau_ok = false;
    if constexpr (T::bounded) tau_ok = tau_ns >= 0;
    else tau_ok = tau_s >= 0.0 && tau_s < 1e6;
    return period_ns > 0 && period_ns <= 1'000'000'000 && tau_ok &&
           latency_cycles >= 0 && latency_cycles <= max_latency && feedback_timeout_ns > 0 &&
           time_valid(start_time);
  }
};

/// A simulated arm: per joint, each servo period dt,
///   target  r_k = the set-point accepted `latency_cycles` periods earlier (zero-order hold),
///   lag     v = alpha (r_k - q_k) / dt + (1 - alpha) u with alpha = 1 - exp(-dt / tau) (alpha = 1 for
///           tau = 0) and u = (r_k - r_{k-1}) / dt the set-point's velocity (feed-forward, as a
///           position-controlled drive; u = 0 unless |u| <= qd_max and |u - u_prev| <=
///           qdd_max dt: a jump is approached, not fed forward): for a constant r and no
///           saturation the exact discretisation of tau q' = r - q,
///           q_k = r + (q_0 - r) exp(-k dt / tau); a ramp at u is followed u dt behind r_k,
///   braking |v - u| <= a dt m, the largest speed relative to the set-point from which
///           whole-cycle decelerations by a dt stop exactly at it: (n + 1)(m - n / 2) =
///           |r - q| / (a dt^2), n = floor(m) (only where qdd_max > 0),
///   limits  |v| <= qd_max, |v - v_prev| <= qdd_max dt, then q_{k+1} = q_k + v dt, kept in
///           [q_min, q_max] (a last-resort clamp; overshoots beyond rounding are counted:
///           position_clamps(), zero unless the limits above cannot be met together).
/// A set-point outside [q_min, q_max] is clamped and latches a Fault with code
/// kSimArmFaultPositionLimit (the arm holds still); stop() then start() clears it.
///
/// Each step() of a started arm produces one feedback sample stamped with the arm's time after
/// the step, unless feedback is being dropped: then, once more than feedback_timeout_ns passed
/// since the last sample, state() is Lost, and it is Up again with the next sample.
/// S: float, double or Fixed (LieFixed positions; the law then runs in PlanFixed, Q40, whose
/// range holds e / dt and the braking distances in units of a dt^2; alpha from tau_ns by
/// integer code, see lag_alpha).
template <typename S, int N, int MaxLatency = 16>
class SimArm final : public RobotArm<S, N> {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;
  using Config = SimArmConfig<S, N>;
  static constexpr int kMaxLatency = MaxLatency;

  /// Precondition: c.valid(MaxLatency); otherwise start() returns IoError.
  explicit SimArm(const Config& c) noexcept : cfg_(c), config_ok_(c.valid(MaxLatency)) {
    now_ = time_valid(c.start_time) ? c.start_time : 0;
    if constexpr (ScalarTraits<S>::bounded) {
      dt_ = control::scalar_from_decimal<C>(c.period_ns, 9);
      alpha_ = lag_alpha(c.period_ns, c.tau_ns);
    } else {
      dt_ = static_cast<S>(static_cast<double>(c.period_ns) * 1e-9);
      alpha_ = c.tau_s > 0.0 ? static_cast<S>(1.0 - __builtin_exp(-static_cast<double>(c.period_ns) * 1e-9 / c.tau_s))
                             : S(1);
    }
    q_ = config_ok_ ? clamp_vec(c.q_start) : Vector::Zero();
    qd_.setZero();
    qdd_.setZero();
    setpoint_ = q_;
    fill_line(q_);
    reset_stats();
  }

  // --- RobotArm ---------------------------------------------------------------------------
  HalStatus start() noexcept override {
    if (running_) return HalStatus::AlreadyStarted;
    if (!reachable_) return HalStatus::LinkDown;
    if (!config_ok_) return HalStatus::IoError;
    running_ = true;
    state_ = LinkState::Up;
    fault_code_ = 0;
    qd_.setZero();
    qdd_.setZero();
    setpoint_ = q_;
    fill_line(q_);
    last_sample_time_ = now_;
    unread_ = false;
    return HalStatus::Ok;
  }

  void stop() noexcept override {
    running_ = false;
    state_ = LinkState::Down;
    unread_ = false;
  }

  LinkState state() const noexcept override { return state_; }

  HalStatus read_feedback(JointFeedback<S, N>& out) noexcept override {
    if (!running_) return HalStatus::NotStarted;
    if (state_ == LinkState::Lost) return HalStatus::LinkDown;
    if (!unread_) return HalStatus::WouldBlock;
    out = sample_;
    unread_ = false;
    return sample_.fault_code != 0 ? HalStatus::Fault : HalStatus::Ok;
  }

  HalStatus command(const Vector& q, TimeNs time) noexcept override {
    if (!running_) return HalStatus::NotStarted;
    for (int i = 0; i < N; ++i)
      if (!ScalarTraits<S>::isfinite(q(i))) return HalStatus::BadArgument;
    if (state_ == LinkState::Lost) return HalStatus::LinkDown;
    if (state_ == LinkState::Fault) return HalStatus::Fault;
    ++commands_;
    last_command_time_ = time;
    const Vector c = clamp_vec(q);
    if (c != q) {
      ++clamped_commands_;
      fault_code_ = kSimArmFaultPositionLimit;
      state_ = LinkState::Fault;
    }
    setpoint_ = c;
    return HalStatus::Ok;
  }

  // --- simulation ----------------------------------------------------------------------------
  /// Advances the arm by one servo period.
  void step() noexcept {
    now_ = cfg_.period_ns > kTimeMax - now_ ? kTimeMax : now_ + cfg_.period_ns;
    ++steps_;
    const bool driving = running_ && state_ != LinkState::Fault;
    if (driving) {
      line_[head_] = setpoint_;
      const int k = cfg_.latency_cycles;
      prev_target_ = target_;
      target_ = line_[static_cast<std::size_t>((head_ + kLine - static_cast<std::size_t>(k)) % kLine)];
      head_ = (head_ + 1) % kLine;
      integrate();
    } else {
      target_ = q_;
      prev_target_ = q_;
      ff_.setZero();
      qd_.setZero();
      qdd_.setZero();
    }
    if (!running_) return;
    if (!drop_feedback_) {
      sample_.time = now_;
      ++sample_.sequence;
      sample_.q = q_;
      sample_.qd = qd_;
      sample_.fault_code = fault_code_;
      unread_ = true;
      last_sample_time_ = now_;
      if (state_ == LinkState::Lost) state_ = fault_code_ != 0 ? LinkState::Fault : LinkState::Up;
    } else if (now_ - last_sample_time_ > cfg_.feedback_timeout_ns) {
      state_ = LinkState::Lost;
      unread_ = false;
    }
  }

  /// Steps while a whole period fits before t; returns the number of steps taken.
  int run_until(TimeNs t) noexcept {
    int n = 0;
    while (now_ <= t - cfg_.period_ns && now_ < kTimeMax) {
      step();
      ++n;
    }
    return n;
  }

  // Fault injection.
  /// While true, steps produce no feedback (the link goes Lost after the timeout).
  void set_feedback_dropped(bool drop) noexcept { drop_feedback_ = drop; }
  /// A drive fault with `code` != 0: the arm holds still, feedback carries the code,
  /// command() returns Fault, until clear_fault() or stop() + start().
  void inject_fault(std::uint32_t code) noexcept {
    if (code == 0) return;
    fault_code_ = code;
    if (running_ && state_ != LinkState::Lost) state_ = LinkState::Fault;
  }
  void clear_fault() noexcept {
    fault_code_ = 0;
    if (running_ && state_ == LinkState::Fault) {
      state_ = LinkState::Up;
      setpoint_ = q_;
      fill_line(q_);
    }
  }
  /// When false, start() returns LinkDown (the arm cannot be reached).
  void set_reachable(bool r) noexcept { reachable_ = r; }

  // Inspection.
  TimeNs now() const noexcept { return now_; }
  TimeNs period() const noexcept { return cfg_.period_ns; }
  const Config& config() const noexcept { return cfg_; }
  const Vector& position() const noexcept { return q_; }
  const Vector& velocity() const noexcept { return qd_; }
  const Vector& acceleration() const noexcept { return qdd_; }
  const Vector& setpoint() const noexcept { return setpoint_; }  ///< last accepted (clamped)
  const Vector& target() const noexcept { return target_; }      ///< acting this period
  std::uint32_t fault_code() const noexcept { return fault_code_; }
  TimeNs last_command_time() const noexcept { return last_command_time_; }
  S alpha() const noexcept { return static_cast<S>(alpha_); }

  // Records since construction or reset_stats().
  const Vector& peak_velocity() const noexcept { return peak_qd_; }      ///< max |qd| per joint
  const Vector& peak_acceleration() const noexcept { return peak_qdd_; } ///< max |qdd| per joint
  std::uint32_t clamped_commands() const noexcept { return clamped_commands_; }
  bool command_exceeded_limits() const noexcept { return clamped_commands_ != 0; }
  std::uint32_t position_clamps() const noexcept { return position_clamps_; }
  std::uint32_t commands() const noexcept { return commands_; }
  std::uint64_t steps() const noexcept { return steps_; }
  void reset_stats() noexcept {
    peak_qd_.setZero();
    peak_qdd_.setZero();
    clamped_commands_ = 0;
    position_clamps_ = 0;
    commands_ = 0;
    steps_ = 0;
  }

 private:
  static constexpr std::size_t kLine = static_cast<std::size_t>(MaxLatency) + 1;
  using T = ScalarTraits<S>;

  Vector clamp_vec(const Vector& q) const noexcept {
    Vector c = q;
    for (int i = 0; i < N; ++i) {
      if (c(i) < cfg_.q_min(i)) c(i) = cfg_.q_min(i);
      if (c(i) > cfg_.q_max(i)) c(i) = cfg_.q_max(i);
    }
    return c;
  }

  void fill_line(const Vector& q) noexcept {
    for (auto& e : line_) e = q;
    target_ = q;
    prev_target_ = q;
    ff_.setZero();
    head_ = 0;
  }

  /// The scalar of the law: S, or Q40 on fixed point.
  using C = std::conditional_t<ScalarTraits<S>::bounded, PlanFixed, S>;
  using TC = ScalarTraits<C>;
  static C to_c(S x) noexcept { return static_cast<C>(x); }
  static S to_s(C x) noexcept { return static_cast<S>(x); }
  /// floor(x) for x >= 0.
  static C floor_nonneg(C x) noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      constexpr int F = C::kFracBits;
      return C::from_raw((x.raw() >> F) << F);
    } else {
      return static_cast<C>(static_cast<std::int32_t>(x));
    }
  }

 public:
  /// alpha = 1 - exp(-dt / tau) in Q40 by integer code (bounded S): x = dt / tau, exp(-x) =
  /// exp(-x / 64)^64 with the Taylor series to the 6th power of y = x / 64 <= 1/4 (truncation
  /// < 2e-8 relative before the squarings; < 1e-9 absolute on alpha, tested); a simulation
  /// constant. tau = 0 or dt >= 16 tau: 1 (exp(-16) < 1.2e-7).
  static C lag_alpha(TimeNs period_ns, TimeNs tau_ns) noexcept {
    if constexpr (ScalarTraits<S>::bounded) {
      if (tau_ns <= 0 || period_ns <= 0 || period_ns >= 16 * tau_ns) return C(1);
      // y = dt / (64 tau) in Q40: raw = dt 2^34 / tau, as two exact integer divisions
      // (dt < 2^30, so dt 2^26 < 2^56; the remainder < tau < 2^34 here).
      const std::int64_t q = (static_cast<std::int64_t>(period_ns) << 26) / tau_ns;
      const std::int64_t rem = (static_cast<std::int64_t>(period_ns) << 26) % tau_ns;
      const C y = C::from_raw((q << 8) + (rem << 8) / tau_ns);
      C term = C(1), e = C(1);
      for (int k = 1; k <= 6; ++k) {
        term = term * y / C(k);
        e = (k % 2 == 1) ? e - term : e + term;
      }
      for (int k = 0; k < 6; ++k) e = e * e;
      return C(1) - e;
    } else {
      (void)period_ns;
      (void)tau_ns;
      return C(1);
    }
  }

 private:
  void integrate() noexcept {
    const C dt = dt_;
    // The braking law below needs 1 + 8 ed in range: ed < 1e6 on Q40, 1e9 on float / double.
    constexpr double kBrakeRange = ScalarTraits<S>::bounded ? 1e6 : 1e9;
    for (int i = 0; i < N; ++i) {
      const C e = to_c(target_(i)) - to_c(q_(i));
      const C a = to_c(cfg_.qdd_max(i));
      // Velocity feed-forward of the set-point (its change over the last period), as a
      // position-controlled drive has: a set-point moving at u is tracked with the lag of the
      // first-order servo, not with the V^2 / (2 a) a pure position loop braking toward a
      // point would need (issue 13: 0.2 rad of lag at 1.8 rad/s on joint 5 tripped the
      // following-error bound with the commands within every limit). u = 0 for a constant
      // set-point: the step response below is unchanged.
      // Only a set-point that moves within the arm's own velocity and acceleration limits is
      // fed forward (a trajectory the drive accepts); a jump is approached as before.
      C u = (to_c(target_(i)) - to_c(prev_target_(i))) / dt;
      const bool smooth = TC::abs(u) <= to_c(cfg_.qd_max(i)) &&
                          (a <= C(0) || TC::abs(u - to_c(ff_(i))) <= a * dt * lieact::detail::lit<C>(1.001));
      ff_(i) = to_s(u);
      if (!smooth) u = C(0);
      C v = alpha_ * e / dt + (C(1) - alpha_) * u;
      if (a > C(0)) {
        const C ed = TC::abs(e) / (a * dt * dt);  // distance to go in units of a dt^2
        if (ed < lieact::detail::lit<C>(kBrakeRange)) {
          // Braking from v = a dt m at a per cycle travels a dt^2 (n + 1)(m - n / 2),
          // n = floor(m); invert it: n from n (n + 1) / 2 <= ed, then m.
          const C n = floor_nonneg((TC::sqrt(C(1) + C(8) * ed) - C(1)) / C(2));
          const C m = ed / (n + C(1)) + n / C(2);
          const C vb = a * dt * m;
          if (TC::abs(v - u) > vb) v = u + (e >= C(0) ? vb : -vb);
        }
      }
      const C vmax = to_c(cfg_.qd_max(i));
      if (v > vmax) v = vmax;
      if (v < -vmax) v = -vmax;
      const C qd = to_c(qd_(i));
      if (a > C(0)) {
        const C lo = qd - a * dt;
        const C hi = qd + a * dt;
        if (v < lo) v = lo;
        if (v > hi) v = hi;
      }
      const C q = to_c(q_(i)), q_max = to_c(cfg_.q_max(i)), q_min = to_c(cfg_.q_min(i));
      C qn = q + v * dt;
      // Rounding may step a few ulps past a limit the arm was braking towards: clamp those
      // silently; count only real overshoots.
      const C ulps = C(16) * to_c(T::epsilon()) * (TC::abs(q_max) + TC::abs(q_min) + C(1));
      // (v is kept then, so the reported acceleration stays within its limit.)
      if (qn > q_max) {
        if (qn - q_max > ulps) {
          ++position_clamps_;
          v = (q_max - q) / dt;
        }
        qn = q_max;
      } else if (qn < q_min) {
        if (q_min - qn > ulps) {
          ++position_clamps_;
          v = (q_min - q) / dt;
        }
        qn = q_min;
      }
      qdd_(i) = to_s((v - qd) / dt);
      qd_(i) = to_s(v);
      q_(i) = to_s(qn);
      if (T::abs(qd_(i)) > peak_qd_(i)) peak_qd_(i) = T::abs(qd_(i));
      if (T::abs(qdd_(i)) > peak_qdd_(i)) peak_qdd_(i) = T::abs(qdd_(i));
    }
  }

  Config cfg_;
  bool config_ok_;
  C dt_ = C(0);
  C alpha_ = C(1);
  TimeNs now_ = 0;
  Vector q_, qd_, qdd_, setpoint_, target_, prev_target_;
  Vector ff_ = Vector::Zero();  ///< the set-point's velocity of the previous period
  std::array<Vector, kLine> line_{};
  std::size_t head_ = 0;

  bool running_ = false;
  bool reachable_ = true;
  bool drop_feedback_ = false;
  LinkState state_ = LinkState::Down;
  std::uint32_t fault_code_ = 0;
  JointFeedback<S, N> sample_{};
  bool unread_ = false;
  TimeNs last_sample_time_ = 0;
  TimeNs last_command_time_ = 0;

  Vector peak_qd_, peak_qdd_;
  std::uint32_t clamped_commands_ = 0;
  std::uint32_t position_clamps_ = 0;
  std::uint32_t commands_ = 0;
  std::uint64_t steps_ = 0;
};

}  // namespace lieact::hal
