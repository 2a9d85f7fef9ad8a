/// Unit tests of edge and bad input for the Lie-group core: non-finite values, non-orthonormal
/// and non-rigid matrices, checked constructors and their reasons, projection by from_matrix,
/// exact pi, zero-norm quaternions.

#include <lieact/lie/lie.hpp>
#include <lieact_test/test.hpp>

#include <limits>

using namespace lieact;

namespace {

template <typename Derived>
double max_abs(const Eigen::MatrixBase<Derived>& m) noexcept {
  return static_cast<double>(m.cwiseAbs().maxCoeff());
}

template <typename Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return detail::all_finite(m);
}

template <typename S>
void check_non_finite() {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  for (int k = 0; k < 2; ++k) {
    const S bad = k == 0 ? nan : inf;
    for (int i = 0; i < 6; ++i) {
      Twist<S> x = Twist<S>::Constant(S(0.1));
      x(i) = bad;
      LIEACT_CHECK(max_abs(SE3<S>::exp(x).matrix() - Mat4<S>::Identity()) == 0.0);
      const Result<SE3<S>, LieError> c = SE3<S>::exp_checked(x);
      LIEACT_CHECK(!c);
      LIEACT_CHECK(c.error == LieError::NonFinite);
      LIEACT_CHECK(max_abs(c.value.matrix() - Mat4<S>::Identity()) == 0.0);
    }
    Vec3<S> w(S(0.1), bad, S(0.2));
    LIEACT_CHECK(max_abs(SO3<S>::exp(w).matrix() - Mat3<S>::Identity()) == 0.0);
    LIEACT_CHECK(SO3<S>::exp_checked(w).error == LieError::NonFinite);
    LIEACT_CHECK(max_abs(Quaternion<S>::exp(w).coeffs() - Vec4<S>(S(1), S(0), S(0), S(0))) == 0.0);
    LIEACT_CHECK(max_abs(SO2<S>::exp(bad).matrix() - Mat2<S>::Identity()) == 0.0);
    LIEACT_CHECK(max_abs(SE2<S>::exp(Twist2<S>(S(0), bad, S(0))).matrix() - Mat3<S>::Identity()) ==
                 0.0);
    LIEACT_CHECK(SE2<S>::exp_checked(Twist2<S>(bad, S(0), S(0))).error == LieError::NonFinite);
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        Mat4<S> m = Mat4<S>::Identity();
        m(r, c) = bad;
        const Result<SE3<S>, LieError> ch = SE3<S>::from_matrix_checked(m, S(1e-3));
        LIEACT_CHECK(ch.error == LieError::NonFinite);
        LIEACT_CHECK(finite(ch.value.matrix()));
        const SE3<S> p = SE3<S>::from_matrix(m);
        LIEACT_CHECK(finite(p.matrix()));
        if (r < 3) LIEACT_CHECK(max_abs(p.matrix() - Mat4<S>::Identity()) == 0.0);
      }
    }
    Mat3<S> m3 = Mat3<S>::Identity();
    m3(1, 2) = bad;
    LIEACT_CHECK(SO3<S>::from_matrix_checked(m3, S(1e-3)).error == LieError::NonFinite);
    LIEACT_CHECK(max_abs(SO3<S>::from_matrix(m3).matrix() - Mat3<S>::Identity()) == 0.0);
    LIEACT_CHECK(Quaternion<S>::from_coeffs_checked(bad, S(0), S(0), S(0), S(1e-3)).error ==
                 LieError::NonFinite);
    LIEACT_CHECK(max_abs(Quaternion<S>::from_coeffs_normalized(S(1), bad, S(0), S(0)).coeffs() -
                         Vec4<S>(S(1), S(0), S(0), S(0))) == 0.0);
  }
}

