#pragma once
#include <lieact/config.hpp>
#include <lieact/result.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/motion/profiles.hpp>
#include <lieact/motion/sramp.hpp>
#include <lieact/motion/vector_axis.hpp>

#include <type_traits>

/// The SE(3) motion generator for freely moving Cartesian targets (thesis 4.1.1-4.1.2 with
/// eq. 4.17, 4.20, 4.21, 4.29, 4.5 corrected: docs/thesis-corrections.md).
///
/// Decoupled representation (eq. 4.21, corrected): the controlled frame's origin p moves on a straight
/// line toward the target origin, its rotation along the geodesic toward the target rotation,
/// each as a 3-D jerk-limited axis (vector_axis.hpp). Rotation is a triple integrator on the
/// accumulated spatial rotation vector: each cycle the increment phi = w T + alpha T^2/2 +
/// j T^3/6 is applied as R' = exp(phi) R (a spatial increment, eq. 4.5, corrected), so the angular
/// velocity from consecutive poses, log(R' R^T)/T, is exactly the mean of the model's w over
/// the period and the limits hold for the emitted poses. The rotation error is the spatial
/// vector log(R_target R^T) (geodesic, accurate near pi; replaces eq. 4.17/4.20).
///
/// Error state: the errors toward the target are integrated, not re-derived from the rounded
/// absolute poses each cycle. The origin error e = p_target - p loses dp (and gains the
/// target's T u) each cycle and the emitted origin is p_target - e; for float and double the
/// rotation error is held as the unit quaternion of E = R_target R^T, updated as
/// q(phi_target) q_E q(-phi) (its vector part keeps relative precision as E -> I), and the
/// emitted rotation is E^T R_target. So the rounding of poses far from the base origin (a
/// float ulp at 12 m is 1e-6 m) or of a rotation matrix (eps per entry) never feeds back into
/// the law: the errors shrink to zero at the precision of the errors themselves. The errors
/// are re-derived from the poses only when the target or the state is set from outside.
///
/// Synchronisation (eq. 4.21, c = min(c_R, c_T), done in time): when the target changes, the
/// time-optimal rest-to-rest durations T_lin, T_ang of both distances are computed; the faster
/// part runs with its limits time-scaled by s = T_slow/T_fast (V/s, A/s^2, J/s^3), so from
/// rest both arrive together. The hard limits are enforced by the envelope projection whatever
/// the working limits are.
///
/// Twist: (w, v) with v = p_dot - w x p, the velocity of the point at the base origin
/// (eq. 4.21, corrected), so J^-1 twist gives joint velocities for a spatial Jacobian.
///
/// Two scalars: `Plan` plans (limits, state, errors), `Pose` holds the poses (SE3<Pose> at the
/// API). For float and double both are the same type. On fixed point Plan = PlanFixed
/// (WideFixed<40>, SI limits fit) and Pose = LieFixed (Q28, the Lie core): the origin is
/// integrated in Plan and rounded to Pose only when emitted, the rotation increment phi is
/// computed in Plan and applied as exp(phi) R in Pose (its rounding carried to the next
/// cycle), the error log(R_t R^T) is taken in Pose and widened to Plan (docs/motion.md,
/// "Fixed point").

namespace lieact {

/// Bounds on the Euclidean norms of linear / angular velocity, acceleration and jerk
/// (m/s, m/s^2, m/s^3, rad/s, rad/s^2, rad/s^3); all must be finite and > 0.
template <typename S>
struct MotionLimits {
  S v_lin;
  S a_lin;
  S j_lin;
  S v_ang;
  S a_ang;
  S j_ang;
};

template <typename S>
struct MotionSample {
  SE3<S> pose;    ///< base_T_frame of the controlled frame after this cycle
  Twist<S> twist; ///< spatial twist (w, p_dot - w x p) at this sample
  bool reached;   ///< within reach_tolerance of a static target and held at rest
};

/// Why a checked construction or a checked call refused its input.
enum class MotionError : std::uint8_t {
  None = 0,
  NonPositiveLimit,   ///< a limit <= 0
  NonPositivePeriod,  ///< period <= 0
  NonFinite,          ///< NaN or infinite limit, period, pose, twist or override
  BadArgument,        ///< e.g. a speed override outside [0, 1]
};

/// Validation shared by the checked constructors.
template <typename S>
MotionError validate_limits(const MotionLimits<S>& l, S period_s) noexcept {
  using ST = ScalarTraits<S>;
  const S xs[7] = {l.v_lin, l.a_lin, l.j_lin, l.v_ang, l.a_ang, l.j_ang, period_s};
  for (const S x : xs) {
    if (!ST::isfinite(x)) return MotionError::NonFinite;
  }
  for (int k = 0; k < 6; ++k) {
    if (!(xs[k] > S(0))) return MotionError::NonPositiveLimit;
  }
  if (!(period_s > S(0))) return MotionError::NonPositivePeriod;
  return MotionError::None;
}

template <typename Plan, typename Pose = Plan>
class MotionGenerator {
 public:
  using Vec = Vec3<Plan>;
  using Limits1 = motion::AxisLimits<Plan>;

  /// Starts at rest at `start`, its target = start. Preconditions (unchecked): limits finite
  /// and > 0, period_s > 0, start finite; see create() for the checked form.
  MotionGenerator(const MotionLimits<Plan>& limits, Plan period_s, const SE3<Pose>& start) noexcept
      : lim_(limits), period_(period_s), pose_(start), target_(start),
        p_(start.translation().template cast<Plan>()), target_p_(p_) {
    set_sync(Plan(1), Plan(1));
  }

