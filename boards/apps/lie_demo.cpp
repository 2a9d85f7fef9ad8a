// The Lie demo: what the core computes on the board, with its own error checks. It prints a
// short report (round trips over the whole rotation range, composing an increment stream,
// BCH against its series, distances, interpolation) in float (hardware FPU on the M4F) and
// double, and exits 0 when every error is within the documented tolerances.
#include <lieact/board/board.hpp>
#include <lieact/lie/lie.hpp>
#include <lieact/util/format.hpp>

namespace {

using lieact::SE3;
using lieact::Twist;

void put(const char* s) { lieact::board::write(s); }
void put_sci(double v) {
  char buf[32];
  lieact::fmt::put_sci(buf, sizeof buf, v, 2);
  put(buf);
}

int g_failures = 0;

void verdict(double err, double tol) {
  put_sci(err);
  if (!(err <= tol)) {
    put(" (FAIL > ");
    put_sci(tol);
    put(")");
    ++g_failures;
  }
}

template <typename S>
double max_abs(const Twist<S>& x) {
  return static_cast<double>(x.cwiseAbs().maxCoeff());
}

/// On-group error |log(a^-1 b)|, valid also where the log branch is ambiguous (at pi).
template <typename S>
double group_error(const SE3<S>& a, const SE3<S>& b) {
  return max_abs<S>((a.inverse() * b).log());
}

template <typename S>
Twist<S> twist(double angle, double tx) {
  Twist<double> x;
  x << 0.48, -0.6, 0.64, tx, -0.3 * tx, 0.5;  // unit rotation axis
  x.head<3>() *= angle;
  return x.cast<S>();
}

template <typename S>
void section(const char* name, double tol) {
  put("\n[");
  put(name);
  put("]\n");
  put("  exp/log round trip, on-group error, |t| ~ 1.2 m:\n");
  const double angles[] = {0.0, 1e-9, 1e-4, 0.5, 2.0, 3.141592653589793 - 1e-6, 3.141592653589793};
  const char* labels[] = {"0", "1e-9", "1e-4", "0.5", "2.0", "pi-1e-6", "pi"};
  for (int i = 0; i < 7; ++i) {
    const Twist<S> x = twist<S>(angles[i], 1.0);
    const SE3<S> T = SE3<S>::exp(x);
    put("    angle ");
    put(labels[i]);
    put(": ");
    verdict(group_error<S>(SE3<S>::exp(T.log()), T), tol);
    put("\n");
  }

  // A 1 kHz increment stream for one second: compose, re-normalise every 100 cycles, compare
  // with the exact closed form exp(1000 x).
  const Twist<S> dx = twist<S>(1e-3, 0.2) * S(1e-3);
  SE3<S> T = SE3<S>::identity();
  for (int k = 1; k <= 1000; ++k) {
    T = T * SE3<S>::exp(dx);
    if (k % 100 == 0) T = T.normalized();
  }
  put("  1000 composed increments vs exp(1000 dx): ");
  verdict(group_error<S>(T, SE3<S>::exp(dx * S(1000))), tol * 200);
  put("\n");

  // Two increments (camera feature and arm motion): exact BCH against the series.
  const Twist<S> a = twist<S>(0.05, 0.1) * S(0.5);
  Twist<S> b;
  b << S(-0.02), S(0.03), S(0.01), S(0.04), S(0.0), S(-0.02);
  const Twist<S> exact = lieact::bch(a, b);
  put("  bch(a, b) vs log(exp a exp b): ");
  verdict(group_error<S>(SE3<S>::exp(exact), SE3<S>::exp(a) * SE3<S>::exp(b)), tol);
  put("\n");
  for (int order = 1; order <= 3; ++order) {
    put("    series order ");
    char o[2] = {static_cast<char>('0' + order), '\0'};
    put(o);
    put(" error: ");
    put_sci(max_abs<S>(lieact::bch_series(a, b, order) - exact));
    put("\n");
  }

  const SE3<S> P = SE3<S>::exp(twist<S>(0.3, 0.5));
  const SE3<S> Q = SE3<S>::exp(twist<S>(0.9, 0.2));
  put("  distance(P, Q), length scale 0.5 m: ");
  put_sci(static_cast<double>(lieact::distance(P, Q, S(0.5))));
  put("\n  interpolate(P, Q, 1/2) = M: the halves P^-1 M and M^-1 Q agree to ");
  const SE3<S> mid = lieact::interpolate(P, Q, S(0.5));
  verdict(group_error<S>(P.inverse() * mid, mid.inverse() * Q), tol);
  put("\n");
}

}  // namespace

int main() {
  put("lieact ");
  put("Lie demo on ");
  put(lieact_board_name());
  put("\n");
  section<float>("float", 2e-6 * 2);
  section<double>("double", 1e-13);
  put("\nreport: ");
  if (g_failures == 0) {
    put("all errors within tolerance\n");
  } else {
    char buf[12];
    lieact::fmt::put_i64(buf, sizeof buf, g_failures);
    put(buf);
    put(" errors above tolerance\n");
  }
  return g_failures == 0 ? 0 : 1;
}
