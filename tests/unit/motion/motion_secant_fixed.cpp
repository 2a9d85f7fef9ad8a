/// The stop-surface search's secant point on the planning scalar (issue 16, round (j)):
/// motion::secant_point on PlanFixed forms lo + (hi - lo) r with the ratio r = -f(lo) /
/// (f(hi) - f(lo)) on 32-bit words (detail::secant_point_bounded) instead of a Q40 division.
/// What the law relies on, checked here against an independent reference (the exact ratio of
/// the raw integers in double, whose own error is below (hi - lo) 2^-49 + 1 LSB):
/// the point lies in [lo, hi], and within (hi - lo) 2^-30 + 1 LSB of the exact secant point.
/// (And the dead-beat test's early rejection, deadbeat_rejection_bound_decides_as_the_horner_test;
/// the products by the period, mul_period_is_the_product.)
/// Brackets: widths from 1 LSB to 2 J = 2e4, ends anywhere in +-1e4, values f of 1 LSB to
/// 1e6 (log-uniform magnitudes), equal and very unequal |f(lo)|, |f(hi)|; plus brackets
/// without the signs (the general form's midpoint / quotient).

#include "motion_support.hpp"

#include <lieact/scalar/wide_fixed.hpp>

#include <cmath>
#include <cstdint>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;
using lieact::detail::lit;

namespace {

using W = PlanFixed;

std::int64_t raw_log_uniform(lieact::test::Rng& rng, double lo_raw, double hi_raw) {
  return static_cast<std::int64_t>(std::floor(log_uniform(rng, lo_raw, hi_raw)));
}

}  // namespace

LIEACT_TEST(secant_point_is_within_its_bound) {
  auto rng = rng_for(1631);
  const int n = cases(200000, 3000);
  int outside = 0, beyond = 0, bad_fallback = 0;
  double worst = 0.0;  // max |point - exact| / ((hi - lo) 2^-30 + 1 LSB)
  for (int c = 0; c < n; ++c) {
    const std::int64_t lo_raw = static_cast<std::int64_t>(rng.uniform(-1e4, 1e4) * 0x1.0p40);
    const std::int64_t width = rng.below(16) == 0 ? static_cast<std::int64_t>(rng.below(4))
                                                  : raw_log_uniform(rng, 1.0, 2e4 * 0x1.0p40);
    const std::int64_t hi_raw = lo_raw + width;
    std::int64_t nlo = raw_log_uniform(rng, 1.0, 1e6 * 0x1.0p40);
    std::int64_t nhi = rng.below(8) == 0 ? nlo : raw_log_uniform(rng, 1.0, 1e6 * 0x1.0p40);
    if (nlo < 1) nlo = 1;
    if (nhi < 1) nhi = 1;
    const W lo = W::from_raw(lo_raw), hi = W::from_raw(hi_raw);
    const W flo = W::from_raw(-nlo), fhi = W::from_raw(nhi);
    const W m = motion::secant_point(lo, hi, flo, fhi);
    if (m < lo || m > hi) ++outside;
    const double w = static_cast<double>(width);
    const double exact = w * (static_cast<double>(nlo) / (static_cast<double>(nlo) + static_cast<double>(nhi)));
    const double got = static_cast<double>(m.raw() - lo_raw);
    const double bound = w * 0x1.0p-30 + 1.0;
    const double err = std::fabs(got - exact) - w * 0x1.0p-49;  // (the reference's own rounding)
    worst = std::fmax(worst, err / bound);
    if (err > bound) ++beyond;
    // Without the signs f(lo) < 0 < f(hi): the general form's value.
    if (c % 64 == 0) {
      const W m2 = motion::secant_point(lo, hi, fhi, flo);  // (f(lo) > 0 > f(hi): den < 0, the midpoint)
      if (!(m2 == motion::detail::half_of(lo + hi))) ++bad_fallback;
    }
  }
  test::print_u64("brackets", static_cast<std::uint64_t>(n));
  test::print_value("max |point - exact secant| / ((hi - lo) 2^-30 + 1 LSB)", worst);
  LIEACT_CHECK(outside == 0);
  LIEACT_CHECK(beyond == 0);
  LIEACT_CHECK(bad_fallback == 0);
}

