#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/motion/profiles.hpp>
#include <lieact/motion/sramp.hpp>
#include <lieact/motion/vector_axis.hpp>

/// The SE(3) motion generator for freely moving Cartesian targets (thesis 4.1.1-4.1.2 with
/// ERRATA 4.17, 4.20, 4.21, 4.29, 4.5).
///
/// Decoupled representation (ERRATA 4.21): the controlled frame's origin p moves on a straight
/// line toward the target origin, its rotation along the geodesic toward the target rotation,
/// each as a 3-D jerk-limited axis (vector_axis.hpp). Rotation is a triple integrator on the
/// accumulated spatial rotation vector: each cycle the increment phi = w T + alpha T^2/2 +
/// j T^3/6 is applied as R' = exp(phi) R (a spatial increment, ERRATA 4.5), so the angular
/// velocity from consecutive poses, log(R' R^T)/T, is exactly the mean of the model's w over
/// the period and the limits hold for the emitted poses. The rotation error is the spatial
/// vector log(R_target R^T) (geodesic, accurate near pi; replaces eq. 4.17/4.20).
///
/// Synchronisation (eq. 4.21, c = min(c_R, c_T), done in time): when the target changes, the
/// time-optimal rest-to-rest durations T_lin, T_ang of both distances are computed; the faster
/// part runs with its limits time-scaled by s = T_slow/T_fast (V/s, A/s^2, J/s^3), so from
/// rest both arrive together. The hard limits are enforced by the envelope projection whatever
/// the working limits are.
///
/// Twist: (w, v) with v = p_dot - w x p, the velocity of the point at the base origin
/// (ERRATA 4.21), so J^-1 twist gives joint velocities for a spatial Jacobian.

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

template <class T>
struct [[nodiscard]] MotionChecked {
  T value;
  MotionError error;
  constexpr bool ok() const noexcept { return error == MotionError::None; }
  constexpr explicit operator bool() const noexcept { return ok(); }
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

template <typename S>
class MotionGenerator {
 public:
  using Vec = Vec3<S>;
  using Limits1 = motion::AxisLimits<S>;

  /// Starts at rest at `start`, its target = start. Preconditions (unchecked): limits finite
  /// and > 0, period_s > 0, start finite; see create() for the checked form.
  MotionGenerator(const MotionLimits<S>& limits, S period_s, const SE3<S>& start) noexcept
      : lim_(limits), period_(period_s), pose_(start), target_(start) {
    set_sync(S(1), S(1));
  }

  /// Checked construction: refuses non-finite or non-positive limits and period, non-finite
  /// start poses; on error the value is a valid generator with unit limits at the identity.
  static MotionChecked<MotionGenerator> create(const MotionLimits<S>& limits, S period_s,
                                               const SE3<S>& start) noexcept {
    const MotionLimits<S> unit{S(1), S(1), S(1), S(1), S(1), S(1)};
    MotionError e = validate_limits(limits, period_s);
    if (e == MotionError::None && !finite_pose(start)) e = MotionError::NonFinite;
    if (e != MotionError::None) return {MotionGenerator(unit, motion::lit<S>(0.001), SE3<S>()), e};
    return {MotionGenerator(limits, period_s, start), MotionError::None};
  }

  /// New global target (may change at every cycle). Re-plans from the current state, so
  /// velocity and acceleration stay continuous. A static target: equivalent to
  /// set_target(base_T_target, zero twist).
  void set_target(const SE3<S>& base_T_target) noexcept;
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
  void set_target(const SE3<S>& base_T_target, const Twist<S>& target_twist) noexcept;
  MotionError set_target_checked(const SE3<S>& base_T_target, const Twist<S>& target_twist) noexcept {
    if (!finite_pose(base_T_target) || !target_twist.allFinite()) return MotionError::NonFinite;
    set_target(base_T_target, target_twist);
    return MotionError::None;
  }
  /// Checked form: refuses non-finite poses and keeps the previous target.
  MotionError set_target_checked(const SE3<S>& base_T_target) noexcept {
    if (!finite_pose(base_T_target)) return MotionError::NonFinite;
    set_target(base_T_target);
    return MotionError::None;
  }

  /// One control period: the next pose, its spatial twist and whether the target is reached.
  MotionSample<S> step() noexcept;

  /// Speed override k in [0, 1] (clamped): the working velocity limits become k V. The
  /// state is not touched, so velocity and acceleration stay continuous; a lowered limit is
  /// approached at the hard acceleration and jerk limits. k = 0 brings the frame to rest.
  void set_speed_override(S k) noexcept;
  MotionError set_speed_override_checked(S k) noexcept {
    if (!ScalarTraits<S>::isfinite(k)) return MotionError::NonFinite;
    if (k < S(0) || k > S(1)) return MotionError::BadArgument;
    set_speed_override(k);
    return MotionError::None;
  }
  S speed_override() const noexcept { return override_; }

