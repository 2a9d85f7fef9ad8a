/// The stop-surface search's secant point on the planning scalar (issue 16, round (j)):
/// motion::secant_point on PlanFixed forms lo + (hi - lo) r with the ratio r = -f(lo) /
/// (f(hi) - f(lo)) on 32-bit words (detail::secant_point_bounded) instead of a Q40 division.
/// What the law relies on, checked here against an independent reference (the exact ratio of
/// the raw integers in double, whose own error is below (hi - lo) 2^-49 + 1 LSB):
/// the point lies in [lo, hi], and within (hi - lo) 2^-30 + 1 LSB of the exact secant point.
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
