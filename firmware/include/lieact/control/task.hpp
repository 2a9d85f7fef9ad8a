#pragma once
#include <lieact/config.hpp>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <lieact/activation/feature.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/control/types.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/motion/generator.hpp>
#include <lieact/motion/joint.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>
#include <lieact/wire/codec.hpp>

/// The control task (thesis 4.1.3, "a low-level robot controller"; docs/control.md).
///
/// One call of cycle() does bounded work, in this order:
///   1. overrun check (late start, long previous cycle);
///   2. feedback: freshness watchdog, drive fault, finite and within the limits;
///   3. drain at most max_items_per_cycle items of the SPSC inbox; validate each one (time
///      span neither stale nor in the future, finite, rigid, magnitude, workspace, state) and
///      apply it to the global target (feature: target = exp(s) p, thesis eq. 3.2);
///   4. step the motion generator (jerk-limited, freely moving target) or the joint jog;
///   5. solve the joint increment: dq = DLS(J(q_cmd), log(T_next T(q_cmd)^-1)) (spatial
///      increment, ERRATA 4.5), then s = limit_scale(...) in [0, 1]; when s < 1 the generator
///      gets the state the arm really has (state injection) and a lower speed override, which
///      is regained at override_recovery_per_s once the limits no longer bind;
///   6. singularity ahead / joint limit ahead -> jerk-limited protective stop with its reason;
///   7. the gripper state machine; 8. the status to publish.
/// No heap, no exceptions, no loop whose count depends on data beyond the fixed drain bound.
///
/// Threading: one producer context calls push() (communication interrupt or thread), one
/// consumer context calls cycle() (the control tick). Everything else belongs to the consumer.

namespace lieact::control {

/// Result of ControlTask::create: the task (inert on error) and the reason.
template <class Task>
struct [[nodiscard]] Created {
  Task task;
  ConfigError error;
  bool ok() const noexcept { return error == ConfigError::None; }
};

/// S: poses, joint values and the inbox / status scalar; P: the planning scalar of the motion
/// generators (P = S for float and double; ControlTask<LieFixed, 6, 16, PlanFixed> plans in
/// WideFixed<40>: SI rates, stop times and the singularity / joint-limit extrapolations are
/// computed in P, the joint increment is rescaled with per-cycle limits, docs/fixed_point.md).
template <typename S, int N, std::size_t InboxCapacity = 16, typename P = S>
class ControlTask {
 public:
  using Config = ControlConfig<S, N, P>;
  using Input = CycleInput<S, N>;
  using Output = CycleOutput<S, N>;
  using Item = InboxItem<S>;
  using Inbox = SpscQueue<Item, InboxCapacity>;
  using Vec = JointVector<S, N>;
  using PVec = JointVector<P, N>;
  using Pose = SE3<S>;

  /// Builds the task. A configuration refused by validate() gives an inert task: config_error()
  /// says why, cycle() never commands and rejects every item (use create() to see the reason
  /// at construction).
  explicit ControlTask(const Config& cfg) noexcept
      : cfg_(cfg),
        error_(validate(cfg)),
        period_(scalar_from_decimal<S>(cfg.period_ns, 9)),
        period_p_(plan_period(cfg, period_)),
        gen_(cfg.motion, period_p_, Pose()),
        jog_(joint_limits(cfg), period_p_, cfg.model.ready.template cast<P>()),
        scale_limits_(rescale_limits(cfg)),
        cycle_limits_(cycle_limits(cfg, period_p_)) {}

  ControlTask(const ControlTask&) = delete;
  ControlTask& operator=(const ControlTask&) = delete;

  /// Checked construction (the value is returned in place; the task is neither copied nor
  /// moved). On error the task is inert, see the constructor.
  static Created<ControlTask> create(const Config& cfg) noexcept;

  // ---- producer side (one context) ----

  /// Queues an item for the next cycles; false (counted in inbox_dropped()) when full.
  /// Stop and Reset never enter the inbox and are never refused: a Stop sets a latched request,
  /// a Reset's stamp goes to a small queue of its own (a fifth pending reset is merged with the
  /// four before it). Both are acted on at the start of the next cycle, ahead of every queued
  /// item: pending resets first, then the stop, so a stop always wins.
  [[nodiscard]] bool push(const Item& item) noexcept {
    if (item.kind == ItemKind::Command && item.command.kind == wire::CommandKind::Stop) {
      stop_req_.fetch_add(1u, std::memory_order_release);
      return true;
    }
    if (item.kind == ItemKind::Command && item.command.kind == wire::CommandKind::Reset) {
      if (!resets_.try_push(item.command.stamp)) resets_merged_.fetch_add(1u, std::memory_order_relaxed);
      return true;
    }
    if (inbox_.try_push(item)) return true;
    dropped_.fetch_add(1u, std::memory_order_relaxed);
    return false;
  }
  [[nodiscard]] bool push_feature(const wire::FeatureMessage<S>& m) noexcept {
    Item it;
    it.kind = ItemKind::Feature;
    it.feature = m;
    return push(it);
  }
  [[nodiscard]] bool push_command(const wire::Command<S>& c) noexcept {
    Item it;
    it.kind = ItemKind::Command;
    it.command = c;
    return push(it);
  }
  /// The same with the frame's sequence number (the wire link): checked for order.
  [[nodiscard]] bool push_feature(const wire::FeatureMessage<S>& m, std::uint32_t sequence) noexcept {
    Item it;
    it.kind = ItemKind::Feature;
    it.sequenced = true;
    it.sequence = sequence;
    it.feature = m;
    return push(it);
  }
  [[nodiscard]] bool push_command(const wire::Command<S>& c, std::uint32_t sequence) noexcept {
    Item it;
    it.kind = ItemKind::Command;
    it.sequenced = true;
    it.sequence = sequence;
    it.command = c;
    return push(it);
  }
  /// A new peer on the command link (its sequence numbers start afresh): the next sequenced
  /// item is accepted whatever its number. Producer side.
  void restart_sequence() noexcept { seq_restart_.fetch_add(1u, std::memory_order_release); }
  std::uint32_t inbox_dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  // ---- consumer side ----

  /// One control cycle (see the file comment). The reference stays valid until the next call.
  const Output& cycle(const Input& in) noexcept;

