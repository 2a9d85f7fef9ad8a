// lieact_workspace_bench: cost of the workspace unit (thesis 4.2.5) on the generated scenario
// (workspace_scenario.hpp), with and without attention, on 1 and 2 worker threads, and the
// detection rate of each (objects found within 2 px at the right rotation / objects present).
//   lieact_workspace_bench <opencv-doc data dir> [frames]   (lieact_workspace_bench --help)
// Prints a markdown table (tests/bench/run-perception-bench.sh puts it in its report).
#include <lieact/host/cli.hpp>
#include <lieact/host/attention/workspace_scenario.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace lieact;
using namespace lieact::attention;

namespace {

double found_rate(const std::vector<ObjectHit>& hits, const std::vector<SceneObject>& truth, int& n) {
  int ok = 0;
  for (const auto& o : truth)
    for (const auto& h : hits)
      if (h.object == o.object && std::hypot(h.centre.x - o.centre.x, h.centre.y - o.centre.y) <= 2.0 &&
          std::abs(std::remainder(h.angle - o.angle, 2 * M_PI)) < 1e-6) {
        ++ok;
        break;
      }
  n += static_cast<int>(truth.size());
  return ok;
}

struct Series {
  std::vector<double> ms;
  double found = 0;
  int total = 0;
  void print(const char* name) {
    std::sort(ms.begin(), ms.end());
    auto q = [&](double p) { return ms[static_cast<std::size_t>(std::min<double>(ms.size() - 1, std::round(p * (ms.size() - 1))))]; };
    std::printf("| %s | %.2f | %.2f | %.2f | %.3f |\n", name, q(0.5), q(0.99), ms.back(), found / std::max(1, total));
  }
};

}  // namespace

static int tool_main(int argc, char** argv) {
  std::string data_dir;
  int frames = 40;
  host::cli::App app("lieact_workspace_bench",
                     "Cost and detection rate of the workspace unit (thesis 4.2.5) on the generated scenario, with and\n"
                     "without attention, on 1 and 2 worker threads; prints a markdown table.",
                     {{0, "the table was printed"}, {1, "fruits.jpg / baboon.jpg cannot be read under the data folder"}});
  app.add_option("data_dir", data_dir, "the opencv-doc data folder (fruits.jpg, baboon.jpg)")->required();
  app.add_option("frames", frames, "scenario frames to run (the first 2 are not measured)")->capture_default_str()->transform(host::cli::whole(3, 1'000'000));
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  WorkspaceScenario sc(data_dir);
  if (!sc.ok) {
    std::fprintf(stderr, "lieact_workspace_bench: cannot read fruits.jpg / baboon.jpg under %s\n", data_dir.c_str());
    return 1;
  }
  WorkspaceUnit one(sc.templates, WorkspaceParams{12, 0.8, 1});
  WorkspaceUnit two(sc.templates, WorkspaceParams{12, 0.8, 2});
  perception::SparseFlow flow;
  AttentionMap map(sc.background.size());
  Series full1, full2, att1, att2, early;
  const cv::Size s = sc.background.size();
  // The full frame as 4 overlapping tiles so that two workers can share it too.
  const std::vector<cv::Rect> tiles = {cv::Rect(0, 0, s.width / 2, s.height / 2), cv::Rect(s.width / 2, 0, s.width - s.width / 2, s.height / 2),
                                       cv::Rect(0, s.height / 2, s.width / 2, s.height - s.height / 2),
                                       cv::Rect(s.width / 2, s.height / 2, s.width - s.width / 2, s.height - s.height / 2)};
  using C = std::chrono::steady_clock;
  auto ms = [](C::time_point a) { return std::chrono::duration<double, std::milli>(C::now() - a).count(); };
  for (int f = 0; f < frames; ++f) {
    const TimeSpan t = perception::frame_span(f, 40'000'000);
    const cv::Mat img = sc.frame(f);
    const cv::Mat mask = project_arm_mask(sc.arm_points(f), sc.k, s, WorkspaceScenario::kArmPx);
    auto t0 = C::now();
    const auto regions = workspace_attention(flow, map, img, mask, f, t);
    const double e = ms(t0);
    if (f < 2) continue;  // attention needs two frames of motion
    early.ms.push_back(e);
    const auto truth = sc.objects(f);
    t0 = C::now();
    auto h = one.match(img, tiles, t);
    full1.ms.push_back(ms(t0));
    full1.found += found_rate(h, truth, full1.total);
    t0 = C::now();
    h = two.match(img, tiles, t);
    full2.ms.push_back(ms(t0));
    full2.found += found_rate(h, truth, full2.total);
    t0 = C::now();
    h = one.match(img, regions, t);
    att1.ms.push_back(ms(t0) + e);
    att1.found += found_rate(h, truth, att1.total);
    t0 = C::now();
    h = two.match(img, regions, t);
    att2.ms.push_back(ms(t0) + e);
    att2.found += found_rate(h, truth, att2.total);
  }
  std::printf("workspace unit, %dx%d frames, 3 templates x 12 rotations, %zu frames measured\n\n", s.width, s.height, early.ms.size());
  std::printf("| per frame (ms) | p50 | p99 | max | detection rate |\n|---|---|---|---|---|\n");
  full1.print("full frame, 1 thread");
  full2.print("full frame, 2 threads");
  att1.print("attention (incl. flow + map), 1 thread");
  att2.print("attention (incl. flow + map), 2 threads");
  std::sort(early.ms.begin(), early.ms.end());
  std::printf("| - of which flow + attention map | %.2f | %.2f | %.2f | - |\n", early.ms[early.ms.size() / 2],
              early.ms[static_cast<std::size_t>(std::round(0.99 * (early.ms.size() - 1)))], early.ms.back());
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_workspace_bench", [&] { return tool_main(argc, argv); });
}
