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

LIEACT_TEST(control_timing_floor_keeps_the_bins_above_it) {
  // TimingStats<B, E, S>: units of 2^S ns; from 2^(B+S) up, the bins of TimingStats<B, E>.
  using Fine = TimingStats<3, 24>;
  using Floor = TimingStats<3, 24, 10>;
  static_assert(Fine::kBins == 177 && Floor::kBins == 97);
  static_assert(sizeof(Floor) + 4 * (Fine::kBins - Floor::kBins) == sizeof(Fine));
  for (std::size_t i = 0; i + 2 < Floor::kBins; ++i) {
    const std::uint64_t e = Floor::upper_edge(i);
    LIEACT_CHECK(Floor::bin_of(e) == i);
    LIEACT_CHECK(Floor::bin_of(e + 1) == i + 1);
  }
  LIEACT_CHECK(Floor::bin_of(std::uint64_t{1} << 24) == Floor::kBins - 1);
  LIEACT_CHECK(Floor::bin_of((std::uint64_t{1} << 24) - 1) == Floor::kBins - 2);
  // Below 2^13 ns: 8 bins of 1 024 ns; each value's bin ends at the next multiple - 1.
  for (std::uint64_t v = 0; v < 8192; v += 7) {
    LIEACT_CHECK(Floor::upper_edge(Floor::bin_of(v)) == ((v >> 10) + 1) * 1024 - 1);
  }
  // Above: the same upper edge as the fine histogram's, for every value up to 2^24.
  lieact::test::Rng rng = lieact::test::rng_for(0xF100);
  for (int k = 0; k < 20000; ++k) {
    const std::uint64_t v = 8192 + static_cast<std::uint64_t>(rng.uniform() * double((1u << 24) - 8192));
    LIEACT_CHECK(Floor::upper_edge(Floor::bin_of(v)) == Fine::upper_edge(Fine::bin_of(v)));
  }
  for (std::uint64_t v : {std::uint64_t{8192}, std::uint64_t{8193}, std::uint64_t{9215}, std::uint64_t{9216},
                          (std::uint64_t{1} << 24) - 1, std::uint64_t{1} << 24, std::uint64_t{1} << 40}) {
    LIEACT_CHECK(Floor::upper_edge(Floor::bin_of(v)) == Fine::upper_edge(Fine::bin_of(v)));
  }
  // So the quantiles of cycle-like samples (10 us - 10 ms, seeded) are the same, and below the
  // floor they overestimate by less than 1 024 ns.
  Fine fine(4000000);
  Floor floor(4000000);
  for (int k = 0; k < 4000; ++k) {
    const auto x = static_cast<std::int64_t>(1e4 * __builtin_pow(1e3, rng.uniform()));
    fine.add(x);
    floor.add(x);
  }
  for (std::uint32_t q : {500000u, 900000u, 990000u, 999000u, 1000000u}) LIEACT_CHECK(fine.quantile_ppm(q) == floor.quantile_ppm(q));
  LIEACT_CHECK(fine.max() == floor.max() && fine.min() == floor.min() && fine.overruns() == floor.overruns());
  floor.reset();
  for (int i = 1; i <= 10; ++i) floor.add(100 * i);  // 100 .. 1000 ns: all in the first bin
  LIEACT_CHECK(floor.p50() == 1000);                 // the bin's edge 1023, clamped to the maximum
  floor.add(1500);
  LIEACT_CHECK(floor.p50() == 1023 && floor.p999() == 1500);  // 600 ns: edge 1023; 1500: max
}

// util/divide.hpp: the 64-bit divisions of the clocks, the loop, the quantile and the number
// printing without the C runtime's divide, against `/` and `%` (seeded, plus the edges).
#include <lieact/util/divide.hpp>
#include <lieact/util/format.hpp>

#include <cstring>

