#pragma once
// Host-side reporting: order statistics of timing samples, histograms, figures (CSV data and a
// drawing spec, drawn by matplotlib), and the cyclictest (rt-tests) JSON result as the machine's own latency baseline.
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

/// Figures: the data is written as CSV (`<name>.csv`) beside a drawing spec
/// (`<name>.plot.json`); `draw_plots(dir)` draws every spec in a folder to `<name>.svg` with
/// host/tools/lieact_plot.py (matplotlib, Debian `python3-matplotlib`). One figure answers one
/// question; every axis carries its quantity and unit; legends sit beside the axes, never on
/// the data. The CSV stays for whoever wants to draw it otherwise.
struct PlotSeries {
  std::string name;       ///< legend label and CSV column
  std::vector<double> y;  ///< one value per x (non-finite: a gap)
  std::size_t panel = 0;  ///< which stacked axes it is drawn in
  bool dashed = false;    ///< drawn dashed (e.g. the target beside the measured value)
};
struct PlotLimit {
  std::size_t panel = 0;
  double y = 0;  ///< a horizontal line (a limit, a bound)
  std::string name;
};
struct LinePlot {
  std::string title;
  std::string x_label;                    ///< quantity and unit, e.g. "host time (s)"
  std::vector<std::string> panel_labels;  ///< y label per panel (quantity and unit); one panel at least
  std::vector<double> x;
  std::vector<PlotSeries> series;
  std::vector<PlotLimit> limits;
};
struct HistogramPlot {
  std::string title;
  std::string x_label;           ///< quantity and unit
  std::vector<double> samples;
  Percentiles p;                 ///< marked: p50, p99, p99.9, max
  std::size_t bins = 80;
  bool log_counts = true;        ///< so that rare long tails stay visible
};
/// Writes `<dir>/<name>.csv` and `<dir>/<name>.plot.json`; false when a file cannot be written
/// or the plot is malformed (no panel, a series longer or shorter than x, a panel out of range).
bool write_plot(const std::string& dir, const std::string& name, const LinePlot& p);
bool write_plot(const std::string& dir, const std::string& name, const HistogramPlot& p);
/// Draws every `*.plot.json` in dir to SVG (lieact_plot.py: $LIEACT_PLOT_SCRIPT, else the
/// source tree's copy; Debian's /usr/bin/python3 when present). Returns the number of figures
/// drawn, or -1 with `error` (e.g. matplotlib missing: the CSV files are there regardless).
int draw_plots(const std::string& dir, std::string& error);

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
