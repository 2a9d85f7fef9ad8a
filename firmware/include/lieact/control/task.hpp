#pragma once
#include <lieact/config.hpp>
#include <lieact/result.hpp>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include <lieact/activation/feature.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/control/admission.hpp>
#include <lieact/control/gripper.hpp>
#include <lieact/control/servo.hpp>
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
///      increment, eq. 4.5, corrected), then s = limit_scale(...) in [0, 1]; when s < 1 the generator
///      gets the state the arm really has (state injection) and a lower speed override, which
///      is regained at override_recovery_per_s once the limits no longer bind;
///   6. singularity ahead / joint limit ahead -> jerk-limited protective stop with its reason;
///   7. the gripper state machine; 8. the status to publish.
/// No heap, no exceptions, no loop whose count depends on data beyond the fixed drain bound.
///
/// Threading: one producer context calls push() (communication interrupt or thread), one
/// consumer context calls cycle() (the control tick). Everything else belongs to the consumer.

namespace lieact::control {

/// Pose: poses, joint values and the inbox / status scalar; Plan: the planning scalar of the motion
/// generators (Plan = Pose for float and double; ControlTask<LieFixed, 6, 16, PlanFixed> plans in
/// WideFixed<40>: SI rates, stop times and the singularity / joint-limit extrapolations are
/// computed in Plan, the joint increment is rescaled with per-cycle limits, docs/fixed_point.md).
/// Gripper = false: a task for an arm without a gripper (the production MXT images): no gripper
/// machine, the gripper feedback is not read, every Gripper command is refused (UnknownKind,
/// after its time check), the status shows no gripper fault and width 0, and no cycle ever
/// requests a gripper action; the rest is the task with a gripper, bit for bit.
template <typename Pose, int N, std::size_t InboxCapacity = 16, typename Plan = Pose, bool Gripper = true>
class ControlTask {
 public:
  static constexpr bool kHasGripper = Gripper;
  using Config = ControlConfig<Pose, N, Plan>;
  using Input = CycleInput<Pose, N>;
  using Output = CycleOutput<Pose, N>;
  using Item = InboxItem<Pose>;
  using Inbox = SpscQueue<Item, InboxCapacity>;
  using Vec = JointVector<Pose, N>;
  using PVec = JointVector<Plan, N>;
  using Transform = SE3<Pose>;
  /// The task's servo keeps the task's configuration (one copy: config() is the servo's).
  using Servo = CartesianServo<Pose, N, Plan, Config>;

  /// Builds the task. A configuration refused by validate() gives an inert task: config_error()
  /// says why, cycle() never commands and rejects every item (use create() to see the reason
  /// at construction).
  explicit ControlTask(const Config& cfg) noexcept
      : error_(validate(cfg)),
        servo_(cfg),
        period_(servo_.period_s()),
        period_p_(servo_.plan_period_s()),
        jog_(joint_limits(cfg), period_p_, cfg.model.ready.template cast<Plan>()) {}

  /// The same task from a configuration whose fields other than the timing ones are known to
  /// pass validate() (FixedPartChecked): only validate_timing(cfg) runs, here and in the servo;
  /// the same task, state and config_error() as ControlTask(cfg) for such a configuration.
  ControlTask(const Config& cfg, FixedPartChecked) noexcept
      : error_(validate_timing(cfg)),
        servo_(cfg, FixedPartChecked{}),
        period_(servo_.period_s()),
        period_p_(servo_.plan_period_s()),
        jog_(joint_limits(cfg), period_p_, cfg.model.ready.template cast<Plan>()) {}

  /// The same with the configuration built in place in the servo (ConfigMaker: no
  /// configuration temporary copied in); the same task as ControlTask(m.make(), FixedPartChecked{}).
  template <class Make>
  ControlTask(const ConfigMaker<Make>& m, FixedPartChecked) noexcept
      : error_(ConfigError::None),
        servo_(m, FixedPartChecked{}),
        period_(servo_.period_s()),
        period_p_(servo_.plan_period_s()),
        jog_(joint_limits(servo_.config()), period_p_, servo_.config().model.ready.template cast<Plan>()) {
    error_ = validate_timing(servo_.config());
  }

  ControlTask(const ControlTask&) = delete;
  ControlTask& operator=(const ControlTask&) = delete;