  /// Checked construction: refuses non-finite or non-positive limits and period, non-finite
  /// start poses, and (BadArgument) an angular velocity limit that turns more than 1 rad in
  /// one period (from 1 rad on, consecutive poses no longer tell the rotation's direction:
  /// at pi the twist from log(R' R^T) is ambiguous). On error the value is a valid generator
  /// with unit limits at the identity.
  static Result<MotionGenerator, MotionError> create(const MotionLimits<Plan>& limits, Plan period_s,
                                               const SE3<Pose>& start) noexcept {
    const MotionLimits<Plan> unit{Plan(1), Plan(1), Plan(1), Plan(1), Plan(1), Plan(1)};
    MotionError e = validate_limits(limits, period_s);
    if (e == MotionError::None && limits.v_ang * period_s > Plan(1)) e = MotionError::BadArgument;
    if (e == MotionError::None && !finite_pose(start)) e = MotionError::NonFinite;
    if (e != MotionError::None) return {MotionGenerator(unit, motion::lit<Plan>(0.001), SE3<Pose>()), e};
    return {MotionGenerator(limits, period_s, start), MotionError::None};
  }

  /// New global target (may change at every cycle). Re-plans from the current state, so
  /// velocity and acceleration stay continuous. A static target: equivalent to
  /// set_target(base_T_target, zero twist).
  void set_target(const SE3<Pose>& base_T_target) noexcept;
  /// Moving target with feed-forward: the target is at `base_T_target` now and moves with the
  /// constant spatial twist `target_twist` (w, v), v = velocity of the point at the base origin
  /// (the convention of MotionSample::twist); its origin moves at p_dot = v + w x p and its
  /// rotation as R(t) = exp(w t) R. The generator extrapolates the target with this twist
  /// every step (target() returns the extrapolated pose) until the next set_target, and plans
  /// the time-optimal jerk-limited rendezvous with the moving target, so a target whose origin
  /// velocity and angular velocity are constant and within the (overridden) velocity limits is
  /// tracked with zero steady-state error. Faster targets are followed at the velocity limit.
  /// No synchronisation of translation and rotation for moving targets; `reached` is false
  /// while the twist is non-zero. A zero twist is a static target.
  void set_target(const SE3<Pose>& base_T_target, const Twist<Pose>& target_twist) noexcept;
  MotionError set_target_checked(const SE3<Pose>& base_T_target, const Twist<Pose>& target_twist) noexcept {
    if (!finite_pose(base_T_target) || !target_twist.allFinite()) return MotionError::NonFinite;
    set_target(base_T_target, target_twist);
    return MotionError::None;
  }
  /// Checked form: refuses non-finite poses and keeps the previous target.
  MotionError set_target_checked(const SE3<Pose>& base_T_target) noexcept {
    if (!finite_pose(base_T_target)) return MotionError::NonFinite;
    set_target(base_T_target);
    return MotionError::None;
  }

  /// One control period: the next pose, its spatial twist and whether the target is reached.
  MotionSample<Pose> step() noexcept;

  /// Speed override k in [0, 1] (clamped): the working velocity limits become k V. The
  /// state is not touched, so velocity and acceleration stay continuous; a lowered limit is
  /// approached at the hard acceleration and jerk limits. k = 0 brings the frame to rest.
  void set_speed_override(Plan k) noexcept;
  MotionError set_speed_override_checked(Plan k) noexcept {
    if (!ScalarTraits<Plan>::isfinite(k)) return MotionError::NonFinite;
    if (k < Plan(0) || k > Plan(1)) return MotionError::BadArgument;
    set_speed_override(k);
    return MotionError::None;
  }
  Plan speed_override() const noexcept { return override_; }

  /// State injection: the pose, spatial twist (w, v_origin) and acceleration (alpha, p_ddot:
  /// angular acceleration and acceleration of the frame origin, base frame) the arm actually
  /// has. The next step continues from exactly this state. A state outside the limits is
  /// brought back at the hard jerk limit (jerk and acceleration bounds keep holding).
  void inject_state(const SE3<Pose>& pose, const Twist<Pose>& twist, const Twist<Pose>& accel) noexcept;

  /// Protective stop: from any state, come to rest as fast as the limits allow, jerk-limited.
  /// Latched until resume(); targets set meanwhile are kept for resume(). A moving target's
  /// velocity reference ends here: the target freezes at its current extrapolated pose (its
  /// twist becomes zero, also for moving targets set while stopping); set it again after
  /// resume().
  void protective_stop() noexcept {
    stopping_ = true;
    clear_target_velocity();
  }
  void resume() noexcept {
    stopping_ = false;
    held_ = false;
    set_sync_for_target();
  }
  bool stopping() const noexcept { return stopping_; }
  /// At rest (v = a = 0 exactly, held).
  bool at_rest() const noexcept { return held_; }