  ConfigError config_error() const noexcept { return error_; }
  const Config& config() const noexcept { return cfg_; }
  State state() const noexcept { return state_; }
  Reason reason() const noexcept { return reason_; }
  bool synced() const noexcept { return synced_; }
  bool jogging() const noexcept { return jog_mode_; }
  /// Latched fault bits (wire::fault), cleared by an accepted Reset.
  std::uint32_t faults() const noexcept { return faults_; }
  const Counters& counters() const noexcept { return counters_; }
  const Output& output() const noexcept { return out_; }
  const Pose& target() const noexcept { return target_; }
  const JointState<S, N>& commanded() const noexcept { return js_; }
  const MotionGenerator<P, S>& generator() const noexcept { return gen_; }
  GripperPhase gripper_phase() const noexcept { return gphase_; }
  S period_s() const noexcept { return period_; }
  /// The period in the planning scalar (= period_s() when P = S; 9e-13 s LSB for PlanFixed).
  P plan_period_s() const noexcept { return period_p_; }
  /// Wire state of the current task state (docs/control.md has the table).
  wire::WireState wire_state() const noexcept;

 private:
  static constexpr bool kCycleUnits = !std::is_same_v<S, P>;  ///< rescale with CycleLimits
  static P to_p(S x) noexcept { return static_cast<P>(x); }
  static S to_s(P x) noexcept { return static_cast<S>(x); }
  static P plan_period(const Config& c, S period) noexcept {
    if constexpr (std::is_same_v<S, P>) return period;
    else return scalar_from_decimal<P>(c.period_ns, 9);
  }
  static JointArray<motion::AxisLimits<P>, N> joint_limits(const Config& c) noexcept {
    JointArray<motion::AxisLimits<P>, N> l;
    for (int i = 0; i < N; ++i) {
      l[static_cast<std::size_t>(i)] = {joint_velocity_limit(c, i), joint_acceleration_limit(c, i),
                                        joint_jerk_limit(c, i)};
    }
    return l;
  }
  /// Per-cycle limits of the fixed-point rescaling (v dt, a dt^2, j dt^3 computed in P and
  /// rounded to S); the rates that are off become max() (no increment of one cycle reaches it).
  static CycleLimits<S, N> cycle_limits(const Config& c, P dt) noexcept {
    CycleLimits<S, N> l;
    if constexpr (kCycleUnits) {
      for (int i = 0; i < N; ++i) {
        l.lower(i) = c.model.limits.lower(i);
        l.upper(i) = c.model.limits.upper(i);
        l.step(i) = to_s(joint_velocity_limit(c, i) * dt);
        l.step_change(i) = c.limit_joint_acceleration ? to_s(joint_acceleration_limit(c, i) * dt * dt) : S::max();
        l.step_change2(i) = c.limit_joint_acceleration && c.limit_joint_jerk
                                ? to_s(joint_jerk_limit(c, i) * dt * dt * dt)
                                : S::max();
      }
    } else {
      (void)c;
      (void)dt;
      l.lower.setZero();
      l.upper.setZero();
      l.step.setZero();
      l.step_change.setZero();
      l.step_change2.setZero();
    }
    return l;
  }
  static JointLimits<S, N> rescale_limits(const Config& c) noexcept {
    JointLimits<S, N> l = c.model.limits;
    if constexpr (!kCycleUnits) {  // (P != S: unused, cycle_limits)
      // Off = a bound no increment of one period can reach.
      const S huge = motion::lit<S>(1e30);
      if (!c.limit_joint_acceleration) l.acceleration.setConstant(huge);
      if (!c.limit_joint_acceleration || !c.limit_joint_jerk) l.jerk.setConstant(huge);
    }
    return l;
  }
  static S norm3(const Vec3<S>& v) noexcept { return ScalarTraits<S>::sqrt(v.squaredNorm()); }
  static P norm3p(const Vec3<P>& v) noexcept { return ScalarTraits<P>::sqrt(v.squaredNorm()); }
  static bool finite_pose(const Pose& p) noexcept {
    return p.rotation_matrix().allFinite() && p.translation().allFinite();
  }
  Pose tool_pose(const Vec& q) const noexcept { return cfg_.model.chain.forward_tool(q); }
  /// Time the generator needs to stop from its current speed (v/A + A/J, the larger of the
  /// linear and the angular part; an upper bound of the jerk-limited stop from zero acceleration).
  /// In P (angular_velocity() is the angular part of twist(), kept in P).
  P stop_time() const noexcept {
    const MotionLimits<P>& l = cfg_.motion;
    const P vl = norm3p(gen_.origin_velocity());
    const P va = norm3p(gen_.angular_velocity());
    const P tl = vl / l.a_lin + l.a_lin / l.j_lin;
    const P ta = va / l.a_ang + l.a_ang / l.j_ang;
    return tl > ta ? tl : ta;
  }
  bool stopped_state() const noexcept { return state_ == State::ProtectiveStop || state_ == State::Fault; }

  void emit(const Event& e) noexcept {
    if (out_.event_count < kMaxEvents) out_.events[out_.event_count++] = e;
    else ++out_.events_dropped;
  }
  void transition(State to, Reason r) noexcept {
    Event e;
    e.kind = EventKind::Transition;
    e.from = state_;
    e.to = to;
    e.reason = r;
    e.time = now_;
    emit(e);
    state_ = to;
    reason_ = r;
  }
  void reject(Reject r) noexcept {
    ++counters_.rejected[static_cast<std::size_t>(r)];
    rejected_this_cycle_ = true;
    Event e;
    e.kind = EventKind::Rejected;
    e.reject = r;
    e.from = e.to = state_;
    e.time = now_;
    emit(e);
  }
  void set_gripper_phase(GripperPhase p, std::uint32_t fault_code = 0) noexcept {
    if (p == gphase_) return;
    Event e;
    e.kind = EventKind::GripperTransition;
    e.from = e.to = state_;
    e.gripper_from = gphase_;
    e.gripper_to = p;
    e.gripper_fault = fault_code;
    e.time = now_;
    emit(e);
    gphase_ = p;
  }

  void enter_stop(Reason r, std::uint32_t bits) noexcept {
    faults_ |= bits;
    if (stopped_state()) return;
    gen_.protective_stop();
    jog_.protective_stop();
    transition(State::ProtectiveStop, r);
  }
  void enter_fault(Reason r, std::uint32_t bits) noexcept {
    faults_ |= bits;
    if (state_ == State::Fault) return;
    gen_.protective_stop();
    jog_.protective_stop();
    transition(State::Fault, r);
  }

