#pragma once
#include <lieact/config.hpp>

#include <array>
#include <cstdint>
#include <limits>
#include <new>
#include <type_traits>

#include <lieact/activation/time.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/motion/generator.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/control/detail/decimal_bounded.hpp>

/// Vocabulary of the control task (docs/control.md): configuration, inbox items, the inputs
/// and outputs of one cycle, states, reasons and events. HAL-agnostic: the gripper units
/// (integer um, um/s, mN) match lieact/hal/gripper.hpp, the feedback fields match
/// hal::JointFeedback, but nothing here includes the HAL.

namespace lieact::control {

// ------------------------------------------------------------------------------------------
// States, reasons, events

/// States of the control task. Every transition carries a Reason.
enum class State : std::uint8_t {
  Idle = 0,            ///< at rest, no target (after start or reset); holds the set-point
  Following = 1,       ///< moving toward the global target (or a joint jog)
  Holding = 2,         ///< target reached, at rest; a new target starts Following again
  ProtectiveStop = 3,  ///< jerk-limited stop (commanded or by a fault), latched until Reset
  Fault = 4,           ///< the arm cannot be trusted (lost or bad feedback, drive fault); latched
};

constexpr const char* to_string(State s) noexcept {
  switch (s) {
    case State::Idle: return "idle";
    case State::Following: return "following";
    case State::Holding: return "holding";
    case State::ProtectiveStop: return "protective stop";
    case State::Fault: return "fault";
  }
  return "?";
}

/// Why a transition happened.
enum class Reason : std::uint8_t {
  None = 0,
  FeedbackSynced,    ///< first valid feedback: set-point and target taken from the arm
  NewTarget,         ///< a feature or target command moved the global target
  JointJog,          ///< a joint jog started
  TargetReached,     ///< the generator reached the target and holds it
  JogFinished,       ///< the joint jog ended at rest
  StopCommand,       ///< Stop command
  ResetCommand,      ///< Reset command accepted
  SingularityAhead,  ///< the singularity report flags a measure that is getting smaller
  JointLimit,        ///< a joint would reach its position limit (braking distance + margin)
  LostFeedback,      ///< watchdog: no fresh feedback for longer than watchdog_ns
  BadFeedback,       ///< feedback not finite or outside the joint limits
  DriveFault,        ///< the arm reports a fault code
  LateCycle,         ///< overrun_stop_count consecutive overruns
  SolverFailure,     ///< the inverse refused the increment (non-finite state)
  LinkLost,          ///< deadman: no feature, command or heartbeat for command_timeout_ns
  FrozenFeedback,    ///< the arm repeats its sample (same sequence or stamp) for watchdog_ns
  FollowingError,    ///< measured and commanded joints apart by more than following_error
};

constexpr const char* to_string(Reason r) noexcept {
  switch (r) {
    case Reason::None: return "none";
    case Reason::FeedbackSynced: return "feedback synced";
    case Reason::NewTarget: return "new target";
    case Reason::JointJog: return "joint jog";
    case Reason::TargetReached: return "target reached";
    case Reason::JogFinished: return "jog finished";
    case Reason::StopCommand: return "stop command";
    case Reason::ResetCommand: return "reset command";
    case Reason::SingularityAhead: return "singularity ahead";
    case Reason::JointLimit: return "joint limit";
    case Reason::LostFeedback: return "lost feedback";
    case Reason::BadFeedback: return "bad feedback";
    case Reason::DriveFault: return "drive fault";
    case Reason::LateCycle: return "late cycle";
    case Reason::SolverFailure: return "solver failure";
    case Reason::LinkLost: return "link lost";
    case Reason::FrozenFeedback: return "frozen feedback";
    case Reason::FollowingError: return "following error";
  }
  return "?";
}

/// Arm fault codes (CycleInput arm.fault_code) are backend-specific, except one class: a code
/// whose high 16 bits are kArmFaultLinkLost says the backend declared its link lost (e.g. the
/// MXT backend after N replies missed in a row); the task faults with LostFeedback for it,
/// DriveFault for every other nonzero code.
inline constexpr std::uint32_t kArmFaultClassMask = 0xFFFF0000u;
inline constexpr std::uint32_t kArmFaultLinkLost = 0x00050000u;

/// Why an inbox item was refused (each counted in Counters::rejected).
enum class Reject : std::uint8_t {
  Stale = 0,        ///< time span ended more than freshness.max_age before now
  Future,           ///< time span begins more than freshness.max_lead after now
  InvalidTime,      ///< not a valid span / instant
  NonFinite,        ///< NaN or infinite value
  NotRigid,         ///< a pose whose rotation is not orthonormal
  OutOfWorkspace,   ///< the resulting target's tool origin is outside the model's workspace
  TooLarge,         ///< |s.w| or |s.v| (feature, relative target) above the magnitude bounds
  OutOfRange,       ///< jog velocity / duration, gripper width / speed / force out of range
  BadState,         ///< not accepted in the current state (e.g. a target during a stop)
  UnknownKind,      ///< an item or command kind the task does not know
  LongSpan,         ///< time span longer than freshness max_span_ns (a replayable frame)
  Repeated,         ///< sequence number not newer than the last one seen (duplicate, reordered)
  Older,            ///< target stamped before the target in force (same kind: feature / command)
  Count_,
};
inline constexpr std::size_t kRejectCount = static_cast<std::size_t>(Reject::Count_);

constexpr const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::Stale: return "stale";
    case Reject::Future: return "future";
    case Reject::InvalidTime: return "invalid time";
    case Reject::NonFinite: return "non-finite";
    case Reject::NotRigid: return "not rigid";
    case Reject::OutOfWorkspace: return "out of workspace";
    case Reject::TooLarge: return "too large";
    case Reject::OutOfRange: return "out of range";
    case Reject::BadState: return "bad state";
    case Reject::UnknownKind: return "unknown kind";
    case Reject::LongSpan: return "long span";
    case Reject::Repeated: return "repeated sequence";
    case Reject::Older: return "older target";
    case Reject::Count_: break;
  }
  return "?";
}

