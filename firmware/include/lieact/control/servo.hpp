#pragma once
#include <lieact/config.hpp>

#include <cstdint>
#include <type_traits>

#include <lieact/activation/time.hpp>
#include <lieact/control/types.hpp>
#include <lieact/control/detail/servo_bounded.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/motion/generator.hpp>
#include <lieact/motion/joint.hpp>
#include <lieact/motion/sramp.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/wide_fixed.hpp>

/// The Cartesian servo (docs/control.md, "The Cartesian servo"): the tool frame of a robot
/// model follows a freely moving Cartesian target, one call per control period.
///
/// One update() does, in this order:
///   1. the motion generator steps the tool frame toward the target (jerk-limited, the target
///      may move and jump; thesis 4.1.1-4.1.2);
///   2. dq = DLS(J(q_cmd), log(T_next T(q_cmd)^-1)): the spatial increment from the pose of
///      the *commanded* joints (eq. 4.5, corrected), so linearisation errors do not accumulate;
///   3. look-ahead while moving toward the target: a singularity measure that falls and,
///      extrapolated over the generator's stop time, would pass its margin, or a joint whose
///      next position plus its braking distance would pass its limit minus the margin, starts
///      a jerk-limited protective stop (result SingularityAhead / JointLimitAhead); with the
///      joint filter the braking distance is also the filtered joint's own (its time-optimal
///      stop under its acceleration / jerk limits), and during that stop the filter keeps each
///      joint's rest position before the margin, so the joints stop outside it;
///   4. s = limit_scale(...) in [0, 1] keeps the joint position and velocity limits (and the
///      joint acceleration / jerk limits when enabled); when s < 1 the generator continues from
///      the pose the arm reaches with its state scaled by s (state injection) and a speed
///      override of 0.95 x the speed achieved, regained at override_recovery_per_s.
/// No heap, no exceptions, fixed work per call.
///
/// Pose: poses and joints; Plan: the planning scalar of the generator (Plan = Pose for float and double;
/// LieFixed poses plan in PlanFixed, docs/fixed_point.md).

namespace lieact::control {

/// What one update() did.
enum class ServoResult : std::uint8_t {
  Working = 0,       ///< moving toward the target
  Reached,           ///< at rest at a static target (within the generator's tolerance)
  SingularityAhead,  ///< a protective stop started this cycle: singularity ahead
  JointLimitAhead,   ///< a protective stop started this cycle: a joint would pass its limit
  Stopping,          ///< a protective stop runs (until at rest)
  Stopped,           ///< at rest after a protective stop; restart() to move again
  SolverFailure,     ///< the inverse refused the increment (non-finite state); stop started
  InvalidTarget,     ///< update() got a non-finite or non-rigid target: ignored, the servo went on
  InvalidConfig,     ///< the configuration was refused (config_error()); nothing commanded
};

constexpr const char* to_string(ServoResult r) noexcept {
  switch (r) {
    case ServoResult::Working: return "working";
    case ServoResult::Reached: return "reached";
    case ServoResult::SingularityAhead: return "singularity ahead";
    case ServoResult::JointLimitAhead: return "joint limit ahead";
    case ServoResult::Stopping: return "stopping";
    case ServoResult::Stopped: return "stopped";
    case ServoResult::SolverFailure: return "solver failure";
    case ServoResult::InvalidTarget: return "invalid target";
    case ServoResult::InvalidConfig: return "invalid config";
  }
  return "?";
}

/// Configuration of a servo: the model (chain with its tool frame, joint limits), the
/// Cartesian limits of the tool frame, the inverse and the period. for_model() fills every
/// field from the model, including the singularity geometry of the inverse.
template <typename Pose, int N, typename Plan = Pose>
struct ServoConfig {
  RobotModel<Pose, N> model;
  MotionLimits<Plan> motion;       ///< Cartesian limits of the tool frame
  InverseConfig<Pose, N> inverse;  ///< DLS settings, singularity margins and geometry
  TimeNs period_ns = 4000000;
  Pose joint_margin = ::lieact::detail::lit<Pose>(0.02);  ///< rad kept free before a position limit
  Pose override_recovery_per_s = Pose(2);
  bool limit_joint_acceleration = false;                        ///< add joint acceleration to the rescaling
  bool limit_joint_jerk = false;                                ///< add joint jerk (with acceleration)
  [[no_unique_address]] PlanJointRates<Pose, Plan, N> rates{};  ///< joint rates in Plan (Plan != Pose)
  /// The joint rate filter (docs/control.md, "Joint limits that always hold"): every joint
  /// command then keeps the joint's velocity, acceleration and jerk limits and stays inside
  /// its position limits, whatever the target and the Cartesian limits do. On fixed point it
  /// plans in Plan (PlanFixed, SI units, as the generator) and rounds the command to Pose: the
  /// finite differences of the Pose samples keep the limits within the stated tolerance of that
  /// rounding (docs/fixed_point.md, "The joint filter on fixed point").
  bool joint_filter = true;

  /// The model's own Cartesian limits, joint limits and singularity geometry (Plan = Pose).
  static ServoConfig for_model(const RobotModel<Pose, N>& m, TimeNs period_ns = 4000000) noexcept
    requires std::is_same_v<Pose, Plan>
  {
    ServoConfig c{m, motion_limits(m.cartesian), InverseConfig<Pose, N>{}};
    c.inverse.geometry = m.geometry;
    c.period_ns = period_ns;
    return c;
  }

