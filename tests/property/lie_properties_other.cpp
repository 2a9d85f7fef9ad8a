/// Property tests of unit quaternions, unit dual quaternions and the
/// conversions between representations (double and float), per angle zone.

#include "lie_generators.hpp"

#include <lieact/lie/lie.hpp>
#include <lieact_test/test.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::test_support;
using lieact::test::rng_for;

namespace {

constexpr Zone kZones[] = {Zone::Zero, Zone::Tiny, Zone::Small, Zone::Any, Zone::NearPi, Zone::Pi};

// SE(2) / SO(2) (embedding into SE(3), round trips, inverse, composition, action, hat / vee,
// adjoint, SO2 exp / log / to_so3) for double, float and Q28: tests/unit/lie/lie_se2_scalars.cpp.

template <typename S>
void check_quaternion(std::uint64_t salt, double tol) {
  Rng rng = rng_for(salt);
  const int n = cases(300, 30);
  for (Zone z : kZones) {
    MaxError e_mat;
    for (int i = 0; i < n; ++i) {
      const double theta = angle_in(z, rng);
      const Vec3<S> w = (theta * unit_vector(rng)).template cast<S>();
      const Quaternion<S> q = Quaternion<S>::exp(w);
      // Consistency with SO3 (two independent exp formulas).
      e_mat.add(max_abs(q.rotation_matrix() - SO3<S>::exp(w).matrix()));
      LIEACT_CHECK_NEAR(q.squared_norm(), 1.0, 4.0 * tol);
      // log round trip; at pi either sign.
      const Vec3<S> l = q.log();
      double el = max_abs(l - w);
      if (z == Zone::Pi || z == Zone::NearPi) el = std::fmin(el, max_abs(Vec3<S>(l + w)));
      if (z == Zone::Pi || z == Zone::NearPi) {
        LIEACT_CHECK_LE(max_abs(Quaternion<S>::exp(l).rotation_matrix() - q.rotation_matrix()), tol);
      } else {
        LIEACT_CHECK_LE(el, tol);
      }
      // -q is the same rotation: same log (hemisphere w >= 0), same matrix.
      LIEACT_CHECK_LE(max_abs((-q).rotation_matrix() - q.rotation_matrix()), S(0));
      if (z != Zone::Pi && z != Zone::NearPi) LIEACT_CHECK_LE(max_abs((-q).log() - l), tol);
      LIEACT_CHECK_NEAR((-q).angle(), q.angle(), tol);
      // Matrix round trip (Shepperd) and conversion helpers.
      const Quaternion<S> qm = Quaternion<S>::from_rotation_matrix(q.rotation_matrix());
      LIEACT_CHECK_LE(max_abs(qm.rotation_matrix() - q.rotation_matrix()), tol);
      LIEACT_CHECK_LE(std::fabs(static_cast<double>(std::fabs(qm.dot(q)) - S(1))), 4.0 * tol);
      LIEACT_CHECK_LE(max_abs(to_so3(to_quaternion(SO3<S>::exp(w))).matrix() - SO3<S>::exp(w).matrix()),
                      tol);
      // Action, product, inverse.
      const Quaternion<S> b =
          Quaternion<S>::exp((rng.uniform(0.0, kPi) * unit_vector(rng)).template cast<S>());
      const Vec3<S> p = ball(rng, 2.0).template cast<S>();
      LIEACT_CHECK_LE(max_abs(q.act(p) - q.rotation_matrix() * p), 2.0 * tol);
      LIEACT_CHECK_LE(max_abs((q * b).rotation_matrix() - q.rotation_matrix() * b.rotation_matrix()),
                      tol);
      LIEACT_CHECK_LE(max_abs((q * q.inverse()).coeffs() - Vec4<S>(S(1), S(0), S(0), S(0))), tol);
      // pow (eq. 4.20, corrected): q^0 = 1, q^1 = q, (q^(1/2))^2 = q, angle(q^t) = t angle(q).
      LIEACT_CHECK_LE(max_abs(q.pow(S(0)).coeffs() - Vec4<S>(S(1), S(0), S(0), S(0))), S(0));
      LIEACT_CHECK_LE(max_abs(q.pow(S(1)).rotation_matrix() - q.rotation_matrix()), tol);
      const Quaternion<S> h = q.pow(S(0.5));
      LIEACT_CHECK_LE(max_abs((h * h).rotation_matrix() - q.rotation_matrix()), tol);
      LIEACT_CHECK_NEAR(q.pow(S(0.3)).angle(), 0.3 * static_cast<double>(q.angle()), 4.0 * tol);
      // SLERP: endpoints, hemisphere handling, constant angular speed.
      LIEACT_CHECK_LE(max_abs(slerp(q, b, S(0)).rotation_matrix() - q.rotation_matrix()), tol);
      LIEACT_CHECK_LE(max_abs(slerp(q, b, S(1)).rotation_matrix() - b.rotation_matrix()), tol);
      const S tt = S(rng.uniform());
      LIEACT_CHECK_LE(max_abs(slerp(q, -b, tt).rotation_matrix() - slerp(q, b, tt).rotation_matrix()),
                      tol);
      const double total = static_cast<double>((q.conjugate() * b).angle());
      const double part = static_cast<double>((q.conjugate() * slerp(q, b, tt)).angle());
      LIEACT_CHECK_NEAR(part, static_cast<double>(tt) * total, 8.0 * tol);
      LIEACT_CHECK_LE(total, kPi + 4.0 * tol);  // shorter arc
    }
    LIEACT_CHECK_LE(e_mat.value, tol);
    lieact::test::print(zone_name(z));
    lieact::test::print_value("  quaternion max |R(exp_q w) - exp_SO3 w|", e_mat.value);
  }
}

}  // namespace

