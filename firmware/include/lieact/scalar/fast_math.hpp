#pragma once
#include <lieact/config.hpp>

/// Inline elementary functions for ScalarTraits<float/double>, cheaper than the C library's
/// and accurate to about one ulp. Header-only, branch-light, no tables in RAM, no errno, no
/// floating-point exceptions beyond those of the arithmetic itself.
///
/// atan2(y, x), both precisions. Method: the direction (x, |y|) lies within pi/8 of one of the
/// five angles k pi/4, k = 0..4; it is rotated onto that angle with one division,
///   k = 0, 4: u = |y| / x,   k = 2: u = -x / |y|,   k = 1, 3: u = +-(|y| - |x|) / (|y| + |x|),
/// so |u| <= tan(pi/8), and atan2 = copysign(k pi/4 + atan(u), y) with k pi/4 split into a
/// rounded head and a tail. atan(u) = u + u z P(z), z = u^2 in [0, tan^2(pi/8)], where P is a
/// near-minimax fit of (atan(sqrt z)/sqrt z - 1)/z (Chebyshev interpolation at the nodes of
/// [0, tan^2(pi/8)] in 60-digit arithmetic, coefficients rounded to the target precision).
/// Fit error |z (P - P*)|: double (11 terms) 6.8e-18, float (5 terms) 2.6e-9, i.e. a few
/// hundredths of an ulp of u; the total error is dominated by the rounding of u and of the
/// final sum (worst near the sector boundaries, where u carries ~1.5 eps relative error).
/// Measured (4e6 random directions/magnitudes/edge pairs against __float128 atan2q; the unit
/// test repeats it against atan2l): double <= 2.35 ulp, float <= 2.1 ulp of the result,
/// absolute error <= 1.45 eps (3.2e-16 in double) everywhere.
///
/// Special values: NaN in -> NaN out; atan2(+-0, +0) = +-0, atan2(+-0, -0) = +-pi,
/// atan2(+-0, x < 0) = +-pi, atan2(+-0, x > 0) = +-0; atan2(y, +-inf) and atan2(+-inf, x)
/// as in C for finite partners. Deviations from C (documented, not needed by lieact):
/// atan2(+-inf, +-inf) is NaN (C: +-pi/4, +-3pi/4), and when |x| + |y| overflows with
/// |y| / |x| in (tan(pi/8), 1/tan(pi/8)) the result is off by up to pi/8; keep
/// |x| + |y| <= the largest finite value.