  Plan velocity_limit(int i) const noexcept { return detail::plan_velocity_limit<Plan>(model.limits, rates, i); }
  Plan acceleration_limit(int i) const noexcept { return detail::plan_acceleration_limit<Plan>(model.limits, rates, i); }
  Plan jerk_limit(int i) const noexcept { return detail::plan_jerk_limit<Plan>(model.limits, rates, i); }
};

/// Whether a CartesianServo keeping configuration Cfg has update() (and the copy of the last
/// target it compares against): exactly for its own ServoConfig, the servo on its own. A
/// larger configuration with ServoConfig's fields (the control task's ControlConfig) drives
/// its servo through set_target() and step() instead, and its servo keeps no such copy. A new
/// configuration type that should have update() specialises this to true.
template <typename Cfg>
inline constexpr bool kServoHasUpdate = false;
template <typename Pose, int N, typename Plan>
inline constexpr bool kServoHasUpdate<ServoConfig<Pose, N, Plan>> = true;

namespace detail {
/// validate(ServoConfig) on the servo's fields of any configuration that has them under the
/// same names (ServoConfig, the control task's ControlConfig): the same checks, in the same order.
template <class Fields>
ConfigError validate_servo_fields(const Fields& c) noexcept {
  using Pose = std::remove_cvref_t<decltype(c.joint_margin)>;
  const ConfigError e = validate_motion_core(c.model.limits, c.rates, c.motion, c.inverse, c.period_ns);
  if (e != ConfigError::None) return e;
  if (!valid_joint_margin(c.model.limits, c.joint_margin)) return ConfigError::BadMargin;
  if (!(ScalarTraits<Pose>::isfinite(c.override_recovery_per_s) && c.override_recovery_per_s > Pose(0)))
    return ConfigError::BadRecovery;
  if (c.model.limits.check_position(c.model.ready) != KinError::None) return ConfigError::BadReady;
  return ConfigError::None;
}
}  // namespace detail

template <typename Pose, int N, typename Plan>
ConfigError validate(const ServoConfig<Pose, N, Plan>& c) noexcept {
  return detail::validate_servo_fields(c);
}

/// The target of one update(): the tool pose in the base frame and, for a moving target, its
/// spatial twist (w, v_origin; zero = static). `guard` = false switches the look-ahead stops
/// off for this cycle (the joint limits still hold).
template <typename Pose>
struct ServoInput {
  SE3<Pose> target{};
  Twist<Pose> target_twist = zero_of<Twist<Pose>>();
  bool guard = true;
};

template <typename Pose, int N>
struct ServoOutput {
  JointVector<Pose, N> q = zero_of<JointVector<Pose, N>>();    ///< joint command (rad)
  JointVector<Pose, N> qd = zero_of<JointVector<Pose, N>>();   ///< its velocity (finite difference)
  JointVector<Pose, N> qdd = zero_of<JointVector<Pose, N>>();  ///< its acceleration (finite difference)
  SE3<Pose> pose{};                                         ///< tool pose the command reaches (first order)
  Pose limit_scale = Pose(1);                               ///< joint-limit scale of this cycle (1 = not slowed)
  Pose speed_override = Pose(1);                            ///< generator override after this cycle
  ServoResult result = ServoResult::Working;
  bool reached = false;        ///< the generator reports the (static) target reached
  bool singular = false;       ///< the singularity report flagged a measure this cycle
  bool rescaled = false;       ///< the joint limits slowed the arm this cycle
  bool rescale_began = false;  ///< ... and not in the cycle before
};

/// Cfg: the configuration the servo keeps (by value, the one copy it reads): its own
/// ServoConfig, or a larger configuration with each of ServoConfig's fields and its
/// velocity_limit / acceleration_limit / jerk_limit under the same names (the control task's
/// ControlConfig: the task keeps its configuration inside its servo, one copy instead of two,
/// and its config() returns the servo's). A copy or a move of the servo carries its own
/// configuration, so nothing refers to another object's.
template <typename Pose, int N, typename Plan = Pose, typename Cfg = ServoConfig<Pose, N, Plan>>
class CartesianServo {
 public:
  using Config = Cfg;
  using Vec = JointVector<Pose, N>;
  using Transform = SE3<Pose>;
  using Input = ServoInput<Pose>;
  using Output = ServoOutput<Pose, N>;

  /// At rest at the model's ready configuration (reset() starts it elsewhere). A configuration
  /// refused by validate() gives an inert servo: update() returns InvalidConfig.
  explicit CartesianServo(const Config& cfg) noexcept : CartesianServo(cfg, Copy{}) {}

  /// The same from the servo's fields of a larger configuration (a ControlConfig, which has
  /// each of ServoConfig's fields under the same name): they are copied straight into the
  /// servo, without a ServoConfig temporary (on the M4F 936 B of stack at the task's
  /// construction, its deepest use).
  struct FromFields {};
  template <class Fields>
  CartesianServo(const Fields& c, FromFields) noexcept : CartesianServo(c, Copy{}) {}

  /// The same with only the period's checks (validate_period): for a
  /// configuration whose other fields are known to pass (control::FixedPartChecked).
  CartesianServo(const Config& cfg, FixedPartChecked) noexcept : CartesianServo(cfg, Copy{}, std::true_type{}) {}
  /// The same with the configuration built in place (ConfigMaker: cfg_ is make()'s result).
  template <class Make>
  CartesianServo(const ConfigMaker<Make>& m, FixedPartChecked) noexcept : CartesianServo(m, Copy{}, std::true_type{}) {}

  ConfigError config_error() const noexcept { return error_; }
  const Config& config() const noexcept { return cfg_; }

  /// The commanded joints become q (at rest), the target their tool pose.
  void reset(const Vec& q) noexcept {
    js_ = JointState<Pose, N>{};
    js_.q = q;
    cs_ = CycleState<Pose, N>{};
    cs_.q = q;
    for (int i = 0; i < N; ++i) fx_[static_cast<std::size_t>(i)] = motion::AxisState<Plan>{to_p(q(i)), Plan(0), Plan(0)};
    jc_ = js_;
    restart();
  }
  /// After a stop: a new generator at rest at the tool pose of the joints (the reference
  /// joints with the joint filter), the speed override back to 1, the rates of the reference
  /// zeroed. The joint filter keeps its state (a restart while the joints still move stays
  /// within their limits).
  void restart() noexcept {
    const Transform p = cfg_.model.chain.forward_tool(js_.q);
    gen_ = MotionGenerator<Plan, Pose>(cfg_.motion, period_p_, p);
    override_ = Plan(1);
    cmd_pose_ = p;
    js_.qd.setZero();
    js_.qdd.setZero();
    cs_.q = js_.q;
    cs_.dq_prev.setZero();
    cs_.ddq_prev.setZero();
    have_ratio_ = false;
    if constexpr (ScalarTraits<Pose>::bounded) {
      sigma_warm_.valid = false;
      sigma_warm_.rhs_valid = false;
    }
    rescaling_ = false;
    if constexpr (kHasUpdate) last_.have = false;
    limit_stop_ = false;
  }
  void set_target(const Transform& t) noexcept { gen_.set_target(t); }
  void set_target(const Transform& t, const Twist<Pose>& twist) noexcept { gen_.set_target(t, twist); }
  /// Jerk-limited stop, latched until restart().
  void protective_stop() noexcept { gen_.protective_stop(); }

  /// update() keeps the target given last, so that it sets a new one only when it changes:
  /// the entry point of the servo on its own (ServoConfig; kServoHasUpdate<Cfg>, declared at
  /// the configuration types). A servo that keeps a larger configuration (the control task's,
  /// which drives it through set_target() and step()) has no update() and keeps no such copy
  /// (a pose and a twist: 76 B for float).
  static constexpr bool kHasUpdate = kServoHasUpdate<Cfg>;