/// Task-side view of the gripper (the device's hal::GripperState plus what was requested).
enum class GripperPhase : std::uint8_t {
  Unknown = 0,  ///< no status seen yet
  Idle,         ///< at rest, nothing requested
  Requested,    ///< a request was sent, the device has not reported motion yet
  Moving,       ///< the device executes the request
  Holding,      ///< grip: contact made, force held
  Lost,         ///< grip closed without contact
  Fault,        ///< device fault, or no reaction within gripper_timeout_ns; needs Reset
};

enum class EventKind : std::uint8_t {
  Transition = 0,     ///< from -> to with reason
  Rejected,           ///< an inbox item was refused (reject)
  Overrun,            ///< this cycle started late or the previous one ran too long
  GripperTransition,  ///< gripper phase from -> to (gripper_from, gripper_to)
  LimitRescaled,      ///< the joint limits slowed the arm (scale < 1), first cycle of a run
};

struct Event {
  EventKind kind = EventKind::Transition;
  State from = State::Idle;
  State to = State::Idle;
  Reason reason = Reason::None;
  Reject reject = Reject::Stale;
  GripperPhase gripper_from = GripperPhase::Unknown;
  GripperPhase gripper_to = GripperPhase::Unknown;
  /// GripperTransition into Fault: the device's fault code (GripperFeedback::fault_code; the
  /// CANopen gripper encodes its fault kind << 24 | detail, docs/gripper.md); 0 = a timeout
  /// of the task itself.
  std::uint32_t gripper_fault = 0;
  TimeNs time = 0;
};

// ------------------------------------------------------------------------------------------
// Inbox

enum class ItemKind : std::uint8_t { Feature = 1, Command = 2 };

/// One decoded wire message, as the communication side pushes it. `sequenced`: the frame
/// header's sequence number is known (wire link); the task then refuses items whose sequence is
/// not newer than the last one (serial-number order, a window of 2^31).
///
/// A tagged union: the feature or the command, the one kind() names, in the storage of the
/// larger (an item is the command's size plus 8 bytes, not the sum of both). Only the member of
/// kind() is alive; feature() / command() require that kind. Copies construct or assign the
/// live member; both members are trivially destructible, so switching kinds reuses the storage
/// without a destructor. A default item is a default command, as before. No allocation.
// GCC 12 at -O1 with the sanitizers (host-asan) does not carry a temporary item's kind into
// the inlined copy assignment (push_feature(): push(Item(m))) and warns that the branch for
// the other kind reads the command's fields uninitialised, which that branch never does for a
// feature. Silenced for these member functions only (GCC checks the pragma along the inlining
// stack); clang does not warn here and does not know the option.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
template <typename S>
class InboxItem {
  ItemKind kind_;  ///< first, beside the two public fields: 8 bytes before the 8-aligned union

