/// Unit tests of lieact/scalar/fast_math.hpp (the atan2 behind ScalarTraits<float/double>):
/// special values and signs, odd symmetry, and the error in ulps over random directions,
/// magnitudes from 2^-60 to 2^60, tiny ratios and the sector boundaries tan(pi/8), 1/tan(pi/8).
/// Reference: long double atan2l on the host (64-bit significand), the C library's atan2 in
/// double on the boards (itself within 1 ulp), double atan2 for the float version everywhere.

#include <lieact/scalar/fast_math.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <limits>
#include <utility>

namespace {

namespace fm = lieact::fast_math;

/// |got - ref| in units of the last place of the precision-P value nearest ref.
template <typename S, typename R>
double ulps(S got, R ref) noexcept {
  const S r = static_cast<S>(ref);
  const R err = std::fabs(static_cast<R>(got) - ref);
  if (r == S(0)) return err == R(0) ? 0.0 : std::numeric_limits<double>::infinity();
  const int e = std::ilogb(r);
  const R ulp = std::ldexp(R(1), e - (std::numeric_limits<S>::digits - 1));
  return static_cast<double>(err / ulp);
}

/// A random (y, x) pair of the kinds listed in the file comment.
template <typename S>
void random_pair(lieact::test::Rng& rng, int i, S& y, S& x) {
  const double pi = 3.14159265358979323846;
  const double mag = std::ldexp(0.5 + rng.uniform(), static_cast<int>(rng.below(121)) - 60);
  const double t8 = 0.41421356237309504880;
  double a = rng.uniform(-pi, pi);
  switch (i % 5) {
    case 0: break;
    case 1:  // near the x axis
      a = std::ldexp(rng.uniform(-1.0, 1.0), -static_cast<int>(rng.below(60)));
      if (rng.below(2) != 0) a = pi - a;
      break;
    case 2:  // near the y axis
      a = 0.5 * pi + std::ldexp(rng.uniform(-1.0, 1.0), -static_cast<int>(rng.below(60)));
      break;
    case 3: {  // around the sector boundaries
      const double r = (rng.below(2) != 0 ? t8 : 1.0 / t8) * (1.0 + rng.uniform(-1e-6, 1e-6));
      y = static_cast<S>(mag * r);
      x = static_cast<S>(mag * (rng.below(2) != 0 ? 1.0 : -1.0));
      if (rng.below(2) != 0) y = -y;
      return;
    }
    default:  // near the diagonals
      a = (rng.below(2) != 0 ? 0.25 : 0.75) * pi + rng.uniform(-0.4, 0.4);
      break;
  }
  y = static_cast<S>(mag * std::sin(a));
  x = static_cast<S>(mag * std::cos(a));
}

template <typename S>
void check_special_values() {
  using L = std::numeric_limits<S>;
  const S pi = lieact::ScalarTraits<S>::pi();
  const S hp = lieact::ScalarTraits<S>::half_pi();
  const S inf = L::infinity();
  const S nan = L::quiet_NaN();
  const S z = S(0);
  // Signed zeros and exact axes: exact results with the C signs.
  LIEACT_CHECK(fm::atan2(z, z) == S(0) && !std::signbit(fm::atan2(z, z)));
  LIEACT_CHECK(fm::atan2(-z, z) == S(0) && std::signbit(fm::atan2(-z, z)));
  LIEACT_CHECK(fm::atan2(z, -z) == pi);
  LIEACT_CHECK(fm::atan2(-z, -z) == -pi);
  LIEACT_CHECK(fm::atan2(z, S(-3)) == pi);
  LIEACT_CHECK(fm::atan2(-z, S(-3)) == -pi);
  LIEACT_CHECK(fm::atan2(z, S(2)) == S(0) && !std::signbit(fm::atan2(z, S(2))));
  LIEACT_CHECK(fm::atan2(-z, S(2)) == S(0) && std::signbit(fm::atan2(-z, S(2))));
  LIEACT_CHECK(fm::atan2(S(1), z) == hp);
  LIEACT_CHECK(fm::atan2(S(1), -z) == hp);
  LIEACT_CHECK(fm::atan2(S(-5), z) == -hp);
  LIEACT_CHECK(fm::atan2(S(1), S(1)) == S(0.25) * pi);
  LIEACT_CHECK(fm::atan2(S(-7), S(-7)) == S(-0.75) * pi);
  // Infinities with finite partners, denormals, extreme ratios.
  LIEACT_CHECK(fm::atan2(inf, S(1)) == hp);
  LIEACT_CHECK(fm::atan2(-inf, S(-1)) == -hp);
  LIEACT_CHECK(fm::atan2(S(1), inf) == S(0));
  LIEACT_CHECK(fm::atan2(S(1), -inf) == pi);
  LIEACT_CHECK(fm::atan2(S(-1), -inf) == -pi);
  LIEACT_CHECK(fm::atan2(L::denorm_min(), L::denorm_min()) == S(0.25) * pi);
  LIEACT_CHECK(fm::atan2(L::max(), L::denorm_min()) == hp);
  LIEACT_CHECK(fm::atan2(L::denorm_min(), L::max()) == S(0));
  LIEACT_CHECK(fm::atan2(-L::denorm_min(), -L::max()) == -pi);
  LIEACT_CHECK(fm::atan2(L::min(), S(1)) == L::min());
  // NaN propagates; (inf, inf) is NaN by design (documented deviation from C).
  LIEACT_CHECK(std::isnan(fm::atan2(nan, S(1))));
  LIEACT_CHECK(std::isnan(fm::atan2(S(1), nan)));
  LIEACT_CHECK(std::isnan(fm::atan2(z, nan)));
  LIEACT_CHECK(std::isnan(fm::atan2(nan, z)));
  LIEACT_CHECK(std::isnan(fm::atan2(nan, nan)));
  LIEACT_CHECK(std::isnan(fm::atan2(inf, inf)));
  // The traits use it.
  LIEACT_CHECK(lieact::ScalarTraits<S>::atan2(S(0.3), S(-0.2)) == fm::atan2(S(0.3), S(-0.2)));
}

/// Odd in y exactly; worst error in ulps against `ref` over random pairs.
template <typename S, typename Ref>
double worst_ulps(std::uint64_t salt, int cases, Ref ref) {
  lieact::test::Rng rng = lieact::test::rng_for(salt);
  double worst = 0.0;
  for (int i = 0; i < cases; ++i) {
    S y = S(0);
    S x = S(1);
    random_pair(rng, i, y, x);
    const S got = fm::atan2(y, x);
    LIEACT_CHECK(fm::atan2(-y, x) == -got);
    const double e = ulps(got, ref(y, x));
    if (!(e <= worst)) worst = e;
  }
  return worst;
}

int cases() noexcept {
  return static_cast<int>((lieact::test::on_target() ? 2000u : 400000u) * lieact::test::scale());
}

}  // namespace

