#include <lieact/host/report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

namespace lieact::host {

double quantile_sorted(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const double n = static_cast<double>(sorted.size());
  std::size_t rank = static_cast<std::size_t>(std::ceil(std::clamp(p, 0.0, 1.0) * n));
  if (rank < 1) rank = 1;
  return sorted[rank - 1];
}

Percentiles percentiles(std::vector<double> samples) {
  Percentiles r;
  r.n = samples.size();
  if (samples.empty()) return r;
  std::sort(samples.begin(), samples.end());
  double sum = 0;
  for (double x : samples) sum += x;
  r.min = samples.front();
  r.max = samples.back();
  r.mean = sum / static_cast<double>(samples.size());
  r.p50 = quantile_sorted(samples, 0.50);
  r.p99 = quantile_sorted(samples, 0.99);
  r.p999 = quantile_sorted(samples, 0.999);
  return r;
}

Percentiles percentiles(const std::map<double, std::uint64_t>& weighted) {
  Percentiles r;
  std::uint64_t n = 0;
  double sum = 0;
  for (const auto& [v, c] : weighted) {
    n += c;
    sum += v * static_cast<double>(c);
  }
  r.n = static_cast<std::size_t>(n);
  if (n == 0) return r;
  r.min = weighted.begin()->first;
  r.max = weighted.rbegin()->first;
  r.mean = sum / static_cast<double>(n);
  auto at = [&](double p) {
    std::uint64_t rank = static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(n)));
    if (rank < 1) rank = 1;
    std::uint64_t seen = 0;
    for (const auto& [v, c] : weighted) {
      seen += c;
      if (seen >= rank) return v;
    }
    return r.max;
  };
  r.p50 = at(0.50);
  r.p99 = at(0.99);
  r.p999 = at(0.999);
  return r;
}

namespace {

std::size_t bin_of(double x, double lo, double hi, std::size_t bins) {
  if (!(x > lo)) return 0;
  if (!(x < hi)) return bins - 1;
  const std::size_t b = static_cast<std::size_t>((x - lo) / (hi - lo) * static_cast<double>(bins));
  return std::min(b, bins - 1);
}

std::string num(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

}  // namespace

Histogram histogram(const std::vector<double>& samples, double lo, double hi, std::size_t bins) {
  Histogram h;
  h.lo = lo;
  h.hi = hi > lo ? hi : lo + 1.0;
  h.counts.assign(bins == 0 ? 1 : bins, 0);
  for (double x : samples) {
    if (x < h.lo) ++h.below;
    if (x > h.hi) ++h.above;
    ++h.counts[bin_of(x, h.lo, h.hi, h.counts.size())];
  }
  return h;
}

Histogram histogram(const std::map<double, std::uint64_t>& weighted, double lo, double hi,
                    std::size_t bins) {
  Histogram h;
  h.lo = lo;
  h.hi = hi > lo ? hi : lo + 1.0;
  h.counts.assign(bins == 0 ? 1 : bins, 0);
  for (const auto& [x, c] : weighted) {
    if (x < h.lo) h.below += c;
    if (x > h.hi) h.above += c;
    h.counts[bin_of(x, h.lo, h.hi, h.counts.size())] += c;
  }
  return h;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

bool write_spec(const std::string& dir, const std::string& name, const nlohmann::json& spec) {
  return write_text_file(dir + "/" + name + ".plot.json", spec.dump(1) + "\n");
}

}  // namespace

bool write_plot(const std::string& dir, const std::string& name, const LinePlot& p) {
  if (p.panel_labels.empty()) return false;
  for (const PlotSeries& s : p.series)
    if (s.y.size() != p.x.size() || s.panel >= p.panel_labels.size()) return false;
  for (const PlotLimit& l : p.limits)
    if (l.panel >= p.panel_labels.size()) return false;
  std::ostringstream csv;
  csv << csv_field(p.x_label);
  for (const PlotSeries& s : p.series) csv << ',' << csv_field(s.name);
  csv << '\n';
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    csv << csv_number(p.x[i]);
    for (const PlotSeries& s : p.series) csv << ',' << csv_number(s.y[i]);
    csv << '\n';
  }
  nlohmann::json panels = nlohmann::json::array();
  for (std::size_t k = 0; k < p.panel_labels.size(); ++k) {
    nlohmann::json series = nlohmann::json::array(), limits = nlohmann::json::array();
    for (std::size_t j = 0; j < p.series.size(); ++j)
      if (p.series[j].panel == k) series.push_back({{"column", j + 1}, {"label", p.series[j].name}, {"dashed", p.series[j].dashed}});
    for (const PlotLimit& l : p.limits)
      if (l.panel == k) limits.push_back({{"y", l.y}, {"label", l.name}});
    panels.push_back({{"ylabel", p.panel_labels[k]}, {"series", series}, {"limits", limits}});
  }
  const nlohmann::json spec = {{"kind", "lines"}, {"title", p.title}, {"csv", name + ".csv"},
                               {"xlabel", p.x_label}, {"panels", panels}};
  return write_text_file(dir + "/" + name + ".csv", csv.str()) && write_spec(dir, name, spec);
}

