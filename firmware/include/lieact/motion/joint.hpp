#pragma once
#include <lieact/config.hpp>
#include <lieact/motion/generator.hpp>
#include <lieact/motion/profiles.hpp>
#include <lieact/motion/sramp.hpp>

#include <array>

/// Joint-space mode (thesis 4.1.3, the debug path: jogging joints directly) with the same
/// online jerk-limited law per joint. Each joint i has its own limits (rad/s, rad/s^2,
/// rad/s^3 or m/s... for prismatic joints); on a target change all joints are synchronised to
/// the slowest one by time-scaling their working limits (V/s, A/s^2, J/s^3 with
/// s = T_slowest / T_i), the per-joint hard limits always hold (the 1-D envelope of
/// sramp.hpp). Speed override, state injection and protective stop as in MotionGenerator.

namespace lieact {

/// Fixed-size per-joint storage.
template <typename T, int N>
using JointArray = std::array<T, static_cast<std::size_t>(N)>;

template <typename S, int N>
struct JointSample {
  Eigen::Matrix<S, N, 1> q;
  Eigen::Matrix<S, N, 1> qd;
  bool reached;
};

template <typename S, int N>
class JointMotionGenerator {
 public:
  using VecN = Eigen::Matrix<S, N, 1>;
  using Limits1 = motion::AxisLimits<S>;

  /// Starts at rest at q0. Preconditions (unchecked): limits finite and > 0, period > 0.
  JointMotionGenerator(const JointArray<Limits1, N>& limits, S period_s, const VecN& q0) noexcept
      : lim_(limits), period_(period_s), target_(q0) {
    for (int i = 0; i < N; ++i) {
      x_[static_cast<std::size_t>(i)] = {q0(i), S(0), S(0)};
      scale_[static_cast<std::size_t>(i)] = S(1);
    }
  }

  static Result<JointMotionGenerator, MotionError> create(const JointArray<Limits1, N>& limits,
                                                    S period_s, const VecN& q0) noexcept {
    using ST = ScalarTraits<S>;
    MotionError e = MotionError::None;
    if (!ST::isfinite(period_s) || !q0.allFinite()) e = MotionError::NonFinite;
    for (const Limits1& l : limits) {
      if (!ST::isfinite(l.v) || !ST::isfinite(l.a) || !ST::isfinite(l.j)) e = MotionError::NonFinite;
      else if (e == MotionError::None && !(l.v > S(0) && l.a > S(0) && l.j > S(0)))
        e = MotionError::NonPositiveLimit;
    }
    if (e == MotionError::None && !(period_s > S(0))) e = MotionError::NonPositivePeriod;
    if (e != MotionError::None) {
      JointArray<Limits1, N> unit;
      unit.fill(Limits1{S(1), S(1), S(1)});
      return {JointMotionGenerator(unit, motion::lit<S>(0.001), VecN::Zero()), e};
    }
    return {JointMotionGenerator(limits, period_s, q0), MotionError::None};
  }

  void set_target(const VecN& q_target) noexcept {
    if (!moving_ && q_target == target_) return;
    target_ = q_target;
    target_vel_.setZero();
    moving_ = false;
    held_ = false;
    resync();
  }
  /// Moving joint target with feed-forward: at q_target now, moving at the constant joint
  /// velocity qd_target (extrapolated every step until the next set_target); each joint plans
  /// the jerk-limited rendezvous with its moving target (sramp.hpp, choose_jerk), so constant
  /// velocities within the limits are tracked with zero steady-state error. No
  /// synchronisation while moving; reached is false. A zero velocity is a static target.
  void set_target(const VecN& q_target, const VecN& qd_target) noexcept {
    if (stopping_ || qd_target.isZero(S(0))) {
      set_target(q_target);
      return;
    }
    target_ = q_target;
    target_vel_ = qd_target;
    moving_ = true;
    held_ = false;
    resync();
  }
  const VecN& target() const noexcept { return target_; }
  const VecN& target_velocity() const noexcept { return target_vel_; }
  void set_speed_override(S k) noexcept {
    override_ = motion::clamp_to(k, S(0), S(1));
    held_ = false;
    resync();
  }
  /// Continue from the state the joints actually have.
  void inject_state(const VecN& q, const VecN& qd, const VecN& qdd) noexcept {
    for (int i = 0; i < N; ++i) x_[static_cast<std::size_t>(i)] = {q(i), qd(i), qdd(i)};
    held_ = false;
    resync();
  }
  /// As MotionGenerator::protective_stop: a moving target freezes where it is.
  void protective_stop() noexcept {
    stopping_ = true;
    held_ = false;
    target_vel_.setZero();
    moving_ = false;
  }
  void resume() noexcept {
    stopping_ = false;
    held_ = false;
    resync();
  }