template <typename S>
void check_matrices(double tol) {
  lieact::test::Rng rng = lieact::test::rng_for(301);
  const S ctol = S(10) * ScalarTraits<S>::sqrt_epsilon();
  for (int i = 0; i < (lieact::test::on_target() ? 20 : 200); ++i) {
    Vec3<S> w(S(rng.uniform(-2, 2)), S(rng.uniform(-2, 2)), S(rng.uniform(-2, 2)));
    const SO3<S> r = SO3<S>::exp(w);
    // A valid rotation passes the check and is reproduced.
    const Result<SO3<S>, LieError> ok = SO3<S>::from_matrix_checked(r.matrix(), ctol);
    LIEACT_CHECK(ok.ok());
    LIEACT_CHECK_LE(max_abs(ok.value.matrix() - r.matrix()), tol);
    // Polar decomposition: R (I + e E) with E symmetric projects back to R; so does 3 R.
    Mat3<S> e;
    e << S(rng.uniform(-1, 1)), S(0.3), S(-0.2), S(0.3), S(rng.uniform(-1, 1)), S(0.1), S(-0.2),
        S(0.1), S(rng.uniform(-1, 1));
    const Mat3<S> m = r.matrix() * (Mat3<S>::Identity() + S(0.05) * e);
    LIEACT_CHECK_LE(max_abs(SO3<S>::from_matrix(m).matrix() - r.matrix()), 20.0 * tol);
    LIEACT_CHECK_LE(max_abs(SO3<S>::from_matrix(Mat3<S>(S(3) * r.matrix())).matrix() - r.matrix()),
                    20.0 * tol);
    const Result<SO3<S>, LieError> bad = SO3<S>::from_matrix_checked(m, ctol);
    LIEACT_CHECK(bad.error == LieError::NotOrthonormal);
    LIEACT_CHECK_LE(max_abs(bad.value.matrix() - Mat3<S>::Identity()), 0.0);
    // A reflection (det -1) is refused by the checked form; from_matrix still returns a
    // proper rotation.
    const Mat3<S> refl = r.matrix() * Vec3<S>(S(1), S(1), S(-1)).asDiagonal();
    LIEACT_CHECK(SO3<S>::from_matrix_checked(refl, ctol).error == LieError::NotOrthonormal);
    const Mat3<S> pr = SO3<S>::from_matrix(refl).matrix();
    LIEACT_CHECK_LE(max_abs(pr.transpose() * pr - Mat3<S>::Identity()), 4.0 * tol);
    LIEACT_CHECK_NEAR(det3(pr), 1.0, 4.0 * tol);
    // SE3: bad bottom row, the translation column, the bottom row ignored by from_matrix.
    Mat4<S> h = Mat4<S>::Identity();
    h.template topLeftCorner<3, 3>() = r.matrix();
    h.template topRightCorner<3, 1>() = Vec3<S>(S(1), S(-2), S(0.5));
    LIEACT_CHECK(SE3<S>::from_matrix_checked(h, ctol).ok());
    h(3, 1) = S(0.5);
    LIEACT_CHECK(SE3<S>::from_matrix_checked(h, ctol).error == LieError::NotRigid);
    const SE3<S> p = SE3<S>::from_matrix(h);
    LIEACT_CHECK_LE(max_abs(p.translation() - Vec3<S>(S(1), S(-2), S(0.5))), 0.0);
    LIEACT_CHECK_LE(max_abs(p.rotation_matrix() - r.matrix()), tol);
    h(3, 1) = S(0);
    h.template topLeftCorner<3, 3>() = m;
    LIEACT_CHECK(SE3<S>::from_matrix_checked(h, ctol).error == LieError::NotOrthonormal);
    LIEACT_CHECK(SE3<S>::from_matrix_checked(h, S(-1)).error == LieError::BadArgument);
    // The unchecked constructor keeps exactly what it is given.
    const SE3<S> u = SE3<S>::from_rotation_translation_unchecked(r.matrix(), Vec3<S>::Zero());
    LIEACT_CHECK_LE(max_abs(u.rotation_matrix() - r.matrix()), 0.0);
  }
  // Degenerate matrices still give finite proper rotations.
  LIEACT_CHECK(finite(SO3<S>::from_matrix(Mat3<S>::Zero()).matrix()));
  const Mat3<S> rank1 = Vec3<S>(S(1), S(2), S(3)) * Vec3<S>(S(0), S(1), S(0)).transpose();
  const Mat3<S> pr1 = SO3<S>::from_matrix(rank1).matrix();
  LIEACT_CHECK_LE(max_abs(pr1.transpose() * pr1 - Mat3<S>::Identity()), 4.0 * tol);
  // 2D.
  Mat2<S> m2;
  m2 << S(2), S(-1), S(1), S(2);  // 2 R + ... : projects to the rotation by atan2(1, 2)
  LIEACT_CHECK_NEAR(SO2<S>::from_matrix(m2).angle(), 0.4636476090008061, tol);
  LIEACT_CHECK(SO2<S>::from_matrix_checked(m2, ctol).error == LieError::NotOrthonormal);
  LIEACT_CHECK(SO2<S>::from_matrix_checked(SO2<S>::exp(S(1)).matrix(), ctol).ok());
  LIEACT_CHECK(max_abs(SO2<S>::from_matrix(Mat2<S>::Zero()).matrix() - Mat2<S>::Identity()) == 0.0);
  Mat3<S> h2 = SE2<S>::exp(Twist2<S>(S(1), S(2), S(3))).matrix();
  LIEACT_CHECK(SE2<S>::from_matrix_checked(h2, ctol).ok());
  h2(2, 0) = S(1);
  LIEACT_CHECK(SE2<S>::from_matrix_checked(h2, ctol).error == LieError::NotRigid);
}

