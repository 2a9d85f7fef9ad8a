#pragma once
#include <lieact/config.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

/// Fixed-capacity timing statistics for the control loop (STYLE 10: p50, p99, p99.9 and the
/// maximum, never only a mean). No heap, no floating point: usable on every board.
///
/// Histogram with log-spaced bins (the HDR scheme): values below 2^B are counted exactly, above
/// that each octave [2^e, 2^(e+1)) is split into 2^B equal bins, so a bin is at most 2^-B of its
/// lower edge wide. A quantile is reported as the upper edge of the bin holding the rank
/// (clamped to the exact maximum), so it never underestimates and overestimates by less than
/// 2^-B relative (6.25 % for the default B = 4). Values at or above 2^E land in the last bin
/// (their exact maximum is still kept). Storage: (E - S - B + 1) 2^B + 1 counters of 32 bits
/// (593 counters, 2.3 KiB for B = 4, E = 40, i.e. up to 18 minutes in ns).
///
/// S (default 0) is a resolution floor for samples that never get small (a cycle's execution
/// time, a loop's start time): values are binned in units of 2^S ns, so below 2^(B+S) the bins
/// are 2^S wide instead of 1, and the (S) octaves under it cost no counters. From 2^(B+S) up
/// the bins, and so every quantile reported there, are exactly those of TimingStats<B, E>.
/// TimingStats<3, 24, 10>: 97 counters (388 B) instead of 177, 1.024 us wide below 8.2 us.

namespace lieact::control {

namespace detail {
/// The totals of a TimingStats, whatever its bins: one add() for every histogram layout.
struct TimingTotals {
  std::uint64_t count = 0;
  std::uint64_t sum = 0;
  std::uint64_t max = 0;
  std::uint64_t min = 0;
  std::uint64_t overruns = 0;
  std::int64_t threshold = 0;
};

/// One sample v = max(ns, 0) counted in its bin's counter and the totals. Out of line in an
/// image built for size (LIEACT_OWN_FRAME): one copy for the loop's two histograms.
LIEACT_OWN_FRAME inline void timing_add(TimingTotals& t, std::uint32_t& bin, std::uint64_t v, std::int64_t ns) noexcept {
  if (bin != UINT32_MAX) ++bin;
  ++t.count;
  t.sum += v;
  if (t.count == 1 || v > t.max) t.max = v;
  if (t.count == 1 || v < t.min) t.min = v;
  if (ns > t.threshold) ++t.overruns;
}
}  // namespace detail

template <int B = 4, int E = 40, int S = 0>
class TimingStats {
  static_assert(B >= 1 && B <= 8, "TimingStats: 1 <= B <= 8 sub-bin bits");
  static_assert(E > B && E <= 62, "TimingStats: B < E <= 62");
  static_assert(S >= 0 && E - S > B, "TimingStats: 0 <= S < E - B (a floor below the top octave)");

 public:
  /// 2^B linear bins (2^S wide), (E - S - B) octaves of 2^B bins, one overflow bin for
  /// values >= 2^E.
  static constexpr std::size_t kBins = (static_cast<std::size_t>(E - S - B + 1) << B) + 1;

  /// threshold_ns: samples strictly above it count as overruns (0 = every positive sample).
  explicit constexpr TimingStats(std::int64_t overrun_threshold_ns = 0) noexcept
      : t_{0, 0, 0, 0, 0, overrun_threshold_ns} {}

  /// Adds one sample (ns); negative values count as 0.
  void add(std::int64_t ns) noexcept {
    const std::uint64_t v = ns > 0 ? static_cast<std::uint64_t>(ns) : 0u;
    detail::timing_add(t_, bins_[bin_of(v)], v, ns);
  }

  void reset() noexcept {
    bins_.fill(0u);
    t_ = detail::TimingTotals{0, 0, 0, 0, 0, t_.threshold};
  }

  void set_overrun_threshold(std::int64_t ns) noexcept { t_.threshold = ns; }
  std::int64_t overrun_threshold() const noexcept { return t_.threshold; }

  std::uint64_t count() const noexcept { return t_.count; }
  std::uint64_t overruns() const noexcept { return t_.overruns; }
  std::int64_t max() const noexcept { return static_cast<std::int64_t>(t_.max); }
  std::int64_t min() const noexcept { return static_cast<std::int64_t>(t_.min); }
  /// Integer mean (sum / count), 0 when empty; for reports beside the quantiles only.
  std::int64_t mean() const noexcept {
    return t_.count == 0 ? 0 : static_cast<std::int64_t>(t_.sum / t_.count);
  }

  /// The smallest bin edge x with at least ceil(q_ppm * count / 1e6) samples <= x, clamped to
  /// max(); q in parts per million (500000 = p50, 990000 = p99, 999000 = p99.9). 0 when empty.
  std::int64_t quantile_ppm(std::uint32_t q_ppm) const noexcept {
    if (t_.count == 0) return 0;
    if (q_ppm > 1000000u) q_ppm = 1000000u;
    // rank = ceil(q count / 1e6), at least 1, and seen >= rank <=> 1e6 seen >= q count (or
    // >= 1 when q count = 0): no division (a 64-bit one is a C runtime call on a 32-bit board);
    // without overflow for count < 2^44.
    std::uint64_t scaled_rank = static_cast<std::uint64_t>(q_ppm) * t_.count;
    if (scaled_rank == 0) scaled_rank = 1;
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i];
      if (seen * 1000000u >= scaled_rank) {
        const std::uint64_t edge = upper_edge(i);
        return static_cast<std::int64_t>(edge < t_.max ? edge : t_.max);
      }
    }
    return static_cast<std::int64_t>(t_.max);
  }
  std::int64_t p50() const noexcept { return quantile_ppm(500000u); }
  std::int64_t p99() const noexcept { return quantile_ppm(990000u); }
  std::int64_t p999() const noexcept { return quantile_ppm(999000u); }

  /// Bin index of a value and the largest value of a bin (exposed for tests).
  static constexpr std::size_t bin_of(std::uint64_t ns) noexcept {
    constexpr std::uint64_t sub = std::uint64_t{1} << B;
    const std::uint64_t v = ns >> S;  // in units of 2^S ns
    if (v < sub) return static_cast<std::size_t>(v);
    const int e = 63 - __builtin_clzll(v);  // 2^e <= v < 2^(e+1), e >= B
    if (e >= E - S) return kBins - 1;
    const int shift = e - B;
    const std::uint64_t mantissa = (v >> shift) & (sub - 1u);
    return static_cast<std::size_t>((static_cast<std::uint64_t>(e - B + 1) << B) + mantissa);
  }
  static constexpr std::uint64_t upper_edge(std::size_t i) noexcept {
    constexpr std::uint64_t sub = std::uint64_t{1} << B;
    if (i == kBins - 1) return UINT64_MAX;
    if (i < sub) return ((static_cast<std::uint64_t>(i) + 1u) << S) - 1u;
    const int octave = static_cast<int>(i >> B);  // >= 1
    const std::uint64_t mantissa = i & (sub - 1u);
    const int shift = octave - 1 + S;
    return ((sub + mantissa + 1u) << shift) - 1u;
  }

 private:
  std::array<std::uint32_t, kBins> bins_{};
  detail::TimingTotals t_{};
};

}  // namespace lieact::control
