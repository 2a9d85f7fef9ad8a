// The fixed-point Lie demo: the Lie core on SE3fx (Fixed<28>: rotation entries, angles,
// metres, one LSB = 2^-28 = 3.73e-9) with integer arithmetic only, for boards without an FPU
// (the cortex-m3 image contains no floating-point code: checked by the build test
// no_float_in_app_images). It prints round trips over the whole rotation range, a composed
// 1 kHz increment stream against its closed form, BCH against its series and the saturation
// status of the checked members, all errors in LSBs, and exits 0 when every error is within
// the tolerances of docs/fixed_point.md.
#include <lieact/board/board.hpp>
#include <lieact/lie/bch.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/util/format.hpp>

#include <cstdint>

namespace {

using lieact::FixedStatus;
using lieact::SE3fx;
using Q = lieact::LieFixed;
using lieact::Twistfx;

void put(const char* s) { lieact::board::write(s); }
void put_int(std::int64_t v) {
  char buf[24];
  lieact::fmt::put_i64(buf, sizeof buf, v);
  put(buf);
}

int g_failures = 0;

/// Prints "N LSB (~M nano)" and counts a failure above `tol` LSB.
void verdict(std::int64_t lsb, std::int64_t tol) {
  put_int(lsb);
  put(" LSB (~");
  put_int((lsb * 3725) / 1000);
  put("e-9)");
  if (lsb > tol) {
    put(" (FAIL > ");
    put_int(tol);
    put(" LSB)");
    ++g_failures;
  }
}

std::int64_t diff_lsb(Q a, Q b) {
  const std::int64_t d = std::int64_t{a.raw()} - b.raw();
  return d < 0 ? -d : d;
}

/// Largest entry difference of the rotation matrices and translations, in LSB.
std::int64_t pose_error(const SE3fx& a, const SE3fx& b) {
  std::int64_t e = 0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const std::int64_t d = diff_lsb(a.rotation_matrix()(r, c), b.rotation_matrix()(r, c));
      if (d > e) e = d;
    }
    const std::int64_t d = diff_lsb(a.translation()(r), b.translation()(r));
    if (d > e) e = d;
  }
  return e;
}

std::int64_t twist_error(const Twistfx& a, const Twistfx& b) {
  std::int64_t e = 0;
  for (int i = 0; i < 6; ++i) {
    const std::int64_t d = diff_lsb(a(i), b(i));
    if (d > e) e = d;
  }
  return e;
}

/// Unit rotation axis (0.48, -0.6, 0.64) times `angle`, translation part (tx, -0.3 tx, 0.5).
Twistfx twist(Q angle, Q tx) {
  constexpr Q ax(0.48);
  constexpr Q ay(-0.6);
  constexpr Q az(0.64);
  constexpr Q k03(-0.3);
  constexpr Q half(0.5);
  Twistfx x;
  x << ax * angle, ay * angle, az * angle, tx, k03 * tx, half;
  return x;
}

}  // namespace

int main() {
  put("lieact fixed-point Lie demo (SE3fx = SE3<Fixed<28>>, 1 LSB = 3.73e-9) on ");
  put(lieact_board_name());
  put("\n\n  exp/log round trip exp(log T) vs T, |t| ~ 1.2 m:\n");
  constexpr Q kAngles[] = {Q(0.0),  Q(1e-8), Q(1e-4), Q(0.5),
                           Q(2.0),  Q(2.9),  Q(3.141592653589793 - 1e-6), Q(3.141592653589793)};
  const char* labels[] = {"0", "1e-8", "1e-4", "0.5", "2.0", "2.9", "pi-1e-6", "pi"};
  constexpr Q kOne(1.0);
  for (int i = 0; i < 8; ++i) {
    FixedStatus st;
    const SE3fx T = SE3fx::exp(twist(kAngles[i], kOne), st);
    const SE3fx back = SE3fx::exp(T.log(st), st);
    put("    angle ");
    put(labels[i]);
    put(": ");
    verdict(pose_error(back, T), 24);
    if (!st.ok()) {
      put(" (FAIL: saturated)");
      ++g_failures;
    }
    put("\n");
  }

  // A 1 kHz increment stream for one second, re-orthonormalised every 100 cycles, against
  // the closed form exp(1000 dx).
  // dx: 1 rad/s and ~0.5 m/s at 1 kHz; 1000 dx is formed exactly on the raw values.
  constexpr Q kMilli(1e-3);
  constexpr Q kTwoTenths(0.2);
  const Twistfx dx = twist(kOne, kTwoTenths) * kMilli;
  Twistfx total;
  for (int i = 0; i < 6; ++i) total(i) = Q::from_raw(dx(i).raw() * 1000);
  SE3fx T;
  for (int k = 1; k <= 1000; ++k) {
    T = T * SE3fx::exp(dx);
    if (k % 100 == 0) T = T.reorthonormalized();
  }
  put("  1000 composed increments vs exp(1000 dx): ");
  verdict(pose_error(T, SE3fx::exp(total)), 2700);  // 1e-5
  put("\n");

  // Two increments (camera feature and arm motion): exact BCH against the order-3 series.
  constexpr Q kA[] = {Q(0.012), Q(-0.015), Q(0.016), Q(0.05), Q(-0.015), Q(0.25)};
  constexpr Q kB[] = {Q(-0.02), Q(0.03), Q(0.01), Q(0.04), Q(0.0), Q(-0.02)};
  Twistfx a;
  Twistfx b;
  for (int i = 0; i < 6; ++i) {
    a(i) = kA[i];
    b(i) = kB[i];
  }
  FixedStatus st;
  const Twistfx exact = lieact::bch(a, b, st);
  put("  bch(a, b) vs its order-3 series (truncation ~|x|^4): ");
  verdict(twist_error(exact, lieact::bch_series(a, b, 3)), 2000);
  put(st.ok() ? "\n" : " (FAIL: saturated)\n");
  if (!st.ok()) ++g_failures;

  // Saturation is reported by the checked members, not hidden.
  put("  saturation status: exp of |w| = 12 (out of range): ");
  st.clear();
  constexpr Q kSeven(7.0);
  Twistfx big = Twistfx::Zero();
  big(0) = big(1) = big(2) = kSeven;
  (void)SE3fx::exp(big, st);
  put(st.overflow() ? "reported" : "NOT reported (FAIL)");
  if (!st.overflow()) ++g_failures;
  put("; log at |t| = 6 m, angle pi (|v| = 3 pi > 8): ");
  st.clear();
  constexpr Q kSix(6.0);
  const SE3fx far(lieact::SO3fx::exp(lieact::Vec3fx(Q(0), Q(0), kAngles[7])), lieact::Vec3fx(kSix, Q(0), Q(0)));
  (void)far.log(st);
  put(st.overflow() ? "reported" : "NOT reported (FAIL)");
  if (!st.overflow()) ++g_failures;
  put("\n\nreport: ");
  if (g_failures == 0) {
    put("all errors within tolerance\n");
  } else {
    put_int(g_failures);
    put(" errors above tolerance\n");
  }
  return g_failures == 0 ? 0 : 1;
}
