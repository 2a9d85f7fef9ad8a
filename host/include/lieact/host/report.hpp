#pragma once
// Host-side reporting: order statistics of timing samples, SVG histograms and time-series
// plots, and the cyclictest (rt-tests) JSON result as the machine's own latency baseline.
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lieact::host {

/// Order statistics by the nearest-rank method (p-quantile = the smallest sample with at least
/// p*n samples <= it). Empty input gives n = 0 and zeros.
struct Percentiles {
  std::size_t n = 0;
  double min = 0, p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
};
Percentiles percentiles(std::vector<double> samples);
/// Nearest-rank quantile of sorted samples, p in [0, 1].
double quantile_sorted(const std::vector<double>& sorted, double p);

/// Histogram with `bins` equal bins over [lo, hi]; samples outside are counted in the first or
/// last bin. Integer-weighted histograms (value -> count) are accepted too.
struct Histogram {
  double lo = 0, hi = 1;
  std::vector<std::uint64_t> counts;
  std::uint64_t below = 0, above = 0;  ///< samples outside [lo, hi] (clamped into the end bins)
};
Histogram histogram(const std::vector<double>& samples, double lo, double hi, std::size_t bins);
Histogram histogram(const std::map<double, std::uint64_t>& weighted, double lo, double hi,
                    std::size_t bins);

/// An SVG histogram (log-scaled count axis, so rare long tails stay visible); markers for the
/// given percentiles; `unit` labels the x axis.
std::string svg_histogram(const std::string& title, const Histogram& h, const std::string& unit,
                          const Percentiles& p);

/// An SVG plot of one or more series against a common x axis.
struct Series {
  std::string name;
  std::vector<double> y;
};
std::string svg_lines(const std::string& title, const std::vector<double>& x,
                      const std::vector<Series>& series, const std::string& x_unit,
                      const std::string& y_unit);

/// The result of `cyclictest --json=<file>` (rt-tests 2.x), thread 0 (or all threads merged).
struct CyclictestResult {
  std::uint64_t cycles = 0;
  double min_us = 0, avg_us = 0, max_us = 0;
  std::map<double, std::uint64_t> histogram_us;  ///< latency (us) -> count
  bool realtime_kernel = false;
  std::string cmdline;
};
/// Parses the JSON text; nullopt with `error` set when it is not a cyclictest result.
std::optional<CyclictestResult> parse_cyclictest_json(const std::string& text, std::string& error);
/// Percentiles of a value->count histogram (nearest rank, as percentiles()).
Percentiles percentiles(const std::map<double, std::uint64_t>& weighted);

/// Markdown table row helpers: "| name | n | p50 | p99 | p99.9 | max |" with a unit scale.
std::string markdown_percentile_header(const std::string& first_column);
std::string markdown_percentile_row(const std::string& name, const Percentiles& p, double scale,
                                    int decimals);

/// Writes text to a file; false (and errno kept) when it cannot.
bool write_text_file(const std::string& path, const std::string& text);

}  // namespace lieact::host