namespace {

/// The dead-beat test of the 1-D law before round (j) (reciprocal constants): the Horner
/// jerks by 1/T, then the steps' envelope; the reference of the new test below.
bool deadbeat_before(const motion::AxisState<W>& x, W A, W J, W vhi, W vlo, W T, W lo, W hi, W& j_out,
                     const motion::LawConstants<W>& k) {
  const W e = x.p;
  const W iT = k.iT;
  const W eT = e * iT;
  const W j1 = -(((eT + (x.v + x.v)) * iT + lit<W>(11.0 / 6.0) * x.a) * iT);
  if (!(j1 >= lo && j1 <= hi)) return false;
  const W j2 = (((e + e) * iT + ((x.v + x.v) + x.v)) * iT + lit<W>(7.0 / 6.0) * x.a) * iT;
  const W j3 = -(((eT + x.v) * iT + lit<W>(1.0 / 3.0) * x.a) * iT);
  if (!motion::deadbeat_steps_inside(x, A, J, vhi, vlo, T, j1, j2, j3)) return false;
  j_out = j1;
  return true;
}

}  // namespace

LIEACT_TEST(deadbeat_rejection_bound_decides_as_the_horner_test) {
  // deadbeat_jerk_rel_bounded rejects a state from j1 T^3 = -(e + 2 v T + (11/6) a T^2),
  // formed by products by T, when |j1 T^3| > 2 J T^3 + 64 LSB, before the Horner jerks by
  // 1/T. Asserted: the same verdict and jerk as the test without that rejection on states
  // whose j1 is near +-J (1 +- 1e-6 .. 1 +- 1, where the verdict turns), near +-2 J (where the
  // new bound turns) and anywhere; limits J = 1 .. 1e4, T = 0.25 .. 8 ms.
  auto rng = rng_for(1632);
  const int n = cases(200000, 3000);
  int differ = 0;
  std::uint64_t accepted = 0, rejected_early = 0;
  for (int c = 0; c < n; ++c) {
    const double J = log_uniform(rng, 1.0, 1e4), A = log_uniform(rng, 0.2, 50.0), V = log_uniform(rng, 0.02, 5.0);
    const double T = rng.below(2) == 0 ? 1e-3 : log_uniform(rng, 2.5e-4, 8e-3);
    const W Tw = W(T);
    const motion::AxisLimits<W> lim{W(V), W(A), W(J)};
    const motion::LawConstants<W> k = motion::law_constants_reciprocal(lim, Tw);
    const double v = rng.uniform(-1.0, 1.0) * V * (rng.below(4) == 0 ? 1e-6 : 1.0);
    const double a = rng.uniform(-1.0, 1.0) * A * (rng.below(4) == 0 ? 1e-6 : 1.0);
    const int kind = static_cast<int>(rng.below(3));
    const double target = kind == 0 ? (1.0 + (rng.below(2) ? 1.0 : -1.0) * log_uniform(rng, 1e-6, 1.0))
                                    : (kind == 1 ? 2.0 * (1.0 + rng.uniform(-1e-3, 1e-3)) : rng.uniform(0.0, 50.0));
    const double j1 = (rng.below(2) ? 1.0 : -1.0) * target * J;  // the wanted dead-beat jerk
    const double e = -(j1 * T * T * T + 2.0 * v * T + 11.0 / 6.0 * a * T * T);
    const motion::AxisState<W> x{W(e), W(v), W(a)};
    const W lo = -lim.j, hi = lim.j;
    W jn = W(0), jr = W(0);
    const bool got = motion::deadbeat_jerk_rel(x, lim.a, lim.j, lim.v, lim.v, Tw, lo, hi, jn, &k);
    const bool ref = deadbeat_before(x, lim.a, lim.j, lim.v, lim.v, Tw, lo, hi, jr, k);
    if (got != ref || (got && jn.raw() != jr.raw())) ++differ;
    if (got) ++accepted;
    const W u1 = x.p + Tw * ((x.v + x.v) + lit<W>(11.0 / 6.0) * (Tw * x.a));
    if (!(ScalarTraits<W>::abs(u1) <= k.pr.jT3)) ++rejected_early;
  }
  test::print_u64("states", static_cast<std::uint64_t>(n));
  test::print_u64("dead-beat jerk taken", accepted);
  test::print_u64("rejected by the bound (before the Horner jerks)", rejected_early);
  test::print_u64("verdict or jerk different from the test without the bound", static_cast<std::uint64_t>(differ));
  LIEACT_CHECK(differ == 0);
}