LIEACT_TEST(util_divide_matches_native_division) {
  using lieact::util::udiv64;
  using lieact::util::udiv64_small;
  lieact::test::Rng rng = lieact::test::rng_for(0xD1F64);
  const std::uint64_t edges[] = {0u, 1u, 2u, 9u, 10u, 15625u, 65535u, 65536u, 999999u, 1000000u,
                                 0xFFFFFFFFu, 0x100000000u, (std::uint64_t{1} << 63) - 1u, std::uint64_t{1} << 63,
                                 (std::uint64_t{1} << 63) + 1u, UINT64_MAX - 1u, UINT64_MAX};
  auto check = [](std::uint64_t n, std::uint64_t d) {
    const lieact::util::UDiv64 r = udiv64(n, d);
    LIEACT_CHECK(r.quot == n / d && r.rem == n % d);
    if (d < 65536u) {
      const lieact::util::UDiv64 s = udiv64_small(n, static_cast<std::uint32_t>(d));
      LIEACT_CHECK(s.quot == n / d && s.rem == n % d);
    }
  };
  for (std::uint64_t n : edges)
    for (std::uint64_t d : edges)
      if (d != 0u) check(n, d);
  for (int k = 0; k < 20000; ++k) {
    const std::uint64_t n = rng.next_u64() >> rng.below(64);
    std::uint64_t d = rng.next_u64() >> rng.below(64);
    if (d == 0u) d = 1u;
    check(n, d);
    check(n, 1u + rng.below(65535u));
    check(n, 10u);
  }
}

LIEACT_TEST(util_ticks_to_ns_is_the_clocks_formula) {
  lieact::test::Rng rng = lieact::test::rng_for(0x71C5);
  const std::uint32_t rates[] = {1u, 25'000'000u, 168'000'000u, 32768u, 1'000'000'000u, 3'000'000'000u, 0xFFFFFFFFu};
  for (std::uint32_t hz : rates) {
    for (int k = 0; k < 4000; ++k) {
      const std::uint64_t t = k < 3 ? (k == 0 ? 0u : k == 1 ? UINT64_MAX : hz - 1u) : rng.next_u64() >> rng.below(64);
      const std::uint64_t h = hz;
      const std::uint64_t want = (t / h) * 1'000'000'000u + (t % h) * 1'000'000'000u / h;
      LIEACT_CHECK(lieact::util::ticks_to_ns(t, hz) == want);
    }
  }
}

LIEACT_TEST(util_put_u64_prints_every_digit) {
  char buf[32];
  const std::uint64_t v[] = {0u, 7u, 10u, 99u, 100u, 4294967295u, 4294967296u, 1000000000000000000u, UINT64_MAX};
  const char* want[] = {"0", "7", "10", "99", "100", "4294967295", "4294967296", "1000000000000000000",
                        "18446744073709551615"};
  for (std::size_t i = 0; i < std::size(v); ++i) {
    const std::size_t n = lieact::fmt::put_u64(buf, sizeof buf, v[i]);
    LIEACT_CHECK(n == std::strlen(want[i]) && std::strcmp(buf, want[i]) == 0);
  }
  LIEACT_CHECK(lieact::fmt::put_i64(buf, sizeof buf, INT64_MIN) == 20u && std::strcmp(buf, "-9223372036854775808") == 0);
}

LIEACT_TEST(control_timing_quantile_rank_without_division) {
  // The quantile against the rank formula it replaced, ceil(q count / 1e6) (at least 1), over
  // counts and quantiles around the rounding steps: the same bin edge, clamped to the maximum.
  using TS = TimingStats<3, 24, 10>;
  lieact::test::Rng rng = lieact::test::rng_for(0x9A4C);
  const std::uint32_t qs[] = {0u, 1u, 333333u, 500000u, 990000u, 999000u, 999999u, 1000000u, 2000000u};
  static std::array<std::uint32_t, TS::kBins> bins;
  for (int round = 0; round < 60; ++round) {
    TS s;
    bins.fill(0u);
    std::uint64_t max = 0;
    const int count = 1 + static_cast<int>(rng.below(round < 30 ? 40u : 3000u));
    for (int i = 0; i < count; ++i) {
      const std::uint64_t v = rng.below(20'000'000u);
      s.add(static_cast<std::int64_t>(v));
      ++bins[TS::bin_of(v)];
      if (v > max) max = v;
    }
    for (std::uint32_t q0 : qs) {
      const std::uint32_t q = q0 > 1000000u ? 1000000u : q0;
      std::uint64_t rank = (static_cast<std::uint64_t>(q) * s.count() + 999999u) / 1000000u;
      if (rank == 0) rank = 1;
      std::uint64_t want = max, seen = 0;
      for (std::size_t i = 0; i < TS::kBins; ++i) {
        seen += bins[i];
        if (seen >= rank) {
          want = TS::upper_edge(i) < max ? TS::upper_edge(i) : max;
          break;
        }
      }
      LIEACT_CHECK(s.quantile_ppm(q0) == static_cast<std::int64_t>(want));
    }
  }
}