  /// One period toward in.target (set when it differs from the last one given). A member
  /// template constrained on its own defaulted parameter (not a plain member function with a
  /// requires clause), so that the explicit instantiation of a servo without it (the task's)
  /// does not instantiate it: clang 14 instantiates a constrained plain member function there
  /// and fails (the host-fuzz build did).
  template <bool Has = kHasUpdate>
    requires Has
  ServoResult update(const Input& in, Output& out) noexcept {
    if (error_ != ConfigError::None) {
      out.result = ServoResult::InvalidConfig;
      return out.result;
    }
    bool bad = false;
    if (!last_.have || !(in.target.translation() == last_.pose.translation()) ||
        !(in.target.rotation_matrix() == last_.pose.rotation_matrix()) || !(in.target_twist == last_.twist)) {
      const KinError k = cfg_.model.check_target(in.target, ::lieact::detail::lit<Pose>(1e-4));
      bad = k == KinError::NonFinite || k == KinError::NotRigid || !in.target_twist.allFinite();
      if (!bad) {
        last_.pose = in.target;
        last_.twist = in.target_twist;
        last_.have = true;
        if (in.target_twist.squaredNorm() == Pose(0)) set_target(in.target);
        else set_target(in.target, in.target_twist);
      }
    }
    const ServoResult r = step(in.guard, out);
    if (bad && (r == ServoResult::Working || r == ServoResult::Reached)) out.result = ServoResult::InvalidTarget;
    return out.result;
  }

  /// One period toward the target set last (the control task's entry point); `guard` as in
  /// ServoInput.
  LIEACT_OWN_FRAME ServoResult step(bool guard, Output& out) noexcept;

  /// Applies the joint increment dq rescaled to the joint limits (a joint-space path, e.g. a
  /// jog, sharing the rate state); returns the scale s in [0, 1].
  Pose apply_joint_increment(const Vec& dq) noexcept {
    Pose s = Pose(1);
    apply_increment(dq, s);
    return s;
  }

  /// The commanded joints and the rates of their samples (the filter's output with the joint
  /// filter, else the rescaled inverse).
  const JointState<Pose, N>& joint_state() const noexcept { return filtering() ? jc_ : js_; }
  /// The joints the inverse follows the generator with (= joint_state() without the filter).
  const JointState<Pose, N>& reference() const noexcept { return js_; }
  const MotionGenerator<Plan, Pose>& generator() const noexcept { return gen_; }
  const Transform& command_pose() const noexcept { return cmd_pose_; }
  Plan speed_override() const noexcept { return override_; }
  bool stopping() const noexcept { return gen_.stopping(); }
  /// The filtered joints have caught up with the reference and rest (true without the filter).
  bool joints_settled() const noexcept { return !filtering() || filter_settled(); }
  /// The generator at rest and, with the joint filter, the joints too.
  bool at_rest() const noexcept { return gen_.at_rest() && (!filtering() || filter_settled()); }
  Pose period_s() const noexcept { return period_; }
  Plan plan_period_s() const noexcept { return period_p_; }
  /// base_T_flange(q) as the last step() computed it, when that step's joints equal q entry
  /// for entry (the same value forward(q) gives: one sweep, same inputs), else nullptr. Lets the
  /// status skip a second forward kinematics when the feedback is the previous set-point.
  const Transform* flange_pose_if(const Vec& q) const noexcept {
    if (!have_fk_) return nullptr;
    for (int i = 0; i < N; ++i)
      if (!(q(i) == fk_q_(i))) return nullptr;
    return &fk_pose_;
  }

  /// The planning period of a configuration (= the Pose period when Plan = Pose).
  static Plan plan_period(const Config& c, Pose period) noexcept {
    if constexpr (std::is_same_v<Pose, Plan>) {
      (void)c;
      return period;
    } else {
      return scalar_from_decimal<Plan>(c.period_ns, 9);
    }
  }

