// Accuracy of the core's SO(3)/SE(3) exp, log, composition and BCH against the independent
// extended-precision reference (lieact_test/reference.hpp), zone by zone:
//   angle 0 exactly, [1e-9, 1e-3] (log-uniform), (1e-3, pi - 1e-3), [pi - 1e-6, pi), pi
//   (exactly representable and conjugated pi rotations), translations up to 2 m.
// Required: double 1e-13 absolute (rad, m); float 2e-6 rad and 2e-6 max(1, |t|) m. Where the
// branch of log is ambiguous (at pi) the error is measured on the group,
// |log_ref(T_ref^-1 exp_ref(x))|. Host only (needs long double / __float128).
#include <lieact_test/reference.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstring>

namespace {

namespace ref = lieact::test::ref;
namespace acc = lieact::test::accuracy;
using ref::Ext;
using ref::Quad;
using ref::M4;
using ref::V6;

constexpr Ext kPi = 3.141592653589793238462643383279502884L;

// ---- the reference proves itself -------------------------------------------------------------

template <class R>
Ext max_orthonormality_defect(const M4<R>& t) {
  Ext worst = 0.0L;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      R d = R(0);
      for (int k = 0; k < 3; ++k) d += t(k, r) * t(k, c);
      if (r == c) d -= R(1);
      worst = std::fmax(worst, std::fabs(static_cast<Ext>(d)));
    }
  return worst;
}

V6<Ext> random_twist(lieact::test::Rng& rng, double max_angle, double max_v) {
  V6<Ext> x;
  Ext n2 = 0.0L;
  for (int i = 0; i < 3; ++i) {
    x[i] = static_cast<Ext>(rng.uniform(-1.0, 1.0));
    n2 += x[i] * x[i];
  }
  const Ext th = static_cast<Ext>(rng.uniform(0.0, max_angle));
  const Ext s = n2 > 0.0L ? th / std::sqrt(n2) : 0.0L;
  for (int i = 0; i < 3; ++i) {
    x[i] *= s;
    x[3 + i] = static_cast<Ext>(rng.uniform(-max_v, max_v));
  }
  return x;
}

/// Rotation about z by th with translation along a screw: closed forms in long double.
LIEACT_TEST(reference_exp_matches_closed_forms) {
  Ext worst = 0.0L;
  for (int i = 0; i <= 200; ++i) {
    const Ext th = kPi * static_cast<Ext>(i) / 200.0L;
    const Ext v[3] = {0.3L, -1.2L, 0.7L};
    const M4<Ext> t = ref::exp_se3<Ext>({0.0L, 0.0L, th, v[0], v[1], v[2]});
    const Ext c = std::cos(th), s = std::sin(th);
    // V v with V = I + a hat(w) + b hat(w)^2, w = th e_z.
    const Ext a = th == 0.0L ? 0.5L : (1.0L - c) / (th * th);
    const Ext b = th < 1e-2L ? 1.0L / 6.0L - th * th / 120.0L : (th - s) / (th * th * th);
    const Ext wv[3] = {-th * v[1], th * v[0], 0.0L};
    const Ext wwv[3] = {-th * wv[1], th * wv[0], 0.0L};
    const Ext expect[3][4] = {{c, -s, 0.0L, v[0] + a * wv[0] + b * wwv[0]},
                              {s, c, 0.0L, v[1] + a * wv[1] + b * wwv[1]},
                              {0.0L, 0.0L, 1.0L, v[2] + a * wv[2] + b * wwv[2]}};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 4; ++k) worst = std::fmax(worst, std::fabs(t(r, k) - expect[r][k]));
  }
  LIEACT_CHECK_LE(static_cast<double>(worst), 5e-18);
  // Pure translation: exactly [I v].
  const M4<Ext> t = ref::exp_se3<Ext>({0.0L, 0.0L, 0.0L, 1.5L, -2.0L, 0.25L});
  LIEACT_CHECK(t(0, 0) == 1.0L && t(1, 1) == 1.0L && t(2, 2) == 1.0L && t(0, 1) == 0.0L);
  LIEACT_CHECK(t(0, 3) == 1.5L && t(1, 3) == -2.0L && t(2, 3) == 0.25L);
}