 public:
  using Feature = wire::FeatureMessage<S>;
  using Command = wire::Command<S>;
  static_assert(std::is_trivially_destructible_v<Feature> && std::is_trivially_destructible_v<Command>);

  bool sequenced = false;
  std::uint32_t sequence = 0;

  InboxItem() noexcept : kind_(ItemKind::Command), command_{} {}
  explicit InboxItem(const Feature& m) noexcept : kind_(ItemKind::Feature), feature_(m) {}
  explicit InboxItem(const Command& c) noexcept : kind_(ItemKind::Command), command_(c) {}
  InboxItem(const InboxItem& o) noexcept : kind_(o.kind_), sequenced(o.sequenced), sequence(o.sequence) {
    if (kind_ == ItemKind::Feature) ::new (static_cast<void*>(&feature_)) Feature(o.feature_);
    else ::new (static_cast<void*>(&command_)) Command(o.command_);
  }
  InboxItem& operator=(const InboxItem& o) noexcept {
    if (this == &o) return *this;
    sequenced = o.sequenced;
    sequence = o.sequence;
    if (o.kind_ == ItemKind::Feature) set(o.feature_);
    else set(o.command_);
    return *this;
  }
  ~InboxItem() = default;

  ItemKind kind() const noexcept { return kind_; }
  /// Precondition: kind() == ItemKind::Feature.
  const Feature& feature() const noexcept { return feature_; }
  /// Precondition: kind() == ItemKind::Command.
  const Command& command() const noexcept { return command_; }

  /// Both kinds are trivially destructible (asserted above): the new value is constructed over
  /// whichever member was active, one copy constructor per kind and no assignment operators.
  /// Precondition: the value is not this item's own member (operator= checks self-assignment).
  void set(const Feature& m) noexcept {
    ::new (static_cast<void*>(&feature_)) Feature(m);
    kind_ = ItemKind::Feature;
  }
  void set(const Command& c) noexcept {
    ::new (static_cast<void*>(&command_)) Command(c);
    kind_ = ItemKind::Command;
  }

 private:
  union {
    Feature feature_;
    Command command_;
  };
};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// ------------------------------------------------------------------------------------------
// Gripper (units of lieact/hal/gripper.hpp)

enum class GripperDeviceState : std::uint8_t {
  Unknown = 0, Idle = 1, Moving = 2, Holding = 3, Lost = 4, Fault = 5,  ///< = hal::GripperState
};

struct GripperFeedback {
  GripperDeviceState state = GripperDeviceState::Unknown;
  std::int32_t width_um = 0;
  std::int32_t force_mN = 0;
  std::uint32_t fault_code = 0;
  bool valid = false;  ///< false when the device could not be polled this cycle
};

enum class GripperAction : std::uint8_t { None = 0, Open, Close, Move, Grip, Reset };

struct GripperRequest {
  GripperAction action = GripperAction::None;
  std::int32_t width_um = 0;
  std::int32_t speed_um_s = 0;
  std::int32_t force_mN = 0;
};

struct GripperConfig {
  std::int32_t min_width_um = 0;
  std::int32_t max_width_um = 85000;
  std::int32_t max_speed_um_s = 150000;
  std::int32_t max_force_mN = 100000;
  TimeNs timeout_ns = 500000000;  ///< request without a reaction of the device -> Fault
};

// ------------------------------------------------------------------------------------------
// Configuration

/// n * 10^-k (n ns -> s with k = 9, um -> m with k = 6) as S. Fixed-point S (int32 or int64
/// raw, kFracBits >= k): round(n 2^F / 10^k) to nearest by integer arithmetic (n = q 10^k + r,
/// r 2^(F-k) / 5^k; 5^k is odd, so there are no ties), saturated; float / double:
/// from_double(n * 10^-k) as before (float with LIEACT_NO_SOFT_DOUBLE: detail::float_from_decimal).
template <typename S>
S scalar_from_decimal(std::int64_t n, int k) noexcept {
  if constexpr (ScalarTraits<S>::bounded) return detail::scalar_from_decimal_bounded<S>(n, k);
#ifdef LIEACT_NO_SOFT_DOUBLE
  if constexpr (std::is_same_v<S, float>) return detail::float_from_decimal(n, k);
#endif
  double scale = 1.0;
  if (k == 9) scale = 1e-9;
  else if (k == 6) scale = 1e-6;
  else
    for (int i = 0; i < k; ++i) scale *= 0.1;
  return ScalarTraits<S>::from_double(static_cast<double>(n) * scale);
}

