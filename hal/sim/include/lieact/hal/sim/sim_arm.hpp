#pragma once
// SimArm: a kinematic joint-position arm behind the RobotArm interface, for tests, host
// simulations and firmware running without a robot (no heap, no exceptions, fixed size).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/robot_arm.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/scalar/traits.hpp>

namespace lieact::hal {

/// Fault code the simulated arm reports after clamping an out-of-range set-point.
inline constexpr std::uint32_t kSimArmFaultPositionLimit = 0x0100u;

/// Parameters of a SimArm. q_min < q_max, qd_max > 0 and qdd_max >= 0 per joint (0 = that
/// joint has no acceleration limit); period_ns > 0; tau_s >= 0 (0 = no servo lag);
/// 0 <= latency_cycles <= MaxLatency of the arm; feedback_timeout_ns > 0.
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
    return period_ns > 0 && period_ns <= 1'000'000'000 && tau_s >= 0.0 && tau_s < 1e6 &&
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
/// S: float or double.
template <typename S, int N, int MaxLatency = 16>
class SimArm final : public RobotArm<S, N> {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;
  using Config = SimArmConfig<S, N>;
  static constexpr int kMaxLatency = MaxLatency;

  /// Precondition: c.valid(MaxLatency); otherwise start() returns IoError.
  explicit SimArm(const Config& c) noexcept : cfg_(c), config_ok_(c.valid(MaxLatency)) {
    now_ = time_valid(c.start_time) ? c.start_time : 0;
    dt_ = static_cast<S>(static_cast<double>(c.period_ns) * 1e-9);
    alpha_ = c.tau_s > 0.0 ? static_cast<S>(1.0 - __builtin_exp(-static_cast<double>(c.period_ns) * 1e-9 / c.tau_s))
                           : S(1);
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
  S alpha() const noexcept { return alpha_; }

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

  void integrate() noexcept {
    const S dt = dt_;
    for (int i = 0; i < N; ++i) {
      const S e = target_(i) - q_(i);
      // Velocity feed-forward of the set-point (its change over the last period), as a
      // position-controlled drive has: a set-point moving at u is tracked with the lag of the
      // first-order servo, not with the V^2 / (2 a) a pure position loop braking toward a
      // point would need (issue 13: 0.2 rad of lag at 1.8 rad/s on joint 5 tripped the
      // following-error bound with the commands within every limit). u = 0 for a constant
      // set-point: the step response below is unchanged.
      // Only a set-point that moves within the arm's own velocity and acceleration limits is
      // fed forward (a trajectory the drive accepts); a jump is approached as before.
      S u = (target_(i) - prev_target_(i)) / dt;
      const bool smooth = T::abs(u) <= cfg_.qd_max(i) &&
                          (cfg_.qdd_max(i) <= S(0) || T::abs(u - ff_(i)) <= cfg_.qdd_max(i) * dt * S(1.001));
      ff_(i) = u;
      if (!smooth) u = S(0);
      S v = alpha_ * e / dt + (S(1) - alpha_) * u;
      const S a = cfg_.qdd_max(i);
      if (a > S(0)) {
        const S ed = T::abs(e) / (a * dt * dt);  // distance to go in units of a dt^2
        if (ed < S(1e9)) {
          // Braking from v = a dt m at a per cycle travels a dt^2 (n + 1)(m - n / 2),
          // n = floor(m); invert it: n from n (n + 1) / 2 <= ed, then m.
          const S n = static_cast<S>(static_cast<std::int32_t>((T::sqrt(S(1) + S(8) * ed) - S(1)) / S(2)));
          const S m = ed / (n + S(1)) + n / S(2);
          const S vb = a * dt * m;
          if (T::abs(v - u) > vb) v = u + (e >= S(0) ? vb : -vb);
        }
      }
      const S vmax = cfg_.qd_max(i);
      if (v > vmax) v = vmax;
      if (v < -vmax) v = -vmax;
      if (a > S(0)) {
        const S lo = qd_(i) - a * dt;
        const S hi = qd_(i) + a * dt;
        if (v < lo) v = lo;
        if (v > hi) v = hi;
      }
      S qn = q_(i) + v * dt;
      // Rounding may step a few ulps past a limit the arm was braking towards: clamp those
      // silently; count only real overshoots.
      const S ulps = S(16) * T::epsilon() * (T::abs(cfg_.q_max(i)) + T::abs(cfg_.q_min(i)) + S(1));
      // (v is kept then, so the reported acceleration stays within its limit.)
      if (qn > cfg_.q_max(i)) {
        if (qn - cfg_.q_max(i) > ulps) {
          ++position_clamps_;
          v = (cfg_.q_max(i) - q_(i)) / dt;
        }
        qn = cfg_.q_max(i);
      } else if (qn < cfg_.q_min(i)) {
        if (cfg_.q_min(i) - qn > ulps) {
          ++position_clamps_;
          v = (cfg_.q_min(i) - q_(i)) / dt;
        }
        qn = cfg_.q_min(i);
      }
      qdd_(i) = (v - qd_(i)) / dt;
      qd_(i) = v;
      q_(i) = qn;
      if (T::abs(v) > peak_qd_(i)) peak_qd_(i) = T::abs(v);
      if (T::abs(qdd_(i)) > peak_qdd_(i)) peak_qdd_(i) = T::abs(qdd_(i));
    }
  }

  Config cfg_;
  bool config_ok_;
  S dt_ = S(0);
  S alpha_ = S(1);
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