LIEACT_TEST(reference_exp_is_orthonormal_and_agrees_across_precisions) {
  lieact::test::Rng rng = lieact::test::rng_for(0x4EF01);
  Ext worst_ld = 0.0L, worst_q = 0.0L, diff = 0.0L;
  for (int i = 0; i < 40; ++i) {
    const V6<Ext> x = random_twist(rng, 3.141592653589793, 2.0);
    V6<Quad> xq;
    for (int k = 0; k < 6; ++k) xq[k] = static_cast<Quad>(x[k]);
    const M4<Ext> t = ref::exp_se3(x);
    const M4<Quad> tq = ref::exp_se3(xq);
    worst_ld = std::fmax(worst_ld, max_orthonormality_defect(t));
    worst_q = std::fmax(worst_q, max_orthonormality_defect(tq));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        diff = std::fmax(diff, std::fabs(t(r, c) - static_cast<Ext>(tq(r, c))));
  }
  lieact::test::print_value("reference orthonormality defect, long double", static_cast<double>(worst_ld));
  lieact::test::print_value("reference orthonormality defect, __float128", static_cast<double>(worst_q));
  lieact::test::print_value("reference exp, long double vs __float128", static_cast<double>(diff));
  LIEACT_CHECK_LE(static_cast<double>(worst_ld), 1e-17);
  LIEACT_CHECK_LE(static_cast<double>(worst_q), 1e-30);
  LIEACT_CHECK_LE(static_cast<double>(diff), 1e-17);
}

LIEACT_TEST(reference_group_identities) {
  lieact::test::Rng rng = lieact::test::rng_for(0x4EF02);
  Ext inv = 0.0L, twice = 0.0L;
  for (int i = 0; i < 200; ++i) {
    const V6<Ext> x = random_twist(rng, 3.141592653589793, 2.0);
    V6<Ext> neg, dbl;
    for (int k = 0; k < 6; ++k) {
      neg[k] = -x[k];
      dbl[k] = 2.0L * x[k];
    }
    const M4<Ext> t = ref::exp_se3(x);
    inv = std::fmax(inv, ref::max_abs_diff(ref::compose(t, ref::exp_se3(neg)), ref::eye4<Ext>()));
    inv = std::fmax(inv, ref::max_abs_diff(ref::inverse(t), ref::exp_se3(neg)));
    twice = std::fmax(twice, ref::max_abs_diff(ref::compose(t, t), ref::exp_se3(dbl)));
  }
  LIEACT_CHECK_LE(static_cast<double>(inv), 1e-17);
  LIEACT_CHECK_LE(static_cast<double>(twice), 3e-17);
}