/// Joint rate limits in the planning scalar Plan (rad/s, rad/s^2, rad/s^3) of a fixed-point task
/// (Plan != Pose): the SI accelerations and jerks of model.limits do not fit Q28 (they saturate
/// there and the task does not use them). Empty when Plan == Pose: the task uses model.limits.
template <typename Pose, typename Plan, int N>
struct PlanJointRates {
  JointVector<Plan, N> velocity = zero_of<JointVector<Plan, N>>();
  JointVector<Plan, N> acceleration = zero_of<JointVector<Plan, N>>();
  JointVector<Plan, N> jerk = zero_of<JointVector<Plan, N>>();
};
template <typename S, int N>
struct PlanJointRates<S, S, N> {};

namespace detail {
/// The joint rate limits a configuration plans with (ServoConfig, ControlConfig: their
/// velocity_limit, acceleration_limit, jerk_limit): model.limits (Plan == Pose) or the Plan
/// copy in rates (Plan != Pose).
template <typename Plan, typename Pose, int N>
Plan plan_velocity_limit(const JointLimits<Pose, N>& lim, const PlanJointRates<Pose, Plan, N>& r, int i) noexcept {
  if constexpr (std::is_same_v<Pose, Plan>) return lim.velocity(i);
  else return r.velocity(i);
}
template <typename Plan, typename Pose, int N>
Plan plan_acceleration_limit(const JointLimits<Pose, N>& lim, const PlanJointRates<Pose, Plan, N>& r, int i) noexcept {
  if constexpr (std::is_same_v<Pose, Plan>) return lim.acceleration(i);
  else return r.acceleration(i);
}
template <typename Plan, typename Pose, int N>
Plan plan_jerk_limit(const JointLimits<Pose, N>& lim, const PlanJointRates<Pose, Plan, N>& r, int i) noexcept {
  if constexpr (std::is_same_v<Pose, Plan>) return lim.jerk(i);
  else return r.jerk(i);
}
}  // namespace detail

/// Pose: poses, joint values, feature / command values (the Lie and kinematics scalar); Plan: the
/// planning scalar of the motion generators (Plan = Pose for float and double; PlanFixed for
/// LieFixed, docs/fixed_point.md "The control task on fixed point").
template <typename Pose, int N, typename Plan = Pose>
struct ControlConfig {
  RobotModel<Pose, N> model;                      ///< chain (with its tool frame), joint limits, workspace
  MotionLimits<Plan> motion;                      ///< Cartesian limits of the tool frame
  InverseConfig<Pose, N> inverse;                 ///< DLS settings and singularity margins
  TimeNs period_ns = 4000000;                     ///< control period
  FreshnessWindow freshness{100000000, 5000000};  ///< features / commands (max_age, max_lead)
  TimeNs watchdog_ns = 20000000;                  ///< no fresh feedback for longer -> Fault(LostFeedback)
  /// Longest time span of a feature (end - begin): a longer one stays "fresh" for its whole
  /// length and could be replayed, so it is refused (Reject::LongSpan).
  TimeNs max_span_ns = 1000000000;
  /// Deadman of the command link: once any item has arrived, no feature, command or heartbeat
  /// for longer than this -> ProtectiveStop(LinkLost). 0 = off.
  TimeNs command_timeout_ns = 0;
  /// Following error: |q_measured - q_commanded| of a joint above this (rad) on a fresh
  /// sample -> Fault(FollowingError). 0 = off. The commanded value is the set-point sent the
  /// cycle before, so the bound must cover the servo's lag at the joint velocity limit.
  Pose following_error = ::lieact::detail::lit<Pose>(0.2);
  TimeNs late_tolerance_ns = 1000000;                               ///< start later than period + this -> overrun
  TimeNs cycle_budget_ns = 4000000;                                 ///< previous cycle's execution above this -> overrun
  std::uint32_t overrun_stop_count = 3;                             ///< consecutive overruns -> ProtectiveStop(LateCycle)
  Pose max_feature_rotation = ::lieact::detail::lit<Pose>(0.5);     ///< |s.w| bound of one feature / relative target (rad)
  Pose max_feature_translation = ::lieact::detail::lit<Pose>(0.2);  ///< |s.v| bound (m)
  Pose joint_margin = ::lieact::detail::lit<Pose>(0.02);            ///< rad kept free before a position limit
  TimeNs max_jog_ns = 2000000000;                                   ///< longest joint jog
  std::uint32_t max_items_per_cycle = 8;                            ///< inbox items drained per cycle (>= 1)
  Pose override_recovery_per_s = Pose(2);                           ///< speed override regained per second after rescaling
  /// The joint increment is always rescaled to the position and velocity limits (hard). The
  /// joint acceleration / jerk limits are added to the rescaling only when these are set: a
  /// one-cycle rescale is itself a Cartesian jerk far above the generator's limits, so with
  /// Cartesian limits that are consistent with the joint rates they are best left off.
  bool limit_joint_acceleration = false;
  bool limit_joint_jerk = false;
  /// The servo's joint rate filter (ServoConfig::joint_filter, docs/control.md "Joint limits
  /// that always hold"): joint velocity, acceleration, jerk and position limits hold for every
  /// set-point. On by default for float / double (Plan == Pose); a stop may then leave the Cartesian
  /// path by a bounded amount (measured in docs/control.md). Off by default on fixed point
  /// (Plan != Pose), where it plans in Plan and costs about 250 000 Cortex-M3 instructions per cycle
  /// (docs/fixed_point.md, "The joint filter on fixed point"); the M3 controller image sets it.
  bool joint_filter = std::is_same_v<Pose, Plan>;
  GripperConfig gripper{};
  /// Joint rate limits in Plan when Plan != Pose (see PlanJointRates); nothing when Plan == Pose.
  [[no_unique_address]] PlanJointRates<Pose, Plan, N> rates{};

