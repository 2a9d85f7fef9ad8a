/// Unit tests of the activation layer: TimeSpan arithmetic and freshness, features {s, p, t}
/// (thesis eq. 3.1-3.3), combination by BCH (eq. 3.13-3.17), distance (eq. 3.19-3.23) and
/// spatio-temporal correspondence (section 3.2.1), for float and double.

#include <lieact/activation/correspondence.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/lie/lie.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/random_lie.hpp>
#include <lieact_test/test.hpp>

using namespace lieact;
using lieact::test::Rng;
using lieact::test::rng_for;

namespace {

using lieact::test::cases;

using lieact::test::random_twist;

template <typename S>
double max_abs_diff(const Mat4<S>& a, const Mat4<S>& b) {
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

template <typename S>
double tol() {
  return sizeof(S) == 4 ? 2e-5 : 1e-12;
}

}  // namespace

LIEACT_TEST(time_span_overlap_average_hull) {
  const TimeSpan a{100, 200};
  const TimeSpan b{150, 400};
  const TimeSpan c{250, 300};
  LIEACT_CHECK(a.valid() && b.valid() && c.valid());
  LIEACT_CHECK(!(TimeSpan{5, 4}.valid()));
  LIEACT_CHECK(!(TimeSpan{-1, 4}.valid()));
  LIEACT_CHECK(!(TimeSpan{0, kTimeMax + 1}.valid()));
  LIEACT_CHECK(TimeSpan::at(kTimeMax).valid());
  LIEACT_CHECK(overlap(a, b) == 50);
  LIEACT_CHECK(overlap(b, a) == 50);
  LIEACT_CHECK(overlap(a, c) == -50);  // a gap of 50 ns
  LIEACT_CHECK((overlap(a, TimeSpan{200, 300}) == 0));
  LIEACT_CHECK(overlap(b, c) == 50);  // c inside b: c's length
  LIEACT_CHECK(average(a, b) == (TimeSpan{125, 300}));
  LIEACT_CHECK(hull(a, c) == (TimeSpan{100, 300}));
  LIEACT_CHECK(a.midpoint() == 150 && a.duration() == 100);
  // Extreme instants: no overflow in the differences or the averages.
  const TimeSpan lo = TimeSpan::at(0);
  const TimeSpan hi = TimeSpan::at(kTimeMax);
  LIEACT_CHECK(overlap(lo, hi) == -kTimeMax);
  LIEACT_CHECK(average(lo, hi).begin == kTimeMax / 2);
  LIEACT_CHECK(time_average(kTimeMax, kTimeMax - 1) == kTimeMax - 1);
  LIEACT_CHECK((TimeSpan{0, kTimeMax}.midpoint() == kTimeMax / 2));
}

LIEACT_TEST(time_freshness_window) {
  const FreshnessWindow w{1000, 200};
  const TimeNs now = 10000;
  LIEACT_CHECK((check_time(TimeSpan{8000, 9000}, now, w) == TimeCheck::Ok));  // ended 1000 ago
  LIEACT_CHECK((check_time(TimeSpan{8000, 8999}, now, w) == TimeCheck::Stale));
  LIEACT_CHECK((check_time(TimeSpan{10200, 10300}, now, w) == TimeCheck::Ok));  // 200 ahead
  LIEACT_CHECK((check_time(TimeSpan{10201, 10300}, now, w) == TimeCheck::Future));
  LIEACT_CHECK((check_time(TimeSpan{9000, 11000}, now, w) == TimeCheck::Ok));  // spans now
  LIEACT_CHECK((check_time(TimeSpan{11000, 9000}, now, w) == TimeCheck::Invalid));
  LIEACT_CHECK((check_time(TimeSpan{-5, 9000}, now, w) == TimeCheck::Invalid));
  LIEACT_CHECK((check_time(TimeSpan{0, 0}, -1, w) == TimeCheck::Invalid));
  LIEACT_CHECK((check_time(TimeSpan::at(kTimeMax), 0, FreshnessWindow{0, kTimeMax}) == TimeCheck::Ok));
  LIEACT_CHECK((check_time(TimeSpan::at(0), kTimeMax, FreshnessWindow{kTimeMax, 0}) == TimeCheck::Ok));
}

namespace {

template <typename S>
void feature_zero_and_apply() {
  Rng rng = rng_for(sizeof(S) * 11 + 1);
  const SE3<S> p = SE3<S>::exp(random_twist<S>(rng, 1.0, 1.0));
  FeatureSE3<S> f;
  f.p = p;
  // Zero activation is the identity transformation (eq. 3.3).
  LIEACT_CHECK(max_abs_diff<S>(apply(f).matrix(), p.matrix()) == 0.0);
  LIEACT_CHECK(f.t == (TimeSpan{0, 0}));
  f.s = random_twist<S>(rng, 1.0, 1.0);
  // T_p' = exp(s) T_p (eq. 3.2).
  LIEACT_CHECK_LE(max_abs_diff<S>(apply(f).matrix(), (SE3<S>::exp(f.s) * p).matrix()), tol<S>());
  FeatureSO3<S> r;
  r.s = Vec3<S>(S(0.1), S(-0.2), S(0.3));
  LIEACT_CHECK_LE(static_cast<double>(((SO3<S>::exp(r.s)).matrix() - apply(r).matrix()).cwiseAbs().maxCoeff()), tol<S>());
}

template <typename S>
void feature_combination() {
  Rng rng = rng_for(sizeof(S) * 13 + 2);
  const int n = cases(300, 30);
  double err = 0.0;
  double t_err = 0.0;
  for (int i = 0; i < n; ++i) {
    FeatureSE3<S> fx;
    FeatureSE3<S> fy;
    fx.s = random_twist<S>(rng, 1.0, 1.0);
    fy.s = random_twist<S>(rng, 1.0, 1.0);
    fx.p = SE3<S>::exp(random_twist<S>(rng, 0.5, 1.0));
    fy.p = SE3<S>::exp(random_twist<S>(rng, 0.5, 1.0));
    fx.t = TimeSpan{1000 + i, 2000 + 2 * i};
    fy.t = TimeSpan{1500, 2500 + i};
    const FeatureSE3<S> fz = combine(fx, fy);
    // exp(s_xy) = exp(s_x) exp(s_y) exactly (eq. 3.13), not exp(s_x + s_y) (eq. 3.4).
    const double e = max_abs_diff<S>(SE3<S>::exp(fz.s).matrix(),
                                     (SE3<S>::exp(fx.s) * SE3<S>::exp(fy.s)).matrix());
    if (e > err) err = e;
    // p-bar: the geodesic midpoint, equally far from both contexts.
    const S dx = distance(fx.p, fz.p, S(1));
    const S dy = distance(fz.p, fy.p, S(1));
    const double te = static_cast<double>(dx > dy ? dx - dy : dy - dx);
    if (te > t_err) t_err = te;
    LIEACT_CHECK(fz.t == average(fx.t, fy.t));
  }
  LIEACT_CHECK_LE(err, 10 * tol<S>());
  LIEACT_CHECK_LE(t_err, 10 * tol<S>());
  lieact::test::print_value("  max |exp(bch) - exp exp|", err);

  // Non-commutative in general, the plain sum when the rotations vanish (eq. 3.16).
  FeatureSE3<S> a;
  FeatureSE3<S> b;
  a.s << S(0.3), S(0), S(0), S(0), S(1), S(0);
  b.s << S(0), S(0.4), S(0), S(1), S(0), S(0);
  const Twist<S> ab = combine(a, b).s;
  const Twist<S> ba = combine(b, a).s;
  LIEACT_CHECK(static_cast<double>((ab - ba).cwiseAbs().maxCoeff()) > 1e-2);
  a.s << S(0), S(0), S(0), S(0.5), S(-1), S(2);
  b.s << S(0), S(0), S(0), S(0.25), S(3), S(-1);
  LIEACT_CHECK_LE(static_cast<double>((combine(a, b).s - (a.s + b.s)).cwiseAbs().maxCoeff()), tol<S>());
}

template <typename S>
void feature_distance_matches_bch() {
  Rng rng = rng_for(sizeof(S) * 17 + 3);
  const int n = cases(300, 30);
  double err = 0.0;
  for (int i = 0; i < n; ++i) {
    FeatureSE3<S> fx;
    FeatureSE3<S> fy;
    fx.s = random_twist<S>(rng, 1.0, 2.0);
    fy.s = random_twist<S>(rng, 1.0, 2.0);
    const S l = static_cast<S>(rng.uniform(0.1, 2.0));
    // dF = |BCH(s_y, -s_x)| (eq. 3.20) with the metric part scaled by 1/L.
    const Twist<S> d = bch(fy.s, Twist<S>(-fx.s));
    const S ref = ScalarTraits<S>::sqrt(d.template head<3>().squaredNorm() +
                                        d.template tail<3>().squaredNorm() / (l * l));
    const S got = feature_distance(fx, fy, l);
    const double e = static_cast<double>(got > ref ? got - ref : ref - got) / (1.0 + static_cast<double>(ref));
    if (e > err) err = e;
    LIEACT_CHECK_NEAR(feature_distance(fy, fx, l), got, 10 * tol<S>() * (1.0 + static_cast<double>(got)));
    LIEACT_CHECK_NEAR(weighted_feature_distance(fx, fy, S(0.5), l), S(0.5) * got, tol<S>() * (1.0 + static_cast<double>(got)));
  }
  LIEACT_CHECK_LE(err, 10 * tol<S>());
  FeatureSE3<S> f;
  f.s = random_twist<S>(rng, 1.0, 1.0);
  LIEACT_CHECK_LE(feature_distance(f, f, S(1)), tol<S>());
  LIEACT_CHECK((weighted_feature_distance(f, FeatureSE3<S>{}, S(-1), S(1)) == S(0)));
  const FeatureSE3<S> zero{};
  LIEACT_CHECK(weighted_feature_distance(f, zero, S(2), S(1)) == feature_distance(f, zero, S(1)));
  FeatureSO3<S> ra;
  FeatureSO3<S> rb;
  ra.s = Vec3<S>(S(0.2), S(0), S(0));
  rb.s = Vec3<S>(S(-0.3), S(0), S(0));
  LIEACT_CHECK_NEAR(feature_distance(ra, rb, S(1)), 0.5, tol<S>());
}

template <typename S>
void feature_correspondence() {
  CorrespondenceThresholds<S> th;
  th.min_overlap = 10;
  th.max_rotation = S(0.2);
  th.max_translation = S(0.1);
  LIEACT_CHECK(th.valid());
  FeatureSE3<S> fx;
  FeatureSE3<S> fy;
  fx.t = TimeSpan{0, 100};
  fy.t = TimeSpan{90, 200};  // overlap 10: exactly the threshold
  fy.p = SE3<S>(SO3<S>::exp(Vec3<S>(S(0), S(0), S(0.1))), Vec3<S>(S(0.03), S(0.04), S(0)));
  Correspondence<S> c = correspondence(fx, fy, th);
  LIEACT_CHECK(c.corresponds);
  LIEACT_CHECK(c.overlap == 10);
  LIEACT_CHECK_NEAR(c.rotation, 0.1, tol<S>());
  LIEACT_CHECK_NEAR(c.translation, 0.05, tol<S>());
  LIEACT_CHECK_NEAR(c.weight, 0.5 * 0.5, 10 * tol<S>());
  LIEACT_CHECK(corresponds(fy, fx, th));
  fy.t = TimeSpan{91, 200};  // overlap 9
  LIEACT_CHECK(!corresponds(fx, fy, th));
  LIEACT_CHECK(correspondence(fx, fy, th).weight == S(0));
  th.min_overlap = -50;  // tolerate a gap of up to 50 ns
  fy.t = TimeSpan{150, 200};
  LIEACT_CHECK(corresponds(fx, fy, th));
  fy.t = TimeSpan{151, 200};
  LIEACT_CHECK(!corresponds(fx, fy, th));
  fy.t = fx.t;
  fy.p = SE3<S>(SO3<S>::exp(Vec3<S>(S(0.25), S(0), S(0))), Vec3<S>::Zero());
  LIEACT_CHECK(!corresponds(fx, fy, th));  // rotation too far
  fy.p = SE3<S>(SO3<S>(), Vec3<S>(S(0), S(0), S(0.11)));
  LIEACT_CHECK(!corresponds(fx, fy, th));  // translation too far
  // Zero thresholds: only exact coincidence passes, with weight 1.
  CorrespondenceThresholds<S> exact;
  fy.p = fx.p;
  LIEACT_CHECK(correspondence(fx, fy, exact).corresponds);
  LIEACT_CHECK(correspondence(fx, fy, exact).weight == S(1));
  CorrespondenceThresholds<S> bad;
  bad.max_rotation = S(-1);
  LIEACT_CHECK(!bad.valid());
  // so(3) features: rotation criterion only.
  FeatureSO3<S> ra;
  FeatureSO3<S> rb;
  rb.p = SO3<S>::exp(Vec3<S>(S(0.15), S(0), S(0)));
  th.min_overlap = 0;
  LIEACT_CHECK(corresponds(ra, rb, th));
  rb.p = SO3<S>::exp(Vec3<S>(S(0.3), S(0), S(0)));
  LIEACT_CHECK(!corresponds(ra, rb, th));
}

}  // namespace

LIEACT_TEST(feature_zero_activation_and_apply_double) { feature_zero_and_apply<double>(); }
LIEACT_TEST(feature_zero_activation_and_apply_float) { feature_zero_and_apply<float>(); }
LIEACT_TEST(feature_combination_bch_double) { feature_combination<double>(); }
LIEACT_TEST(feature_combination_bch_float) { feature_combination<float>(); }
LIEACT_TEST(feature_distance_bch_double) { feature_distance_matches_bch<double>(); }
LIEACT_TEST(feature_distance_bch_float) { feature_distance_matches_bch<float>(); }
LIEACT_TEST(feature_correspondence_double) { feature_correspondence<double>(); }
LIEACT_TEST(feature_correspondence_float) { feature_correspondence<float>(); }
