/// Report helpers against closed forms: nearest-rank quantiles of 1..n, weighted and unweighted
/// agreeing, histogram bin counts, figure data (CSV and drawing spec) and their drawing, and the cyclictest JSON layout of rt-tests 2.x
/// (field names as printed by `cyclictest --json`), including refusal of other JSON.

#include <lieact/host/report.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

using namespace lieact::host;

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

LIEACT_TEST(report_percentiles_nearest_rank) {
  std::vector<double> v;
  for (int i = 1000; i >= 1; --i) v.push_back(i);  // reversed: percentiles() sorts
  const Percentiles p = percentiles(v);
  LIEACT_CHECK(p.n == 1000);
  LIEACT_CHECK(p.min == 1.0 && p.max == 1000.0);
  LIEACT_CHECK(p.p50 == 500.0);   // ceil(0.5 * 1000) = 500th
  LIEACT_CHECK(p.p99 == 990.0);
  LIEACT_CHECK(p.p999 == 999.0);
  LIEACT_CHECK_NEAR(p.mean, 500.5, 1e-12);
  const Percentiles e = percentiles(std::vector<double>{});
  LIEACT_CHECK(e.n == 0 && e.max == 0.0);
  const Percentiles one = percentiles(std::vector<double>{7.0});
  LIEACT_CHECK(one.p50 == 7.0 && one.p999 == 7.0 && one.max == 7.0);
}

LIEACT_TEST(report_weighted_matches_unweighted) {
  std::vector<double> v;
  std::map<double, std::uint64_t> w;
  for (int k = 1; k <= 50; ++k)
    for (int r = 0; r < k; ++r) {
      v.push_back(k);
      ++w[k];
    }
  const Percentiles a = percentiles(v), b = percentiles(w);
  LIEACT_CHECK(a.n == b.n);
  LIEACT_CHECK(a.p50 == b.p50 && a.p99 == b.p99 && a.p999 == b.p999 && a.max == b.max && a.min == b.min);
  LIEACT_CHECK_NEAR(a.mean, b.mean, 1e-9);
}

LIEACT_TEST(report_histogram_bins) {
  const std::vector<double> v{-1.0, 0.0, 0.05, 0.1, 0.55, 0.99, 1.0, 2.0};
  const Histogram h = histogram(v, 0.0, 1.0, 10);
  LIEACT_CHECK(h.counts.size() == 10);
  LIEACT_CHECK(h.below == 1 && h.above == 1);
  LIEACT_CHECK(h.counts[0] == 3);  // -1 (clamped), 0, 0.05
  LIEACT_CHECK(h.counts[1] == 1);  // 0.1
  LIEACT_CHECK(h.counts[5] == 1);  // 0.55
  LIEACT_CHECK(h.counts[9] == 3);  // 0.99, 1.0, 2.0 (clamped)
  std::uint64_t total = 0;
  for (auto c : h.counts) total += c;
  LIEACT_CHECK(total == v.size());
}