  /// The joint rate limits the servo and the jog plan with, as ServoConfig's: model.limits
  /// (Plan == Pose) or rates (Plan != Pose). The task's servo keeps this configuration
  /// (CartesianServo<..., ControlConfig>) and reads its limits through these.
  Plan velocity_limit(int i) const noexcept { return detail::plan_velocity_limit<Plan>(model.limits, rates, i); }
  Plan acceleration_limit(int i) const noexcept { return detail::plan_acceleration_limit<Plan>(model.limits, rates, i); }
  Plan jerk_limit(int i) const noexcept { return detail::plan_jerk_limit<Plan>(model.limits, rates, i); }
};

/// The joint rate limits the task plans with: model.limits (Plan == Pose) or cfg.rates (Plan != Pose).
template <typename Pose, int N, typename Plan>
Plan joint_velocity_limit(const ControlConfig<Pose, N, Plan>& c, int i) noexcept {
  return c.velocity_limit(i);
}
template <typename Pose, int N, typename Plan>
Plan joint_acceleration_limit(const ControlConfig<Pose, N, Plan>& c, int i) noexcept {
  return c.acceleration_limit(i);
}
template <typename Pose, int N, typename Plan>
Plan joint_jerk_limit(const ControlConfig<Pose, N, Plan>& c, int i) noexcept {
  return c.jerk_limit(i);
}

/// Why create() refused a configuration.
enum class ConfigError : std::uint8_t {
  None = 0,
  BadJointLimits,   ///< JointLimits::validate failed
  BadMotionLimits,  ///< non-finite or non-positive Cartesian limits
  BadInverse,       ///< InverseConfig::validate failed
  BadPeriod,        ///< period_ns <= 0 or above 1 s
  BadWindow,        ///< freshness bounds negative or beyond kTimeMax
  BadWatchdog,      ///< watchdog shorter than one period
  BadOverrun,       ///< negative tolerance / budget, or overrun_stop_count 0
  BadMagnitude,     ///< feature bounds not finite and > 0
  BadMargin,        ///< joint margin negative, not finite, or half a joint range or more
  BadDrain,         ///< max_items_per_cycle 0
  BadRecovery,      ///< override recovery not finite and > 0
  BadGripper,       ///< gripper range empty, speed / force / timeout <= 0
  BadWorkspace,     ///< workspace bounds not finite or empty
  BadReady,         ///< the model's ready configuration is outside the limits
  BadLink,          ///< max_span_ns <= 0, command timeout negative or shorter than a period,
                    ///< following error negative or not finite
};