  void check_overrun(const Input& in) noexcept;
  void check_feedback(const Input& in) noexcept;
  void sync_from(const Vec& q) noexcept;
  void restart_cartesian_at_command() noexcept;
  void take_latched() noexcept;
  void check_link() noexcept;
  bool in_sequence(const Item& it) noexcept;
  void handle(const Item& it) noexcept;
  void handle_feature(const wire::FeatureMessage<S>& m) noexcept;
  void handle_command(const wire::Command<S>& c) noexcept;
  bool accepts_targets() noexcept;
  void set_global_target(const Pose& t) noexcept;
  bool check_pose_target(const Pose& t) noexcept;
  void gripper_command(const wire::Command<S>& c) noexcept;
  void reset_command() noexcept;
  void stop_command() noexcept;
  void step_motion() noexcept;
  void step_jog() noexcept;
  void apply_increment(const Vec& dq, S& scale_out) noexcept;
  void step_gripper(const GripperFeedback& g) noexcept;
  void fill_status(const Input& in) noexcept;

  Config cfg_;
  ConfigError error_;
  S period_;
  P period_p_;
  MotionGenerator<P, S> gen_;
  JointMotionGenerator<P, N> jog_;
  JointLimits<S, N> scale_limits_;  ///< limits the increment is rescaled to (SI, P = S)
  CycleLimits<S, N> cycle_limits_;  ///< the same per cycle (P != S)
  CycleState<S, N> cs_{};           ///< rate state of cycle_limits_ (P != S)
  Inbox inbox_{};
  std::atomic<std::uint32_t> dropped_{0};
  SpscQueue<TimeNs, 4> resets_{};                 ///< latched Reset stamps
  std::atomic<std::uint32_t> stop_req_{0};        ///< latched Stop requests
  std::atomic<std::uint32_t> resets_merged_{0};   ///< resets merged into pending ones
  std::atomic<std::uint32_t> seq_restart_{0};
  std::uint32_t seq_restart_seen_ = 0;
  std::uint32_t dropped_seen_ = 0;
  bool have_seq_ = false;
  std::uint32_t last_seq_ = 0;
  bool have_feature_stamp_ = false;
  bool have_command_stamp_ = false;
  TimeNs last_feature_stamp_ = 0;
  TimeNs last_command_stamp_ = 0;
  bool input_seen_ = false;       ///< any item arrived since start (arms the deadman)
  TimeNs last_input_ = 0;
  bool have_prev_sample_ = false;
  bool frozen_ = false;
  std::uint32_t prev_sample_seq_ = 0;
  TimeNs prev_sample_time_ = 0;

  State state_ = State::Idle;
  Reason reason_ = Reason::None;
  bool synced_ = false;
  bool jog_mode_ = false;
  bool rescaling_ = false;
  bool rejected_this_cycle_ = false;
  bool have_prev_now_ = false;
  bool have_fresh_ = false;
  TimeNs now_ = 0;
  TimeNs prev_now_ = 0;
  TimeNs first_now_ = 0;
  TimeNs last_fresh_ = 0;
  std::uint32_t consecutive_overruns_ = 0;
  std::uint32_t faults_ = 0;
  P override_ = P(1);
  P ratio_prev_[4] = {P(0), P(0), P(0), P(0)};
  bool have_ratio_ = false;

  JointState<S, N> js_{};        ///< commanded q and the rates of the applied increments
  Pose target_{};                ///< global target (tool frame, base coordinates)
  Pose cmd_pose_{};              ///< tool pose of the applied set-point (linearised)
  ArmFeedback<S, N> last_fb_{};

  GripperPhase gphase_ = GripperPhase::Unknown;
  GripperRequest greq_{};
  TimeNs greq_time_ = 0;

