/// One unit-quaternion test set run for every scalar of the core: double, float and the
/// fixed-point LieFixed (Q28), one typed body with the bounds of each scalar from
/// test::Tolerance<S> (lie_scalars.hpp). Results are cast to double and compared with
/// references in double from the same (S-rounded) inputs: Rodrigues for the rotation of
/// exp, the rotation vector for log, the matrix products for the product and the action;
/// plus the identities of the double cover (q and -q), Shepperd's matrix round trip, the
/// SO3 conversions, pow (q^0 = 1, q^1 = q, (q^(1/2))^2 = q, angle(q^t) = t angle(q)) and SLERP
/// (end points, hemisphere, constant angular speed, shorter arc).
/// Inputs: angles over [0, pi] with the edge points first, then log-uniform in [1e-9, 0.1],
/// within 1e-6 of pi and uniform; |p| <= 2 m. Q28 bounds are in LSBs (3.73e-9); the measured
/// maxima are printed. Fixed seeds 1531-1533 (printed with the run's seed). Host 10^4 cases
/// for Q28, 2000 for double / float; boards 1000 / 100 (scale=N for more).

#include <lieact/lie/conversions.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include "lie_scalars.hpp"

#include <cmath>
#include <cstdint>

namespace {

using lieact::Mat3;
using lieact::Quaternion;
using lieact::SO3;
using lieact::Vec3;
using lieact::Vec4;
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
Mat3<double> rot_d(const Quaternion<S>& q) {
  return q.rotation_matrix().template cast<double>();
}

template <typename S>
double angle_d(const Quaternion<S>& q) {
  return static_cast<double>(q.angle());
}

template <typename S>
void check_quaternion(std::uint64_t salt) {
  using Tol = Tolerance<S>;
  Rng rng = lieact::test::rng_for(salt);
  Worst exp_e{"  R(exp w) vs Rodrigues", Tol::quat_exp};
  Worst so3_e{"  R(exp w) vs SO3 exp(w)", Tol::quat_so3};
  Worst unit_e{"  | |q|^2 - 1 |; | |q' . q| - 1 | of Shepperd's q'", Tol::quat_unit};
  Worst log_e{"  log(exp w) vs w, angle < pi - 1e-3", Tol::quat_log};
  Worst log_pi{"  R(exp(log q)) vs R(q), within 1e-3 of pi", Tol::quat_log};
  Worst cover{"  -q: log, angle vs those of q (angle < pi - 1e-3)", Tol::quat_log};
  Worst angle_e{"  angle(exp w) vs |w|, angle < pi - 1e-3", Tol::quat_log};
  Worst shepperd{"  R(from_rotation_matrix(R(q))); to_so3(to_quaternion(r)) vs r", Tol::quat_matrix};
  Worst act{"  act(p) vs R(q) p, |p| <= 2 m", Tol::quat_act};
  Worst prod{"  R(q b) vs R(q) R(b); q q^-1 vs 1", Tol::quat_product};
  Worst pw{"  pow: q^1, (q^(1/2))^2 vs q", Tol::quat_pow};
  Worst pw_angle{"  pow: angle(q^0.3) vs 0.3 angle(q)", Tol::quat_pow_angle};
  Worst sl{"  slerp: end points, slerp(q, -b) vs slerp(q, b)", Tol::quat_slerp};
  Worst sl_speed{"  slerp: angle(q^-1 slerp(q, b, t)) vs t angle(q^-1 b)", Tol::quat_slerp_speed};
  const std::uint32_t n = case_count<S>();
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = edge_or_zone_angle(i % 64, rng);
    const Vec3<S> w = (unit(rng) * angle).template cast<S>();
    const Vec3<double> w0 = w.template cast<double>();
    const Quaternion<S> q = Quaternion<S>::exp(w);
    const Mat3<double> rq = rot_d(q);
    exp_e.add(max_abs(rq - rodrigues(w0)));
    so3_e.add(max_abs(rq - SO3<S>::exp(w).matrix().template cast<double>()));
    unit_e.add(std::fabs(static_cast<double>(q.squared_norm()) - 1.0));
    // The rotation of -q is the same, bit for bit.
    LIEACT_CHECK(Quaternion<S>(-q).rotation_matrix() == q.rotation_matrix());
    const Vec3<S> l = q.log();
    if (angle < kPi - 1e-3) {
      log_e.add(max_abs(l.template cast<double>() - w0));
      angle_e.add(std::fabs(angle_d(q) - w0.norm()));
      cover.add(max_abs((Quaternion<S>(-q).log() - l).template cast<double>()));
      cover.add(std::fabs(angle_d(Quaternion<S>(-q)) - angle_d(q)));
    } else {
      log_pi.add(max_abs(rot_d(Quaternion<S>::exp(l)) - rq));
    }
    const Quaternion<S> qm = Quaternion<S>::from_rotation_matrix(q.rotation_matrix());
    shepperd.add(max_abs(rot_d(qm) - rq));
    unit_e.add(std::fabs(std::fabs(static_cast<double>(qm.dot(q))) - 1.0));
    const SO3<S> r = SO3<S>::exp(w);
    shepperd.add(max_abs((lieact::to_so3(lieact::to_quaternion(r)).matrix() - r.matrix()).template cast<double>()));

    const Quaternion<S> b = Quaternion<S>::exp((unit(rng) * rng.uniform(0.0, kPi)).template cast<S>());
    const Vec3<S> p = (unit(rng) * rng.uniform(0.0, 2.0)).template cast<S>();
    act.add(max_abs(q.act(p).template cast<double>() - rq * p.template cast<double>()));
    prod.add(max_abs(rot_d(Quaternion<S>(q * b)) - rq * rot_d(b)));
    prod.add(max_abs(Quaternion<S>(q * q.inverse()).coeffs().template cast<double>() - Vec4<double>(1, 0, 0, 0)));
    // pow (eq. 4.20, corrected).
    LIEACT_CHECK(q.pow(S(0)).coeffs() == Quaternion<S>().coeffs());
    pw.add(max_abs(rot_d(q.pow(S(1))) - rq));
    const Quaternion<S> h = q.pow(S(0.5));
    pw.add(max_abs(rot_d(Quaternion<S>(h * h)) - rq));
    pw_angle.add(std::fabs(angle_d(q.pow(S(0.3))) - 0.3 * angle_d(q)));
    // SLERP: end points, hemisphere, constant angular speed, the shorter arc.
    sl.add(max_abs(rot_d(lieact::slerp(q, b, S(0))) - rq));
    sl.add(max_abs(rot_d(lieact::slerp(q, b, S(1))) - rot_d(b)));
    const S tt = S(rng.uniform());
    sl.add(max_abs(rot_d(lieact::slerp(q, Quaternion<S>(-b), tt)) - rot_d(lieact::slerp(q, b, tt))));
    const double total = angle_d(Quaternion<S>(q.conjugate() * b));
    const double part = angle_d(Quaternion<S>(q.conjugate() * lieact::slerp(q, b, tt)));
    sl_speed.add(std::fabs(part - static_cast<double>(tt) * total));
    LIEACT_CHECK_LE(total, kPi + Tol::quat_unit);  // the shorter arc
  }
  exp_e.report_and_check();
  so3_e.report_and_check();
  unit_e.report_and_check();
  log_e.report_and_check();
  angle_e.report_and_check();
  log_pi.report_and_check();
  cover.report_and_check();
  shepperd.report_and_check();
  act.report_and_check();
  prod.report_and_check();
  pw.report_and_check();
  pw_angle.report_and_check();
  sl.report_and_check();
  sl_speed.report_and_check();
}

}  // namespace

LIEACT_LIE_SCALAR_SET(quaternion_generic, "Quaternion", check_quaternion, 1531)