LIEACT_TEST(mul_period_is_the_product) {
  // motion::detail::mul_period(t, x), the law's products by the period (issue 16, round (k)):
  // its one-word path (0 <= t < 2^-8, t's raw value below 2^32) inlined, else the operator.
  // The reference is the operator itself (on the host the 128-bit product rounded half to
  // even, on the Cortex-M3 FixedRawOps::mul_small_first): equal raw values for every pair.
  // t: 0, 1 LSB, 2^32 - 1 LSB (the largest one-word t), periods 1e-5 .. 3.9e-3 s, and
  // beyond the word (2^32 LSB, 8 ms, negative: the operator's path); x: 0, +-1 LSB, the
  // range's ends, log-uniform magnitudes of both signs, values ending in exact halves (ties
  // of the rounding, to even).
  auto rng = rng_for(1641);
  const int n = cases(400000, 6000);
  int differ = 0, one_word = 0;
  const std::int64_t t_edges[] = {0, 1, 2, (std::int64_t{1} << 32) - 1, std::int64_t{1} << 32,
                                  static_cast<std::int64_t>(8e-3 * 0x1.0p40), -1, -static_cast<std::int64_t>(1e-3 * 0x1.0p40)};
  const std::int64_t x_edges[] = {0, 1, -1, INT64_MAX, INT64_MIN, INT64_MIN + 1, std::int64_t{1} << 40, -(std::int64_t{1} << 40),
                                  std::int64_t{1} << 62, std::int64_t{0x80}, -std::int64_t{0x80}, std::int64_t{0x180}};
  // Ties: t = 2^k LSB and x = (m + 1/2) 2^(40-k) LSB, m even and odd, both signs.
  for (int k = 0; k <= 31; ++k) {
    for (std::int64_t m = -4; m <= 4; ++m) {
      const std::int64_t xr = (2 * m + 1) * (std::int64_t{1} << (39 - (k < 39 ? k : 38)));
      const W t = W::from_raw(std::int64_t{1} << k), x = W::from_raw(xr);
      if (motion::detail::mul_period(t, x).raw() != (t * x).raw()) ++differ;
    }
  }
  for (int c = 0; c < n; ++c) {
    std::int64_t tr;
    const std::uint32_t kt = rng.below(8);
    if (kt == 0) tr = t_edges[rng.below(8)];
    else if (kt <= 5) tr = static_cast<std::int64_t>(std::floor(log_uniform(rng, 1e-5, 3.9e-3) * 0x1.0p40));
    else tr = static_cast<std::int64_t>(rng.next_u64() & 0xffffffffu);
    std::int64_t xr;
    const std::uint32_t kx = rng.below(8);
    if (kx == 0) xr = x_edges[rng.below(12)];
    else if (kx == 1) xr = static_cast<std::int64_t>(rng.next_u64());
    else xr = static_cast<std::int64_t>(std::floor(log_uniform(rng, 1.0, 0x1.0p62))) * (rng.below(2) ? 1 : -1);
    const W t = W::from_raw(tr), x = W::from_raw(xr);
    if (tr >= 0 && tr < (std::int64_t{1} << 32)) ++one_word;
    if (motion::detail::mul_period(t, x).raw() != (t * x).raw()) ++differ;
  }
  test::print_u64("pairs", static_cast<std::uint64_t>(n));
  test::print_u64("of them with a one-word t", static_cast<std::uint64_t>(one_word));
  test::print_u64("mul_period(t, x) != t * x", static_cast<std::uint64_t>(differ));
  LIEACT_CHECK(differ == 0);
  LIEACT_CHECK(one_word > n / 2);
}