 private:
  static constexpr bool kCycleUnits = !std::is_same_v<Pose, Plan>;  ///< rescale with CycleLimits
  bool filtering() const noexcept { return cfg_.joint_filter; }
  /// Reciprocals of the configuration's divisors in the look-ahead (fixed point only,
  /// detail/servo_bounded.hpp; float and double divide).
  using Reciprocals = detail::ServoReciprocals<Plan, N>;
  static Reciprocals reciprocals(const Config& c, Plan dt) noexcept {
    if constexpr (kCycleUnits) return detail::servo_reciprocals_bounded<Plan, N>(c, dt);
    (void)c;
    (void)dt;
    return Reciprocals{};
  }
  /// x / d, or x times the reciprocal inv = 1 / d on fixed point.
  static Plan over(Plan x, Plan d, Plan inv) noexcept {
    if constexpr (kCycleUnits) return x * inv;
    (void)inv;
    return x / d;
  }
  /// The limits the joint filter plans with (in Plan): below each rate limit by 1e-6 of it plus
  /// what the rounding of the samples can add to their finite differences (an ulp of the
  /// sample per sample: 2, 4, 8 ulp / dt, dt^2, dt^3 for velocity, acceleration, jerk), at
  /// most half of the limit. The ulp is that of the largest joint value |q|max for float and
  /// double (1e-8 of a jerk limit for double at 1 ms, up to 18 % for float at 7 ms) and one
  /// LSB of Pose on fixed point (the Q40 plan rounded to Q28 to nearest: the rounding adds at most
  /// 1, 2, 4 LSB, half the reserve; 8 LSB / dt^3 = 0.3 rad/s^3 at 7 ms, 30 at 1 ms).
  /// So the samples' own rates stay below the limits, not only the plan's, while the reserve
  /// is at most half of the limit (on fixed point: j dt^3 >= 16 LSB, a dt^2 >= 8, v dt >= 4);
  /// beyond that the plan keeps half the limit and the samples stay within half the limit
  /// plus the rounding (1, 2, 4 LSB).
  static JointArray<motion::AxisLimits<Plan>, N> filter_limits(const Config& c, Plan dt) noexcept {
    JointArray<motion::AxisLimits<Plan>, N> l{};
    const Plan keep = ::lieact::detail::lit<Plan>(1.0 - 1e-6);
    const Plan half = ::lieact::detail::lit<Plan>(0.5);
    for (int i = 0; i < N; ++i) {
      auto reserve = [&](Plan lim, Plan noise) {
        const Plan r = keep * lim - noise;
        return r > half * lim ? r : half * lim;
      };
      const detail::SampleNoise<Plan> u = sample_noise(c, i, dt);
      l[static_cast<std::size_t>(i)] = {reserve(c.velocity_limit(i), Plan(2) * u.u1),
                                        reserve(c.acceleration_limit(i), Plan(4) * u.u2),
                                        reserve(c.jerk_limit(i), Plan(8) * u.u3)};
    }
    return l;
  }
  /// An ulp of joint i's largest value |q|max over dt, dt^2, dt^3 (one LSB of Pose on fixed point).
  static detail::SampleNoise<Plan> sample_noise(const Config& c, int i, Plan dt) noexcept {
    if constexpr (kCycleUnits) return detail::sample_noise_bounded<Pose>(dt);
    using T = ScalarTraits<Pose>;
    const Pose q_max = motion::max_of(T::abs(c.model.limits.lower(i)), T::abs(c.model.limits.upper(i)));
    const Plan ulp = static_cast<Plan>(T::epsilon() * q_max);
    return detail::SampleNoise<Plan>{ulp / dt, ulp / (dt * dt), ulp / (dt * dt * dt)};
  }
  static JointArray<motion::LawConstants<Plan>, N> filter_constants(const JointArray<motion::AxisLimits<Plan>, N>& l,
                                                                  Plan dt) noexcept {
    JointArray<motion::LawConstants<Plan>, N> k{};
    for (std::size_t i = 0; i < l.size(); ++i) k[i] = motion::law_constants_reciprocal(l[i], dt);
    return k;
  }
  Plan filter_joint(int i, Plan goal, Plan u) noexcept;
  /// Some joint whose reference moves by dq this cycle toward a position limit would, braking
  /// from its filter state at its own acceleration / jerk limits, come to rest inside the
  /// margin before that limit.
  /// The protective stop of a joint limit ahead; with the filter, its joints then keep their
  /// rest positions before the margins (filter_joint), so the joints, not only the reference,
  /// stop outside them (where the look-ahead found the stop feasible, filter_limit_ahead).
  void begin_limit_stop() noexcept {
    gen_.protective_stop();
    if (!filtering()) return;
    limit_stop_ = true;
    for (int i = 0; i < N; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const Plan p = fx_[k].p;
      limit_lo_[k] = motion::min_of(to_p(cfg_.model.limits.lower(i) + cfg_.joint_margin), p);
      limit_hi_[k] = motion::max_of(to_p(cfg_.model.limits.upper(i) - cfg_.joint_margin), p);
    }
  }
  bool filter_limit_ahead(const Vec& dq) const noexcept {
    for (int i = 0; i < N; ++i) {
      if (dq(i) == Pose(0)) continue;
      const std::size_t k = static_cast<std::size_t>(i);
      const motion::AxisState<Plan>& y = fx_[k];
      const motion::AxisLimits<Plan>& lim = flim_[k];
      const Plan hi = to_p(cfg_.model.limits.upper(i) - cfg_.joint_margin);
      const Plan lo = to_p(cfg_.model.limits.lower(i) + cfg_.joint_margin);
      const motion::LawConstants<Plan>* kc = kCycleUnits ? &fk_[k] : nullptr;
      const Plan a_plan = fk_[k].a_plan;
      if constexpr (kCycleUnits)
        if (detail::stops_far_inside(y, lo, hi, a_plan, *kc)) continue;
      const Plan rest = y.p + motion::stop_displacement(y.v, y.a, a_plan, lim.j, kc);
      if ((dq(i) > Pose(0) && rest > hi) || (dq(i) < Pose(0) && rest < lo)) return true;
    }
    return false;
  }
  /// The filter has caught up with the reference and rests: within 1e-9 rad plus 64 ulp of
  /// the joint value, and that per period in velocity. On fixed point within 256 LSB of Pose
  /// (1e-6 rad): at rest the inverse of the Q28 pose still moves the reference by tens of LSB,
  /// which the filter follows.
  bool filter_settled() const noexcept {
    using T = ScalarTraits<Plan>;
    for (int i = 0; i < N; ++i) {
      const motion::AxisState<Plan>& x = fx_[static_cast<std::size_t>(i)];
      const Plan tol = settle_tolerance(x.p);
      if (T::abs(x.p - to_p(js_.q(i))) > tol || T::abs(x.v) * period_p_ > tol) return false;
    }
    return true;
  }
  /// filter_settled()'s tolerance at joint value p.
  static Plan settle_tolerance(Plan p) noexcept {
    if constexpr (kCycleUnits) return Plan(256) * to_p(ScalarTraits<Pose>::epsilon());
    using T = ScalarTraits<Plan>;
    return ::lieact::detail::lit<Plan>(1e-9) + Plan(64) * T::epsilon() * (Plan(1) + T::abs(p));
  }
  static Plan to_p(Pose x) noexcept { return static_cast<Plan>(x); }
  static Pose to_s(Plan x) noexcept { return static_cast<Pose>(x); }
  static Plan norm3p(const Vec3<Plan>& v) noexcept { return ScalarTraits<Plan>::sqrt(v.squaredNorm()); }