namespace lieact::fast_math {

namespace detail {

/// atan(u) for |u| <= tan(pi/8) (slightly beyond is fine): u + u z P(z).
inline double atan_kernel(double u) noexcept {
  const double z = u * u;
  double p = -0x1.3a31b1c0fd3b7p-6;
  p = p * z + 0x1.4162c02b1dda3p-5;
  p = p * z - 0x1.a0999c632b6edp-5;
  p = p * z + 0x1.dfe6497e96323p-5;
  p = p * z - 0x1.10fa77b1a6d57p-4;
  p = p * z + 0x1.3b1263064f6b9p-4;
  p = p * z - 0x1.745d0b28a7e37p-4;
  p = p * z + 0x1.c71c71853d7fap-4;
  p = p * z - 0x1.2492492436201p-3;
  p = p * z + 0x1.999999999934cp-3;
  p = p * z - 0x1.5555555555555p-2;
  return u + (u * z) * p;
}

inline float atan_kernel(float u) noexcept {
  const float z = u * u;
  float p = -0x1.08455ep-4f;
  p = p * z + 0x1.b81030p-4f;
  p = p * z - 0x1.242036p-3f;
  p = p * z + 0x1.999730p-3f;
  p = p * z - 0x1.555554p-2f;
  return u + (u * z) * p;
}

/// k pi/4 as head + tail for k = 0..4 (head = k pi/4 rounded, tail = the rest rounded).
template <typename S>
struct QuarterPi;

template <>
struct QuarterPi<double> {
  static constexpr double hi1 = 0x1.921fb54442d18p-1, lo1 = 0x1.1a62633145c07p-55;
  static constexpr double hi2 = 0x1.921fb54442d18p+0, lo2 = 0x1.1a62633145c07p-54;
  static constexpr double hi3 = 0x1.2d97c7f3321d2p+1, lo3 = 0x1.a79394c9e8a0ap-54;
  static constexpr double hi4 = 0x1.921fb54442d18p+1, lo4 = 0x1.1a62633145c07p-53;
  static constexpr double tan_eighth = 0x1.a827999fcef32p-2;
};

template <>
struct QuarterPi<float> {
  static constexpr float hi1 = 0x1.921fb6p-1f, lo1 = -0x1.777a5cp-26f;
  static constexpr float hi2 = 0x1.921fb6p+0f, lo2 = -0x1.777a5cp-25f;
  static constexpr float hi3 = 0x1.2d97c8p+1f, lo3 = -0x1.99bc5cp-28f;
  static constexpr float hi4 = 0x1.921fb6p+1f, lo4 = -0x1.777a5cp-24f;
  static constexpr float tan_eighth = 0x1.a8279ap-2f;
};

inline double fabs(double x) noexcept { return __builtin_fabs(x); }
inline float fabs(float x) noexcept { return __builtin_fabsf(x); }
inline double copysign(double x, double s) noexcept { return __builtin_copysign(x, s); }
inline float copysign(float x, float s) noexcept { return __builtin_copysignf(x, s); }

template <typename S>
inline S atan2_impl(S y, S x) noexcept {
  using Q = QuarterPi<S>;
  const S ay = fabs(y);
  const S ax = fabs(x);
  const bool x_negative = __builtin_signbit(x) != 0;
  S u;
  S hi;
  S lo;
  if (ay <= Q::tan_eighth * ax) {
    // Near the x axis (x is not NaN here; x = +-0 only with y = +-0).
    u = ay == S(0) ? S(0) : ay / x;
    hi = x_negative ? Q::hi4 : S(0);
    lo = x_negative ? Q::lo4 : S(0);
  } else if (ax <= Q::tan_eighth * ay) {
    // Near the y axis.
    u = -x / ay;
    hi = Q::hi2;
    lo = Q::lo2;
  } else {
    // Near a diagonal (also every NaN input).
    u = (x_negative ? ax - ay : ay - ax) / (ay + ax);
    hi = x_negative ? Q::hi3 : Q::hi1;
    lo = x_negative ? Q::lo3 : Q::lo1;
  }
  const S r = hi + (atan_kernel(u) + lo);
  return copysign(r, y);
}

}  // namespace detail

/// sin and cos of one float argument (sincosf), inline and without the C library's large
/// argument reduction (its 2/pi table and __kernel_rem_pio2f, about 4 KB of an M4F image).
/// Method: k = x 2/pi rounded to the nearest integer (the 1.5 * 2^23 addition, exact for
/// |x 2/pi| < 2^22); r = x - k pi/2 with pi/2 = p1 + p2 + p3 (each the float rounding of what
/// is left), each step one fused multiply-add: x - k p1 is exact for |x| >= 1 (both terms are
/// multiples of 2^-23 and the difference is below 1), so |r| <= pi/4 + 2^-22 carries only the
/// rounding of the last two steps and k |pi/2 - p1 - p2 - p3| <= k 1.1e-23. On r the Taylor
/// series: sin to r^9 (truncation below r^11/11! <= 1.8e-9, 2.5e-9 of sin r), cos to r^10
/// (below r^12/12! <= 1.1e-10); the quadrant k mod 4 swaps and negates them.
/// Domain: |x| <= 2^21 (about 3.3e6 rad); beyond it, and for non-finite x, both are NaN (a
/// control path validates its angles long before that). Measured against double sin/cos
/// (tests/unit/lie/lie_fast_math.cpp: seeded arguments in +-pi/4, +-10, +-1e4 and +-2^21, the
/// floats next to k pi/2, +-0, subnormals): within 1.5 ulp of the result (or 2^-25 absolute
/// where the result is that small); the test asserts 2 ulp.
/// Chosen for ScalarTraits<float> when LIEACT_FAST_SINCOSF is defined (the M4F production MXT
/// image; every other build keeps the C library's sinf/cosf).
inline void sincos(float x, float& s_out, float& c_out) noexcept {
  if (!(detail::fabs(x) <= 0x1.0p21f)) {  // also NaN
    s_out = c_out = __builtin_nanf("");
    return;
  }
  const float shifted = x * 0x1.45f306p-1f + 0x1.8p23f;
  const float kf = shifted - 0x1.8p23f;
  const int quadrant = static_cast<int>(kf) & 3;
  float r = __builtin_fmaf(-kf, 0x1.921fb6p+0f, x);
  r = __builtin_fmaf(-kf, -0x1.777a5cp-25f, r);
  r = __builtin_fmaf(-kf, -0x1.ee59dap-50f, r);
  const float z = r * r;
  float ps = 0x1.71de3ap-19f;     // 1/9!
  ps = ps * z - 0x1.a01a02p-13f;  // 1/7!
  ps = ps * z + 0x1.111112p-7f;   // 1/5!
  ps = ps * z - 0x1.555556p-3f;   // 1/3!
  const float sr = r + (r * z) * ps;
  float pc = -0x1.27e4fcp-22f;    // 1/10!
  pc = pc * z + 0x1.a01a02p-16f;  // 1/8!
  pc = pc * z - 0x1.6c16c2p-10f;  // 1/6!
  pc = pc * z + 0x1.555556p-5f;   // 1/4!
  const float cr = 1.0f + (-0.5f * z + (z * z) * pc);
  switch (quadrant) {
    case 0: s_out = sr; c_out = cr; break;
    case 1: s_out = cr; c_out = -sr; break;
    case 2: s_out = -sr; c_out = -cr; break;
    default: s_out = -cr; c_out = sr; break;
  }
}

/// atan2(y, x) in [-pi, pi]; see the file comment for accuracy and special values.
inline double atan2(double y, double x) noexcept { return detail::atan2_impl(y, x); }
inline float atan2(float y, float x) noexcept { return detail::atan2_impl(y, x); }

}  // namespace lieact::fast_math