  const SE3<Pose>& pose() const noexcept { return pose_; }
  const SE3<Pose>& target() const noexcept { return target_; }
  /// Origin of the controlled frame and of the target in the planning scalar (Plan; pose()
  /// and target() round them to Pose).
  const Vec& origin() const noexcept { return p_; }
  const Vec& target_origin() const noexcept { return target_p_; }
  /// Spatial twist of the (moving) target, zero for a static target.
  Twist<Pose> target_twist() const noexcept {
    Twist<Pose> t;
    t.template head<3>() = u_ang_.template cast<Pose>();
    t.template tail<3>() = Vec(u_lin_ - cross(u_ang_, target_p_)).template cast<Pose>();
    return t;
  }
  /// True while the target moves (non-zero target twist).
  bool target_moving() const noexcept { return moving_; }
  /// Spatial twist (w, p_dot - w x p) of the current state.
  Twist<Pose> twist() const noexcept {
    Twist<Pose> t;
    t.template head<3>() = w_.template cast<Pose>();
    if constexpr (ScalarTraits<Plan>::bounded) {  // w = 0: w x p = 0 exactly, no products
      if (motion::all_zero(w_)) {
        t.template tail<3>() = v_.template cast<Pose>();
        return t;
      }
    }
    t.template tail<3>() = Vec(v_ - cross(w_, p_)).template cast<Pose>();
    return t;
  }
  /// (alpha, p_ddot) of the current state.
  Twist<Pose> acceleration() const noexcept {
    Twist<Pose> t;
    t.template head<3>() = alpha_.template cast<Pose>();
    t.template tail<3>() = a_.template cast<Pose>();
    return t;
  }
  /// The same in the planning scalar (w, p_dot, alpha, p_ddot; no rounding to Pose).
  const Vec& angular_velocity() const noexcept { return w_; }
  const Vec& origin_acceleration() const noexcept { return a_; }
  const Vec& angular_acceleration() const noexcept { return alpha_; }
  /// Velocity of the frame origin p_dot.
  const Vec& origin_velocity() const noexcept { return v_; }
  const MotionLimits<Plan>& limits() const noexcept { return lim_; }
  Plan period() const noexcept { return period_; }

  /// Reach tolerances: position 64 eps (1 + |p_target|_inf) metres, rotation 64 eps rad,
  /// at rest (see step()). eps of Plan for the position (integrated in Plan), of Pose for the
  /// rotation (held and compared in Pose).
  Plan reach_tolerance_lin() const noexcept {
    return motion::lit<Plan>(64.0) * ScalarTraits<Plan>::epsilon() *
           (Plan(1) + target_p_.cwiseAbs().maxCoeff());
  }
  Plan reach_tolerance_ang() const noexcept {
    if constexpr (kConstTolerances) return kTolAng;
    return motion::lit<Plan>(64.0) * static_cast<Plan>(ScalarTraits<Pose>::epsilon());
  }

  /// Rounding of the error vectors: below it an error's direction is not known
  /// (motion::on_line). Position 4 eps of the position scale (integrated in Plan), rotation 4
  /// eps of Pose.
  Plan noise_lin() const noexcept {
    return motion::lit<Plan>(4.0) * ScalarTraits<Plan>::epsilon() * (Plan(1) + target_p_.cwiseAbs().maxCoeff());
  }
  Plan noise_ang() const noexcept {
    if constexpr (kConstTolerances) return kNoiseAng;
    return motion::lit<Plan>(4.0) * static_cast<Plan>(ScalarTraits<Pose>::epsilon());
  }

  /// Bounded scalars: the products of constants in the tolerances above and in step() formed
  /// at compile time (the same values; at run time each was a Q40 product of two constants).
  static constexpr bool kConstTolerances = ScalarTraits<Plan>::bounded;
  static constexpr Plan kTolAng = motion::lit<Plan>(64.0) * static_cast<Plan>(ScalarTraits<Pose>::epsilon());
  static constexpr Plan kNoiseAng = motion::lit<Plan>(4.0) * static_cast<Plan>(ScalarTraits<Pose>::epsilon());
  static constexpr Plan kEps4 = motion::lit<Plan>(4.0) * ScalarTraits<Plan>::epsilon();
  static constexpr Plan kEps8 = motion::lit<Plan>(8.0) * ScalarTraits<Plan>::epsilon();
  static constexpr Plan kEps64 = motion::lit<Plan>(64.0) * ScalarTraits<Plan>::epsilon();

  /// Working (time-scaled, overridden) limits of translation and rotation this cycle
  /// (bounded scalars: the velocity bounds kept from when the override or the scales changed,
  /// the same quotients; a Q40 division each less per step).
  Limits1 working_lin() const noexcept {
    if constexpr (kKeepsWorking) return {kept_.v_lin_w, a_lin_w_, j_lin_w_};
    return {lim_.v_lin * override_ / s_lin_, a_lin_w_, j_lin_w_};
  }
  Limits1 working_ang() const noexcept {
    if constexpr (kKeepsWorking) return {kept_.v_ang_w, a_ang_w_, j_ang_w_};
    return {lim_.v_ang * override_ / s_ang_, a_ang_w_, j_ang_w_};
  }