constexpr const char* to_string(ConfigError e) noexcept {
  switch (e) {
    case ConfigError::None: return "none";
    case ConfigError::BadJointLimits: return "bad joint limits";
    case ConfigError::BadMotionLimits: return "bad motion limits";
    case ConfigError::BadInverse: return "bad inverse config";
    case ConfigError::BadPeriod: return "bad period";
    case ConfigError::BadWindow: return "bad freshness window";
    case ConfigError::BadWatchdog: return "bad watchdog";
    case ConfigError::BadOverrun: return "bad overrun settings";
    case ConfigError::BadMagnitude: return "bad magnitude bounds";
    case ConfigError::BadMargin: return "bad joint margin";
    case ConfigError::BadDrain: return "bad drain count";
    case ConfigError::BadRecovery: return "bad override recovery";
    case ConfigError::BadGripper: return "bad gripper config";
    case ConfigError::BadLink: return "bad link watch settings";
    case ConfigError::BadWorkspace: return "bad workspace";
    case ConfigError::BadReady: return "ready configuration outside limits";
  }
  return "?";
}

/// The Cartesian limits of a model as generator limits (the same six fields).
template <typename S>
MotionLimits<S> motion_limits(const CartesianLimits<S>& c) noexcept {
  return MotionLimits<S>{c.v_lin, c.a_lin, c.j_lin, c.v_ang, c.a_ang, c.j_ang};
}

/// What default_config derives from the model and the period, on a configuration whose model
/// is set (c.model built in place, e.g. ControlConfig<S, N> c{make_model(...)}: no model
/// temporary on a small stack).
template <typename S, int N>
void apply_model_defaults(ControlConfig<S, N>& c, TimeNs period_ns) noexcept {
  c.motion = motion_limits(c.model.cartesian);
  c.inverse.geometry = c.model.geometry;
  c.period_ns = period_ns;
  c.cycle_budget_ns = period_ns;
  c.watchdog_ns = 5 * period_ns;
}

/// A configuration for `model` with the defaults above, its Cartesian limits as the motion
/// limits and its singularity geometry in the inverse.
template <typename S, int N>
ControlConfig<S, N> default_config(const RobotModel<S, N>& model, TimeNs period_ns = 4000000) noexcept {
  ControlConfig<S, N> c{model, MotionLimits<S>{}, InverseConfig<S, N>{}};
  apply_model_defaults(c, period_ns);
  return c;
}

/// The period's checks (validate_motion_core's last ones, and all that the servo's fields have
/// of timing): 0 < period <= 1 s, and at most 1 rad per period at the angular velocity limit.
template <typename Plan>
ConfigError validate_period(const MotionLimits<Plan>& motion, TimeNs period_ns) noexcept {
  if (!(period_ns > 0 && period_ns <= 1000000000)) return ConfigError::BadPeriod;
  if (motion.v_ang * scalar_from_decimal<Plan>(period_ns, 9) > Plan(1)) return ConfigError::BadMotionLimits;
  return ConfigError::None;
}

/// The checks shared by the servo and the task configurations, in this order:
/// joint limits (and the Plan rates), Cartesian limits, inverse, period (and at most 1 rad per
/// period at the angular velocity limit).
template <typename Pose, int N, typename Plan>
ConfigError validate_motion_core(const JointLimits<Pose, N>& limits, const PlanJointRates<Pose, Plan, N>& rates,
                                 const MotionLimits<Plan>& motion, const InverseConfig<Pose, N>& inverse,
                                 TimeNs period_ns) noexcept {
  if (limits.validate() != KinError::None) return ConfigError::BadJointLimits;
  if constexpr (!std::is_same_v<Pose, Plan>) {
    for (int i = 0; i < N; ++i) {
      const Plan r[3] = {rates.velocity(i), rates.acceleration(i), rates.jerk(i)};
      for (const Plan x : r)
        if (!ScalarTraits<Plan>::isfinite(x) || !(x > Plan(0))) return ConfigError::BadJointLimits;
    }
  } else {
    (void)rates;
  }
  if (validate_limits(motion, Plan(1)) != MotionError::None) return ConfigError::BadMotionLimits;
  if (inverse.validate() != KinError::None) return ConfigError::BadInverse;
  return validate_period(motion, period_ns);
}