template <typename S>
void check_quaternion_and_pi(double tol) {
  LIEACT_CHECK(Quaternion<S>::from_coeffs_checked(S(0), S(0), S(0), S(0), S(1e-3)).error ==
               LieError::Zero);
  LIEACT_CHECK(Quaternion<S>::from_coeffs_checked(S(2), S(0), S(0), S(0), S(1e-3)).error ==
               LieError::NotUnit);
  const Result<Quaternion<S>, LieError> q = Quaternion<S>::from_coeffs_checked(S(0.5), S(0.5), S(0.5),
                                                                      S(0.5), S(1e-3));
  LIEACT_CHECK(q.ok());
  LIEACT_CHECK(max_abs(Quaternion<S>::from_coeffs_normalized(S(0), S(0), S(0), S(0)).coeffs() -
                       Vec4<S>(S(1), S(0), S(0), S(0))) == 0.0);
  // pow of the identity (q_vec = 0) is the identity; log of -1 is 0.
  LIEACT_CHECK(max_abs(Quaternion<S>().pow(S(0.3)).coeffs() - Vec4<S>(S(1), S(0), S(0), S(0))) == 0.0);
  LIEACT_CHECK(max_abs(Quaternion<S>::from_coeffs_unchecked(S(-1), S(0), S(0), S(0)).log()) == 0.0);
  // Exactly pi about each axis, as exact matrices: log returns angle pi, a valid branch.
  const S pi = ScalarTraits<S>::pi();
  for (int k = 0; k < 3; ++k) {
    Mat3<S> m = -Mat3<S>::Identity();
    m(k, k) = S(1);
    const SO3<S> r = SO3<S>::from_matrix_unchecked(m);
    const Vec3<S> l = r.log();
    LIEACT_CHECK_NEAR(l.norm(), pi, tol);
    LIEACT_CHECK_NEAR(ScalarTraits<S>::abs(l(k)), pi, tol);
    LIEACT_CHECK_LE(max_abs(SO3<S>::exp(l).matrix() - m), tol);
    const SE3<S> t(r, Vec3<S>(S(1), S(2), S(3)));
    const SE3<S> back = SE3<S>::exp(t.log());
    LIEACT_CHECK_LE(max_abs(back.matrix() - t.matrix()), 4.0 * tol);
    LIEACT_CHECK(finite(t.log()));
    // Quaternion with w = 0.
    const Quaternion<S> qp = r.quaternion();
    LIEACT_CHECK_NEAR(qp.angle(), pi, tol);
  }
  // SE2 at exactly +-pi.
  const SE2<S> t2 = SE2<S>::from_rotation_translation_unchecked(S(-1), S(0), Vec2<S>(S(1), S(2)));
  LIEACT_CHECK_LE(max_abs(SE2<S>::exp(t2.log()).matrix() - t2.matrix()), 4.0 * tol);
  // Checked axis-angle.
  LIEACT_CHECK(from_axis_angle_checked(Vec3<S>(Vec3<S>::Zero()), S(1), S(1e-3)).error == LieError::Zero);
  LIEACT_CHECK(from_axis_angle_checked(Vec3<S>(S(2), S(0), S(0)), S(1), S(1e-3)).error ==
               LieError::NotUnit);
  LIEACT_CHECK(from_axis_angle_checked(Vec3<S>(S(0), S(0), S(1)), S(1), S(1e-3)).ok());
  // Huge angles stay finite and orthonormal.
  const SO3<S> big = SO3<S>::exp(Vec3<S>(S(1e6), S(-3e5), S(2e5)));
  LIEACT_CHECK_LE(max_abs(big.matrix().transpose() * big.matrix() - Mat3<S>::Identity()),
                  8.0 * tol);
  // Order arguments of bch_series outside 1..3 are clamped.
  const Twist<S> a = Twist<S>::Constant(S(0.1));
  const Twist<S> b = Twist<S>::Constant(S(-0.05));
  LIEACT_CHECK(max_abs(bch_series(a, b, 0) - bch_series(a, b, 1)) == 0.0);
  LIEACT_CHECK(max_abs(bch_series(a, b, 7) - bch_series(a, b, 3)) == 0.0);
}

}  // namespace

LIEACT_TEST(lie_non_finite_input_double) { check_non_finite<double>(); }
LIEACT_TEST(lie_non_finite_input_float) { check_non_finite<float>(); }
LIEACT_TEST(lie_matrix_projection_and_checks_double) { check_matrices<double>(1e-14); }
LIEACT_TEST(lie_matrix_projection_and_checks_float) { check_matrices<float>(1e-6); }
LIEACT_TEST(lie_quaternion_and_exact_pi_double) { check_quaternion_and_pi<double>(1e-14); }
LIEACT_TEST(lie_quaternion_and_exact_pi_float) { check_quaternion_and_pi<float>(1e-6); }
