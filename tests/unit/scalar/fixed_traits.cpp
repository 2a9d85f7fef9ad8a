/// ScalarTraits<Fixed<F>> constants and Eigen fixed-size matrices of Fixed<28>: products,
/// sums, transposes, determinant, norm, against the same operations in double.

#include <lieact/scalar/fixed_traits.hpp>
#include <lieact_test/test.hpp>

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>

namespace {

using Q28 = lieact::Fixed<28>;
using T28 = lieact::ScalarTraits<Q28>;
using M3q = Eigen::Matrix<Q28, 3, 3>;
using V3q = Eigen::Matrix<Q28, 3, 1>;

static_assert(T28::epsilon().raw() == 1);
static_assert(T28::pi().raw() == 843314857);
static_assert(T28::series_threshold() > Q28(0.16) && T28::series_threshold() < Q28(0.17));
static_assert(T28::sqrt_epsilon().raw() == (1 << 14));
static_assert(Eigen::NumTraits<Q28>::digits10() == 8);

LIEACT_TEST(fixed_traits_constants) {
  LIEACT_CHECK_NEAR(T28::pi().to_double(), 3.14159265358979323846, 0x1.0p-29);
  LIEACT_CHECK_NEAR(T28::half_pi().to_double(), 1.57079632679489661923, 0x1.0p-29);
  LIEACT_CHECK_NEAR(T28::series_threshold().to_double(),
                    std::pow(5040.0 * 0x1.0p-28, 1.0 / 6.0), 0x1.0p-28);
  LIEACT_CHECK(T28::from_double(0.25) == Q28(0.25));
  LIEACT_CHECK(T28::to_double(Q28(-0.75)) == -0.75);
}

LIEACT_TEST(fixed_eigen_matrices) {
  auto rng = lieact::test::rng_for(21);
  const int n = lieact::test::on_target() ? 20 : 2000;
  for (int it = 0; it < n; ++it) {
    Eigen::Matrix3d ad;
    Eigen::Matrix3d bd;
    Eigen::Vector3d vd;
    M3q a;
    M3q b;
    V3q v;
    for (int i = 0; i < 3; ++i) {
      vd(i) = Q28(rng.uniform(-1.0, 1.0)).to_double();
      v(i) = Q28(vd(i));
      for (int j = 0; j < 3; ++j) {
        ad(i, j) = Q28(rng.uniform(-1.0, 1.0)).to_double();
        bd(i, j) = Q28(rng.uniform(-1.0, 1.0)).to_double();
        a(i, j) = Q28(ad(i, j));
        b(i, j) = Q28(bd(i, j));
      }
    }
    const M3q c = a * b + a.transpose() - b;
    const Eigen::Matrix3d cd = ad * bd + ad.transpose() - bd;
    const V3q w = a * v;
    const Eigen::Vector3d wd = ad * vd;
    for (int i = 0; i < 3; ++i) {
      LIEACT_CHECK_NEAR(w(i).to_double(), wd(i), 3 * 0x1.0p-28);
      for (int j = 0; j < 3; ++j) LIEACT_CHECK_NEAR(c(i, j).to_double(), cd(i, j), 3 * 0x1.0p-28);
    }
    LIEACT_CHECK_NEAR(a.determinant().to_double(), ad.determinant(), 16 * 0x1.0p-28);
    LIEACT_CHECK_NEAR(v.norm().to_double(), vd.norm(), 4 * 0x1.0p-28);
    LIEACT_CHECK_NEAR(v.dot(w).to_double(), vd.dot(wd), 8 * 0x1.0p-28);
  }
}

}  // namespace