  /// Checked construction (the value is returned in place; the task is neither copied nor
  /// moved). On error the task is inert, see the constructor.
  static Result<ControlTask, ConfigError> create(const Config& cfg) noexcept;
  /// The same with FixedPartChecked (validate_timing only).
  static Result<ControlTask, ConfigError> create(const Config& cfg, FixedPartChecked) noexcept {
    return Result<ControlTask, ConfigError>{ControlTask(cfg, FixedPartChecked{}), validate_timing(cfg)};
  }

  // ---- producer side (one context) ----

  /// Queues an item for the next cycles; false (counted in inbox_dropped()) when full.
  /// Stop and Reset never enter the inbox and are never refused: a Stop sets a latched request,
  /// a Reset's stamp goes to a small queue of its own (a fifth pending reset is merged with the
  /// four before it). Both are acted on at the start of the next cycle, ahead of every queued
  /// item: pending resets first, then the stop, so a stop always wins.
  [[nodiscard]] bool push(const Item& item) noexcept {
    if (item.kind() == ItemKind::Command && item.command().kind == wire::CommandKind::Stop) {
      stop_req_.fetch_add(1u, std::memory_order_release);  // the cycle takes it (exchange): two writers
      return true;
    }
    if (item.kind() == ItemKind::Command && item.command().kind == wire::CommandKind::Reset) {
      if (!resets_.try_push(item.command().stamp)) resets_merged_.fetch_add(1u, std::memory_order_relaxed);
      return true;
    }
    if (inbox_.try_push(item)) return true;
    bump(dropped_, std::memory_order_relaxed);
    return false;
  }
  [[nodiscard]] bool push_feature(const wire::FeatureMessage<Pose>& m) noexcept { return push(Item(m)); }
  [[nodiscard]] bool push_command(const wire::Command<Pose>& c) noexcept { return push(Item(c)); }
  /// The same with the frame's sequence number (the wire link): checked for order.
  [[nodiscard]] bool push_feature(const wire::FeatureMessage<Pose>& m, std::uint32_t sequence) noexcept {
    Item it(m);
    it.sequenced = true;
    it.sequence = sequence;
    return push(it);
  }
  [[nodiscard]] bool push_command(const wire::Command<Pose>& c, std::uint32_t sequence) noexcept {
    Item it(c);
    it.sequenced = true;
    it.sequence = sequence;
    return push(it);
  }
  /// A new peer on the command link (its sequence numbers start afresh): the next sequenced
  /// item is accepted whatever its number. Producer side.
  void restart_sequence() noexcept { bump(seq_restart_, std::memory_order_release); }
  std::uint32_t inbox_dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  // ---- consumer side ----

  /// One control cycle (see the file comment). The reference stays valid until the next call.
  const Output& cycle(const Input& in) noexcept;

  ConfigError config_error() const noexcept { return error_; }
  /// The configuration the task was built with (kept once, in the servo: servo().config()).
  const Config& config() const noexcept { return servo_.config(); }
  State state() const noexcept { return state_; }
  Reason reason() const noexcept { return reason_; }
  bool synced() const noexcept { return synced_; }
  bool jogging() const noexcept { return jog_mode_; }
  /// Latched fault bits (wire::fault), cleared by an accepted Reset.
  std::uint32_t faults() const noexcept { return faults_; }
  const Counters& counters() const noexcept { return counters_; }
  const Output& output() const noexcept { return out_; }
  const Transform& target() const noexcept { return target_; }
  const JointState<Pose, N>& commanded() const noexcept { return servo_.joint_state(); }
  const MotionGenerator<Plan, Pose>& generator() const noexcept { return servo_.generator(); }
  const Servo& servo() const noexcept { return servo_; }
  GripperPhase gripper_phase() const noexcept {
    if constexpr (Gripper) return gripper_.phase();
    else return GripperPhase::Unknown;
  }
  Pose period_s() const noexcept { return period_; }
  /// The period in the planning scalar (= period_s() when Plan = Pose; 9e-13 s LSB for PlanFixed).
  Plan plan_period_s() const noexcept { return period_p_; }
  /// Wire state of the current task state (docs/control.md has the table).
  wire::WireState wire_state() const noexcept;