  /// Per-cycle limits of the fixed-point rescaling (detail/servo_bounded.hpp); unused (zero)
  /// for float and double.
  static CycleLimits<Pose, N> cycle_limits(const Config& c, Plan dt) noexcept {
    if constexpr (kCycleUnits) return detail::servo_cycle_limits_bounded<Pose, N>(c, dt);
    (void)c;
    (void)dt;
    CycleLimits<Pose, N> l;
    l.lower.setZero();
    l.upper.setZero();
    l.step.setZero();
    l.step_change.setZero();
    l.step_change2.setZero();
    return l;
  }
  static JointLimits<Pose, N> rescale_limits(const Config& c) noexcept {
    JointLimits<Pose, N> l = c.model.limits;
    if constexpr (kCycleUnits) return l;  // (unused: cycle_limits)
    // Off = a bound no increment of one period can reach.
    const Pose huge = ::lieact::detail::lit<Pose>(1e30);
    if (!c.limit_joint_acceleration) l.acceleration.setConstant(huge);
    if (!c.limit_joint_acceleration || !c.limit_joint_jerk) l.jerk.setConstant(huge);
    return l;
  }
  /// Time the generator needs to stop from its current speed (v/A + A/J, the larger of the
  /// linear and the angular part; an upper bound of the jerk-limited stop from zero
  /// acceleration). In Plan.
  Plan stop_time() const noexcept {
    const MotionLimits<Plan>& l = cfg_.motion;
    const Plan vl = norm3p(gen_.origin_velocity());
    const Plan va = norm3p(gen_.angular_velocity());
    if constexpr (kCycleUnits) return detail::stop_time_bounded(vl, va, inv_);
    const Plan tl = vl / l.a_lin + l.a_lin / l.j_lin;
    const Plan ta = va / l.a_ang + l.a_ang / l.j_ang;
    return tl > ta ? tl : ta;
  }
  /// The stop time from the generator's current velocity and acceleration (the larger of the
  /// linear and the angular part): the ramp of the acceleration a to zero (t_r = a / J, the
  /// speed rising to v + a^2 / (2 J)), then the stop from that speed, (v + a^2 / (2 J)) / A +
  /// A / J. In Plan.
  using StopTimes = detail::ServoStopTimes<Plan>;
  StopTimes stop_times() const noexcept {
    const MotionLimits<Plan>& l = cfg_.motion;
    const Plan h = ::lieact::detail::lit<Plan>(0.5);
    // Only an acceleration along the velocity lengthens the stop (braking already, the stop
    // takes at most v / A + A / J).
    const Plan vl = norm3p(gen_.origin_velocity()), va = norm3p(gen_.angular_velocity());
    const bool up_l = gen_.origin_velocity().dot(gen_.origin_acceleration()) > Plan(0);
    const bool up_a = gen_.angular_velocity().dot(gen_.angular_acceleration()) > Plan(0);
    const Plan al = up_l ? norm3p(gen_.origin_acceleration()) : Plan(0);
    const Plan aa = up_a ? norm3p(gen_.angular_acceleration()) : Plan(0);
    if constexpr (kCycleUnits) return detail::stop_times_bounded(vl, va, al, aa, inv_);
    const Plan rl = al / l.j_lin;
    const Plan ra = aa / l.j_ang;
    const Plan tl = rl + (vl + h * al * rl) / l.a_lin + l.a_lin / l.j_lin;
    const Plan ta = ra + (va + h * aa * ra) / l.a_ang + l.a_ang / l.j_ang;
    return StopTimes{tl > ta ? tl : ta, rl > ra ? rl : ra};
  }
  void apply_increment(const Vec& dq, Pose& scale_out) noexcept;
  ServoResult finish(Output& out, ServoResult r, Pose s) noexcept;
  LIEACT_OWN_FRAME void slowed(Output& out, const Transform& prev, Pose s) noexcept;

  struct Copy {};
  static const Config& config_of(const Config& c) noexcept { return c; }
  template <class Make>
  static Config config_of(const ConfigMaker<Make>& m) noexcept {
    return m.make();
  }
  template <class Fields>
  static Config config_of(const Fields& c) noexcept {
    return Config{c.model, c.motion, c.inverse, c.period_ns, c.joint_margin, c.override_recovery_per_s,
                  c.limit_joint_acceleration, c.limit_joint_jerk, c.rates, c.joint_filter};
  }
  /// The public constructors: cfg_ first (a copy of the Config, or built in place from the
  /// fields or by a ConfigMaker), everything else from cfg_.
  template <bool TimingOnly>
  static ConfigError check(const Config& c) noexcept {
    if constexpr (TimingOnly) return validate_period(c.motion, c.period_ns);
    else return detail::validate_servo_fields(c);
  }
  template <class C, class TimingOnly = std::false_type>
  CartesianServo(const C& c, Copy, TimingOnly = {}) noexcept
      : cfg_(config_of(c)),
        error_(check<TimingOnly::value>(cfg_)),
        period_(scalar_from_decimal<Pose>(cfg_.period_ns, 9)),
        period_p_(plan_period(cfg_, period_)),
        gen_(cfg_.motion, period_p_, Transform()),
        scale_limits_(rescale_limits(cfg_)),
        cycle_limits_(cycle_limits(cfg_, period_p_)),
        inv_(reciprocals(cfg_, period_p_)) {
    if (error_ == ConfigError::None) reset(cfg_.model.ready);
  }

  Config cfg_;
  ConfigError error_;
  Pose period_;
  Plan period_p_;
  MotionGenerator<Plan, Pose> gen_;
  JointLimits<Pose, N> scale_limits_;  ///< limits the increment is rescaled to (SI, Plan = Pose)
  CycleLimits<Pose, N> cycle_limits_;  ///< the same per cycle (Plan != Pose)
  Reciprocals inv_;                    ///< divisors of the look-ahead (Plan != Pose)
  CycleState<Pose, N> cs_{};           ///< rate state of cycle_limits_ (Plan != Pose)
  JointState<Pose, N> js_{};           ///< commanded q and the rates of the applied increments
  Transform cmd_pose_{};               ///< tool pose of the applied set-point (linearised)
  Plan override_ = Plan(1);
  Plan ratio_prev_[4] = {Plan(0), Plan(0), Plan(0), Plan(0)};
  bool have_ratio_ = false;
  /// The solve's sigma_min iteration vector from the last step (fixed point only: one warm
  /// iteration a cycle instead of three cold ones; reset by restart()).
  struct NoWarmStart {};
  [[no_unique_address]] std::conditional_t<ScalarTraits<Pose>::bounded, SigmaWarmStart<Pose>, NoWarmStart> sigma_warm_{};
  bool rescaling_ = false;
  /// Fixed point: the look-ahead's joint speeds v = dq / dt of the increments dq it saw last
  /// (each v is to_p(dq) times inv_.period, a function of dq alone, so an entry is valid
  /// whatever cycle wrote it: next cycle's dq_prev is this dq unless the limits rescaled it);
  /// nothing for float and double.
  struct SpeedMemo {
    JointArray<Pose, N> dq{};
    JointArray<Plan, N> v{};
  };
  struct NoSpeedMemo {};
  [[no_unique_address]] std::conditional_t<kCycleUnits, SpeedMemo, NoSpeedMemo> vmemo_{};
  /// update(): the target set last (have: there is one).
  struct LastTarget {
    bool have = false;
    Transform pose{};
    Twist<Pose> twist = Twist<Pose>::Zero();
  };
  struct NoLastTarget {};
  [[no_unique_address]] std::conditional_t<kHasUpdate, LastTarget, NoLastTarget> last_{};
  JointArray<motion::AxisState<Plan>, N> fx_{};  ///< joint filter state (p = jc_.q, rounded to Pose)
  JointArray<motion::AxisLimits<Plan>, N> flim_ = filter_limits(cfg_, period_p_);
  /// The law's constants per joint (a_plan for every scalar; fixed point: with the reciprocals,
  /// which the law then uses).
  JointArray<motion::LawConstants<Plan>, N> fk_ = filter_constants(flim_, period_p_);
  JointState<Pose, N> jc_{};                     ///< commanded joints with the joint filter
  /// A joint-limit-ahead stop runs (until restart()): the filter keeps each joint's rest
  /// position inside [limit_lo_, limit_hi_] (the limits minus the margin, or where the joint
  /// was when the stop began if it was inside the margin already), widened to the reference.
  bool limit_stop_ = false;
  JointArray<Plan, N> limit_lo_{}, limit_hi_{};
  Vec fk_q_ = zero_of<Vec>();  ///< joints of the last step's forward kinematics
  Transform fk_pose_{};     ///< base_T_flange(fk_q_)
  bool have_fk_ = false;
  /// Fixed point: what the cycle needs of the configuration alone, formed once (the period's
  /// divisor, whether the tool frame is the identity); nothing for float and double.
  [[no_unique_address]] detail::ServoFixedConstants<Pose> fc_{period_, cfg_.model.chain.flange_T_tool()};

