#pragma once
/// Shared helpers of the motion suites: case counts, random limits / poses / targets, and the
/// independent limit checker that differentiates emitted poses.
///
/// The checker never looks at the generator's state: linear velocity is (p_k - p_{k-1})/T,
/// angular velocity log(R_k R_{k-1}^T)/T (base frame), then acceleration and jerk are further
/// differences. Each is compared with its limit; the ratio allowed above 1 is the rounding of
/// the differences themselves: 2^(order+1) eps |x|_max / T^order relative to the limit, plus
/// 1e-9 relative.

#include <lieact/motion/motion.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cmath>

namespace lieact::motion_test {

using lieact::test::Rng;

using lieact::test::cases;

/// log-uniform in [lo, hi].
inline double log_uniform(Rng& rng, double lo, double hi) noexcept {
  return lo * std::pow(hi / lo, rng.uniform());
}

inline Vec3<double> unit3(Rng& rng) noexcept {
  for (;;) {
    const Vec3<double> x(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n = x.norm();
    if (n > 0.1 && n <= 1.0) return x / n;
  }
}

/// Random limits; `extreme` spans jerk/acceleration ratios from far below to far above 1/T.
inline MotionLimits<double> random_limits(Rng& rng, bool extreme) noexcept {
  const double lo = extreme ? 1e-3 : 0.2;
  const double hi = extreme ? 1e3 : 5.0;
  return {log_uniform(rng, lo, hi), log_uniform(rng, lo, hi) * 4.0, log_uniform(rng, lo, hi) * 40.0,
          log_uniform(rng, lo, hi), log_uniform(rng, lo, hi) * 4.0, log_uniform(rng, lo, hi) * 40.0};
}

/// A random displacement: distance kind 0 zero, 1 tiny, 2 normal, 3 huge; rotation up to pi
/// (kind 4: exactly pi).
inline SE3<double> random_pose(Rng& rng, const SE3<double>& around) noexcept {
  const std::uint32_t kt = rng.below(8);
  const double dist = kt == 0 ? 0.0 : (kt == 1 ? log_uniform(rng, 1e-9, 1e-5)
                                               : (kt == 7 ? log_uniform(rng, 5.0, 50.0)
                                                          : log_uniform(rng, 1e-3, 2.0)));
  const std::uint32_t kr = rng.below(8);
  const double ang = kr == 0 ? 0.0 : (kr == 1 ? log_uniform(rng, 1e-9, 1e-5)
                                              : (kr == 2 ? 3.141592653589793
                                                         : rng.uniform(0.0, 3.14)));
  const SO3<double> r = SO3<double>::exp(Vec3<double>(ang * unit3(rng))) * around.rotation();
  return SE3<double>(r, Vec3<double>(around.translation() + dist * unit3(rng)));
}

/// Reference follower for sensor-driven targets (test_motion_jitter*): the 1-D time-optimal
/// law run independently on each base axis with the full limits per axis. Its limit box
/// contains the Euclidean balls of the generator's limits, so its tracking error is a lower
/// bound for any follower with those limits.
struct AxisReference {
  motion::AxisLimits<double> lim;
  double T;
  Vec3<double> p = Vec3<double>::Zero(), v = Vec3<double>::Zero(), a = Vec3<double>::Zero();
  void step(const Vec3<double>& goal) noexcept {
    for (int i = 0; i < 3; ++i) {
      const motion::AxisState<double> x{p(i), v(i), a(i)};
      const double j = motion::choose_jerk(x, goal(i), lim, T);
      const motion::AxisState<double> y = motion::advance(x, j, T);
      p(i) = y.p;
      v(i) = y.v;
      a(i) = y.a;
    }
  }
};

/// Finite-difference limit checker on emitted poses (file comment).
class FdChecker {
 public:
  FdChecker(const MotionLimits<double>& lim, double period, const SE3<double>& start) noexcept
      : lim_(lim), T_(period), prev_(start) {}

  void add(const SE3<double>& pose) noexcept {
    const Vec3<double> v = (pose.translation() - prev_.translation()) / T_;
    const Vec3<double> w = (pose.rotation() * prev_.rotation().inverse()).log() / T_;
    const double xs = 1.0 + pose.translation().cwiseAbs().maxCoeff();
    const double e = 2.220446049250313e-16;
    ratio(max_v_lin, v.norm(), lim_.v_lin, 4 * e * xs / T_);
    ratio(max_v_ang, w.norm(), lim_.v_ang, 4 * e * 4.0 / T_);
    if (n_ >= 1) {
      const Vec3<double> a = (v - v_) / T_;
      const Vec3<double> al = (w - w_) / T_;
      ratio(max_a_lin, a.norm(), lim_.a_lin, 8 * e * xs / (T_ * T_));
      ratio(max_a_ang, al.norm(), lim_.a_ang, 8 * e * 4.0 / (T_ * T_));
      if (n_ >= 2) {
        ratio(max_j_lin, ((a - a_) / T_).norm(), lim_.j_lin, 16 * e * xs / (T_ * T_ * T_));
        ratio(max_j_ang, ((al - al_) / T_).norm(), lim_.j_ang, 16 * e * 4.0 / (T_ * T_ * T_));
      }
      a_ = a;
      al_ = al;
    }
    v_ = v;
    w_ = w;
    prev_ = pose;
    ++n_;
    finite = finite && pose.translation().allFinite() && pose.rotation_matrix().allFinite();
  }

  /// Largest (value - rounding allowance) / limit seen, per quantity.
  double max_v_lin = 0, max_a_lin = 0, max_j_lin = 0, max_v_ang = 0, max_a_ang = 0, max_j_ang = 0;
  bool finite = true;
  double worst() const noexcept {
    double m = max_v_lin;
    for (double x : {max_a_lin, max_j_lin, max_v_ang, max_a_ang, max_j_ang}) m = x > m ? x : m;
    return m;
  }

 private:
  static void ratio(double& slot, double value, double limit, double rounding) noexcept {
    const double r = (value - rounding) / limit;
    if (!(r <= slot)) slot = r;  // NaN sticks
  }
  MotionLimits<double> lim_;
  double T_;
  SE3<double> prev_;
  Vec3<double> v_{Vec3<double>::Zero()}, w_{Vec3<double>::Zero()};
  Vec3<double> a_{Vec3<double>::Zero()}, al_{Vec3<double>::Zero()};
  int n_ = 0;
};

/// Relative allowance on limits in the generator's own state (rounding of the envelope test).
template <typename S>
constexpr double state_tolerance() noexcept {
  return 1e3 * static_cast<double>(ScalarTraits<S>::epsilon());
}

/// The period and limits of the SE(3) generator suites (motion_generator, motion_feedforward).
inline constexpr double kT = 1e-3;
inline const MotionLimits<double> kLim{1.0, 4.0, 40.0, 2.0, 8.0, 80.0};

/// Translation and rotation distance between two poses (m, rad).
inline double lin_err(const SE3<double>& a, const SE3<double>& b) { return (a.translation() - b.translation()).norm(); }
inline double ang_err(const SE3<double>& a, const SE3<double>& b) {
  return (a.rotation() * b.rotation().inverse()).log().norm();
}

}  // namespace lieact::motion_test