LIEACT_TEST(quaternion_properties_double) { check_quaternion<double>(203, 1e-13); }
LIEACT_TEST(quaternion_properties_float) { check_quaternion<float>(204, 4e-6); }

namespace {

template <typename S>
void check_dual_quaternion(std::uint64_t salt, double tol) {
  Rng rng = rng_for(salt);
  const int n = cases(300, 30);
  for (Zone z : kZones) {
    for (int i = 0; i < n; ++i) {
      Twist<double> xd;
      xd.head<3>() = angle_in(z, rng) * unit_vector(rng);
      xd.tail<3>() = ball(rng, 2.0);
      const Twist<S> x = xd.template cast<S>();
      const SE3<S> a = SE3<S>::exp(x);
      const SE3<S> b = random_pose(rng).template cast<S>();
      const DualQuaternion<S> qa = to_dual_quaternion(a);
      const DualQuaternion<S> qb = DualQuaternion<S>::from_se3(b);
      const double tn = 1.0 + static_cast<double>(a.translation().norm()) +
                        static_cast<double>(b.translation().norm());
      // Conversion round trip, composition, inverse, action, invariants.
      LIEACT_CHECK_LE(max_abs(to_se3(qa).matrix() - a.matrix()), tol * tn);
      LIEACT_CHECK_LE(max_abs((qa * qb).matrix() - (a * b).matrix()), tol * tn);
      LIEACT_CHECK_LE(max_abs(qa.inverse().matrix() - a.inverse().matrix()), tol * tn);
      const Vec3<S> p = ball(rng, 2.0).template cast<S>();
      LIEACT_CHECK_LE(max_abs(qa.act(p) - a.act(p)), tol * tn);
      LIEACT_CHECK_NEAR(qa.real().coeffs().dot(qa.dual()), 0.0, tol * tn);
      LIEACT_CHECK_LE(max_abs((-qa).matrix() - qa.matrix()), tol * tn);
      // exp / log.
      LIEACT_CHECK_LE(max_abs(DualQuaternion<S>::exp(x).matrix() - a.matrix()), tol * tn);
      LIEACT_CHECK_LE(max_abs(DualQuaternion<S>::exp(qa.log()).matrix() - a.matrix()), tol * tn);
      if (z != Zone::Pi && z != Zone::NearPi) LIEACT_CHECK_LE(max_abs(qa.log() - x), tol * tn);
      // ScLERP: endpoints and agreement with the SE3 geodesic.
      LIEACT_CHECK_LE(max_abs(sclerp(qa, qb, S(0)).matrix() - a.matrix()), tol * tn);
      LIEACT_CHECK_LE(max_abs(sclerp(qa, qb, S(1)).matrix() - b.matrix()), 4.0 * tol * tn);
      const S tt = S(rng.uniform());
      LIEACT_CHECK_LE(max_abs(sclerp(qa, qb, tt).matrix() - interpolate(a, b, tt).matrix()),
                      4.0 * tol * tn);
      // normalized() restores the invariants of a perturbed element.
      const Vec4<S> rr = qa.real().coeffs() * S(1.001);
      const Vec4<S> dd = qa.dual() + S(0.001) * qa.real().coeffs();
      const DualQuaternion<S> pn = DualQuaternion<S>::from_coeffs_unchecked(rr, dd).normalized();
      LIEACT_CHECK_NEAR(pn.real().squared_norm(), 1.0, 4.0 * tol);
      LIEACT_CHECK_NEAR(pn.real().coeffs().dot(pn.dual()), 0.0, 4.0 * tol * tn);
    }
  }
}

}  // namespace

LIEACT_TEST(dual_quaternion_properties_double) { check_dual_quaternion<double>(205, 1e-13); }
LIEACT_TEST(dual_quaternion_properties_float) { check_dual_quaternion<float>(206, 4e-6); }

LIEACT_TEST(boundary_twist_order_conversions) {
  Rng rng = rng_for(207);
  for (int i = 0; i < cases(100, 10); ++i) {
    const Twist<double> x = random_twist(rng, 3.0, 2.0);
    const TwistVW<double> y = to_vw_order(x);
    LIEACT_CHECK_LE(max_abs(y.head<3>() - x.tail<3>()), 0.0);
    LIEACT_CHECK_LE(max_abs(y.tail<3>() - x.head<3>()), 0.0);
    LIEACT_CHECK_LE(max_abs(from_vw_order(y) - x), 0.0);
    // An operator re-expressed in (v, w) acts consistently: (P M P)(P x) = P (M x).
    const SE3d t = random_pose(rng);
    const Mat6<double> ad = t.adjoint();
    LIEACT_CHECK_LE(max_abs(to_vw_order(ad) * y - to_vw_order(Twist<double>(ad * x))), 1e-14);
    LIEACT_CHECK_LE(max_abs(from_vw_order(to_vw_order(ad)) - ad), 0.0);
  }
}
