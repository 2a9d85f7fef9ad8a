/// Property tests of unit dual quaternions and the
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

// Unit quaternions (exp vs SO3, |q| = 1, log, the double cover, Shepperd, the SO3
// conversions, act, product, inverse, pow, SLERP) for double, float and Q28:
// tests/unit/lie/lie_quaternion_scalars.cpp.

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