  /// One period. reached: every joint within 64 eps (1 + |q_target|) of its target, at rest
  /// (|v| <= 8 eps (1 + |q_target|) / T, |a| <= that / T) and held.
  JointSample<S, N> step() noexcept {
    using namespace motion;
    const S T = period_;
    if (!held_) {
      bool all_rest = true;
      bool all_there = true;
      for (int i = 0; i < N; ++i) {
        const std::size_t k = static_cast<std::size_t>(i);
        const Limits1 w = (stopping_ || override_ == S(0)) ? lim_[k] : working(i);
        const S tol = tolerance(i);
        const bool near = ScalarTraits<S>::abs(x_[k].p - target_(i)) <= tol;
        const AxisMode mode =
            (stopping_ || override_ == S(0) || near) ? AxisMode::Stop : AxisMode::Track;
        const S u = (stopping_ || override_ == S(0)) ? S(0) : target_vel_(i);
        const S j = choose_jerk(x_[k], target_(i), w, T, mode, u);
        // Hard envelope: the working limits never exceed the hard ones, so the law's own
        // interval already bounds j, a and v by the hard limits; clip for rounding only.
        x_[k] = advance(x_[k], clamp_to(j, -lim_[k].j, lim_[k].j), T);
        const S kr = lit<S>(8.0) * ScalarTraits<S>::epsilon() * (S(1) + ScalarTraits<S>::abs(target_(i)));
        all_rest = all_rest && ScalarTraits<S>::abs(x_[k].v) <= kr / T &&
                   ScalarTraits<S>::abs(x_[k].a) <= kr / (T * T);
        all_there = all_there && ScalarTraits<S>::abs(x_[k].p - target_(i)) <= tol;
      }
      if (moving_) {
        target_ += T * target_vel_;
      } else if (all_rest && (stopping_ || all_there)) {
        held_ = true;
        for (AxisState<S>& x : x_) {
          x.v = S(0);
          x.a = S(0);
        }
      }
    }
    JointSample<S, N> out;
    for (int i = 0; i < N; ++i) {
      out.q(i) = x_[static_cast<std::size_t>(i)].p;
      out.qd(i) = x_[static_cast<std::size_t>(i)].v;
    }
    out.reached = held_ && !stopping_;
    return out;
  }

  const motion::AxisState<S>& joint_state(int i) const noexcept { return x_[static_cast<std::size_t>(i)]; }
  S tolerance(int i) const noexcept {
    return motion::lit<S>(64.0) * ScalarTraits<S>::epsilon() * (S(1) + ScalarTraits<S>::abs(target_(i)));
  }
  Limits1 working(int i) const noexcept {
    const std::size_t k = static_cast<std::size_t>(i);
    const S s = scale_[k];
    const S v = lim_[k].v * override_ / s;
    return {v > S(0) ? v : lim_[k].v, lim_[k].a / (s * s), lim_[k].j / (s * s * s)};
  }

 private:
  void resync() noexcept {
    if (moving_) {
      scale_.fill(S(1));
      return;
    }
    S t_max = S(0);
    JointArray<S, N> t{};
    for (int i = 0; i < N; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      const S v = lim_[k].v * override_;
      const S d = ScalarTraits<S>::abs(target_(i) - x_[k].p);
      t[k] = v > S(0) ? motion::SRampProfile<S>::plan(d, Limits1{v, lim_[k].a, lim_[k].j}).duration() : S(0);
      t_max = motion::max_of(t_max, t[k]);
    }
    for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k) {
      S s = t[k] > S(0) ? t_max / t[k] : S(1);
      // Fixed point: the working jerk keeps its resolution (profiles.hpp, limit_sync_scale); a
      // joint that would need a larger scale arrives early instead.
      s = motion::limit_sync_scale(s, lim_[k].j, period_);
      // Only slow a joint whose state fits the slowed limits (see MotionGenerator).
      const motion::AxisState<S>& x = x_[k];
      const Limits1 l{lim_[k].v * override_ / s, lim_[k].a / (s * s), lim_[k].j / (s * s * s)};
      const S e = target_(static_cast<int>(k)) - x.p;
      const bool fits = motion::feasible_jerks(x, l, period_).ok &&
                        ScalarTraits<S>::abs(motion::stop_displacement(ScalarTraits<S>::abs(x.v), ScalarTraits<S>::abs(x.a), l.a, l.j)) <=
                            ScalarTraits<S>::abs(e) &&
                        x.v * e >= S(0);
      scale_[k] = fits ? s : S(1);
    }
  }

  JointArray<Limits1, N> lim_;
  S period_;
  VecN target_;
  VecN target_vel_{zero_of<VecN>()};
  JointArray<motion::AxisState<S>, N> x_{};
  JointArray<S, N> scale_{};
  S override_{S(1)};
  bool moving_{false};
  bool stopping_{false};
  bool held_{true};
};

}  // namespace lieact