LIEACT_TEST(fast_math_atan2_special_values_double) { check_special_values<double>(); }
LIEACT_TEST(fast_math_atan2_special_values_float) { check_special_values<float>(); }

LIEACT_TEST(fast_math_atan2_accuracy_double) {
#if !defined(__arm__)
  const double worst = worst_ulps<double>(701, cases(), [](double y, double x) {
    return std::atan2(static_cast<long double>(y), static_cast<long double>(x));
  });
  lieact::test::print_value("fast atan2 double, worst ulps vs atan2l", worst);
  LIEACT_CHECK_LE(worst, 2.5);
#else
  const double worst = worst_ulps<double>(701, cases(), [](double y, double x) {
    return std::atan2(y, x);
  });
  lieact::test::print_value("fast atan2 double, worst ulps vs libm atan2", worst);
  LIEACT_CHECK_LE(worst, 3.5);
#endif
}

LIEACT_TEST(fast_math_atan2_accuracy_float) {
  const double worst = worst_ulps<float>(702, cases(), [](float y, float x) {
    return std::atan2(static_cast<double>(y), static_cast<double>(x));
  });
  lieact::test::print_value("fast atan2 float, worst ulps vs double atan2", worst);
  LIEACT_CHECK_LE(worst, 2.5);
}

/// The float sincos (LIEACT_FAST_SINCOSF): against double sin/cos of the same float argument,
/// the error of each result within 2 ulp of it, or 2^-24 absolute where the result is below
/// 2^-1 ulp-scale noise of the reduction (|result| < 2^-25 near the multiples of pi/2 at
/// large |x|); odd/even symmetry exact; NaN beyond the domain and for non-finite input.
/// Arguments: uniform in +-pi/4 (no reduction), +-10, +-1e4 and +-2^21, and each float within
/// 3 steps of k pi/2 for |k| <= 2e4 (host; fewer on the boards).
LIEACT_TEST(fast_math_sincos_float) {
  lieact::test::Rng rng = lieact::test::rng_for(703);
  double worst = 0.0;
  double worst_abs = 0.0;
  auto check = [&](float x) {
    float s = 0.0f, c = 0.0f;
    fm::sincos(x, s, c);
    const double rs = std::sin(static_cast<double>(x));
    const double rc = std::cos(static_cast<double>(x));
    for (const auto& [got, ref] : {std::pair{s, rs}, std::pair{c, rc}}) {
      const double abs_err = std::fabs(static_cast<double>(got) - ref);
      if (abs_err > worst_abs) worst_abs = abs_err;
      if (abs_err > 0x1.0p-25) {
        const double e = ulps(got, ref);
        if (e > worst) worst = e;
      }
    }
    float sn = 0.0f, cn = 0.0f;
    fm::sincos(-x, sn, cn);
    LIEACT_CHECK(sn == -s);
    LIEACT_CHECK(cn == c);
  };
  const double ranges[] = {0.785398, 10.0, 1e4, 0x1.0p21};
  const int n = cases();
  for (const double r : ranges)
    for (int i = 0; i < n; ++i) check(static_cast<float>(rng.uniform(-r, r)));
  const int kmax = lieact::test::on_target() ? 200 : 20000;
  for (int k = -kmax; k <= kmax; ++k) {
    float x = static_cast<float>(k * 1.57079632679489661923);
    for (int d = 0; d < 3; ++d) x = std::nextafter(x, -1e30f);
    for (int d = 0; d < 7; ++d, x = std::nextafter(x, 1e30f)) check(x);
  }
  for (const float x : {0.0f, 0x1.0p-149f, 0x1.0p-126f, 1e-20f, 0x1.0p21f}) check(x);
  float s = 1.0f, c = 1.0f;
  fm::sincos(0.0f, s, c);
  LIEACT_CHECK(s == 0.0f && c == 1.0f);
  for (const float x : {0x1.000002p21f, 1e30f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()}) {
    fm::sincos(x, s, c);
    LIEACT_CHECK(std::isnan(s) && std::isnan(c));
  }
  lieact::test::print_value("fast sincos float, worst ulps vs double sin/cos", worst);
  lieact::test::print_value("fast sincos float, worst absolute error", worst_abs);
  LIEACT_CHECK_LE(worst, 2.0);
  LIEACT_CHECK_LE(worst_abs, 0x1.0p-23);
}
