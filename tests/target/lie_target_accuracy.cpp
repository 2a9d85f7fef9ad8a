// Accuracy of the core's double and float SO(3)/SE(3) exp, log, from_matrix, composition and
// exp(log(T)) against tables computed on the host with the __float128 reference
// (lie_reference_tables.inc, written by gen_lie_tables.cpp). Runs on every platform,
// including the Cortex-M boards under QEMU: no type wider than double, no stdio.
//
// Required: double 1e-13 absolute (rad, m; |t| <= 2 m); float 2e-6 rad and 2e-6 max(1, |t|) m.
// Where the branch of log is ambiguous (the reference angle within 1e-9 (double) or 1e-4
// (float) of pi) either side of pi is accepted, and |w| may exceed pi by 8 eps only.
// Float runs over the cases whose inputs are floats (float_exact).
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>
#include <lieact_test/test.hpp>

#include "lie_reference_tables.inc"

namespace {

namespace tb = lieact::test::tables;
using lieact::Mat3;
using lieact::Mat4;
using lieact::SE3;
using lieact::SO3;
using lieact::Twist;
using lieact::Vec3;

constexpr double kPi = 3.141592653589793238462643383279502884;

template <class S>
struct Req;
template <>
struct Req<double> {
  static constexpr double tol = 1e-13;        ///< rad, and m (absolute)
  static constexpr double pi_margin = 1e-9;   ///< branch ambiguous nearer to pi than this
  static constexpr double eps = 0x1.0p-52;
  static double trans_scale(double) { return 1.0; }
};
template <>
struct Req<float> {
  static constexpr double tol = 2e-6;  ///< rad, and m relative to max(1, |t|)
  static constexpr double pi_margin = 1e-4;
  static constexpr double eps = 0x1.0p-23;
  static double trans_scale(double t) { return t > 1.0 ? t : 1.0; }
};

double sqrt_d(double v) { return lieact::ScalarTraits<double>::sqrt(v); }
/// max that keeps NaN (so a NaN result fails the check).
double fmax_d(double a, double b) {
  if (a != a || b != b) return a + b;
  return a < b ? b : a;
}

double norm3(double a, double b, double c) { return sqrt_d(a * a + b * b + c * c); }
double t_norm(const double (&m)[12]) { return norm3(m[3], m[7], m[11]); }

template <class S>
Mat4<S> to_mat4(const double (&a)[12]) {
  Mat4<S> m = Mat4<S>::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = static_cast<S>(a[4 * r + c]);
  return m;
}
template <class S>
Mat3<S> to_mat3(const double (&a)[12]) {
  Mat3<S> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = static_cast<S>(a[4 * r + c]);
  return m;
}
template <class S>
Twist<S> to_twist(const double (&a)[6]) {
  Twist<S> x;
  for (int i = 0; i < 6; ++i) x(i) = static_cast<S>(a[i]);
  return x;
}

/// Rotation error ||R - R_ref||_F / sqrt 2 (the angle, to first order).
template <class M>
double rot_err(const M& m, const double (&a)[12]) {
  double f = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(m(r, c)) - a[4 * r + c];
      f += d * d;
    }
  return sqrt_d(0.5 * f);
}
template <class S>
double trans_err(const Mat4<S>& m, const double (&a)[12]) {
  return norm3(static_cast<double>(m(0, 3)) - a[3], static_cast<double>(m(1, 3)) - a[7],
               static_cast<double>(m(2, 3)) - a[11]);
}
/// max(rotation error, translation error / scale) of a pose result; NaN gives NaN.
template <class S>
double pose_err(const Mat4<S>& m, const double (&a)[12], double t) {
  return fmax_d(rot_err(m, a), trans_err(m, a) / Req<S>::trans_scale(t));
}
template <class S>
double twist_err(const Twist<S>& x, const double (&a)[6], double t, bool with_v) {
  const double ew = norm3(static_cast<double>(x(0)) - a[0], static_cast<double>(x(1)) - a[1],
                          static_cast<double>(x(2)) - a[2]);
  if (!with_v) return ew;
  const double ev = norm3(static_cast<double>(x(3)) - a[3], static_cast<double>(x(4)) - a[4],
                          static_cast<double>(x(5)) - a[5]);
  return fmax_d(ew, ev / Req<S>::trans_scale(t));
}