bool write_plot(const std::string& dir, const std::string& name, const HistogramPlot& p) {
  if (p.bins == 0) return false;
  std::ostringstream csv;
  csv << csv_field(p.x_label) << '\n';
  for (double v : p.samples) csv << csv_number(v) << '\n';
  const nlohmann::json marks = {{{"label", "p50"}, {"x", p.p.p50}}, {{"label", "p99"}, {"x", p.p.p99}},
                                {{"label", "p99.9"}, {"x", p.p.p999}}, {{"label", "max"}, {"x", p.p.max}}};
  const nlohmann::json spec = {{"kind", "histogram"}, {"title", p.title}, {"csv", name + ".csv"},
                               {"xlabel", p.x_label}, {"bins", p.bins}, {"log_counts", p.log_counts},
                               {"n", p.p.n}, {"marks", marks}};
  return write_text_file(dir + "/" + name + ".csv", csv.str()) && write_spec(dir, name, spec);
}

int draw_plots(const std::string& dir, std::string& error) {
  const char* env = std::getenv("LIEACT_PLOT_SCRIPT");
  const std::string script = env != nullptr && *env != '\0' ? env : LIEACT_PLOT_SCRIPT;
  const std::string python = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string log = dir + "/plots.log";
  auto quoted = [](const std::string& s) {
    std::string o = "'";
    for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return o + "'";
  };
  const std::string cmd = python + " " + quoted(script) + " " + quoted(dir) + " >" + quoted(log) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  const std::string out = text.str();
  if (rc != 0) {
    error = "lieact_plot.py failed (" + (out.empty() ? std::string("no output") : out.substr(0, out.find('\n'))) +
            "); the figures' data is in " + dir + "/*.csv";
    return -1;
  }
  const auto at = out.rfind("drew ");
  return at == std::string::npos ? 0 : std::atoi(out.c_str() + at + 5);
}

std::optional<CyclictestResult> parse_cyclictest_json(const std::string& text, std::string& error) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "not JSON";
    return std::nullopt;
  }
  if (!j.contains("thread") || !j["thread"].is_object() || j["thread"].empty()) {
    error = "no \"thread\" results (is this cyclictest --json output?)";
    return std::nullopt;
  }
  CyclictestResult r;
  if (j.contains("sysinfo") && j["sysinfo"].contains("realtime"))
    r.realtime_kernel = j["sysinfo"]["realtime"].get<int>() != 0;
  for (const char* key : {"cmdline", "cmdline:"})
    if (j.contains(key) && j[key].is_string()) r.cmdline = j[key].get<std::string>();
  double wsum = 0;
  bool first = true;
  for (const auto& [name, t] : j["thread"].items()) {
    if (!t.is_object() || !t.contains("cycles") || !t.contains("max")) {
      error = "thread " + name + " lacks cycles/max";
      return std::nullopt;
    }
    const auto cycles = t["cycles"].get<std::uint64_t>();
    const double mn = t.value("min", 0.0), mx = t["max"].get<double>(), av = t.value("avg", 0.0);
    r.min_us = first ? mn : std::min(r.min_us, mn);
    r.max_us = first ? mx : std::max(r.max_us, mx);
    first = false;
    wsum += av * static_cast<double>(cycles);
    r.cycles += cycles;
    if (t.contains("histogram") && t["histogram"].is_object())
      for (const auto& [lat, count] : t["histogram"].items())
        r.histogram_us[std::stod(lat)] += count.get<std::uint64_t>();
  }
  r.avg_us = r.cycles ? wsum / static_cast<double>(r.cycles) : 0.0;
  return r;
}

std::string markdown_percentile_header(const std::string& first_column) {
  return "| " + first_column + " | n | p50 | p99 | p99.9 | max |\n|---|---:|---:|---:|---:|---:|\n";
}

std::string markdown_percentile_row(const std::string& name, const Percentiles& p, double scale,
                                    int decimals) {
  std::ostringstream o;
  o << "| " << name << " | " << p.n << " | " << num(p.p50 * scale, decimals) << " | "
    << num(p.p99 * scale, decimals) << " | " << num(p.p999 * scale, decimals) << " | "
    << num(p.max * scale, decimals) << " |\n";
  return o.str();
}

bool write_text_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return false;
  f << text;
  return static_cast<bool>(f);
}

}  // namespace lieact::host