/// log_ref inverts exp_ref over [0, pi) (log-uniform small angles too), converges from a
/// perturbed guess to the same point, and at pi returns a twist whose exp is the input.
LIEACT_TEST(reference_log_inverts_exp) {
  lieact::test::Rng rng = lieact::test::rng_for(0x4EF03);
  Ext worst = 0.0L, from_guess = 0.0L, at_pi = 0.0L;
  for (int i = 0; i < 300; ++i) {
    V6<Ext> x = random_twist(rng, 3.141592653589793, 2.0);
    if (i % 3 == 1) {  // angle log-uniform in [1e-12, 1e-2]
      const Ext n = ref::norm3(ref::rot_part(x));
      const Ext th = static_cast<Ext>(std::pow(10.0, rng.uniform(-12.0, -2.0)));
      for (int k = 0; k < 3; ++k) x[k] *= th / n;
    }
    const M4<Ext> t = ref::exp_se3(x);
    const V6<Ext> y = ref::log_se3(t);
    V6<Ext> g = x;
    for (int k = 0; k < 6; ++k) g[k] += static_cast<Ext>(rng.uniform(-1e-3, 1e-3));
    const V6<Ext> yg = ref::log_se3(t, &g);
    for (int k = 0; k < 6; ++k) {
      worst = std::fmax(worst, std::fabs(y[k] - x[k]));
      from_guess = std::fmax(from_guess, std::fabs(yg[k] - y[k]));
    }
    // A pi rotation about a random axis with a translation.
    ref::V3<Ext> n{x[0], x[1], x[2]};
    const Ext nn = ref::norm3(n);
    if (nn == 0.0L) continue;
    M4<Ext> p = ref::eye4<Ext>();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) p(r, c) = 2.0L * n[r] * n[c] / (nn * nn) - (r == c ? 1.0L : 0.0L);
      p(r, 3) = x[3 + r];
    }
    const V6<Ext> z = ref::log_se3(p);
    const ref::PoseError<Ext> e = ref::group_error(p, ref::exp_se3(z));
    at_pi = std::fmax(at_pi, std::fmax(e.rot, e.trans));
    at_pi = std::fmax(at_pi, std::fabs(ref::norm3(ref::rot_part(z)) - kPi));
  }
  LIEACT_CHECK_LE(static_cast<double>(worst), 1e-17);
  LIEACT_CHECK_LE(static_cast<double>(from_guess), 1e-17);
  LIEACT_CHECK_LE(static_cast<double>(at_pi), 1e-17);
}

/// The polar projection of a symmetric near-pi-rotation double matrix is an exact pi rotation,
/// and the projection of a rotation is itself.
LIEACT_TEST(reference_projection) {
  lieact::test::Rng rng = lieact::test::rng_for(0x4EF04);
  Ext sym = 0.0L, ang = 0.0L, ortho = 0.0L, fixed = 0.0L;
  for (int i = 0; i < 100; ++i) {
    const V6<Ext> x = random_twist(rng, 1.0, 0.0);
    const Ext nn = ref::norm3(ref::rot_part(x));
    M4<Ext> m = ref::eye4<Ext>();
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) {
        const double e = static_cast<double>(2.0L * x[r] * x[c] / (nn * nn) - (r == c ? 1.0L : 0.0L));
        m(r, c) = e;
        m(c, r) = e;
      }
    const M4<Ext> p = ref::project(m);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) sym = std::fmax(sym, std::fabs(p(r, c) - p(c, r)));
    ortho = std::fmax(ortho, max_orthonormality_defect(p));
    ang = std::fmax(ang, std::fabs(ref::angle(p) - kPi));
    const M4<Ext> q = ref::exp_se3(random_twist(rng, 3.14, 1.0));
    fixed = std::fmax(fixed, ref::max_abs_diff(ref::project(q), q));
  }
  LIEACT_CHECK_LE(static_cast<double>(sym), 1e-18);
  LIEACT_CHECK_LE(static_cast<double>(ortho), 1e-18);
  LIEACT_CHECK_LE(static_cast<double>(ang), 1e-17);
  LIEACT_CHECK_LE(static_cast<double>(fixed), 1e-17);
}

// ---- the core against the reference ----------------------------------------------------------

void report_worst(acc::Op op, acc::Scalar s, acc::Zone z, const acc::Cell& c) {
  lieact::test::print("lie_accuracy: ");
  lieact::test::print(acc::name(op));
  lieact::test::print(" ");
  lieact::test::print(acc::name(s));
  lieact::test::print(" zone ");
  lieact::test::print(acc::name(z));
  lieact::test::print(c.pass ? " ok\n" : " FAILED\n");
  lieact::test::print_value("  max error (normalised)", c.max_err);
  lieact::test::print_value("  max rotation error [rad]", c.max_rot);
  lieact::test::print_value("  max translation error [m]", c.max_trans);
  if (c.pass) return;
  lieact::test::print_u64("  branch violations", static_cast<std::uint64_t>(c.branch_violations));
  lieact::test::print_u64("  worst case index", static_cast<std::uint64_t>(c.worst_case));
  lieact::test::print("  worst case inputs (IEEE bit patterns of doubles; ");
  lieact::test::print(acc::input_layout(op));
  lieact::test::print("):\n");
  for (int k = 0; k < c.n_inputs; ++k) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &c.worst_input[k], sizeof bits);
    lieact::test::print_u64("   ", bits);
  }
}