template <class S>
bool runs(bool float_exact) {
  return sizeof(S) >= sizeof(double) || float_exact;
}

void report(const char* what, const char* zone, unsigned index) {
  lieact::test::print("lie_target_accuracy: ");
  lieact::test::print(what);
  lieact::test::print(" zone ");
  lieact::test::print(zone);
  lieact::test::print_u64(" case", index);
}

/// Records e <= tol, naming the failing case first.
template <class S>
void expect(double e, const char* what, const char* zone, unsigned index) {
  if (!(e <= Req<S>::tol)) report(what, zone, index);
  LIEACT_CHECK_LE(e, Req<S>::tol);
}

template <class S>
void check_exp() {
  unsigned i = 0;
  for (const tb::ExpCase& c : tb::kExpCases) {
    if (runs<S>(c.float_exact)) {
      const Twist<S> x = to_twist<S>(c.x);
      const double t = fmax_d(t_norm(c.T), norm3(c.x[3], c.x[4], c.x[5]));
      expect<S>(pose_err(SE3<S>::exp(x).matrix(), c.T, t), "SE3 exp", c.zone, i);
      const Vec3<S> w = x.template head<3>();
      expect<S>(rot_err(SO3<S>::exp(w).matrix(), c.T), "SO3 exp", c.zone, i);
    }
    ++i;
  }
  LIEACT_CHECK(i >= 10);
}

template <class S>
void check_log() {
  unsigned i = 0;
  for (const tb::LogCase& c : tb::kLogCases) {
    if (runs<S>(c.float_exact)) {
      const double t = t_norm(c.P);
      const bool ambiguous = kPi - norm3(c.x[0], c.x[1], c.x[2]) < Req<S>::pi_margin;
      const SE3<S> pose = SE3<S>::from_matrix(to_mat4<S>(c.M));
      expect<S>(pose_err(pose.matrix(), c.P, t), "SE3 from_matrix", c.zone, i);

      const Twist<S> x = pose.log();
      double e = twist_err(x, c.x, t, true);
      if (ambiguous) {
        const double ea = twist_err(x, c.x_alt, t, true);
        if (ea < e) e = ea;
      }
      expect<S>(e, "SE3 log", c.zone, i);
      const double th = norm3(static_cast<double>(x(0)), static_cast<double>(x(1)),
                              static_cast<double>(x(2)));
      if (!(th <= kPi * (1.0 + 8.0 * Req<S>::eps))) report("SE3 log branch", c.zone, i);
      LIEACT_CHECK_LE(th, kPi * (1.0 + 8.0 * Req<S>::eps));

      const Vec3<S> w = SO3<S>::from_matrix(to_mat3<S>(c.M)).log();
      Twist<S> wx = Twist<S>::Zero();
      wx.template head<3>() = w;
      double ew = twist_err(wx, c.x, t, false);
      if (ambiguous) {
        const double ea = twist_err(wx, c.x_alt, t, false);
        ew = ew < ea ? ew : ea;
      }
      expect<S>(ew, "SO3 log", c.zone, i);

      expect<S>(pose_err(SE3<S>::exp(x).matrix(), c.P, t), "exp(log T)", c.zone, i);
    }
    ++i;
  }
  LIEACT_CHECK(i >= 10);
}

template <class S>
void check_compose() {
  unsigned i = 0;
  for (const tb::ComposeCase& c : tb::kComposeCases) {
    if (runs<S>(c.float_exact)) {
      const double t = fmax_d(fmax_d(t_norm(c.A), t_norm(c.B)), t_norm(c.AB));
      const Mat4<S> ab =
          (SE3<S>::from_matrix(to_mat4<S>(c.A)) * SE3<S>::from_matrix(to_mat4<S>(c.B))).matrix();
      expect<S>(pose_err(ab, c.AB, t), "compose", c.zone, i);
    }
    ++i;
  }
  LIEACT_CHECK(i >= 5);
}

LIEACT_TEST(lie_table_exp_double) { check_exp<double>(); }
LIEACT_TEST(lie_table_exp_float) { check_exp<float>(); }
LIEACT_TEST(lie_table_log_double) { check_log<double>(); }
LIEACT_TEST(lie_table_log_float) { check_log<float>(); }
LIEACT_TEST(lie_table_compose_double) { check_compose<double>(); }
LIEACT_TEST(lie_table_compose_float) { check_compose<float>(); }

}  // namespace