namespace detail {
/// validate()'s timing checks other than the period's, one per error (validate_timing runs the
/// same ones).
template <typename Pose, int N, typename Plan>
bool watchdog_ok(const ControlConfig<Pose, N, Plan>& c) noexcept {
  return c.watchdog_ns >= c.period_ns && c.watchdog_ns <= kTimeMax;
}
template <typename Pose, int N, typename Plan>
bool overrun_ok(const ControlConfig<Pose, N, Plan>& c) noexcept {
  return c.late_tolerance_ns >= 0 && c.late_tolerance_ns <= kTimeMax && c.cycle_budget_ns > 0 &&
         c.cycle_budget_ns <= kTimeMax && c.overrun_stop_count >= 1;
}
template <typename Pose, int N, typename Plan>
bool link_ok(const ControlConfig<Pose, N, Plan>& c) noexcept {
  return c.max_span_ns > 0 && c.max_span_ns <= kTimeMax && c.command_timeout_ns >= 0 &&
         c.command_timeout_ns <= kTimeMax && (c.command_timeout_ns == 0 || c.command_timeout_ns >= c.period_ns) &&
         ScalarTraits<Pose>::isfinite(c.following_error) && c.following_error >= Pose(0);
}
}  // namespace detail

/// Joint margin finite, >= 0 and below half of every joint's range.
template <typename S, int N>
bool valid_joint_margin(const JointLimits<S, N>& l, S margin) noexcept {
  if (!(ScalarTraits<S>::isfinite(margin) && margin >= S(0))) return false;
  for (int i = 0; i < N; ++i)
    if (!(S(2) * margin < l.upper(i) - l.lower(i))) return false;
  return true;
}

template <typename Pose, int N, typename Plan>
ConfigError validate(const ControlConfig<Pose, N, Plan>& c) noexcept {
  using T = ScalarTraits<Pose>;
  const ConfigError core = validate_motion_core(c.model.limits, c.rates, c.motion, c.inverse, c.period_ns);
  if (core != ConfigError::None) return core;
  if (!(c.freshness.max_age >= 0 && c.freshness.max_age <= kTimeMax && c.freshness.max_lead >= 0 &&
        c.freshness.max_lead <= kTimeMax))
    return ConfigError::BadWindow;
  if (!detail::watchdog_ok(c)) return ConfigError::BadWatchdog;
  if (!detail::overrun_ok(c)) return ConfigError::BadOverrun;
  if (!(T::isfinite(c.max_feature_rotation) && T::isfinite(c.max_feature_translation) &&
        c.max_feature_rotation > Pose(0) && c.max_feature_translation > Pose(0)))
    return ConfigError::BadMagnitude;
  if (!valid_joint_margin(c.model.limits, c.joint_margin)) return ConfigError::BadMargin;
  if (!(c.max_jog_ns > 0 && c.max_jog_ns <= kTimeMax)) return ConfigError::BadPeriod;
  if (c.max_items_per_cycle < 1) return ConfigError::BadDrain;
  if (!(T::isfinite(c.override_recovery_per_s) && c.override_recovery_per_s > Pose(0)))
    return ConfigError::BadRecovery;
  const GripperConfig& g = c.gripper;
  if (!(g.min_width_um >= 0 && g.min_width_um < g.max_width_um && g.max_speed_um_s > 0 &&
        g.max_force_mN > 0 && g.timeout_ns > 0 && g.timeout_ns <= kTimeMax))
    return ConfigError::BadGripper;
  if (!detail::link_ok(c)) return ConfigError::BadLink;
  const Workspace<Pose>& w = c.model.workspace;
  if (!(T::isfinite(w.r_min) && T::isfinite(w.r_max) && T::isfinite(w.z_min) && T::isfinite(w.z_max) &&
        T::isfinite(w.reach) && w.center.allFinite() && w.r_min >= Pose(0) && w.r_min < w.r_max &&
        w.z_min < w.z_max && w.reach > Pose(0)))
    return ConfigError::BadWorkspace;
  if (c.model.limits.check_position(c.model.ready) != KinError::None) return ConfigError::BadReady;
  return ConfigError::None;
}

/// Tag: a configuration whose fields other than the timing ones (the period, the watchdog, the
/// overrun settings, the command link's timeout: what validate_timing reads) are known to pass
/// validate(), so only validate_timing needs to run (ControlTask's and CartesianServo's
/// constructors with it). For a configuration compiled into an image, whose other fields are
/// constants checked once on the host (test_board_mxt_config for the MXT production images);
/// a configuration from outside goes through validate().
struct FixedPartChecked {
  explicit FixedPartChecked() = default;
};

