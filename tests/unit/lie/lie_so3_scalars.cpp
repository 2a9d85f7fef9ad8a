/// One SO(3) test set run for every scalar of the core: double, float and the fixed-point
/// LieFixed (Q28), one typed body per algorithm with the bounds of each scalar from
/// test::Tolerance<S> (lie_scalars.hpp). Every result is cast to double and compared with a
/// reference formed in double from the same (S-rounded) inputs by an independent formula:
/// Rodrigues for exp, the rotation vector itself for log, and on the group exp_double(log R)
/// against R, where the log's branch is ambiguous (angle pi) or ill-conditioned (near pi);
/// conjugated rotations by pi, pi - 1e-6 and pi - 1e-4 about random axes (the log must give a
/// valid branch, in SO3 and in SE3).
/// Inputs: angles over [0, pi] with the edge points first (0, 1e-8, the series threshold,
/// 2.83 where t^2 leaves Q28, pi - 1e-6, pi), then log-uniform in [1e-9, 0.1], within 1e-6
/// of pi and uniform. Q28 bounds are in LSBs (3.73e-9); the measured maxima are printed.
/// Fixed seeds 1521-1523 (printed with the run's seed). Host 10^4 cases for Q28, 2000 for
/// double / float; boards 1000 / 100 (scale=N for more).

#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include "lie_scalars.hpp"

#include <cmath>
#include <cstdint>

namespace {

using lieact::Mat3;
using lieact::SE3;
using lieact::SO3;
using lieact::Twist;
using lieact::Vec3;
using lieact::test::Rng;
using lieact::test::Tolerance;
using lieact::test::lie_scalars::case_count;
using lieact::test::lie_scalars::kPi;
using lieact::test::lie_scalars::max_abs;
using lieact::test::lie_scalars::unit;
using lieact::test::lie_scalars::Worst;
using lieact::test::lie_scalars::edge_or_zone_angle;
using lieact::test::lie_scalars::rodrigues;

template <typename S>
Mat3<double> mat_d(const SO3<S>& r) {
  return r.matrix().template cast<double>();
}

/// exp against Rodrigues, log against the rotation vector and on the group, exp(log R) = R.
template <typename S>
void check_so3_exp_log(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst exp_e{"  exp(w) vs Rodrigues, |w| in [0, pi]", Tol::so3_exp};
  Worst log_group{"  Rodrigues(log R) vs R", Tol::so3_log_group};
  Worst log_twist{"  log R vs w, |w| < pi - 1e-3", Tol::so3_log_twist};
  Worst log_twist_pi{"  log R vs +-w, |w| >= pi - 1e-3", Tol::so3_log_twist_pi};
  Worst rt{"  exp(log R) vs R", Tol::so3_round_trip};
  Worst ortho{"  R^T R - I of exp(w)", Tol::so3_orthonormal};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = edge_or_zone_angle(i % 64, rng);
    const Vec3<S> w = (unit(rng) * angle).template cast<S>();
    const Vec3<double> w0 = w.template cast<double>();
    const SO3<S> e = SO3<S>::exp(w);
    const Mat3<double> me = mat_d(e);
    exp_e.add(max_abs(me - rodrigues(w0)));
    ortho.add(max_abs(me.transpose() * me - Mat3<double>::Identity()));

    // log of the S-rounded Rodrigues matrix of w (the input the S code sees).
    const SO3<S> r = SO3<S>::from_matrix_unchecked(rodrigues(w0).template cast<S>());
    const Mat3<double> mr = mat_d(r);
    const Vec3<S> l = r.log();
    log_group.add(max_abs(rodrigues(l.template cast<double>()) - mr));
    const Vec3<double> l0 = l.template cast<double>();
    if (angle < kPi - 1e-3) {
      log_twist.add(max_abs(l0 - w0));
    } else {
      // Near pi the log's conditioning (1 / sin t across the axis) enters the twist, and the
      // rounding of R to S may carry its angle across pi (the branch -w is then as valid).
      log_twist_pi.add(std::fmin(max_abs(l0 - w0), max_abs(l0 + w0)));
    }
    rt.add(max_abs(mat_d(SO3<S>(SO3<S>::exp(l))) - mr));

    if constexpr (lieact::ScalarTraits<S>::bounded) {
      lieact::FixedStatus st;
      LIEACT_CHECK(SO3<S>::exp(w, st).matrix() == e.matrix());
      LIEACT_CHECK(r.log(st) == l);
      LIEACT_CHECK(st.ok());
    }
  }
  exp_e.report_and_check();
  ortho.report_and_check();
  log_group.report_and_check();
  log_twist.report_and_check();
  log_twist_pi.report_and_check();
  rt.report_and_check();
}

/// R = Q Rx(a) Q^T for a = pi, pi - 1e-6, pi - 1e-4: the log gives the angle and an axis
/// whose exp (in double and in S) reproduces R; at exactly pi (R = Q diag(1, -1, -1) Q^T)
/// the axis is +-Q e_x. SE3 log / exp of (R, t) give back the pose.
template <typename S>
void check_so3_near_pi(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst group{"  conjugated pi: exp(log R) vs R (double and S exp)", Tol::so3_pi_group};
  Worst angle_e{"  conjugated pi: | |log R| - angle |", Tol::so3_pi_angle};
  Worst axis{"  conjugated pi: log R vs +-pi Q e_x at angle pi", Tol::so3_pi_axis};
  Worst se3{"  conjugated pi: SE3 exp(log (R, t)) vs (R, t)", Tol::so3_pi_se3};
  const std::uint32_t n = case_count<S>() / 2;
  for (std::uint32_t i = 0; i < n; ++i) {
    const Mat3<double> q = rodrigues(unit(rng) * rng.uniform(0.0, kPi));
    const double a = (i % 3 == 0) ? kPi : (i % 3 == 1) ? kPi - 1e-6 : kPi - 1e-4;
    const Mat3<double> m = q * rodrigues(Vec3<double>(a, 0, 0)) * q.transpose();
    const SO3<S> r = SO3<S>::from_matrix_unchecked(m.template cast<S>());
    const Mat3<double> exact = mat_d(r);
    const Vec3<S> l = r.log();
    const Vec3<double> l0 = l.template cast<double>();
    group.add(max_abs(rodrigues(l0) - exact));
    group.add(max_abs(mat_d(SO3<S>(SO3<S>::exp(l))) - exact));
    angle_e.add(std::fabs(l0.norm() - a));
    if (i % 3 == 0) {
      const Vec3<double> ax = q.col(0);
      axis.add(std::fmin(max_abs(l0 - kPi * ax), max_abs(l0 + kPi * ax)));
    }
    const Vec3<S> t = Vec3<double>(0.3, -1.0, 0.5).template cast<S>();
    const SE3<S> pose(r, t);
    const SE3<S> back = SE3<S>::exp(pose.log());
    se3.add(max_abs(back.rotation_matrix().template cast<double>() - exact));
    se3.add(max_abs((back.translation() - t).template cast<double>()));
    if constexpr (lieact::ScalarTraits<S>::bounded) {
      lieact::FixedStatus st;
      LIEACT_CHECK(r.log(st) == l);
      LIEACT_CHECK(st.ok());
    }
  }
  group.report_and_check();
  angle_e.report_and_check();
  axis.report_and_check();
  se3.report_and_check();
}

template <typename S>
void check_so3(std::uint64_t salt) {
  check_so3_exp_log<S>(salt);
  check_so3_near_pi<S>(salt + 100);
}

}  // namespace

LIEACT_LIE_SCALAR_SET(so3_generic, "SO3", check_so3, 1521)