  /// State injection: the pose, spatial twist (w, v_origin) and acceleration (alpha, p_ddot:
  /// angular acceleration and acceleration of the frame origin, base frame) the arm actually
  /// has. The next step continues from exactly this state. A state outside the limits is
  /// brought back at the hard jerk limit (jerk and acceleration bounds keep holding).
  void inject_state(const SE3<S>& pose, const Twist<S>& twist, const Twist<S>& accel) noexcept;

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

  const SE3<S>& pose() const noexcept { return pose_; }
  const SE3<S>& target() const noexcept { return target_; }
  /// Spatial twist of the (moving) target, zero for a static target.
  Twist<S> target_twist() const noexcept {
    Twist<S> t;
    t.template head<3>() = u_ang_;
    t.template tail<3>() = u_lin_ - cross(u_ang_, target_.translation());
    return t;
  }
  /// True while the target moves (non-zero target twist).
  bool target_moving() const noexcept { return moving_; }
  /// Spatial twist (w, p_dot - w x p) of the current state.
  Twist<S> twist() const noexcept {
    Twist<S> t;
    t.template head<3>() = w_;
    t.template tail<3>() = v_ - cross(w_, pose_.translation());
    return t;
  }
  /// (alpha, p_ddot) of the current state.
  Twist<S> acceleration() const noexcept {
    Twist<S> t;
    t.template head<3>() = alpha_;
    t.template tail<3>() = a_;
    return t;
  }
  /// Velocity of the frame origin p_dot.
  const Vec& origin_velocity() const noexcept { return v_; }
  const MotionLimits<S>& limits() const noexcept { return lim_; }
  S period() const noexcept { return period_; }

  /// Reach tolerances: position 64 eps (1 + |p_target|_inf) metres, rotation 64 eps rad,
  /// at rest (see step()).
  S reach_tolerance_lin() const noexcept {
    return motion::lit<S>(64.0) * ScalarTraits<S>::epsilon() *
           (S(1) + target_.translation().cwiseAbs().maxCoeff());
  }
  S reach_tolerance_ang() const noexcept {
    return motion::lit<S>(64.0) * ScalarTraits<S>::epsilon();
  }

  /// Working (time-scaled, overridden) limits of translation and rotation this cycle.
  Limits1 working_lin() const noexcept { return {lim_.v_lin * override_ / s_lin_, a_lin_w_, j_lin_w_}; }
  Limits1 working_ang() const noexcept { return {lim_.v_ang * override_ / s_ang_, a_ang_w_, j_ang_w_}; }

 private:
  static bool finite_pose(const SE3<S>& x) noexcept {
    return x.rotation_matrix().allFinite() && x.translation().allFinite();
  }
  void set_sync(S s_lin, S s_ang) noexcept {
    s_lin_ = s_lin;
    s_ang_ = s_ang;
    a_lin_w_ = lim_.a_lin / (s_lin * s_lin);
    j_lin_w_ = lim_.j_lin / (s_lin * s_lin * s_lin);
    a_ang_w_ = lim_.a_ang / (s_ang * s_ang);
    j_ang_w_ = lim_.j_ang / (s_ang * s_ang * s_ang);
  }
  void set_sync_for_target() noexcept;
  void clear_target_velocity() noexcept {
    u_lin_.setZero();
    u_ang_.setZero();
    moving_ = false;
  }
  bool sync_fits(const Vec& v, const Vec& a, const Vec& e, S d, const Limits1& l) const noexcept;