 private:
  static constexpr bool kCycleUnits = !std::is_same_v<Pose, Plan>;  ///< rescale with CycleLimits
  static Plan to_p(Pose x) noexcept { return static_cast<Plan>(x); }
  static Pose to_s(Plan x) noexcept { return static_cast<Pose>(x); }
  static JointArray<motion::AxisLimits<Plan>, N> joint_limits(const Config& c) noexcept {
    JointArray<motion::AxisLimits<Plan>, N> l;
    for (int i = 0; i < N; ++i) {
      l[static_cast<std::size_t>(i)] = {joint_velocity_limit(c, i), joint_acceleration_limit(c, i),
                                        joint_jerk_limit(c, i)};
    }
    return l;
  }
  static Pose norm3(const Vec3<Pose>& v) noexcept { return ScalarTraits<Pose>::sqrt(v.squaredNorm()); }
  static bool finite_pose(const Transform& p) noexcept {
    return p.rotation_matrix().allFinite() && p.translation().allFinite();
  }
  Transform tool_pose(const Vec& q) const noexcept { return config().model.chain.forward_tool(q); }
  const JointState<Pose, N>& js() const noexcept { return servo_.joint_state(); }
  /// The joints a jog plans with: the servo's reference (= js() without the joint filter; with
  /// it, the filter follows the reference like it follows the Cartesian path).
  const JointState<Pose, N>& ref() const noexcept { return servo_.reference(); }
  /// A jog at rest: its reference does not move and the filtered joints have caught up.
  bool jog_at_rest() const noexcept { return ref().qd.squaredNorm() == Pose(0) && servo_.joints_settled(); }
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
  /// The gripper machine's sink: a GripperTransition event per phase change.
  auto gripper_events() noexcept {
    return [this](GripperPhase from, GripperPhase to, std::uint32_t fault_code) {
      Event e;
      e.kind = EventKind::GripperTransition;
      e.from = e.to = state_;
      e.gripper_from = from;
      e.gripper_to = to;
      e.gripper_fault = fault_code;
      e.time = now_;
      emit(e);
    };
  }