/// A configuration built in place by the object that keeps it (ControlTask's and
/// CartesianServo's constructors with it): make() returns it, straight into the servo's copy
/// (no configuration temporary copied in; for a production image, its construction's code
/// and stack).
template <class Make>
struct ConfigMaker {
  Make make;
};

/// validate(c)'s checks that read the period, the watchdog, the overrun settings or the
/// command link's timeout, whole and in validate's order: for a configuration whose other
/// fields pass validate's other checks, validate(c) == validate_timing(c).
template <typename Pose, int N, typename Plan>
ConfigError validate_timing(const ControlConfig<Pose, N, Plan>& c) noexcept {
  if (const ConfigError e = validate_period(c.motion, c.period_ns); e != ConfigError::None) return e;
  if (!detail::watchdog_ok(c)) return ConfigError::BadWatchdog;
  if (!detail::overrun_ok(c)) return ConfigError::BadOverrun;
  if (!detail::link_ok(c)) return ConfigError::BadLink;
  return ConfigError::None;
}

// ------------------------------------------------------------------------------------------
// One cycle

/// Arm feedback as the HAL delivers it (hal::JointFeedback plus what read_feedback returned).
template <typename S, int N>
struct ArmFeedback {
  TimeNs time = 0;                                   ///< when the arm took the sample (controller time)
  std::uint32_t sequence = 0;                        ///< the arm's sample counter
  // Built every cycle (ControlLoop): Zero() inline, not zero_of's call.
  JointVector<S, N> q = JointVector<S, N>::Zero();   ///< rad
  JointVector<S, N> qd = JointVector<S, N>::Zero();  ///< rad/s
  std::uint32_t fault_code = 0;                      ///< 0 = none
  bool fresh = false;                                ///< a new sample arrived this cycle (read_feedback returned Ok or Fault)
  bool valid = false;                                ///< q / qd hold a sample (the newest one, possibly old)
};

template <typename S, int N>
struct CycleInput {
  TimeNs now = 0;  ///< controller time at the start of this cycle
  /// Execution time of the previous cycle (ns) as measured by the caller; < 0 = unknown.
  TimeNs last_cycle_ns = -1;
  ArmFeedback<S, N> arm{};
  GripperFeedback gripper{};
};

inline constexpr std::size_t kMaxEvents = 16;

template <typename S, int N>
struct CycleOutput {
  bool send_command = false;                                ///< false until the first valid feedback
  JointVector<S, N> q_command = zero_of<JointVector<S, N>>();  ///< joint set-point (rad)
  GripperRequest gripper{};                                 ///< at most one gripper request per cycle
  wire::Status<S> status{};                                 ///< to publish
  State state = State::Idle;
  Reason reason = Reason::None;  ///< reason of the last transition into `state`
  S limit_scale = S(1);          ///< joint-limit scale applied this cycle (1 = not slowed)
  S speed_override = S(1);       ///< generator override after this cycle
  std::array<Event, kMaxEvents> events{};
  std::uint32_t event_count = 0;
  std::uint32_t events_dropped = 0;  ///< events beyond kMaxEvents this cycle (counted only)
};

/// Counters since start (monotonic; never reset by Reset).
struct Counters {
  std::uint64_t cycles = 0;
  std::uint64_t features_accepted = 0;
  std::uint64_t commands_accepted = 0;
  std::array<std::uint32_t, kRejectCount> rejected{};
  std::uint64_t overruns = 0;
  std::uint64_t late_starts = 0;
  std::uint64_t long_cycles = 0;
  std::uint64_t rescaled_cycles = 0;
  std::uint64_t missed_feedback = 0;  ///< cycles without a fresh sample
  std::uint64_t solver_singular = 0;  ///< cycles the singularity report flagged something
  std::uint64_t frozen_feedback = 0;  ///< fresh samples that repeated the previous sequence / stamp
  std::uint64_t stop_requests = 0;    ///< Stop commands latched (outside the inbox)
  std::uint64_t reset_requests = 0;   ///< Reset commands latched
  std::uint64_t resets_coalesced = 0; ///< resets merged because 4 were already pending
  std::uint64_t heartbeats = 0;       ///< Heartbeat commands

  std::uint32_t rejected_total() const noexcept {
    std::uint32_t n = 0;
    for (std::uint32_t r : rejected) n += r;
    return n;
  }
  std::uint32_t count(Reject r) const noexcept { return rejected[static_cast<std::size_t>(r)]; }
};

}  // namespace lieact::control