/// Runs every zone of one operation: `per_zone` cases each (times the run's scale).
void check_op(acc::Op op, acc::Scalar s, int per_zone, std::uint64_t salt) {
  lieact::test::Rng rng = lieact::test::rng_for(salt);
  const std::uint64_t cell_seed = rng.next_u64();
  const int n = per_zone * static_cast<int>(lieact::test::scale());
  const double tol = acc::tolerance(s);
  bool all = true;
  double worst = 0.0;
  int violations = 0;
  for (int zi = 0; zi < static_cast<int>(acc::Zone::count); ++zi) {
    const auto z = static_cast<acc::Zone>(zi);
    const acc::Cell c = acc::measure(op, s, z, n, cell_seed);
    if (!c.pass) report_worst(op, s, z, c);
    all = all && c.pass;
    worst = std::fmax(worst, c.max_err);
    violations += c.branch_violations;
  }
  LIEACT_CHECK_LE(static_cast<double>(violations), 0.0);
  LIEACT_CHECK_LE(worst, tol);
  LIEACT_CHECK(all);
}

// Cases per zone and scalar: about 1.6 s in total at -O2; unoptimised and sanitizer builds
// run fewer (LIEACT_TEST_SCALE multiplies either).
#if defined(__OPTIMIZE__) && !defined(__SANITIZE_ADDRESS__)
constexpr int kCases = 2000;
#else
constexpr int kCases = 300;
#endif
constexpr int kCasesBch = kCases;

LIEACT_TEST(so3_exp_accuracy_double) { check_op(acc::Op::so3_exp, acc::Scalar::f64, kCases, 0xACC01); }
LIEACT_TEST(so3_exp_accuracy_float) { check_op(acc::Op::so3_exp, acc::Scalar::f32, kCases, 0xACC02); }
LIEACT_TEST(so3_log_accuracy_double) { check_op(acc::Op::so3_log, acc::Scalar::f64, kCases, 0xACC03); }
LIEACT_TEST(so3_log_accuracy_float) { check_op(acc::Op::so3_log, acc::Scalar::f32, kCases, 0xACC04); }
LIEACT_TEST(se3_exp_accuracy_double) { check_op(acc::Op::se3_exp, acc::Scalar::f64, kCases, 0xACC05); }
LIEACT_TEST(se3_exp_accuracy_float) { check_op(acc::Op::se3_exp, acc::Scalar::f32, kCases, 0xACC06); }
LIEACT_TEST(se3_log_accuracy_double) { check_op(acc::Op::se3_log, acc::Scalar::f64, kCases, 0xACC07); }
LIEACT_TEST(se3_log_accuracy_float) { check_op(acc::Op::se3_log, acc::Scalar::f32, kCases, 0xACC08); }
LIEACT_TEST(se3_compose_accuracy_double) { check_op(acc::Op::compose, acc::Scalar::f64, kCases, 0xACC09); }
LIEACT_TEST(se3_compose_accuracy_float) { check_op(acc::Op::compose, acc::Scalar::f32, kCases, 0xACC0A); }
LIEACT_TEST(bch_accuracy_double) { check_op(acc::Op::bch, acc::Scalar::f64, kCasesBch, 0xACC0B); }
LIEACT_TEST(bch_accuracy_float) { check_op(acc::Op::bch, acc::Scalar::f32, kCasesBch, 0xACC0C); }
/// exp(log(T)) reproduces T, including exact and conjugated pi rotations (valid branch).
LIEACT_TEST(se3_exp_log_round_trip_double) {
  check_op(acc::Op::exp_log_round_trip, acc::Scalar::f64, kCases, 0xACC0D);
}
LIEACT_TEST(se3_exp_log_round_trip_float) {
  check_op(acc::Op::exp_log_round_trip, acc::Scalar::f32, kCases, 0xACC0E);
}

}  // namespace