LIEACT_TEST(report_figures_data_spec_and_drawing) {
  char tmpl[] = "/tmp/lieact-plots.XXXXXX";
  const char* made = mkdtemp(tmpl);
  LIEACT_CHECK(made != nullptr);
  if (made == nullptr) return;
  const std::string dir = made;
  LinePlot lp{"pos, \"quoted\"", "time (s)", {"x (m)", "rate / limit"}, {0.0, 0.5, 1.0},
              {{"target x", {0.1, 0.2, 0.3}, 0, true}, {"arm, x", {0.0, std::nan(""), 0.25}, 0, false},
               {"joint 1", {0.0, 0.5, -0.25}, 1, false}},
              {{1, 1.0, "+limit"}}};
  LIEACT_CHECK(write_plot(dir, "lines", lp));
  // The CSV: a header naming x and every series (fields with commas quoted), a gap for NaN.
  LIEACT_CHECK(read_file(dir + "/lines.csv") ==
               "time (s),target x,\"arm, x\",joint 1\n0,0.1,0,0\n0.5,0.2,,0.5\n1,0.3,0.25,-0.25\n");
  const auto spec = nlohmann::json::parse(read_file(dir + "/lines.plot.json"));
  LIEACT_CHECK(spec["kind"] == "lines" && spec["csv"] == "lines.csv" && spec["title"] == "pos, \"quoted\"");
  LIEACT_CHECK(spec["panels"].size() == 2u && spec["panels"][0]["series"].size() == 2u);
  LIEACT_CHECK(spec["panels"][0]["series"][1]["column"] == 2 && spec["panels"][0]["series"][0]["dashed"] == true);
  LIEACT_CHECK(spec["panels"][1]["ylabel"] == "rate / limit" && spec["panels"][1]["limits"][0]["y"] == 1.0);
  // Malformed figures are refused, nothing half-written is drawn from them.
  LinePlot bad = lp;
  bad.series[0].y.pop_back();
  LIEACT_CHECK(!write_plot(dir, "bad", bad));
  bad = lp;
  bad.series[2].panel = 2;
  LIEACT_CHECK(!write_plot(dir, "bad", bad));
  bad = lp;
  bad.panel_labels.clear();
  bad.series.clear();
  bad.limits.clear();
  LIEACT_CHECK(!write_plot(dir, "bad", bad));
  std::vector<double> v;
  for (int i = 0; i < 100; ++i) v.push_back(i % 10);
  HistogramPlot hp{"exec", "microseconds", v, percentiles(v), 10, true};
  LIEACT_CHECK(write_plot(dir, "hist", hp));
  LIEACT_CHECK(read_file(dir + "/hist.csv").rfind("microseconds\n0\n1\n2\n", 0) == 0);
  const auto hs = nlohmann::json::parse(read_file(dir + "/hist.plot.json"));
  LIEACT_CHECK(hs["kind"] == "histogram" && hs["bins"] == 10 && hs["n"] == 100 && hs["marks"].size() == 4u);
  LIEACT_CHECK(hs["marks"][0]["label"] == "p50" && hs["marks"][0]["x"] == 4.0);
  // Drawing: matplotlib turns each spec into an SVG carrying its title and legend labels.
  if (std::system("/usr/bin/python3 -c 'import matplotlib' 2>/dev/null") != 0) {
    lieact::test::print("  skip: drawing (no matplotlib for /usr/bin/python3: Debian python3-matplotlib)\n");
  } else {
    std::string err;
    LIEACT_CHECK(draw_plots(dir, err) == 2);
    const std::string svg = read_file(dir + "/lines.svg");
    LIEACT_CHECK(svg.find("<svg") != std::string::npos);
    LIEACT_CHECK(svg.find("target x") != std::string::npos && svg.find("+limit") != std::string::npos);
    LIEACT_CHECK(read_file(dir + "/hist.svg").find("p99.9") != std::string::npos);
    // A broken spec fails the drawing with a message, and the data stays.
    LIEACT_CHECK(write_text_file(dir + "/broken.plot.json", "{\"kind\": \"pie\"}\n"));
    LIEACT_CHECK(draw_plots(dir, err) == -1 && err.find("lieact_plot.py failed") != std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

LIEACT_TEST(report_cyclictest_json) {
  const std::string text = R"({
    "file_version": 1, "cmdline:": "cyclictest -q -m -i 1000 --json=x",
    "sysinfo": {"sysname": "Linux", "realtime": 0},
    "num_threads": 2,
    "thread": {
      "0": {"histogram": {"10": 3, "20": 1}, "cycles": 4, "min": 10, "max": 20, "avg": 12.5},
      "1": {"histogram": {"30": 4}, "cycles": 4, "min": 30, "max": 30, "avg": 30}
    }})";
  std::string err;
  const auto r = parse_cyclictest_json(text, err);
  LIEACT_CHECK(r.has_value());
  if (!r) return;
  LIEACT_CHECK(r->cycles == 8);
  LIEACT_CHECK(r->min_us == 10.0 && r->max_us == 30.0);
  LIEACT_CHECK_NEAR(r->avg_us, 21.25, 1e-12);
  LIEACT_CHECK(!r->realtime_kernel);
  LIEACT_CHECK(r->histogram_us.size() == 3 && r->histogram_us.at(30.0) == 4);
  LIEACT_CHECK(r->cmdline.find("cyclictest") == 0);
  const Percentiles p = percentiles(r->histogram_us);
  LIEACT_CHECK(p.p50 == 20.0 && p.max == 30.0);

  LIEACT_CHECK(!parse_cyclictest_json("{\"a\": 1}", err).has_value());
  LIEACT_CHECK(!err.empty());
  LIEACT_CHECK(!parse_cyclictest_json("not json", err).has_value());
  LIEACT_CHECK(!parse_cyclictest_json(R"({"thread": {"0": {"min": 1}}})", err).has_value());
}
