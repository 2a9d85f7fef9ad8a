#include <lieact/host/report.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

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

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '\'': o += "&apos;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string num(double x, int decimals = 3) {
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

std::string svg_histogram(const std::string& title, const Histogram& h, const std::string& unit,
                          const Percentiles& p) {
  const int W = 720, H = 300, L = 60, R = 20, T = 40, B = 50;
  const double pw = W - L - R, ph = H - T - B;
  std::uint64_t cmax = 1;
  for (auto c : h.counts) cmax = std::max(cmax, c);
  const double lmax = std::log10(static_cast<double>(cmax) + 1.0);
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n";
  o << "<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << L << "' y='20' font-size='14'>" << escape(title) << "</text>\n";
  const double bw = pw / static_cast<double>(h.counts.size());
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    if (h.counts[i] == 0) continue;
    const double hh = ph * std::log10(static_cast<double>(h.counts[i]) + 1.0) / lmax;
    o << "<rect class='bar' x='" << num(L + bw * static_cast<double>(i), 2) << "' y='"
      << num(T + ph - hh, 2) << "' width='" << num(std::max(bw - 0.5, 0.5), 2) << "' height='"
      << num(hh, 2) << "' fill='#4477aa'><title>" << h.counts[i] << "</title></rect>\n";
  }
  auto xpos = [&](double x) { return L + pw * std::clamp((x - h.lo) / (h.hi - h.lo), 0.0, 1.0); };
  const struct { const char* name; double v; const char* color; } marks[] = {
      {"p50", p.p50, "#228833"}, {"p99", p.p99, "#ccbb44"}, {"p99.9", p.p999, "#ee6677"},
      {"max", p.max, "#aa3377"}};
  int k = 0;
  for (const auto& m : marks) {
    const double x = xpos(m.v);
    o << "<line x1='" << num(x, 2) << "' x2='" << num(x, 2) << "' y1='" << T << "' y2='" << T + ph
      << "' stroke='" << m.color << "' stroke-dasharray='4 3'/>\n";
    o << "<text x='" << num(x + 3, 2) << "' y='" << T + 12 + 14 * k << "' fill='" << m.color << "'>"
      << m.name << " " << num(m.v, 3) << "</text>\n";
    ++k;
  }
  o << "<line x1='" << L << "' x2='" << L + pw << "' y1='" << T + ph << "' y2='" << T + ph
    << "' stroke='black'/>\n";
  for (int i = 0; i <= 4; ++i) {
    const double v = h.lo + (h.hi - h.lo) * i / 4.0;
    o << "<text x='" << num(L + pw * i / 4.0 - 10, 2) << "' y='" << T + ph + 16 << "'>" << num(v, 3)
      << "</text>\n";
  }
  o << "<text x='" << L << "' y='" << H - 10 << "'>" << escape(unit) << " (n = " << p.n
    << ", count axis logarithmic, max bin " << cmax << ")</text>\n";
  o << "</svg>\n";
  return o.str();
}

std::string svg_lines(const std::string& title, const std::vector<double>& x,
                      const std::vector<Series>& series, const std::string& x_unit,
                      const std::string& y_unit) {
  const int W = 720, H = 320, L = 70, R = 20, T = 40, B = 50;
  const double pw = W - L - R, ph = H - T - B;
  double x0 = x.empty() ? 0 : x.front(), x1 = x.empty() ? 1 : x.back();
  if (!(x1 > x0)) x1 = x0 + 1;
  double y0 = 0, y1 = 0;
  bool any = false;
  for (const auto& s : series)
    for (double v : s.y) {
      if (!std::isfinite(v)) continue;
      if (!any) { y0 = y1 = v; any = true; }
      y0 = std::min(y0, v);
      y1 = std::max(y1, v);
    }
  if (!(y1 > y0)) { y0 -= 1; y1 += 1; }
  const char* colors[] = {"#4477aa", "#ee6677", "#228833", "#ccbb44", "#66ccee", "#aa3377", "#bbbbbb"};
  std::ostringstream o;
  o << "<svg xmlns='http://www.w3.org/2000/svg' width='" << W << "' height='" << H
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  o << "<text x='" << L << "' y='20' font-size='14'>" << escape(title) << "</text>\n";
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    o << "<polyline class='series' fill='none' stroke='" << colors[k % 7] << "' stroke-width='1.3' points='";
    const std::size_t n = std::min(s.y.size(), x.size());
    const std::size_t step = std::max<std::size_t>(1, n / 1500);
    for (std::size_t i = 0; i < n; i += step) {
      if (!std::isfinite(s.y[i])) continue;
      o << num(L + pw * (x[i] - x0) / (x1 - x0), 1) << ',' << num(T + ph - ph * (s.y[i] - y0) / (y1 - y0), 1) << ' ';
    }
    o << "'/>\n<text x='" << L + 10 + 130 * static_cast<int>(k % 5) << "' y='" << T - 6 + 0 * k
      << "' fill='" << colors[k % 7] << "'>" << escape(s.name) << "</text>\n";
  }
  o << "<rect x='" << L << "' y='" << T << "' width='" << pw << "' height='" << ph
    << "' fill='none' stroke='black'/>\n";
  o << "<text x='4' y='" << T + 10 << "'>" << num(y1, 4) << "</text><text x='4' y='" << T + ph
    << "'>" << num(y0, 4) << "</text>\n";
  o << "<text x='" << L << "' y='" << H - 10 << "'>" << escape(x_unit) << " " << num(x0, 3) << " .. "
    << num(x1, 3) << "; y: " << escape(y_unit) << "</text>\n</svg>\n";
  return o.str();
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