  Counters counters_{};
  Output out_{};
};

// ------------------------------------------------------------------------------------------

template <typename S, int N, std::size_t C, typename P>
Created<ControlTask<S, N, C, P>> ControlTask<S, N, C, P>::create(const Config& cfg) noexcept {
  return Created<ControlTask>{ControlTask(cfg), validate(cfg)};
}

template <typename S, int N, std::size_t C, typename P>
wire::WireState ControlTask<S, N, C, P>::wire_state() const noexcept {
  if (error_ != ConfigError::None) return wire::WireState::Fault;
  switch (state_) {
    case State::Idle: return synced_ ? wire::WireState::Idle : wire::WireState::Init;
    case State::Holding: return wire::WireState::Idle;
    case State::Following: return wire::WireState::Moving;
    case State::ProtectiveStop: {
      const bool rest = jog_mode_ ? js_.qd.squaredNorm() == S(0) : gen_.at_rest();
      return rest ? wire::WireState::Stopped : wire::WireState::Stopping;
    }
    case State::Fault: return wire::WireState::Fault;
  }
  return wire::WireState::Fault;
}

template <typename S, int N, std::size_t C, typename P>
const typename ControlTask<S, N, C, P>::Output& ControlTask<S, N, C, P>::cycle(const Input& in) noexcept {
  out_.event_count = 0;
  out_.events_dropped = 0;
  out_.gripper = GripperRequest{};
  out_.limit_scale = S(1);
  rejected_this_cycle_ = false;
  now_ = in.now;
  ++counters_.cycles;
  if (error_ != ConfigError::None) {
    Item it;
    for (std::uint32_t k = 0; k < 8u && inbox_.try_pop(it); ++k) reject(Reject::BadState);
    TimeNs stamp = 0;
    while (resets_.try_pop(stamp)) reject(Reject::BadState);
    if (stop_req_.exchange(0u, std::memory_order_acquire) != 0u) reject(Reject::BadState);
    out_.send_command = false;
    out_.state = State::Fault;
    out_.reason = Reason::None;
    fill_status(in);
    return out_;
  }
  if (counters_.cycles == 1) first_now_ = now_;

  check_overrun(in);
  check_feedback(in);

  take_latched();
  Item it;
  for (std::uint32_t k = 0; k < cfg_.max_items_per_cycle; ++k) {
    if (!inbox_.try_pop(it)) break;
    input_seen_ = true;
    last_input_ = now_;
    if (!in_sequence(it)) continue;
    handle(it);
  }
  check_link();

  if (synced_) {
    if (jog_mode_) step_jog();
    else step_motion();
  }
  step_gripper(in.gripper);

  out_.send_command = synced_;
  out_.q_command = js_.q;
  out_.state = state_;
  out_.reason = reason_;
  out_.speed_override = to_s(override_);
  fill_status(in);
  return out_;
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::check_overrun(const Input& in) noexcept {
  bool over = false;
  if (have_prev_now_ && now_ - prev_now_ > cfg_.period_ns + cfg_.late_tolerance_ns) {
    ++counters_.late_starts;
    over = true;
  }
  if (in.last_cycle_ns > cfg_.cycle_budget_ns) {
    ++counters_.long_cycles;
    over = true;
  }
  prev_now_ = now_;
  have_prev_now_ = true;
  if (!over) {
    consecutive_overruns_ = 0;
    return;
  }
  ++counters_.overruns;
  ++consecutive_overruns_;
  Event e;
  e.kind = EventKind::Overrun;
  e.from = e.to = state_;
  e.time = now_;
  emit(e);
  if (consecutive_overruns_ >= cfg_.overrun_stop_count && synced_)
    enter_stop(Reason::LateCycle, wire::fault::kLateCycle);
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::check_feedback(const Input& in) noexcept {
  const ArmFeedback<S, N>& fb = in.arm;
  bool fresh = fb.fresh && fb.valid;
  if (fresh) {
    // A "new" sample with the previous sequence number or stamp is the old one again (a hung
    // drive or driver): not fresh, so the watchdog runs; it ends in FrozenFeedback.
    const bool frozen = have_prev_sample_ && (fb.sequence == prev_sample_seq_ || fb.time == prev_sample_time_);
    have_prev_sample_ = true;
    prev_sample_seq_ = fb.sequence;
    prev_sample_time_ = fb.time;
    if (frozen) {
      ++counters_.frozen_feedback;
      frozen_ = true;
      fresh = false;
    }
  }
  if (fresh) {
    last_fresh_ = now_;
    have_fresh_ = true;
    frozen_ = false;
    last_fb_ = fb;
    bool finite = fb.q.allFinite() && fb.qd.allFinite();
    bool inside = finite;
    for (int i = 0; finite && i < N; ++i) {
      if (fb.q(i) < cfg_.model.limits.lower(i) - cfg_.joint_margin ||
          fb.q(i) > cfg_.model.limits.upper(i) + cfg_.joint_margin)
        inside = false;
    }
    if (!inside) {
      enter_fault(Reason::BadFeedback, wire::fault::kDrive);
      return;
    }
    if (fb.fault_code != 0u) {
      // A backend that declared its link lost (then heard again) reports it as a fault code.
      if ((fb.fault_code & kArmFaultClassMask) == kArmFaultLinkLost) enter_fault(Reason::LostFeedback, wire::fault::kLinkLost);
      else enter_fault(Reason::DriveFault, wire::fault::kDrive);
      return;
    }
    if (!synced_ && state_ == State::Idle) {
      sync_from(fb.q);
      transition(State::Idle, Reason::FeedbackSynced);
    } else if (synced_ && state_ != State::Fault && cfg_.following_error > S(0)) {
      // Measured against the set-point sent last cycle (js_ before this cycle's step).
      const S bound = cfg_.following_error;
      for (int i = 0; i < N; ++i) {
        const S e = fb.q(i) - js_.q(i);
        if (e > bound || e < -bound) {
          enter_fault(Reason::FollowingError, wire::fault::kFollowingError);
          break;
        }
      }
    }
  } else {
    ++counters_.missed_feedback;
  }
  const TimeNs since = have_fresh_ ? now_ - last_fresh_ : now_ - first_now_;
  if (since > cfg_.watchdog_ns) {
    if (frozen_) enter_fault(Reason::FrozenFeedback, wire::fault::kFrozenFeedback);
    else enter_fault(Reason::LostFeedback, wire::fault::kLinkLost);
  }
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::sync_from(const Vec& q) noexcept {
  js_ = JointState<S, N>{};
  js_.q = q;
  cs_ = CycleState<S, N>{};
  cs_.q = q;
  restart_cartesian_at_command();
  jog_mode_ = false;
  synced_ = true;
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::restart_cartesian_at_command() noexcept {
  const Pose p = tool_pose(js_.q);
  gen_ = MotionGenerator<P, S>(cfg_.motion, period_p_, p);
  override_ = P(1);
  target_ = p;
  cmd_pose_ = p;
  js_.qd.setZero();
  js_.qdd.setZero();
  cs_.q = js_.q;
  cs_.dq_prev.setZero();
  cs_.ddq_prev.setZero();
  have_ratio_ = false;
  rescaling_ = false;
}

// ---- latched requests, order, deadman ----

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::take_latched() noexcept {
  const std::uint32_t restart = seq_restart_.load(std::memory_order_acquire);
  if (restart != seq_restart_seen_) {
    seq_restart_seen_ = restart;
    have_seq_ = false;
  }
  counters_.resets_coalesced += resets_merged_.exchange(0u, std::memory_order_relaxed);
  TimeNs stamp = 0;
  for (std::uint32_t k = 0; k < 4u && resets_.try_pop(stamp); ++k) {
    ++counters_.reset_requests;
    input_seen_ = true;
    last_input_ = now_;
    switch (check_time(TimeSpan::at(stamp), now_, cfg_.freshness)) {
      case TimeCheck::Ok: reset_command(); break;
      case TimeCheck::Stale: reject(Reject::Stale); break;
      case TimeCheck::Future: reject(Reject::Future); break;
      case TimeCheck::Invalid: reject(Reject::InvalidTime); break;
    }
  }
  const std::uint32_t stops = stop_req_.exchange(0u, std::memory_order_acquire);
  if (stops != 0u) {
    counters_.stop_requests += stops;
    input_seen_ = true;
    last_input_ = now_;
    stop_command();
  }
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::stop_command() noexcept {
  // A stop is honoured whatever its stamp; before the first feedback there is nothing to stop
  // (the task does not command yet): refused, and counted only as refused.
  if (!synced_) {
    reject(Reject::BadState);
    return;
  }
  ++counters_.commands_accepted;
  enter_stop(Reason::StopCommand, 0u);
}

template <typename S, int N, std::size_t C, typename P>
bool ControlTask<S, N, C, P>::in_sequence(const Item& it) noexcept {
  if (!it.sequenced) return true;
  // Serial-number order: newer when 0 < seq - last < 2^31.
  if (have_seq_ && static_cast<std::int32_t>(it.sequence - last_seq_) <= 0) {
    reject(Reject::Repeated);
    return false;
  }
  have_seq_ = true;
  last_seq_ = it.sequence;
  return true;
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::check_link() noexcept {
  if (cfg_.command_timeout_ns > 0 && input_seen_ && synced_ && now_ - last_input_ > cfg_.command_timeout_ns)
    enter_stop(Reason::LinkLost, wire::fault::kCommandLinkLost);
}

// ---- inbox ----

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::handle(const Item& it) noexcept {
  if (it.kind == ItemKind::Feature) handle_feature(it.feature);
  else if (it.kind == ItemKind::Command) handle_command(it.command);
  else reject(Reject::UnknownKind);
}

template <typename S, int N, std::size_t C, typename P>
bool ControlTask<S, N, C, P>::accepts_targets() noexcept {
  if (!synced_ || stopped_state() || jog_mode_) {
    reject(Reject::BadState);
    return false;
  }
  return true;
}

template <typename S, int N, std::size_t C, typename P>
bool ControlTask<S, N, C, P>::check_pose_target(const Pose& t) noexcept {
  const KinError e = cfg_.model.check_target(t, motion::lit<S>(1e-4));
  switch (e) {
    case KinError::None: return true;
    case KinError::NonFinite: reject(Reject::NonFinite); return false;
    case KinError::NotRigid: reject(Reject::NotRigid); return false;
    default: reject(Reject::OutOfWorkspace); return false;
  }
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::set_global_target(const Pose& t) noexcept {
  target_ = t;
  gen_.set_target(t);
  if (state_ == State::Idle || state_ == State::Holding) transition(State::Following, Reason::NewTarget);
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::handle_feature(const wire::FeatureMessage<S>& m) noexcept {
  const FeatureSE3<S>& f = m.feature;
  switch (check_time(f.t, now_, cfg_.freshness)) {
    case TimeCheck::Ok: break;
    case TimeCheck::Stale: reject(Reject::Stale); return;
    case TimeCheck::Future: reject(Reject::Future); return;
    case TimeCheck::Invalid: reject(Reject::InvalidTime); return;
  }
  if (f.t.end - f.t.begin > cfg_.max_span_ns) {
    reject(Reject::LongSpan);
    return;
  }
  if (have_feature_stamp_ && f.t.end < last_feature_stamp_) {
    reject(Reject::Older);
    return;
  }
  if (!f.s.allFinite() || !finite_pose(f.p)) {
    reject(Reject::NonFinite);
    return;
  }
  if (norm3(f.s.template head<3>()) > cfg_.max_feature_rotation ||
      norm3(f.s.template tail<3>()) > cfg_.max_feature_translation) {
    reject(Reject::TooLarge);
    return;
  }
  const KinError rigid = cfg_.model.check_target(f.p, motion::lit<S>(1e-4));
  if (rigid == KinError::NotRigid) {
    reject(Reject::NotRigid);
    return;
  }
  const Pose t = apply(f);  // exp(s) p, thesis eq. 3.2
  if (!check_pose_target(t)) return;
  if (!accepts_targets()) return;
  ++counters_.features_accepted;
  have_feature_stamp_ = true;
  last_feature_stamp_ = f.t.end;
  set_global_target(t);
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::handle_command(const wire::Command<S>& c) noexcept {
  using wire::CommandKind;
  if (c.kind == CommandKind::Stop) {  // (latched by push(); kept for items built by hand)
    stop_command();
    return;
  }
  switch (check_time(TimeSpan::at(c.stamp), now_, cfg_.freshness)) {
    case TimeCheck::Ok: break;
    case TimeCheck::Stale: reject(Reject::Stale); return;
    case TimeCheck::Future: reject(Reject::Future); return;
    case TimeCheck::Invalid: reject(Reject::InvalidTime); return;
  }
  const bool target_kind = c.kind == CommandKind::AbsoluteTarget || c.kind == CommandKind::RelativeTarget;
  if (target_kind && have_command_stamp_ && c.stamp < last_command_stamp_) {
    reject(Reject::Older);
    return;
  }
  switch (c.kind) {
    case CommandKind::AbsoluteTarget: {
      if (!check_pose_target(c.target)) return;
      if (!accepts_targets()) return;
      ++counters_.commands_accepted;
      have_command_stamp_ = true;
      last_command_stamp_ = c.stamp;
      set_global_target(c.target);
      return;
    }
    case CommandKind::RelativeTarget: {
      if (!c.increment.allFinite()) {
        reject(Reject::NonFinite);
        return;
      }
      if (norm3(c.increment.template head<3>()) > cfg_.max_feature_rotation ||
          norm3(c.increment.template tail<3>()) > cfg_.max_feature_translation) {
        reject(Reject::TooLarge);
        return;
      }
      const Pose x = Pose::exp(c.increment);
      const Pose t = c.frame == wire::IncrementFrame::Tool ? target_ * x : x * target_;
      if (!check_pose_target(t)) return;
      if (!accepts_targets()) return;
      ++counters_.commands_accepted;
      have_command_stamp_ = true;
      last_command_stamp_ = c.stamp;
      set_global_target(t);
      return;
    }
    case CommandKind::JointJog: {
      if (!synced_ || !(state_ == State::Idle || state_ == State::Holding) || jog_mode_) {
        reject(Reject::BadState);
        return;
      }
      if (c.joint_count != static_cast<std::uint8_t>(N) || !(c.jog_duration > 0) ||
          c.jog_duration > cfg_.max_jog_ns) {
        reject(Reject::OutOfRange);
        return;
      }
      Vec v;
      for (int i = 0; i < N; ++i) v(i) = c.joint_velocity[static_cast<std::size_t>(i)];
      if (!v.allFinite()) {
        reject(Reject::NonFinite);
        return;
      }
      P ratio = P(0);
      for (int i = 0; i < N; ++i) {
        const P r = to_p(ScalarTraits<S>::abs(v(i))) / joint_velocity_limit(cfg_, i);
        if (r > P(1)) {
          reject(Reject::OutOfRange);
          return;
        }
        if (r > ratio) ratio = r;
      }
      const S d = scalar_from_decimal<S>(c.jog_duration, 9);
      Vec qt = js_.q + d * v;
      for (int i = 0; i < N; ++i) {
        const S lo = cfg_.model.limits.lower(i) + cfg_.joint_margin;
        const S hi = cfg_.model.limits.upper(i) - cfg_.joint_margin;
        // Never push a joint further out than it already is.
        const S lo_i = js_.q(i) < lo ? js_.q(i) : lo;
        const S hi_i = js_.q(i) > hi ? js_.q(i) : hi;
        if (qt(i) < lo_i) qt(i) = lo_i;
        if (qt(i) > hi_i) qt(i) = hi_i;
      }
      ++counters_.commands_accepted;
      jog_.inject_state(js_.q.template cast<P>(), PVec::Zero(), PVec::Zero());
      jog_.resume();
      jog_.set_speed_override(ratio > P(0) ? ratio : P(1));
      jog_.set_target(qt.template cast<P>());
      jog_mode_ = true;
      transition(State::Following, Reason::JointJog);
      return;
    }
    case CommandKind::Gripper: gripper_command(c); return;
    case CommandKind::Reset: reset_command(); return;
    case CommandKind::Heartbeat: ++counters_.heartbeats; return;
    case CommandKind::Stop: return;  // handled above
  }
  reject(Reject::UnknownKind);
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::gripper_command(const wire::Command<S>& c) noexcept {
  using T = ScalarTraits<S>;
  if (!T::isfinite(c.gripper_width) || !T::isfinite(c.gripper_speed) || !T::isfinite(c.gripper_force)) {
    reject(Reject::NonFinite);
    return;
  }
  const GripperConfig& g = cfg_.gripper;
  // Width and speed in um (um/s), force in mN, rounded half up; range checks before the
  // integer conversion (no overflow for huge values).
  bool in_range = false;
  std::int32_t w_um = 0, v_um = 0, f_mN = 0;
  bool v_pos = false, f_pos = false;
  if constexpr (ScalarTraits<S>::bounded) {
    // Exact: x = raw 10^k 2^-F in units of 2^-F (|raw| < 2^31, so below 2^51); the double
    // path computes the same products exactly.
    constexpr int F = S::kFracBits;
    const std::int64_t W = static_cast<std::int64_t>(c.gripper_width.raw()) * 1000000;
    const std::int64_t V = static_cast<std::int64_t>(c.gripper_speed.raw()) * 1000000;
    const std::int64_t Fo = static_cast<std::int64_t>(c.gripper_force.raw()) * 1000;
    // x >= b - 0.5  <=>  2 x 2^F >= (2 b - 1) 2^F
    auto ge = [](std::int64_t x, std::int32_t b) { return 2 * x >= (2 * static_cast<std::int64_t>(b) - 1) * (std::int64_t{1} << F); };
    auto le = [](std::int64_t x, std::int32_t b) { return 2 * x <= (2 * static_cast<std::int64_t>(b) + 1) * (std::int64_t{1} << F); };
    in_range = ge(W, g.min_width_um) && le(W, g.max_width_um) && V >= 0 && le(V, g.max_speed_um_s) && Fo >= 0 &&
               le(Fo, g.max_force_mN);
    auto round = [](std::int64_t x) {  // x >= -2^(F-1) here
      return static_cast<std::int32_t>((x + (std::int64_t{1} << (F - 1))) >> F);
    };
    if (in_range) {
      w_um = round(W);
      v_um = round(V);
      f_mN = round(Fo);
      v_pos = V > 0;
      f_pos = Fo > 0;
    }
  } else {
    const double w = T::to_double(c.gripper_width) * 1e6;
    const double v = T::to_double(c.gripper_speed) * 1e6;
    const double f = T::to_double(c.gripper_force) * 1e3;
    in_range = w >= static_cast<double>(g.min_width_um) - 0.5 && w <= static_cast<double>(g.max_width_um) + 0.5 &&
               v >= 0.0 && v <= static_cast<double>(g.max_speed_um_s) + 0.5 && f >= 0.0 &&
               f <= static_cast<double>(g.max_force_mN) + 0.5;
    auto round = [](double x) { return static_cast<std::int32_t>(x + 0.5); };
    if (in_range) {
      w_um = round(w);
      v_um = round(v);
      f_mN = round(f);
      v_pos = v > 0.0;
      f_pos = f > 0.0;
    }
  }
  if (!in_range) {
    reject(Reject::OutOfRange);
    return;
  }
  if (stopped_state() || gphase_ == GripperPhase::Fault) {
    reject(Reject::BadState);
    return;
  }
  GripperRequest r;
  r.width_um = w_um;
  if (r.width_um < g.min_width_um) r.width_um = g.min_width_um;
  if (r.width_um > g.max_width_um) r.width_um = g.max_width_um;
  if (f_pos) {
    r.action = GripperAction::Grip;
    r.force_mN = f_mN > 0 ? f_mN : 1;
  } else if (v_pos) {
    r.action = GripperAction::Move;
    r.speed_um_s = v_um > 0 ? v_um : 1;
  } else if (r.width_um >= g.max_width_um) {
    r.action = GripperAction::Open;
  } else if (r.width_um <= g.min_width_um) {
    r.action = GripperAction::Close;
  } else {
    r.action = GripperAction::Move;
    r.speed_um_s = g.max_speed_um_s;
  }
  if (r.action == GripperAction::Open) r.width_um = g.max_width_um;
  if (r.action == GripperAction::Close) r.width_um = g.min_width_um;
  ++counters_.commands_accepted;
  out_.gripper = r;
  greq_ = r;
  greq_time_ = now_;
  set_gripper_phase(GripperPhase::Requested);
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::reset_command() noexcept {
  if (!synced_ && state_ != State::Fault) {
    reject(Reject::BadState);
    return;
  }
  if (state_ == State::ProtectiveStop) {
    const bool rest = jog_mode_ ? js_.qd.squaredNorm() == S(0) : gen_.at_rest();
    if (!rest) {  // a stop runs to its end before it can be acknowledged
      reject(Reject::BadState);
      return;
    }
    jog_mode_ = false;
    restart_cartesian_at_command();
  } else if (state_ == State::Fault) {
    const bool cause_gone = have_fresh_ && now_ - last_fresh_ <= cfg_.watchdog_ns &&
                            last_fb_.fault_code == 0u && last_fb_.q.allFinite() &&
                            cfg_.model.limits.check_position(last_fb_.q) == KinError::None;
    if (!cause_gone) {
      reject(Reject::BadState);
      return;
    }
    sync_from(last_fb_.q);  // command where the arm is
  }
  ++counters_.commands_accepted;
  faults_ = 0;
  consecutive_overruns_ = 0;
  if (gphase_ == GripperPhase::Fault) {
    GripperRequest r;
    r.action = GripperAction::Reset;
    out_.gripper = r;
    greq_ = r;
    greq_time_ = now_;
    set_gripper_phase(GripperPhase::Idle);
  }
  if (state_ == State::ProtectiveStop || state_ == State::Fault) transition(State::Idle, Reason::ResetCommand);
}

// ---- motion ----

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::apply_increment(const Vec& dq, S& scale_out) noexcept {
  if constexpr (kCycleUnits) {
    const LimitScale<S> ls = limit_scale_cycle(cycle_limits_, cs_, dq);
    S s = ls.error == KinError::None ? ls.scale : S(0);
    if (s > S(1)) s = S(1);
    if (!(s >= S(0))) s = S(0);
    const Vec applied = s * dq;
    cs_.advance(applied);
    // The SI view (status, commanded()): qd = dq / dt fits (|dq| <= v dt); qdd saturates
    // beyond the Q28 range (it is reported only).
    const Vec qd_new = applied / period_;
    js_.qdd = (qd_new - js_.qd) / period_;
    js_.qd = qd_new;
    js_.q = cs_.q;
    scale_out = s;
  } else {
    const LimitScale<S> ls = limit_scale(scale_limits_, js_, dq, period_);
    S s = ls.error == KinError::None ? ls.scale : S(0);
    if (s > S(1)) s = S(1);
    if (!(s >= S(0))) s = S(0);
    js_.advance(s * dq, period_);
    scale_out = s;
  }
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::step_jog() noexcept {
  const JointSample<P, N> smp = jog_.step();
  S s = S(1);
  apply_increment(Vec(smp.q.template cast<S>() - js_.q), s);
  out_.limit_scale = s;
  if (s < motion::lit<S>(1.0) - S(64) * ScalarTraits<S>::epsilon()) {
    ++counters_.rescaled_cycles;
    PVec qd, qdd;
    for (int i = 0; i < N; ++i) {
      qd(i) = to_p(s) * jog_.joint_state(i).v;
      qdd(i) = to_p(s) * jog_.joint_state(i).a;
    }
    jog_.inject_state(js_.q.template cast<P>(), qd, qdd);
  }
  if (smp.reached && state_ == State::Following) {
    jog_mode_ = false;
    restart_cartesian_at_command();
    transition(State::Holding, Reason::JogFinished);
  }
}

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::step_motion() noexcept {
  using T = ScalarTraits<S>;
  const MotionSample<S> smp = gen_.step();
  if (smp.reached && state_ == State::Following) transition(State::Holding, Reason::TargetReached);

  Pose base_T_flange;
  Jacobian<S, N> j;
  cfg_.model.chain.forward_and_jacobian(js_.q, base_T_flange, j);
  const Pose now_pose = base_T_flange * cfg_.model.chain.flange_T_tool();
  const SpatialIncrement<S> x = spatial_increment(now_pose, smp.pose);
  const InverseResult<S, N> r = solve_increment(j, x, cfg_.inverse);
  if (!r.ok()) {
    enter_stop(Reason::SolverFailure, 0u);
    S s0 = S(0);
    apply_increment(Vec::Zero(), s0);
    out_.limit_scale = s0;
    return;
  }

  // Singularity ahead: a measure (sigma_min, wrist, elbow, shoulder; each divided by its
  // margin) that is getting smaller and, extrapolated over the time the generator needs to
  // stop, would fall below its margin. Moving away is always allowed, so the arm can leave the
  // zone after a reset.
  const SingularityReport<S>& rep = r.singularity;
  const SingularityMargins<S>& m = cfg_.inverse.margins;
  if (rep.any()) ++counters_.solver_singular;
  const P ratio[4] = {to_p(rep.sigma_min) / to_p(m.sigma), to_p(rep.wrist) / to_p(m.wrist),
                      to_p(rep.elbow) / to_p(m.elbow), to_p(rep.shoulder) / to_p(m.shoulder)};
  const bool classified[4] = {true, rep.wrist >= S(0), rep.elbow >= S(0), rep.shoulder >= S(0)};
  const P t_stop = stop_time();
  bool ahead = false;
  for (int k = 0; k < 4; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    if (!classified[u]) continue;
    if (have_ratio_ && ratio[u] < ratio_prev_[u]) {
      const P rate = (ratio_prev_[u] - ratio[u]) / period_p_;  // > 0: approaching
      if (ratio[u] - rate * t_stop < P(1)) ahead = true;
    }
    ratio_prev_[u] = ratio[u];
  }
  have_ratio_ = true;
  if (state_ == State::Following && ahead) enter_stop(Reason::SingularityAhead, wire::fault::kSingularity);

  // Joint limit ahead: the joint would pass its limit minus the margin while the generator
  // stops. Braking distance bound |v| t_stop (twice the distance of the jerk-limited stop at
  // constant mapping), at least v^2 / (2 a_max) of the joint itself.
  if (state_ == State::Following) {
    for (int i = 0; i < N; ++i) {
      const P v = to_p(r.dq(i)) / period_p_;
      const P b_joint = v * v / (P(2) * joint_acceleration_limit(cfg_, i));
      const P b_cart = ScalarTraits<P>::abs(v) * t_stop;
      const P brake = b_joint > b_cart ? b_joint : b_cart;
      const P qn = to_p(js_.q(i) + r.dq(i));
      if ((v > P(0) && qn + brake > to_p(cfg_.model.limits.upper(i) - cfg_.joint_margin)) ||
          (v < P(0) && qn - brake < to_p(cfg_.model.limits.lower(i) + cfg_.joint_margin))) {
        enter_stop(Reason::JointLimit, wire::fault::kJointLimit);
        break;
      }
    }
  }

  S s = S(1);
  apply_increment(r.dq, s);
  out_.limit_scale = s;

  // The pose the set-point reaches, to first order exp(s x) T(q): the generator's own pose when
  // s = 1. When the limits slowed the arm, the generator continues from that pose with its own
  // velocity and acceleration scaled by s (so the injection adds no discontinuity beyond the
  // rescale itself) and a working speed the arm achieved.
  const Pose prev = cmd_pose_;
  cmd_pose_ = s < S(1) ? Pose(Pose::exp(Twist<S>(s * x.twist)) * now_pose) : smp.pose;
  const P inv_t = P(1) / period_p_;  // in P: 1 / dt is beyond the Q28 range
  const Vec3<P> v_new = Vec3<S>(cmd_pose_.translation() - prev.translation()).template cast<P>() * inv_t;
  const Vec3<P> w_new = Vec3<S>((cmd_pose_.rotation() * prev.rotation().inverse()).log()).template cast<P>() * inv_t;

  const S rescale_tol = motion::lit<S>(1.0) - S(64) * T::epsilon();
  if (s < rescale_tol) {
    ++counters_.rescaled_cycles;
    if (!rescaling_) {
      Event e;
      e.kind = EventKind::LimitRescaled;
      e.from = e.to = state_;
      e.time = now_;
      emit(e);
    }
    rescaling_ = true;
    // In P (angular_velocity() = the angular part of twist()); the twist and acceleration
    // are rounded to S for inject_state (Q28: accelerations above 8 m/s^2, rad/s^2 saturate).
    const P sp = to_p(s);
    const Vec3<P> w = sp * gen_.angular_velocity();
    const Vec3<P> v = sp * gen_.origin_velocity();
    Twist<P> tw;
    tw.template head<3>() = w;
    tw.template tail<3>() = v - cross(w, Vec3<P>(cmd_pose_.translation().template cast<P>()));
    Twist<P> acc;
    acc.template head<3>() = sp * gen_.angular_acceleration();
    acc.template tail<3>() = sp * gen_.origin_acceleration();
    gen_.inject_state(cmd_pose_, tw.template cast<S>(), acc.template cast<S>());
    if (!stopped_state()) {
      const P ratio_lin = norm3p(v_new) / cfg_.motion.v_lin;
      const P ratio_ang = norm3p(w_new) / cfg_.motion.v_ang;
      P k = (ratio_lin > ratio_ang ? ratio_lin : ratio_ang) * motion::lit<P>(0.95);
      if (k > override_) k = override_;
      if (k < motion::lit<P>(0.02)) k = motion::lit<P>(0.02);
      override_ = k;
      gen_.set_speed_override(override_);
    }
  } else {
    rescaling_ = false;
    if (override_ < P(1) && !stopped_state()) {
      override_ += to_p(cfg_.override_recovery_per_s) * period_p_;
      if (override_ > P(1)) override_ = P(1);
      gen_.set_speed_override(override_);
    }
  }
}

// ---- gripper ----

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::step_gripper(const GripperFeedback& g) noexcept {
  if (g.valid) {
    const GripperDeviceState d = g.state;
    // The device still reports the fault it is reset from in the cycle the Reset goes out.
    const bool resetting = greq_.action == GripperAction::Reset && greq_time_ == now_;
    if (d == GripperDeviceState::Fault && !resetting) {
      if (gphase_ != GripperPhase::Fault) faults_ |= wire::fault::kGripper;
      set_gripper_phase(GripperPhase::Fault, g.fault_code);
    } else if (d == GripperDeviceState::Fault) {
      // reset requested this cycle: judged on the next status
    } else if (gphase_ == GripperPhase::Fault) {
      // latched until Reset
    } else if (gphase_ == GripperPhase::Requested) {
      if (d == GripperDeviceState::Moving) set_gripper_phase(GripperPhase::Moving);
      else if (d == GripperDeviceState::Holding) set_gripper_phase(GripperPhase::Holding);
      else if (d == GripperDeviceState::Lost) set_gripper_phase(GripperPhase::Lost);
      else if (d == GripperDeviceState::Idle && greq_.action != GripperAction::Grip &&
               greq_.action != GripperAction::Reset) {
        const std::int32_t e = g.width_um - greq_.width_um;
        if (e <= 1000 && e >= -1000) set_gripper_phase(GripperPhase::Idle);  // done within a cycle
      } else if (d == GripperDeviceState::Idle && greq_.action == GripperAction::Reset) {
        set_gripper_phase(GripperPhase::Idle);
      }
    } else {
      switch (d) {
        case GripperDeviceState::Idle: set_gripper_phase(GripperPhase::Idle); break;
        case GripperDeviceState::Moving: set_gripper_phase(GripperPhase::Moving); break;
        case GripperDeviceState::Holding: set_gripper_phase(GripperPhase::Holding); break;
        case GripperDeviceState::Lost: set_gripper_phase(GripperPhase::Lost); break;
        default: break;
      }
    }
  }
  if (gphase_ == GripperPhase::Requested && now_ - greq_time_ > cfg_.gripper.timeout_ns) {
    faults_ |= wire::fault::kGripper;
    set_gripper_phase(GripperPhase::Fault);
  }
}

// ---- status ----

template <typename S, int N, std::size_t C, typename P>
void ControlTask<S, N, C, P>::fill_status(const Input& in) noexcept {
  wire::Status<S>& st = out_.status;
  st.time = time_valid(now_) ? now_ : 0;
  st.state = wire_state();
  static_assert(N <= static_cast<int>(wire::kWireMaxJoints), "status carries at most 8 joints");
  st.joint_count = static_cast<std::uint8_t>(N);
  const std::uint32_t dropped = dropped_.load(std::memory_order_relaxed);
  const bool dropped_now = dropped != dropped_seen_;
  dropped_seen_ = dropped;
  st.faults = (faults_ | (rejected_this_cycle_ ? wire::fault::kBadInput : 0u) |
               (dropped_now ? wire::fault::kInputDropped : 0u) |
               (gphase_ == GripperPhase::Fault ? wire::fault::kGripper : 0u)) &
              wire::fault::kMask;
  st.inbox_dropped = dropped;
  st.rejected = counters_.rejected_total();
  st.last_sequence = last_seq_;
  const bool have = last_fb_.valid && last_fb_.q.allFinite() && last_fb_.qd.allFinite();
  const Vec q = have ? last_fb_.q : js_.q;
  const Vec qd = have ? last_fb_.qd : js_.qd;
  for (int i = 0; i < N; ++i) {
    st.q[static_cast<std::size_t>(i)] = q(i);
    st.qd[static_cast<std::size_t>(i)] = qd(i);
  }
  st.pose = (have || synced_) ? cfg_.model.chain.forward(q) : Pose();
  const std::int32_t w = in.gripper.valid && in.gripper.width_um > 0 ? in.gripper.width_um : 0;
  st.gripper_width = scalar_from_decimal<S>(w, 6);
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class ControlTask<double, 6>;
extern template class ControlTask<float, 6>;
extern template class ControlTask<LieFixed, 6, 16, PlanFixed>;
#endif

}  // namespace lieact::control