  MotionLimits<S> lim_;
  S period_;
  SE3<S> pose_;
  SE3<S> target_;
  Vec v_{Vec::Zero()};      ///< p_dot
  Vec a_{Vec::Zero()};      ///< p_ddot
  Vec w_{Vec::Zero()};      ///< angular velocity (base frame)
  Vec alpha_{Vec::Zero()};  ///< angular acceleration (base frame)
  S override_{S(1)};
  S s_lin_{S(1)};
  S s_ang_{S(1)};
  S a_lin_w_{S(1)};
  S j_lin_w_{S(1)};
  S a_ang_w_{S(1)};
  S j_ang_w_{S(1)};
  Vec e_lin_{Vec::Zero()};  ///< target origin - origin (valid while err_cached_)
  Vec e_ang_{Vec::Zero()};  ///< log(R_target R^T) (valid while err_cached_)
  Vec u_lin_{Vec::Zero()};  ///< target origin velocity (feed-forward)
  Vec u_ang_{Vec::Zero()};  ///< target angular velocity (base frame)
  bool moving_{false};
  bool err_cached_{false};
  bool stopping_{false};
  bool held_{true};
};

template <typename S>
void MotionGenerator<S>::set_sync_for_target() noexcept {
  using motion::SRampProfile;
  if (moving_) {  // rendezvous with a moving target: each part as fast as it can
    err_cached_ = false;
    set_sync(S(1), S(1));
    return;
  }
  // The error vectors are kept for the next step() (same pose and target): one SO(3) log
  // per cycle instead of two when the target changes every cycle.
  e_lin_ = target_.translation() - pose_.translation();
  e_ang_ = (target_.rotation() * pose_.rotation().inverse()).log();
  err_cached_ = true;
  const Vec& e_lin = e_lin_;
  const Vec& e_ang = e_ang_;
  const S d_lin = ScalarTraits<S>::sqrt(e_lin.squaredNorm());
  const S d_ang = ScalarTraits<S>::sqrt(e_ang.squaredNorm());
  const S v_lin = lim_.v_lin * override_;
  const S v_ang = lim_.v_ang * override_;
  if (!(v_lin > S(0)) || !(v_ang > S(0))) {
    set_sync(S(1), S(1));
    return;
  }
  const S t_lin = SRampProfile<S>::plan(d_lin, Limits1{v_lin, lim_.a_lin, lim_.j_lin}).duration();
  const S t_ang = SRampProfile<S>::plan(d_ang, Limits1{v_ang, lim_.a_ang, lim_.j_ang}).duration();
  S s_lin = S(1);
  S s_ang = S(1);
  if (t_lin > S(0) && t_ang > t_lin) s_lin = t_ang / t_lin;
  if (t_ang > S(0) && t_lin > t_ang) s_ang = t_lin / t_ang;
  // Slowing a part down is only safe if its current state fits the slowed limits: inside
  // their envelope and able to stop within the remaining distance. Otherwise (a target
  // changed while moving fast) that part keeps its own limits and the arrival is not
  // synchronised for this target.
  if (s_lin > S(1) && !sync_fits(v_, a_, e_lin, d_lin, Limits1{v_lin / s_lin, lim_.a_lin / (s_lin * s_lin),
                                                         lim_.j_lin / (s_lin * s_lin * s_lin)})) {
    s_lin = S(1);
  }
  if (s_ang > S(1) && !sync_fits(w_, alpha_, e_ang, d_ang, Limits1{v_ang / s_ang, lim_.a_ang / (s_ang * s_ang),
                                                             lim_.j_ang / (s_ang * s_ang * s_ang)})) {
    s_ang = S(1);
  }
  set_sync(s_lin, s_ang);
}

template <typename S>
bool MotionGenerator<S>::sync_fits(const Vec& v, const Vec& a, const Vec& e, S d, const Limits1& l) const noexcept {
  if (!motion::in_envelope(v, a, l, period_, S(0))) return false;
  // Conservative: the stop distance as if all of |a| pushed along v, and v toward the goal.
  const S nv = ScalarTraits<S>::sqrt(v.squaredNorm());
  const S na = ScalarTraits<S>::sqrt(a.squaredNorm());
  if (!(motion::stop_displacement(nv, na, l.a, l.j) <= d)) return false;
  return !(nv > S(0)) || e.dot(v) >= S(0);
}

template <typename S>
void MotionGenerator<S>::set_target(const SE3<S>& base_T_target) noexcept {
  const bool same = !moving_ && base_T_target.translation() == target_.translation() &&
                    base_T_target.rotation_matrix() == target_.rotation_matrix();
  target_ = base_T_target;
  if (same) return;
  clear_target_velocity();
  held_ = false;
  set_sync_for_target();
}

template <typename S>
void MotionGenerator<S>::set_target(const SE3<S>& base_T_target, const Twist<S>& target_twist) noexcept {
  if (stopping_ || target_twist.isZero(S(0))) {
    set_target(base_T_target);
    return;
  }
  target_ = base_T_target;
  u_ang_ = target_twist.template head<3>();
  u_lin_ = target_twist.template tail<3>() + cross(u_ang_, base_T_target.translation());
  moving_ = true;
  held_ = false;
  err_cached_ = false;
  set_sync(S(1), S(1));
}

template <typename S>
void MotionGenerator<S>::set_speed_override(S k) noexcept {
  const S kk = motion::clamp_to(k, S(0), S(1));
  if (kk == override_) return;
  override_ = kk;
  held_ = false;
  set_sync_for_target();
}

template <typename S>
void MotionGenerator<S>::inject_state(const SE3<S>& pose, const Twist<S>& twist,
                                      const Twist<S>& accel) noexcept {
  pose_ = pose;
  w_ = twist.template head<3>();
  v_ = twist.template tail<3>() + cross(w_, pose.translation());
  alpha_ = accel.template head<3>();
  a_ = accel.template tail<3>();
  held_ = false;
  set_sync_for_target();
}

template <typename S>
MotionSample<S> MotionGenerator<S>::step() noexcept {
  using namespace motion;
  const S T = period_;
  const Limits1 hard_lin{lim_.v_lin, lim_.a_lin, lim_.j_lin};
  const Limits1 hard_ang{lim_.v_ang, lim_.a_ang, lim_.j_ang};
  const AxisMode mode = stopping_ ? AxisMode::Stop : AxisMode::Track;
  if (held_) return {pose_, twist(), !stopping_};

  // Error vectors toward the target (spatial frame), cached by set_sync_for_target().
  if (!err_cached_) {
    e_lin_ = target_.translation() - pose_.translation();
    e_ang_ = (target_.rotation() * pose_.rotation().inverse()).log();
  }
  err_cached_ = false;  // the pose (and a moving target) change below
  const Vec& e_lin = e_lin_;
  const Vec& e_ang = e_ang_;

  // Within the reach tolerance an axis settles with the stop law (no position feedback, so
  // rounding of absolute poses cannot make it dither); override 0 brings both to rest.
  const S tol_p = reach_tolerance_lin();
  const S tol_r = reach_tolerance_ang();
  const bool still = stopping_ || !(override_ > S(0));
  const AxisMode mode_lin = (still || e_lin.squaredNorm() <= tol_p * tol_p) ? AxisMode::Stop : mode;
  const AxisMode mode_ang = (still || e_ang.squaredNorm() <= tol_r * tol_r) ? AxisMode::Stop : mode;
  // A stop (protective, or override 0) uses the hard limits: as fast as they allow.
  const Limits1 wl = still ? hard_lin : working_lin();
  const Limits1 wa = still ? hard_ang : working_ang();

  // Feed-forward of the target velocity (zero for static targets and for stops to rest).
  const Vec zero = Vec::Zero();
  const Vec& u_lin = still ? zero : u_lin_;
  const Vec& u_ang = still ? zero : u_ang_;
  const Vec jd_lin = desired_jerk(e_lin, v_, a_, u_lin, wl, T, mode_lin);
  const Vec jd_ang = desired_jerk(e_ang, w_, alpha_, u_ang, wa, T, mode_ang);
  const Vec j_lin = safe_jerk(v_, a_, jd_lin, hard_lin, T);
  const Vec j_ang = safe_jerk(w_, alpha_, jd_ang, hard_ang, T);

  const S h = lit<S>(0.5);
  const S sixth = lit<S>(1.0 / 6.0);
  const Vec dp = T * (v_ + T * (h * a_ + sixth * T * j_lin));
  const Vec phi = T * (w_ + T * (h * alpha_ + sixth * T * j_ang));
  v_ = v_ + T * (a_ + h * T * j_lin);
  a_ = a_ + T * j_lin;
  w_ = w_ + T * (alpha_ + h * T * j_ang);
  alpha_ = alpha_ + T * j_ang;
  pose_ = SE3<S>(SO3<S>::exp(phi) * pose_.rotation(), Vec(pose_.translation() + dp));
  if (moving_) {  // extrapolate the moving target by one period (same integrator form)
    const Vec phi_t = T * u_ang_;
    target_ = SE3<S>(SO3<S>::exp(phi_t) * target_.rotation(), Vec(target_.translation() + T * u_lin_));
    return {pose_, twist(), false};
  }

  // Rest: |v| <= 8 eps X / T, |a| <= 8 eps X / T^2 (X = 1 + |p_target|_inf for translation,
  // 4 for rotation): holding (v = a = 0) then changes the finite differences of the emitted
  // poses by no more than the rounding of those differences themselves.
  const S k = lit<S>(8.0) * ScalarTraits<S>::epsilon();
  const S xs = S(1) + target_.translation().cwiseAbs().maxCoeff();
  const S tv = k * xs / T;
  const S ta = tv / T;
  const S tw = lit<S>(4.0) * k / T;
  const S tal = tw / T;
  const bool rest = v_.squaredNorm() <= tv * tv && a_.squaredNorm() <= ta * ta &&
                    w_.squaredNorm() <= tw * tw && alpha_.squaredNorm() <= tal * tal;
  bool reached = false;
  if (rest) {
    if (stopping_) {
      held_ = true;
    } else if (override_ > S(0)) {
      const S el = (target_.translation() - pose_.translation()).squaredNorm();
      const S ea = (target_.rotation() * pose_.rotation().inverse()).log().squaredNorm();
      reached = el <= tol_p * tol_p && ea <= tol_r * tol_r;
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