  void enter_stop(Reason r, std::uint32_t bits) noexcept {
    faults_ |= bits;
    if (stopped_state()) return;
    servo_.protective_stop();
    jog_.protective_stop();
    stop_at_rest_ = false;
    transition(State::ProtectiveStop, r);
  }
  void enter_fault(Reason r, std::uint32_t bits) noexcept {
    faults_ |= bits;
    if (state_ == State::Fault) return;
    servo_.protective_stop();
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
  void handle_feature(const wire::FeatureMessage<Pose>& m) noexcept;
  void handle_command(const wire::Command<Pose>& c) noexcept;
  bool accepts_targets() noexcept;
  void set_global_target(const Transform& t) noexcept;
  bool check_pose_target(const Transform& t) noexcept;
  void gripper_command(const wire::Command<Pose>& c) noexcept;
  void reset_command() noexcept;
  void stop_command() noexcept;
  void step_motion() noexcept;
  void step_jog() noexcept;
  void step_gripper(const GripperFeedback& g) noexcept;
  void fill_status(const Input& in) noexcept;

  ConfigError error_;
  Servo servo_;  ///< the configuration, generator, inverse, joint limits (servo.hpp)
  Pose period_;
  Plan period_p_;
  JointMotionGenerator<Plan, N> jog_;
  ServoOutput<Pose, N> sout_{};
  Inbox inbox_{};
  /// +1 on a counter of the producer side that the consumer only reads (dropped_,
  /// seq_restart_; not stop_req_ or resets_merged_, which the cycle takes with an exchange):
  /// its one writer, so a load and a store with `order`, no read-modify-write loop.
  static void bump(std::atomic<std::uint32_t>& c, std::memory_order order) noexcept {
    c.store(c.load(std::memory_order_relaxed) + 1u, order);
  }
  std::atomic<std::uint32_t> dropped_{0};
  SpscQueue<TimeNs, 4> resets_{};                 ///< latched Reset stamps
  std::atomic<std::uint32_t> stop_req_{0};        ///< latched Stop requests
  std::atomic<std::uint32_t> resets_merged_{0};   ///< resets merged into pending ones
  std::atomic<std::uint32_t> seq_restart_{0};
  std::uint32_t seq_restart_seen_ = 0;
  std::uint32_t dropped_seen_ = 0;
  std::uint32_t last_seq_ = 0;
  std::uint32_t prev_sample_seq_ = 0;
  TimeNs last_feature_stamp_ = 0;
  TimeNs last_command_stamp_ = 0;
  TimeNs last_input_ = 0;
  TimeNs prev_sample_time_ = 0;
  // The flags together, so that no padding sits between them and the 8-byte stamps.
  bool have_seq_ = false;
  bool have_feature_stamp_ = false;
  bool have_command_stamp_ = false;
  bool input_seen_ = false;       ///< any item arrived since start (arms the deadman)
  bool have_prev_sample_ = false;
  bool frozen_ = false;

  State state_ = State::Idle;
  Reason reason_ = Reason::None;
  bool synced_ = false;
  bool jog_mode_ = false;
  /// The protective stop came to rest once (latched until the stop ends): the status says
  /// Stopped from then on and a Reset is taken. The joint filter's settle test can pass and
  /// fail again while the joints close the last LSB to their rest; a host that read Stopped
  /// must not have its reset refused by such a cycle.
  bool stop_at_rest_ = false;
  bool rejected_this_cycle_ = false;
  bool have_prev_now_ = false;
  bool have_fresh_ = false;
  TimeNs now_ = 0;
  TimeNs prev_now_ = 0;
  TimeNs first_now_ = 0;
  TimeNs last_fresh_ = 0;
  std::uint32_t consecutive_overruns_ = 0;
  std::uint32_t faults_ = 0;
  Transform target_{};                ///< global target (tool frame, base coordinates)
  ArmFeedback<Pose, N> last_fb_{};

  struct NoGripperMachine {};
  [[no_unique_address]] std::conditional_t<Gripper, GripperMachine, NoGripperMachine> gripper_{};

  Counters counters_{};
  Output out_{};
};

// ------------------------------------------------------------------------------------------

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
Result<ControlTask<Pose, N, C, Plan, G>, ConfigError> ControlTask<Pose, N, C, Plan, G>::create(const Config& cfg) noexcept {
  return Result<ControlTask, ConfigError>{ControlTask(cfg), validate(cfg)};
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
wire::WireState ControlTask<Pose, N, C, Plan, G>::wire_state() const noexcept {
  if (error_ != ConfigError::None) return wire::WireState::Fault;
  switch (state_) {
    case State::Idle: return synced_ ? wire::WireState::Idle : wire::WireState::Init;
    case State::Holding: return wire::WireState::Idle;
    case State::Following: return wire::WireState::Moving;
    case State::ProtectiveStop: return stop_at_rest_ ? wire::WireState::Stopped : wire::WireState::Stopping;
    case State::Fault: return wire::WireState::Fault;
  }
  return wire::WireState::Fault;
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
const typename ControlTask<Pose, N, C, Plan, G>::Output& ControlTask<Pose, N, C, Plan, G>::cycle(const Input& in) noexcept {
  out_.event_count = 0;
  out_.events_dropped = 0;
  out_.gripper = GripperRequest{};
  out_.limit_scale = Pose(1);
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
  for (std::uint32_t k = 0; k < config().max_items_per_cycle; ++k) {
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
  if constexpr (G) step_gripper(in.gripper);
  if (state_ == State::ProtectiveStop && !stop_at_rest_) stop_at_rest_ = jog_mode_ ? jog_at_rest() : servo_.at_rest();

  out_.send_command = synced_;
  out_.q_command = js().q;
  out_.state = state_;
  out_.reason = reason_;
  out_.speed_override = to_s(servo_.speed_override());
  fill_status(in);
  return out_;
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::check_overrun(const Input& in) noexcept {
  bool over = false;
  if (have_prev_now_ && now_ - prev_now_ > config().period_ns + config().late_tolerance_ns) {
    ++counters_.late_starts;
    over = true;
  }
  if (in.last_cycle_ns > config().cycle_budget_ns) {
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
  if (consecutive_overruns_ >= config().overrun_stop_count && synced_)
    enter_stop(Reason::LateCycle, wire::fault::kLateCycle);
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::check_feedback(const Input& in) noexcept {
  const ArmFeedback<Pose, N>& fb = in.arm;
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
      if (fb.q(i) < config().model.limits.lower(i) - config().joint_margin ||
          fb.q(i) > config().model.limits.upper(i) + config().joint_margin)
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
    } else if (synced_ && state_ != State::Fault && config().following_error > Pose(0)) {
      // Measured against the set-point sent last cycle (before this cycle's step).
      const Pose bound = config().following_error;
      for (int i = 0; i < N; ++i) {
        const Pose e = fb.q(i) - js().q(i);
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
  if (since > config().watchdog_ns) {
    if (frozen_) enter_fault(Reason::FrozenFeedback, wire::fault::kFrozenFeedback);
    else enter_fault(Reason::LostFeedback, wire::fault::kLinkLost);
  }
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::sync_from(const Vec& q) noexcept {
  servo_.reset(q);
  target_ = servo_.command_pose();
  jog_mode_ = false;
  synced_ = true;
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::restart_cartesian_at_command() noexcept {
  servo_.restart();
  target_ = servo_.command_pose();
}

// ---- latched requests, order, deadman ----

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::take_latched() noexcept {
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
    switch (check_time(TimeSpan::at(stamp), now_, config().freshness)) {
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

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::stop_command() noexcept {
  // A stop is honoured whatever its stamp; before the first feedback there is nothing to stop
  // (the task does not command yet): refused, and counted only as refused.
  if (!synced_) {
    reject(Reject::BadState);
    return;
  }
  ++counters_.commands_accepted;
  enter_stop(Reason::StopCommand, 0u);
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
bool ControlTask<Pose, N, C, Plan, G>::in_sequence(const Item& it) noexcept {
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

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::check_link() noexcept {
  if (config().command_timeout_ns > 0 && input_seen_ && synced_ && now_ - last_input_ > config().command_timeout_ns)
    enter_stop(Reason::LinkLost, wire::fault::kCommandLinkLost);
}

// ---- inbox ----

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::handle(const Item& it) noexcept {
  if (it.kind() == ItemKind::Feature) handle_feature(it.feature());
  else handle_command(it.command());
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
bool ControlTask<Pose, N, C, Plan, G>::accepts_targets() noexcept {
  if (!synced_ || stopped_state() || jog_mode_) {
    reject(Reject::BadState);
    return false;
  }
  return true;
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
bool ControlTask<Pose, N, C, Plan, G>::check_pose_target(const Transform& t) noexcept {
  const KinError e = config().model.check_target(t, ::lieact::detail::lit<Pose>(1e-4));
  switch (e) {
    case KinError::None: return true;
    case KinError::NonFinite: reject(Reject::NonFinite); return false;
    case KinError::NotRigid: reject(Reject::NotRigid); return false;
    default: reject(Reject::OutOfWorkspace); return false;
  }
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::set_global_target(const Transform& t) noexcept {
  target_ = t;
  servo_.set_target(t);
  if (state_ == State::Idle || state_ == State::Holding) transition(State::Following, Reason::NewTarget);
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::handle_feature(const wire::FeatureMessage<Pose>& m) noexcept {
  // The admission rules (admission.hpp), shared with the senders that must not send what the
  // task refuses (the association layer); the state-dependent refusals are the task's.
  const FeatureAdmission<Pose> a =
      admit_feature(config(), m.feature, now_, have_feature_stamp_ ? &last_feature_stamp_ : nullptr);
  if (!a.accepted) {
    reject(a.reason);
    return;
  }
  if (!accepts_targets()) return;
  ++counters_.features_accepted;
  have_feature_stamp_ = true;
  last_feature_stamp_ = m.feature.t.end;
  set_global_target(a.target);
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::handle_command(const wire::Command<Pose>& c) noexcept {
  using wire::CommandKind;
  if (c.kind == CommandKind::Stop) {  // (latched by push(); kept for items built by hand)
    stop_command();
    return;
  }
  switch (check_time(TimeSpan::at(c.stamp), now_, config().freshness)) {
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
      if (norm3(c.increment.template head<3>()) > config().max_feature_rotation ||
          norm3(c.increment.template tail<3>()) > config().max_feature_translation) {
        reject(Reject::TooLarge);
        return;
      }
      const Transform x = Transform::exp(c.increment);
      const Transform t = c.frame == wire::IncrementFrame::Tool ? target_ * x : x * target_;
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
          c.jog_duration > config().max_jog_ns) {
        reject(Reject::OutOfRange);
        return;
      }
      Vec v;
      for (int i = 0; i < N; ++i) v(i) = c.joint_velocity[static_cast<std::size_t>(i)];
      if (!v.allFinite()) {
        reject(Reject::NonFinite);
        return;
      }
      Plan ratio = Plan(0);
      for (int i = 0; i < N; ++i) {
        const Plan r = to_p(ScalarTraits<Pose>::abs(v(i))) / joint_velocity_limit(config(), i);
        if (r > Plan(1)) {
          reject(Reject::OutOfRange);
          return;
        }
        if (r > ratio) ratio = r;
      }
      const Pose d = scalar_from_decimal<Pose>(c.jog_duration, 9);
      Vec qt = ref().q + d * v;
      for (int i = 0; i < N; ++i) {
        const Pose lo = config().model.limits.lower(i) + config().joint_margin;
        const Pose hi = config().model.limits.upper(i) - config().joint_margin;
        // Never push a joint further out than it already is.
        const Pose lo_i = ref().q(i) < lo ? ref().q(i) : lo;
        const Pose hi_i = ref().q(i) > hi ? ref().q(i) : hi;
        if (qt(i) < lo_i) qt(i) = lo_i;
        if (qt(i) > hi_i) qt(i) = hi_i;
      }
      ++counters_.commands_accepted;
      jog_.inject_state(ref().q.template cast<Plan>(), PVec::Zero(), PVec::Zero());
      jog_.resume();
      jog_.set_speed_override(ratio > Plan(0) ? ratio : Plan(1));
      jog_.set_target(qt.template cast<Plan>());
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

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::gripper_command(const wire::Command<Pose>& c) noexcept {
  if constexpr (!G) {
    static_cast<void>(c);
    reject(Reject::UnknownKind);  // no gripper on this task
    return;
  } else {
    const GripperDecision d = decide_gripper_request(c, config().gripper);
    if (!d.ok) {
      reject(d.reject);
      return;
    }
    if (stopped_state() || gripper_.phase() == GripperPhase::Fault) {
      reject(Reject::BadState);
      return;
    }
    ++counters_.commands_accepted;
    out_.gripper = d.request;
    gripper_.requested(d.request, now_, gripper_events());
  }
}

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::reset_command() noexcept {
  if (!synced_ && state_ != State::Fault) {
    reject(Reject::BadState);
    return;
  }
  if (state_ == State::ProtectiveStop) {
    if (!stop_at_rest_) {  // a stop runs to its end before it can be acknowledged
      reject(Reject::BadState);
      return;
    }
    jog_mode_ = false;
    restart_cartesian_at_command();
  } else if (state_ == State::Fault) {
    const bool cause_gone = have_fresh_ && now_ - last_fresh_ <= config().watchdog_ns &&
                            last_fb_.fault_code == 0u && last_fb_.q.allFinite() &&
                            config().model.limits.check_position(last_fb_.q) == KinError::None;
    if (!cause_gone) {
      reject(Reject::BadState);
      return;
    }
    sync_from(last_fb_.q);  // command where the arm is
  }
  ++counters_.commands_accepted;
  faults_ = 0;
  consecutive_overruns_ = 0;
  if constexpr (G) {
    if (gripper_.phase() == GripperPhase::Fault) out_.gripper = gripper_.reset(now_, gripper_events());
  }
  if (state_ == State::ProtectiveStop || state_ == State::Fault) transition(State::Idle, Reason::ResetCommand);
}

// ---- motion ----

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::step_jog() noexcept {
  const JointSample<Plan, N> smp = jog_.step();
  const Pose s = servo_.apply_joint_increment(Vec(smp.q.template cast<Pose>() - ref().q));
  out_.limit_scale = s;
  if (s < ::lieact::detail::lit<Pose>(1.0) - Pose(64) * ScalarTraits<Pose>::epsilon()) {
    ++counters_.rescaled_cycles;
    PVec qd, qdd;
    for (int i = 0; i < N; ++i) {
      qd(i) = to_p(s) * jog_.joint_state(i).v;
      qdd(i) = to_p(s) * jog_.joint_state(i).a;
    }
    jog_.inject_state(ref().q.template cast<Plan>(), qd, qdd);
  }
  // The jog ends when the filtered joints are there too (a filter that still moves would
  // otherwise be restarted toward the Cartesian pose of a joint set not yet reached).
  if (smp.reached && servo_.joints_settled() && state_ == State::Following) {
    jog_mode_ = false;
    restart_cartesian_at_command();
    transition(State::Holding, Reason::JogFinished);
  }
}

/// The servo steps; its result becomes the task's transitions (servo.hpp has the law).
template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::step_motion() noexcept {
  const ServoResult r = servo_.step(state_ == State::Following, sout_);
  out_.limit_scale = sout_.limit_scale;
  if (sout_.reached && state_ == State::Following) transition(State::Holding, Reason::TargetReached);
  if (r == ServoResult::SolverFailure) {
    enter_stop(Reason::SolverFailure, 0u);
    return;
  }
  if (sout_.singular) ++counters_.solver_singular;
  if (r == ServoResult::SingularityAhead) enter_stop(Reason::SingularityAhead, wire::fault::kSingularity);
  else if (r == ServoResult::JointLimitAhead) enter_stop(Reason::JointLimit, wire::fault::kJointLimit);
  if (sout_.rescaled) {
    ++counters_.rescaled_cycles;
    if (sout_.rescale_began) {
      Event e;
      e.kind = EventKind::LimitRescaled;
      e.from = e.to = state_;
      e.time = now_;
      emit(e);
    }
  }
}

// ---- gripper ----

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::step_gripper(const GripperFeedback& g) noexcept {
  if constexpr (G) {
    if (gripper_.step(g, now_, config().gripper, gripper_events())) faults_ |= wire::fault::kGripper;
  } else {
    static_cast<void>(g);
  }
}

// ---- status ----

template <typename Pose, int N, std::size_t C, typename Plan, bool G>
void ControlTask<Pose, N, C, Plan, G>::fill_status(const Input& in) noexcept {
  wire::Status<Pose>& st = out_.status;
  st.time = time_valid(now_) ? now_ : 0;
  st.state = wire_state();
  static_assert(N <= static_cast<int>(wire::kWireMaxJoints), "status carries at most 8 joints");
  st.joint_count = static_cast<std::uint8_t>(N);
  const std::uint32_t dropped = dropped_.load(std::memory_order_relaxed);
  const bool dropped_now = dropped != dropped_seen_;
  dropped_seen_ = dropped;
  st.faults = (faults_ | (rejected_this_cycle_ ? wire::fault::kBadInput : 0u) |
               (dropped_now ? wire::fault::kInputDropped : 0u) |
               (gripper_phase() == GripperPhase::Fault ? wire::fault::kGripper : 0u)) &
              wire::fault::kMask;
  st.inbox_dropped = dropped;
  st.rejected = counters_.rejected_total();
  st.last_sequence = last_seq_;
  const bool have = last_fb_.valid && last_fb_.q.allFinite() && last_fb_.qd.allFinite();
  const Vec q = have ? last_fb_.q : js().q;
  const Vec qd = have ? last_fb_.qd : js().qd;
  for (int i = 0; i < N; ++i) {
    st.q[static_cast<std::size_t>(i)] = q(i);
    st.qd[static_cast<std::size_t>(i)] = qd(i);
  }
  if (have || synced_) {
    const Transform* cached = servo_.flange_pose_if(q);  // this cycle's servo FK of the same joints
    st.pose = cached != nullptr ? *cached : config().model.chain.forward(q);
  } else {
    st.pose = Transform();
  }
  if constexpr (G) {
    const std::int32_t w = in.gripper.valid && in.gripper.width_um > 0 ? in.gripper.width_um : 0;
    st.gripper_width = scalar_from_decimal<Pose>(w, 6);
  } else {
    st.gripper_width = Pose(0);  // (= scalar_from_decimal(0, 6), the width without a gripper)
  }
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class CartesianServo<double, 6, double, ControlConfig<double, 6, double>>;
extern template class CartesianServo<float, 6, float, ControlConfig<float, 6, float>>;
extern template class CartesianServo<LieFixed, 6, PlanFixed, ControlConfig<LieFixed, 6, PlanFixed>>;
extern template class ControlTask<double, 6>;
extern template class ControlTask<float, 6>;
extern template class ControlTask<LieFixed, 6, 16, PlanFixed>;
#endif

}  // namespace lieact::control
