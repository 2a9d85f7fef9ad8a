/// Report helpers against closed forms: nearest-rank quantiles of 1..n, weighted and unweighted
/// agreeing, histogram bin counts, SVG structure, and the cyclictest JSON layout of rt-tests 2.x
/// (field names as printed by `cyclictest --json`), including refusal of other JSON.

#include <lieact/host/report.hpp>
#include <lieact_test/test.hpp>

#include <string>
#include <vector>

using namespace lieact::host;

namespace {

std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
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

LIEACT_TEST(report_svg_structure) {
  std::vector<double> v;
  for (int i = 0; i < 100; ++i) v.push_back(i % 10);
  const Histogram h = histogram(v, 0.0, 10.0, 10);
  const std::string s = svg_histogram("t <&> q", h, "us", percentiles(v));
  LIEACT_CHECK(s.rfind("<svg", 0) == 0);
  LIEACT_CHECK(s.find("</svg>") != std::string::npos);
  LIEACT_CHECK(count_of(s, "class='bar'") == 10);
  LIEACT_CHECK(s.find("t &lt;&amp;&gt; q") != std::string::npos);
  const std::string l = svg_lines("x", {0, 1, 2}, {{"a", {0, 1, 0}}, {"b", {1, 1, 1}}}, "s", "m");
  LIEACT_CHECK(count_of(l, "class='series'") == 2);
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