  /// j.advance(dq, period_), with the period's divisor formed once on fixed point (the same values).
  void advance_joints(JointState<Pose, N>& j, const Vec& dq) const noexcept {
    if constexpr (::lieact::detail::kRawFixed<Pose>) j.advance(dq, fc_.period);
    else j.advance(dq, period_);
  }
};

// ------------------------------------------------------------------------------------------

template <typename Pose, int N, typename Plan, typename Cfg>
void CartesianServo<Pose, N, Plan, Cfg>::apply_increment(const Vec& dq, Pose& scale_out) noexcept {
  // The reference may lead the filtered joints by at most 4 periods at the velocity limit:
  // beyond that the rescale binds and the generator is slowed to what the joints do (the
  // state injection in step()), so the lag, and with it the distance from the Cartesian
  // path, stays bounded.
  auto band = [&](int i) noexcept { return to_s(Plan(4) * cfg_.velocity_limit(i) * period_p_); };
  Vec applied_ref;
  const Pose s = detail::servo_rescale<kCycleUnits>(cycle_limits_, scale_limits_, cs_, js_, cfg_.model.limits,
                                                    filtering() ? &jc_.q : nullptr, band, dq, period_, applied_ref);
  scale_out = s;
  if (!filtering()) {
    // (fixed point: qd = dq / dt fits, |dq| <= v dt; qdd saturates beyond the Q28 range, it
    // is reported only)
    advance_joints(js_, applied_ref);
    return;
  }
  // The filter tracks the reference: at q_ref now, moving at s dq / dt this period (in Plan:
  // 1 / dt is beyond the Q28 range).
  const Plan inv_t = kCycleUnits ? inv_.period : Plan(1) / period_p_;
  Vec applied;
  for (int i = 0; i < N; ++i)
    applied(i) = to_s(filter_joint(i, to_p(js_.q(i)), to_p(applied_ref(i)) * inv_t)) - jc_.q(i);
  advance_joints(js_, applied_ref);
  advance_joints(jc_, applied);
  for (int i = 0; i < N; ++i) jc_.q(i) = to_s(fx_[static_cast<std::size_t>(i)].p);
}

/// One joint of the joint filter: the jerk-limited law of sramp.hpp (choose_jerk) tracks the
/// reference joint (at `goal` now, moving at u over this period: a time-optimal rendezvous
/// with the moving goal, no overshoot of a goal that stops), then
/// the jerk is lowered / raised so that the rest position of the time-optimal stop from the
/// next state (motion::rest_after, the stop surface of choose_jerk) stays inside
/// [lower, upper]. The state is integrated exactly at constant jerk, so the continuous
/// velocity, acceleration and jerk stay within the limits, and with them their finite
/// differences over the samples (means of the continuous ones over 1, 2 and 3 periods).
/// In Plan: the same law the generator runs on fixed point (PlanFixed, SI units).
template <typename Pose, int N, typename Plan, typename Cfg>
Plan CartesianServo<Pose, N, Plan, Cfg>::filter_joint(int i, Plan goal, Plan u) noexcept {
  const std::size_t k = static_cast<std::size_t>(i);
  const motion::AxisLimits<Plan>& lim = flim_[k];
  const Plan dt = period_p_;
  motion::AxisState<Plan>& x = fx_[k];
  // Fixed point: the law with the reciprocals of its divisors (motion::law_constants_reciprocal)
  // and 2 root steps on the stop surface instead of 6 (a root step is a square root and a
  // division there). Any jerk of the feasible interval keeps the rate limits (the root only
  // makes the rendezvous time-optimal; the position limits are kept below), so fewer steps
  // cost tracking accuracy, not the guarantee.
  const motion::LawConstants<Plan>* kc = kCycleUnits ? &fk_[k] : nullptr;
  const int steps = kCycleUnits ? 2 : motion::kRootIterations;
  Plan j = motion::choose_jerk(x, goal, lim, dt, motion::AxisMode::Track, u, steps, kc, static_cast<const Plan*>(nullptr));
  // The stop is continuous, the law's jerk constant per period: J dt^3 of room absorbs the
  // difference (3e-5 rad at 4 ms and 500 rad/s^3).
  const Plan room = lim.j * dt * dt * dt;
  Plan lo = to_p(cfg_.model.limits.lower(i)) + room;
  Plan hi = to_p(cfg_.model.limits.upper(i)) - room;
  if (limit_stop_) {  // a joint-limit-ahead stop: before the margin, unless the reference is past it
    const Plan wl = motion::min_of(limit_lo_[k] + room, goal), wh = motion::max_of(limit_hi_[k] - room, goal);
    lo = motion::max_of(lo, wl);
    hi = motion::min_of(hi, wh);
  }
  const Plan a_plan = fk_[k].a_plan;
  auto rest = [&](Plan jj) { return motion::rest_after(x, jj, a_plan, lim.j, dt, kc); };
  if constexpr (kCycleUnits)  // far from both limits: no bisection
    if (detail::advance_if_far(x, j, dt, lo, hi, a_plan, *kc)) return x.p;
  const Plan r = rest(j);
  if (r > hi || r < lo) {
    // rest() increases with the jerk: bisect toward the side that keeps the limit, within
    // the jerks the velocity / acceleration envelope allows.
    const motion::JerkInterval<Plan> iv = motion::feasible_jerks(x, lim, dt);
    const bool upper = r > hi;
    Plan ok_end = upper ? iv.lo : iv.hi;  // the hardest braking the envelope allows
    const Plan bound = upper ? hi : lo;
    const Plan f_ok = rest(ok_end) - bound;
    if ((upper && f_ok < Plan(0)) || (!upper && f_ok > Plan(0))) {
      Plan bad_end = j;
      for (int it = 0; it < 24; ++it) {
        const Plan m = ::lieact::detail::lit<Plan>(0.5) * (ok_end + bad_end);
        const Plan f = rest(m) - bound;
        if ((upper && f <= Plan(0)) || (!upper && f >= Plan(0))) ok_end = m;
        else bad_end = m;
      }
    }
    j = ok_end;
  }
  x = motion::advance(x, j, dt);
  return x.p;
}

template <typename Pose, int N, typename Plan, typename Cfg>
ServoResult CartesianServo<Pose, N, Plan, Cfg>::finish(Output& out, ServoResult r, Pose s) noexcept {
  const JointState<Pose, N>& c = joint_state();
  out.q = c.q;
  out.qd = c.qd;
  out.qdd = c.qdd;
  out.pose = cmd_pose_;
  out.limit_scale = s;
  out.speed_override = to_s(override_);
  if (r == ServoResult::Working || r == ServoResult::Reached) {
    if (gen_.stopping()) r = at_rest() ? ServoResult::Stopped : ServoResult::Stopping;
  }
  out.result = r;
  return r;
}

/// step()'s rescaled branch (the limits slowed the arm: the generator continues from the
/// pose reached, with its state scaled by s and a working speed the arm achieved). Its own
/// frame in an image built for size (LIEACT_OWN_FRAME): its temporaries are not in step()'s.
template <typename Pose, int N, typename Plan, typename Cfg>
void CartesianServo<Pose, N, Plan, Cfg>::slowed(Output& out, const Transform& prev, Pose s) noexcept {
  const Plan inv_t = kCycleUnits ? inv_.period : Plan(1) / period_p_;  // in Plan: 1 / dt is beyond the Q28 range
  const Vec3<Plan> v_new = Vec3<Pose>(cmd_pose_.translation() - prev.translation()).template cast<Plan>() * inv_t;
  const Vec3<Plan> w_new =
      Vec3<Pose>((cmd_pose_.rotation() * prev.rotation().inverse()).log()).template cast<Plan>() * inv_t;
  out.rescaled = true;
  out.rescale_began = !rescaling_;
  rescaling_ = true;
  // In Plan (angular_velocity() = the angular part of twist()); the twist and acceleration
  // are rounded to Pose for inject_state (Q28: accelerations above 8 m/s^2, rad/s^2 saturate).
  const Plan sp = to_p(s);
  const Vec3<Plan> w = sp * gen_.angular_velocity();
  const Vec3<Plan> v = sp * gen_.origin_velocity();
  Twist<Plan> tw;
  tw.template head<3>() = w;
  tw.template tail<3>() = v - cross(w, Vec3<Plan>(cmd_pose_.translation().template cast<Plan>()));
  Twist<Plan> acc;
  acc.template head<3>() = sp * gen_.angular_acceleration();
  acc.template tail<3>() = sp * gen_.origin_acceleration();
  gen_.inject_state(cmd_pose_, tw.template cast<Pose>(), acc.template cast<Pose>());
  if (!gen_.stopping()) {
    const Plan ratio_lin = norm3p(v_new) / cfg_.motion.v_lin;
    const Plan ratio_ang = norm3p(w_new) / cfg_.motion.v_ang;
    Plan k = (ratio_lin > ratio_ang ? ratio_lin : ratio_ang) * ::lieact::detail::lit<Plan>(0.95);
    if (k > override_) k = override_;
    if (k < ::lieact::detail::lit<Plan>(0.02)) k = ::lieact::detail::lit<Plan>(0.02);
    override_ = k;
    gen_.set_speed_override(override_);
  }
}

template <typename Pose, int N, typename Plan, typename Cfg>
ServoResult CartesianServo<Pose, N, Plan, Cfg>::step(bool guard, Output& out) noexcept {
  using T = ScalarTraits<Pose>;
  out.singular = false;
  out.rescaled = false;
  out.rescale_began = false;
  const MotionSample<Pose> smp = gen_.step();
  out.reached = smp.reached && (!filtering() || filter_settled());
  // The look-ahead watches the way toward the target (not a held or reached one).
  const bool watch = guard && !smp.reached && !gen_.stopping();
  ServoResult res = out.reached ? ServoResult::Reached : ServoResult::Working;

  Transform base_T_flange;
  Jacobian<Pose, N> j;
  cfg_.model.chain.forward_and_jacobian(js_.q, base_T_flange, j);
  fk_q_ = js_.q;
  fk_pose_ = base_T_flange;
  have_fk_ = true;
  const Transform& tool = cfg_.model.chain.flange_T_tool();
  Transform now_pose;
  if constexpr (::lieact::detail::kRawFixed<Pose>) {
    // Fixed point: T I is T exactly (each fused entry of R I is one exact term, R 0 + t = t),
    // so an identity tool (the shipped models' default; decided once, at construction) costs
    // no product (issue 16: about 1 000 instructions a cycle on the M3). Float and double
    // keep the product (x 1 + y 0 may turn -0 into +0).
    if (fc_.identity_tool) now_pose = base_T_flange;
    else now_pose = base_T_flange * tool;
  } else {
    now_pose = base_T_flange * tool;
  }
  const SpatialIncrement<Pose> x = spatial_increment(now_pose, smp.pose);
  SigmaWarmStart<Pose>* warm = nullptr;
  if constexpr (T::bounded) warm = &sigma_warm_;
  // The servo reads no manipulability (below: the kinds and the four measures of the
  // look-ahead), so the bounded solve leaves it (six Q28 roots); float and double compute it.
  const InverseResult<Pose, N> r = solve_increment(j, x, cfg_.inverse, static_cast<const JointVector<Pose, N>*>(nullptr), warm,
                                                   SolveNeeds{false});
  if (!r.ok()) {
    gen_.protective_stop();
    Pose s0 = Pose(0);
    apply_increment(Vec::Zero(), s0);
    return finish(out, ServoResult::SolverFailure, s0);
  }

  // Singularity ahead: a measure (sigma_min, wrist, elbow, shoulder; each divided by its
  // margin) that is getting smaller and, extrapolated over the time the generator needs to
  // stop, would fall below its margin. Moving away is always allowed, so the arm can leave the
  // zone after a restart.
  const SingularityReport<Pose>& rep = r.singularity;
  const SingularityMargins<Pose>& m = cfg_.inverse.margins;
  out.singular = rep.any();
  const Plan ratio[4] = {over(to_p(rep.sigma_min), to_p(m.sigma), inv_.margin[0]),
                      over(to_p(rep.wrist), to_p(m.wrist), inv_.margin[1]),
                      over(to_p(rep.elbow), to_p(m.elbow), inv_.margin[2]),
                      over(to_p(rep.shoulder), to_p(m.shoulder), inv_.margin[3])};
  const bool classified[4] = {true, rep.wrist >= Pose(0), rep.elbow >= Pose(0), rep.shoulder >= Pose(0)};
  // The stop time (two norms of the generator's velocities, square roots in Plan) only when a
  // check uses it; on fixed point each check is first tried with an upper bound of it,
  // t_bound >= stop_time() (Reciprocals::stop_bound), which decides every case far from
  // stopping: the decisions are the same as with the exact stop time.
  Plan t_stop_v = Plan(0);
  bool have_t_stop = false;
  auto t_stop = [&]() noexcept {
    if (!have_t_stop) {
      t_stop_v = stop_time();
      have_t_stop = true;
    }
    return t_stop_v;
  };
  bool ahead = false;
  for (int k = 0; k < 4; ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    if (!classified[u]) continue;
    if (have_ratio_ && ratio[u] < ratio_prev_[u]) {
      const Plan rate = over(ratio_prev_[u] - ratio[u], period_p_, inv_.period);  // > 0: approaching
      const bool maybe = !kCycleUnits || ratio[u] - rate * inv_.stop_bound < Plan(1);  // t_stop <= the bound
      if (maybe && ratio[u] - rate * t_stop() < Plan(1)) ahead = true;
    }
    ratio_prev_[u] = ratio[u];
  }
  have_ratio_ = true;
  if (watch && ahead) {
    gen_.protective_stop();
    res = ServoResult::SingularityAhead;
  }

  // Joint limit ahead: the joint would pass its limit minus the margin while the generator
  // stops. The stop first ramps the generator's acceleration down (t_r = a / J, the speed
  // still rising by a t_r / 2), then brakes: at constant mapping the joint's speed stays below
  // |v| + |a_j| t_r / 2 (a_j: the joint's acceleration, from its last two increments) for the
  // whole stop time, so it covers at most that times the stop time (about twice the distance),
  // and at least v^2 / (2 a_max) of the joint itself.
  if (watch && res != ServoResult::SingularityAhead) {
    StopTimes ts{};
    bool have_ts = false;
    using TP = ScalarTraits<Plan>;
    for (int i = 0; i < N; ++i) {
      const Plan v = over(to_p(r.dq(i)), period_p_, inv_.period);
      Plan v_prev;
      if constexpr (kCycleUnits) {
        // dq_prev times 1 / dt: the v of an earlier cycle when dq_prev is the increment it was
        // formed from (the same product of the same values: no rescale since), else formed.
        const std::size_t u = static_cast<std::size_t>(i);
        v_prev = cs_.dq_prev(i) == vmemo_.dq[u] ? vmemo_.v[u] : to_p(cs_.dq_prev(i)) * inv_.period;
        vmemo_.dq[u] = r.dq(i);
        vmemo_.v[u] = v;
      } else {
        v_prev = to_p(js_.qd(i));
      }
      const Plan dv = v - v_prev;  // only an acceleration toward the limit raises the speed
      const Plan a_j = (dv > Plan(0)) == (v > Plan(0)) ? over(dv, period_p_, inv_.period) : Plan(0);
      const Plan b_joint = over(v * v, Plan(2) * cfg_.acceleration_limit(i), inv_.two_a[static_cast<std::size_t>(i)]);
      const Plan qn = to_p(js_.q(i) + r.dq(i));
      const Plan hi = to_p(cfg_.model.limits.upper(i) - cfg_.joint_margin);
      const Plan lo = to_p(cfg_.model.limits.lower(i) + cfg_.joint_margin);
      if constexpr (kCycleUnits)  // far from both limits even at the bound: not ahead
        if (detail::joint_far_inside(qn, v, a_j, b_joint, lo, hi, inv_)) continue;
      const Plan half = ::lieact::detail::lit<Plan>(0.5);
      if (!have_ts) {
        ts = stop_times();
        have_ts = true;
      }
      const Plan b_cart = (TP::abs(v) + half * TP::abs(a_j) * ts.ramp) * ts.total;
      const Plan brake = b_joint > b_cart ? b_joint : b_cart;
      if ((v > Plan(0) && qn + brake > hi) || (v < Plan(0) && qn - brake < lo)) {
        begin_limit_stop();
        res = ServoResult::JointLimitAhead;
        break;
      }
    }
  }

  Pose s = Pose(1);
  apply_increment(r.dq, s);

  // Joint limit ahead, with the joint filter: the reference joints stop before the margin
  // (above), but each commanded joint brakes at its own acceleration and jerk limits, so it
  // may need more room than its reference (the Cartesian stop can brake a joint harder than
  // the joint may). Where the filtered joint, from its state after this cycle, would come to
  // rest braking at its limits (the time-optimal stop, the same one the filter keeps inside
  // the position limits) must stay before the margin too, on the side the reference moves to.
  if (filtering() && watch && !gen_.stopping() && filter_limit_ahead(r.dq)) {
    begin_limit_stop();
    res = ServoResult::JointLimitAhead;
  }

  // The pose the set-point reaches, to first order exp(s x) T(q): the generator's own pose when
  // s = 1. When the limits slowed the arm, the generator continues from that pose with its own
  // velocity and acceleration scaled by s (so the injection adds no discontinuity beyond the
  // rescale itself) and a working speed the arm achieved.
  const Transform prev = cmd_pose_;
  cmd_pose_ = s < Pose(1) ? Transform(Transform::exp(Twist<Pose>(s * x.twist)) * now_pose) : smp.pose;

  const Pose rescale_tol = ::lieact::detail::lit<Pose>(1.0) - Pose(64) * T::epsilon();
  if (s < rescale_tol) {
    slowed(out, prev, s);
  } else {
    rescaling_ = false;
    if (override_ < Plan(1) && !gen_.stopping()) {
      override_ += to_p(cfg_.override_recovery_per_s) * period_p_;
      if (override_ > Plan(1)) override_ = Plan(1);
      gen_.set_speed_override(override_);
    }
  }
  return finish(out, res, s);
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class CartesianServo<double, 6>;
extern template class CartesianServo<float, 6>;
extern template class CartesianServo<LieFixed, 6, PlanFixed>;
// (the control task's servo, CartesianServo<S, 6, Plan, ControlConfig<S, 6, Plan>>, is
// declared extern in task.hpp with the task)
#endif

}  // namespace lieact::control
