/// TimingStats: exact small values, quantiles against a sorted reference (seeded), overruns.
#include <lieact/control/timing.hpp>
#include <lieact_test/test.hpp>

#include <algorithm>
#include <array>
#include <cstdint>

using lieact::control::TimingStats;

LIEACT_TEST(control_timing_bins_cover_every_value) {
  using TS = TimingStats<>;
  // Each bin's upper edge maps back to the bin, the next value to the next bin.
  for (std::size_t i = 0; i + 2 < TS::kBins; ++i) {
    const std::uint64_t e = TS::upper_edge(i);
    LIEACT_CHECK(TS::bin_of(e) == i);
    LIEACT_CHECK(TS::bin_of(e + 1) == i + 1);
  }
  LIEACT_CHECK(TS::bin_of(std::uint64_t{1} << 40) == TS::kBins - 1);
}

LIEACT_TEST(control_timing_quantiles_and_overruns) {
  TimingStats<> s(4000000);
  LIEACT_CHECK(s.p50() == 0);
  for (int i = 1; i <= 10; ++i) s.add(i);  // below 16: exact bins
  LIEACT_CHECK(s.p50() == 5);
  LIEACT_CHECK(s.max() == 10);
  LIEACT_CHECK(s.min() == 1);
  LIEACT_CHECK(s.overruns() == 0u);
  s.reset();
  // Seeded log-uniform samples between 10 us and 10 ms; quantiles vs the sorted samples.
  lieact::test::Rng rng = lieact::test::rng_for(0xC0117);
  static std::array<std::int64_t, 4000> v;
  std::uint64_t over = 0;
  for (std::int64_t& x : v) {
    const double u = rng.uniform();
    x = static_cast<std::int64_t>(1e4 * __builtin_pow(1e3, u));
    if (x > 4000000) ++over;
    s.add(x);
  }
  std::array<std::int64_t, 4000> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const std::uint32_t qs[3] = {500000u, 990000u, 999000u};
  for (std::uint32_t q : qs) {
    const std::size_t rank = (static_cast<std::size_t>(q) * sorted.size() + 999999u) / 1000000u;
    const double exact = static_cast<double>(sorted[rank - 1]);
    const double got = static_cast<double>(s.quantile_ppm(q));
    LIEACT_CHECK(got >= exact);                 // never underestimates
    LIEACT_CHECK_LE(got, exact * (1.0 + 1.0 / 16.0));  // bin width
  }
  LIEACT_CHECK(s.max() == sorted.back());
  LIEACT_CHECK(s.p999() <= s.max());
  LIEACT_CHECK(s.overruns() == over);
  LIEACT_CHECK(s.count() == 4000u);
}