 private:
  static bool finite_pose(const SE3<Pose>& x) noexcept {
    return x.rotation_matrix().allFinite() && x.translation().allFinite();
  }
  /// Bounded scalars keep the working limits (quotients of lim_, override_ and the scales,
  /// so the same values) while their inputs stay: a target set every cycle re-derives the
  /// same scales, four Q40 divisions each time (and working_lin/ang one each per step).
  static constexpr bool kKeepsWorking = ScalarTraits<Plan>::bounded;
  void set_sync(Plan s_lin, Plan s_ang) noexcept {
    if constexpr (kKeepsWorking) {
      if (kept_.sync_set && s_lin == s_lin_ && s_ang == s_ang_) return;
      kept_.sync_set = true;
    }
    s_lin_ = s_lin;
    s_ang_ = s_ang;
    a_lin_w_ = lim_.a_lin / (s_lin * s_lin);
    j_lin_w_ = lim_.j_lin / (s_lin * s_lin * s_lin);
    a_ang_w_ = lim_.a_ang / (s_ang * s_ang);
    j_ang_w_ = lim_.j_ang / (s_ang * s_ang * s_ang);
    if constexpr (kKeepsWorking) set_working_velocity();
  }
  void set_working_velocity() noexcept {
    if constexpr (kKeepsWorking) {
      kept_.v_lin_w = lim_.v_lin * override_ / s_lin_;
      kept_.v_ang_w = lim_.v_ang * override_ / s_ang_;
    }
  }
  /// What bounded scalars keep across cycles (kKeepsWorking; float and double: nothing, no
  /// storage).
  struct Kept {
    Plan v_lin_w{Plan(1)};  ///< working velocity bounds
    Plan v_ang_w{Plan(1)};
    bool sync_set{false};  ///< the working limits hold s_lin_, s_ang_
    /// The rest thresholds of step() for the product rest_kx = 8 eps X they were formed from
    /// (X changes with the target; the product takes a few values only).
    Plan rest_kx{Plan(-1)};
    Plan rest_tv{Plan(0)};
    Plan rest_ta{Plan(0)};
    Plan rest_tw{Plan(0)};
    Plan rest_tal{Plan(0)};
    motion::NormMemo<Plan> na_lin;  ///< safe_jerk's last |a + T j| of each part
    motion::NormMemo<Plan> na_ang;
  };
  struct NothingKept {};
  void set_sync_for_target() noexcept;
  /// Float and double (Plan = Pose): the error state described in the file comment, entered at
  /// the first step after the target or the state was set from outside; the step right
  /// after such a change integrates the poses (the errors are re-derived from them anyway
  /// if the target changes again, so a target set every cycle costs no conversions).
  /// Fixed point: the origin error is integrated exactly, the rotation error comes from
  /// the poses.
  static constexpr bool kErrorState = std::is_same_v<Plan, Pose>;
  /// The target or the state was set from outside: errors from the poses.
  void rebase_error() noexcept {
    e_lin_ = target_p_ - p_;
    err_cached_ = false;
    lines_next_ = false;
    if constexpr (kErrorState) {
      err_state_ = false;
      fresh_ = true;
    }
  }
  /// Float and double: the error state from the poses. e = p_target - p exactly as
  /// e_lin_ - e_carry_ (TwoSum: the rounding of the subtraction goes into the carry, so the
  /// emitted origin continues from p itself, not from p rounded at ulp(|p_target|)); the
  /// quaternions of the target, the pose (projecting its rounding drift, at most a few eps
  /// after the periodic re-orthonormalisation) and q_E = q_target q_pose^-1.
  [[gnu::noinline]] void enter_error_state() noexcept {  // (rare: out of the hot path)
    if constexpr (kErrorState) {
      e_lin_ = target_p_ - p_;
      const Vec bb = e_lin_ - target_p_;
      e_carry_ = -Vec(Vec(target_p_ - Vec(e_lin_ - bb)) + Vec(-p_ - bb));
      tp_carry_.setZero();
      q_t_ = target_.rotation().quaternion();
      q_p_ = pose_.rotation().quaternion();
      q_err_ = q_t_ * q_p_.conjugate();
      err_state_ = true;
      err_cached_ = false;
      lines_next_ = false;
    }
  }
  /// sum += x with the compensation carry (sum - carry is the exact sum to about eps^2).
  static void kahan_add(Vec& sum, Vec& carry, const Vec& x) noexcept {
    const Vec y = x - carry;
    const Vec t = sum + y;
    carry = (t - sum) - y;
    sum = t;
  }
  /// q (3 - |q|^2) / 2: first-order renormalisation (no square root; |q| within a few eps of
  /// 1 stays there).
  static Quaternion<Plan> renormalized(const Quaternion<Plan>& q) noexcept {
    const Plan k = motion::lit<Plan>(0.5) * (motion::lit<Plan>(3.0) - q.squared_norm());
    return Quaternion<Plan>::from_coeffs_unchecked(k * q.w(), k * q.x(), k * q.y(), k * q.z());
  }
  /// e_ang_ valid for this state (the quaternion's log, or the log of R_t R^T).
  void refresh_error() noexcept {
    if (err_cached_) return;
    if constexpr (kErrorState) {
      e_ang_ = err_state_ ? q_err_.log() : (target_.rotation() * pose_.rotation().inverse()).log();
    } else {
      e_ang_ = (target_.rotation() * pose_.rotation().inverse()).log().template cast<Plan>();
    }
    err_cached_ = true;
  }
  void clear_target_velocity() noexcept {
    u_lin_.setZero();
    u_ang_.setZero();
    moving_ = false;
  }
  bool sync_fits(const Vec& v, const Vec& a, const Vec& e, Plan d, const Limits1& l) const noexcept;

  MotionLimits<Plan> lim_;
  Limits1 hard_lin_{lim_.v_lin, lim_.a_lin, lim_.j_lin};  ///< (after lim_: initialised from it)
  Limits1 hard_ang_{lim_.v_ang, lim_.a_ang, lim_.j_ang};
  Plan period_;
  SE3<Pose> pose_;
  SE3<Pose> target_;
  Vec p_;         ///< origin (Plan; pose_.translation() is its rounding to Pose)
  Vec target_p_;  ///< target origin (Plan)
  Vec phi_carry_{zero_of<Vec>()};  ///< rounding of the last rotation increment to Pose (Pose != Plan)
  std::uint32_t cycles_{0};     ///< re-orthonormalisation counter (bounded Pose)
  Vec v_{zero_of<Vec>()};      ///< p_dot
  Vec a_{zero_of<Vec>()};      ///< p_ddot
  Vec w_{zero_of<Vec>()};      ///< angular velocity (base frame)
  Vec alpha_{zero_of<Vec>()};  ///< angular acceleration (base frame)
  /// Last period's jerks: float and double the jerks applied (they only order the per-axis
  /// law's evaluations); bounded scalars the law's own (desired) jerks, where its stop-surface
  /// search starts (motion::detail::stop_surface_jerk_warm: a jerk at an end of its interval
  /// starts the cold search, a projected one would not be at the end).
  Vec j_lin_{zero_of<Vec>()};
  Vec j_ang_{zero_of<Vec>()};
  motion::LawCache<Plan> law_lin_;  ///< the per-axis law's constants (static goal) of each part
  motion::LawCache<Plan> law_ang_;
  Plan override_{Plan(1)};
  Plan s_lin_{Plan(1)};
  Plan s_ang_{Plan(1)};
  Plan a_lin_w_{Plan(1)};
  Plan j_lin_w_{Plan(1)};
  Plan a_ang_w_{Plan(1)};
  Plan j_ang_w_{Plan(1)};
  [[no_unique_address]] std::conditional_t<kKeepsWorking, Kept, NothingKept> kept_{};
  Vec e_lin_{zero_of<Vec>()};  ///< target origin - origin (integrated state)
  Vec e_carry_{zero_of<Vec>()};  ///< compensation of e_lin_'s sum (floating point)
  Vec tp_carry_{zero_of<Vec>()};  ///< compensation of a moving target's origin (floating point)
  Vec e_ang_{zero_of<Vec>()};  ///< log(R_target R^T) (valid while err_cached_)
  Quaternion<Plan> q_err_{};   ///< unit quaternion of R_target R^T (error state)
  Quaternion<Plan> q_p_{};     ///< unit quaternion of the pose's rotation (error state)
  Quaternion<Plan> q_t_{};     ///< unit quaternion of the target's rotation (error state)
  bool err_state_{false};   ///< float/double: the errors are the integrated state
  bool fresh_{true};        ///< float/double: target or state set since the last step
  Vec u_lin_{zero_of<Vec>()};  ///< target origin velocity (feed-forward)
  Vec u_ang_{zero_of<Vec>()};  ///< target angular velocity (base frame)
  bool moving_{false};
  bool line_lin_{true};     ///< translation on its error's line at the last step (on_line)
  bool line_ang_{true};     ///< rotation likewise
  bool lines_next_lin_{false};  ///< on_line of the next step, found by set_sync_for_target
  bool lines_next_ang_{false};
  bool lines_next_{false};      ///< lines_next_* valid (static target, state and target unchanged)
  bool err_cached_{false};
  bool stopping_{false};
  bool held_{true};
};

template <typename Plan, typename Pose>
void MotionGenerator<Plan, Pose>::set_sync_for_target() noexcept {
  using motion::SRampProfile;
  if (moving_) {  // rendezvous with a moving target: each part as fast as it can
    err_cached_ = false;
    lines_next_ = false;
    set_sync(Plan(1), Plan(1));
    return;
  }
  // The error vectors are kept for the next step() (same pose and target): one rotation
  // log per cycle instead of two when the target changes every cycle.
  refresh_error();
  const Vec& e_lin = e_lin_;
  const Vec& e_ang = e_ang_;
  const Plan d_lin = motion::norm_of(e_lin);
  const Plan d_ang = motion::norm_of(e_ang);
  const Plan v_lin = lim_.v_lin * override_;
  const Plan v_ang = lim_.v_ang * override_;
  // Only a part on one line with its error (rest, a straight approach) is slowed: a target
  // that jitters every cycle would otherwise re-scale the limits of a part that is following
  // the jitter with its per-axis law (vector_axis.hpp) every cycle. Neither on its line: no
  // synchronisation, and no rest-to-rest plans to compute.
  // (A part with no distance to go has duration 0 and slows nothing.)
  const bool both = d_lin > Plan(0) && d_ang > Plan(0);
  const Vec zero = Vec::Zero();
  const bool line_lin = both && motion::on_line(e_lin, v_, a_, zero, hard_lin_, noise_lin(), line_lin_);
  const bool line_ang = both && motion::on_line(e_ang, w_, alpha_, zero, hard_ang_, noise_ang(), line_ang_);
  // The next step() asks the same (static target: u = 0; same errors, state and verdicts).
  lines_next_ = both;
  lines_next_lin_ = line_lin;
  lines_next_ang_ = line_ang;
  if (!(v_lin > Plan(0)) || !(v_ang > Plan(0)) || (!line_lin && !line_ang)) {
    set_sync(Plan(1), Plan(1));
    return;
  }
  const Plan t_lin = SRampProfile<Plan>::plan(d_lin, Limits1{v_lin, lim_.a_lin, lim_.j_lin}).duration();
  const Plan t_ang = SRampProfile<Plan>::plan(d_ang, Limits1{v_ang, lim_.a_ang, lim_.j_ang}).duration();
  Plan s_lin = Plan(1);
  Plan s_ang = Plan(1);
  if (t_lin > Plan(0) && t_ang > t_lin) s_lin = t_ang / t_lin;
  if (t_ang > Plan(0) && t_lin > t_ang) s_ang = t_lin / t_ang;
  // (fixed point: the working jerks keep their resolution, profiles.hpp)
  s_lin = motion::limit_sync_scale(s_lin, lim_.j_lin, period_);
  s_ang = motion::limit_sync_scale(s_ang, lim_.j_ang, period_);
  // Slowing a part down is only safe if its current state fits the slowed limits: inside
  // their envelope and able to stop within the remaining distance. Otherwise (a target
  // changed while moving fast) that part keeps its own limits and the arrival is not
  // synchronised for this target.
  if (!line_lin) s_lin = Plan(1);
  if (!line_ang) s_ang = Plan(1);
  if (s_lin > Plan(1) && !sync_fits(v_, a_, e_lin, d_lin, Limits1{v_lin / s_lin, lim_.a_lin / (s_lin * s_lin),
                                                         lim_.j_lin / (s_lin * s_lin * s_lin)})) {
    s_lin = Plan(1);
  }
  if (s_ang > Plan(1) && !sync_fits(w_, alpha_, e_ang, d_ang, Limits1{v_ang / s_ang, lim_.a_ang / (s_ang * s_ang),
                                                             lim_.j_ang / (s_ang * s_ang * s_ang)})) {
    s_ang = Plan(1);
  }
  set_sync(s_lin, s_ang);
}

template <typename Plan, typename Pose>
bool MotionGenerator<Plan, Pose>::sync_fits(const Vec& v, const Vec& a, const Vec& e, Plan d, const Limits1& l) const noexcept {
  if (!motion::in_envelope(v, a, l, period_, Plan(0))) return false;
  // Conservative: the stop distance as if all of |a| pushed along v, and v toward the goal.
  const Plan nv = motion::norm_of(v);
  const Plan na = motion::norm_of(a);
  if (!(motion::stop_displacement(nv, na, l.a, l.j) <= d)) return false;
  return !(nv > Plan(0)) || e.dot(v) >= Plan(0);
}

template <typename Plan, typename Pose>
void MotionGenerator<Plan, Pose>::set_target(const SE3<Pose>& base_T_target) noexcept {
  const bool same = !moving_ && base_T_target.translation() == target_.translation() &&
                    base_T_target.rotation_matrix() == target_.rotation_matrix();
  target_ = base_T_target;
  if (same) return;  // target_p_ keeps its Plan value (e.g. a frozen moving target)
  target_p_ = base_T_target.translation().template cast<Plan>();
  tp_carry_.setZero();
  clear_target_velocity();
  held_ = false;
  rebase_error();
  set_sync_for_target();
}

template <typename Plan, typename Pose>
void MotionGenerator<Plan, Pose>::set_target(const SE3<Pose>& base_T_target, const Twist<Pose>& target_twist) noexcept {
  if (stopping_ || target_twist.isZero(Pose(0))) {
    set_target(base_T_target);
    return;
  }
  target_ = base_T_target;
  target_p_ = base_T_target.translation().template cast<Plan>();
  tp_carry_.setZero();
  u_ang_ = target_twist.template head<3>().template cast<Plan>();
  u_lin_ = Vec(target_twist.template tail<3>().template cast<Plan>()) + cross(u_ang_, target_p_);
  moving_ = true;
  held_ = false;
  rebase_error();
  set_sync(Plan(1), Plan(1));
}

template <typename Plan, typename Pose>
void MotionGenerator<Plan, Pose>::set_speed_override(Plan k) noexcept {
  const Plan kk = motion::clamp_to(k, Plan(0), Plan(1));
  if (kk == override_) return;
  override_ = kk;
  if constexpr (kKeepsWorking) set_working_velocity();
  held_ = false;
  set_sync_for_target();
}

template <typename Plan, typename Pose>
void MotionGenerator<Plan, Pose>::inject_state(const SE3<Pose>& pose, const Twist<Pose>& twist,
                                         const Twist<Pose>& accel) noexcept {
  pose_ = pose;
  p_ = pose.translation().template cast<Plan>();
  phi_carry_.setZero();
  w_ = twist.template head<3>().template cast<Plan>();
  v_ = Vec(twist.template tail<3>().template cast<Plan>()) + cross(w_, p_);
  alpha_ = accel.template head<3>().template cast<Plan>();
  a_ = accel.template tail<3>().template cast<Plan>();
  held_ = false;
  rebase_error();
  set_sync_for_target();
}

template <typename Plan, typename Pose>
MotionSample<Pose> MotionGenerator<Plan, Pose>::step() noexcept {
  using namespace motion;
  const Plan T = period_;
  const Limits1& hard_lin = hard_lin_;
  const Limits1& hard_ang = hard_ang_;
  const AxisMode mode = stopping_ ? AxisMode::Stop : AxisMode::Track;
  if (held_) return {pose_, twist(), !stopping_};
  if constexpr (kErrorState) {
    const bool fresh = fresh_;
    fresh_ = false;
    if (!fresh && !err_state_) enter_error_state();
  }

  // Error vectors toward the target (spatial frame), cached by set_sync_for_target().
  refresh_error();
  err_cached_ = false;  // the pose (and a moving target) change below
  const Vec& e_lin = e_lin_;  // (both updated only after the law below)
  const Vec& e_ang = e_ang_;

  // Within the reach tolerance an axis settles with the stop law (no position feedback, so
  // rounding of absolute poses cannot make it dither); override 0 brings both to rest.
  const Plan xs = Plan(1) + target_p_.cwiseAbs().maxCoeff();  // (static target: the same below)
  const Plan tol_p = kConstTolerances ? kEps64 * xs : lit<Plan>(64.0) * ScalarTraits<Plan>::epsilon() * xs;
  const Plan tol_r = reach_tolerance_ang();
  const bool still = stopping_ || !(override_ > Plan(0));
  const AxisMode mode_lin = (still || norm_le(e_lin, tol_p)) ? AxisMode::Stop : mode;
  const AxisMode mode_ang = (still || norm_le(e_ang, tol_r)) ? AxisMode::Stop : mode;
  // A stop (protective, or override 0) uses the hard limits: as fast as they allow.
  const Limits1 wl = still ? hard_lin : working_lin();
  const Limits1 wa = still ? hard_ang : working_ang();

  // Feed-forward of the target velocity (zero for static targets and for stops to rest).
  const Vec zero = Vec::Zero();
  const Vec& u_lin = still ? zero : u_lin_;
  const Vec& u_ang = still ? zero : u_ang_;
  // Which law each part runs (vector_axis.hpp, on_line): along/cross-track while the part's
  // state is on its error's line, per axis otherwise; with hysteresis (line_lin_, line_ang_).
  if (lines_next_) {
    line_lin_ = lines_next_lin_;
    line_ang_ = lines_next_ang_;
    lines_next_ = false;
  } else {
    line_lin_ = motion::on_line(e_lin, v_, a_, u_lin, hard_lin, kConstTolerances ? kEps4 * xs : noise_lin(), line_lin_);
    line_ang_ = motion::on_line(e_ang, w_, alpha_, u_ang, hard_ang, noise_ang(), line_ang_);
  }
  const Vec jd_lin = desired_jerk(e_lin, v_, a_, u_lin, wl, T, mode_lin, line_lin_, &j_lin_, &law_lin_);
  const Vec jd_ang = desired_jerk(e_ang, w_, alpha_, u_ang, wa, T, mode_ang, line_ang_, &j_ang_, &law_ang_);
  motion::NormMemo<Plan>* memo_lin = nullptr;  // (bounded scalars: kept_'s norms)
  motion::NormMemo<Plan>* memo_ang = nullptr;
  if constexpr (kKeepsWorking) {
    memo_lin = &kept_.na_lin;
    memo_ang = &kept_.na_ang;
  }
  const Vec j_lin = safe_jerk(v_, a_, jd_lin, hard_lin, T, memo_lin);
  const Vec j_ang = safe_jerk(w_, alpha_, jd_ang, hard_ang, T, memo_ang);
  if constexpr (ScalarTraits<Plan>::bounded) {  // where the law's search starts (its own jerks)
    j_lin_ = jd_lin;
    j_ang_ = jd_ang;
  } else {
    j_lin_ = j_lin;
    j_ang_ = j_ang;
  }

  Vec dp;
  Vec phi;
  if constexpr (ScalarTraits<Plan>::bounded) {
    // The same values: T/6 once, the halvings as shifts, and a part (or an axis) at rest with
    // no jerk (every product 0) not integrated.
    const Plan st = lit<Plan>(1.0 / 6.0) * T;
    const Plan ht = motion::detail::half_of(T);
    const auto integrate = [&](Vec& x1, Vec& x2, const Vec& j, Vec& d) {
      if (all_zero(x1) && all_zero(x2) && all_zero(j)) {
        d.setZero();
        return;
      }
      for (int i = 0; i < 3; ++i) {
        if (x1(i) == Plan(0) && x2(i) == Plan(0) && j(i) == Plan(0)) {  // (an axis at rest: the same zeros)
          d(i) = Plan(0);
          continue;
        }
        using motion::detail::mul_period;
        d(i) = mul_period(T, x1(i) + mul_period(T, motion::detail::half_of(x2(i)) + mul_period(st, j(i))));
        x1(i) = x1(i) + mul_period(T, x2(i) + mul_period(ht, j(i)));
        x2(i) = x2(i) + mul_period(T, j(i));
      }
    };
    integrate(v_, a_, j_lin, dp);
    integrate(w_, alpha_, j_ang, phi);
  } else {
    const Plan h = lit<Plan>(0.5);
    const Plan sixth = lit<Plan>(1.0 / 6.0);
    dp = T * (v_ + T * (h * a_ + sixth * T * j_lin));
    phi = T * (w_ + T * (h * alpha_ + sixth * T * j_ang));
    v_ = v_ + T * (a_ + h * T * j_lin);
    a_ = a_ + T * j_lin;
    w_ = w_ + T * (alpha_ + h * T * j_ang);
    alpha_ = alpha_ + T * j_ang;
  }
  if constexpr (kErrorState) {
    if (!err_state_) {
      // The step after a new target or state: the poses integrated as the increments
      // (R' = exp(phi) R, as fast as before the error state existed), the errors re-derived
      // next cycle. Entering the error state projects R's rounding drift away (quaternion
      // of R), a step in the emitted rotation: a Newton-Schulz step every 64 such cycles in
      // a row keeps it at a few eps (a longer drift shows in third differences).
      p_ = p_ + dp;
      if (moving_) target_p_ = target_p_ + T * u_lin_;
      e_lin_ = target_p_ - p_;
      // (A rotation at rest, phi = 0 exactly, keeps R: no exp.)
      SO3<Pose> r = motion::all_zero(phi) ? pose_.rotation() : SO3<Pose>(SO3<Pose>::exp(phi) * pose_.rotation());
      if ((++cycles_ & 63u) == 0u) r = r.reorthonormalized();
      pose_ = SE3<Pose>(r, p_);
      if (moving_) {
        target_ = SE3<Pose>(SO3<Pose>::exp(Vec(T * u_ang_)) * target_.rotation(), target_p_);
        return {pose_, twist(), false};
      }
    } else {
      // e' = e + T u - dp and a moving target's origin advances by T u, both sums
      // compensated (Kahan: e_lin_ - e_carry_ and target_p_ - tp_carry_ are the values to
      // about eps^2), so the emitted origin (p_target - e) + (e_carry - tp_carry) is as fine
      // as ulp(p) although e is held at ulp(|e|) (a long motion starts with |e| >> |p|) and
      // a far moving target at ulp(|p_target|), and the target's extrapolation has no
      // rounding bias for the feed-forward to miss.
      const Vec de = moving_ ? Vec(T * u_lin_ - dp) : Vec(-dp);
      if (moving_) kahan_add(target_p_, tp_carry_, Vec(T * u_lin_));
      kahan_add(e_lin_, e_carry_, de);
      p_ = Vec(target_p_ - e_lin_) + Vec(e_carry_ - tp_carry_);
      // E' = exp(phi_t) E exp(-phi), R_t' = exp(phi_t) R_t; the emitted rotation
      // E'^-1 R_t' = exp(phi) R, the matrix of a unit quaternion.
      Quaternion<Plan> q = motion::all_zero(phi) ? q_err_ : Quaternion<Plan>(q_err_ * Quaternion<Plan>::exp(-phi));
      if (moving_) {
        const Quaternion<Plan> qt = Quaternion<Plan>::exp(Vec(T * u_ang_));
        q = qt * q;
        q_t_ = renormalized(qt * q_t_);
        target_ = SE3<Pose>(SO3<Pose>::from_quaternion(q_t_), target_p_);
      }
      q_err_ = renormalized(q);
      q_p_ = q_err_.conjugate() * q_t_;
      pose_ = SE3<Pose>(SO3<Pose>::from_quaternion(q_p_), p_);
      if (moving_) return {pose_, twist(), false};
    }
  } else {
    // Fixed point: e' = e + T u - dp exactly, the emitted origin p_target - e.
    if (moving_) target_p_ = target_p_ + T * u_lin_;
    e_lin_ = e_lin_ + (moving_ ? Vec(T * u_lin_ - dp) : Vec(-dp));
    p_ = target_p_ - e_lin_;
    // phi rounded to Pose with the rounding carried to the next cycle (the integral of the
    // applied increments stays within 1/2 LSB of Pose of the model's); periodic Newton-Schulz
    // re-orthonormalisation against the drift of the composed rotation in Pose.
    const Vec phi_s = phi + phi_carry_;
    const Vec3<Pose> phi_p = phi_s.template cast<Pose>();
    phi_carry_ = phi_s - phi_p.template cast<Plan>();
    SO3<Pose> r = motion::all_zero(phi_p) ? pose_.rotation() : SO3<Pose>(SO3<Pose>::exp(phi_p) * pose_.rotation());
    if ((++cycles_ & 63u) == 0u) r = r.reorthonormalized();
    pose_ = SE3<Pose>(r, p_.template cast<Pose>());
    if (moving_) {
      const Vec phi_t = T * u_ang_;
      target_ = SE3<Pose>(SO3<Pose>::exp(phi_t.template cast<Pose>()) * target_.rotation(), target_p_.template cast<Pose>());
      return {pose_, twist(), false};
    }
  }

  // Rest: |v| <= 8 eps X / T, |a| <= 8 eps X / T^2 (X = 1 + |p_target|_inf for translation,
  // 4 for rotation): holding (v = a = 0) then changes the finite differences of the emitted
  // poses by no more than the rounding of those differences themselves.
  const Plan k = kConstTolerances ? kEps8 : lit<Plan>(8.0) * ScalarTraits<Plan>::epsilon();
  bool rest = false;
  if constexpr (ScalarTraits<Plan>::bounded) {  // the same thresholds, divided when k X changes
    const Plan kx = k * xs;
    Kept& c = kept_;
    if (!(kx == c.rest_kx)) {
      c.rest_kx = kx;
      c.rest_tv = kx / T;
      c.rest_ta = c.rest_tv / T;
      c.rest_tw = lit<Plan>(4.0) * k / T;
      c.rest_tal = c.rest_tw / T;
    }
    rest = norm_le(v_, c.rest_tv) && norm_le(a_, c.rest_ta) && norm_le(w_, c.rest_tw) && norm_le(alpha_, c.rest_tal);
  } else {
    const Plan tv = k * xs / T;
    const Plan ta = tv / T;
    const Plan tw = lit<Plan>(4.0) * k / T;
    const Plan tal = tw / T;
    rest = norm_le(v_, tv) && norm_le(a_, ta) && norm_le(w_, tw) && norm_le(alpha_, tal);
  }
  bool reached = false;
  if (rest) {
    if (stopping_) {
      held_ = true;
    } else if (override_ > Plan(0)) {
      refresh_error();
      reached = norm_le(e_lin_, tol_p) && norm_le(e_ang_, tol_r);
      held_ = reached;
    }
    if (held_) {
      v_.setZero();
      a_.setZero();
      w_.setZero();
      alpha_.setZero();
    }
  }
  return {pose_, twist(), reached};
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class MotionGenerator<double>;
extern template class MotionGenerator<float>;
#endif

}  // namespace lieact
