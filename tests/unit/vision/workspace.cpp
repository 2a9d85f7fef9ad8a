// Workspace unit (thesis 4.2.5) on generated scenes with known ground truth: objects pasted at
// known centres and rotations on a real background, moving; the arm projected from its joint
// positions inhibits attention where it is.
#include <lieact_test/test.hpp>

#include <lieact/host/attention/workspace_scenario.hpp>

#include <cmath>

using namespace lieact;
using namespace lieact::attention;
using namespace lieact::test;

namespace {

const std::string kData = LIEACT_OPENCV_DATA;

void check_hits(const std::vector<ObjectHit>& hits, const std::vector<SceneObject>& truth) {
  LIEACT_CHECK(hits.size() == truth.size());
  for (const SceneObject& o : truth) {
    bool found = false;
    for (const ObjectHit& h : hits)
      if (h.object == o.object && std::hypot(h.centre.x - o.centre.x, h.centre.y - o.centre.y) <= 2.0) {
        found = true;
        LIEACT_CHECK_NEAR(std::remainder(h.angle - o.angle, 2 * M_PI), 0.0, 1e-9);
        LIEACT_CHECK(h.score > 0.9);
        // Its feature: the object's pose in the image plane (y down: angle negated).
        LIEACT_CHECK_NEAR(h.feature.p.translation()(0), h.centre.x, 1e-9);
      }
    LIEACT_CHECK(found);
  }
}

}  // namespace

LIEACT_TEST(templates_found_at_known_pose_full_frame_and_in_attention) {
  WorkspaceScenario sc(kData);
  LIEACT_CHECK(sc.ok);
  WorkspaceUnit unit(sc.templates);
  perception::SparseFlow flow;
  AttentionMap map(sc.background.size());
  std::vector<cv::Rect> regions;
  const int frames = 5;
  for (int f = 0; f < frames; ++f) {
    const TimeSpan t = perception::frame_span(f, 40'000'000);
    const cv::Mat mask = project_arm_mask(sc.arm_points(f), sc.k, sc.background.size(), WorkspaceScenario::kArmPx);
    regions = workspace_attention(flow, map, sc.frame(f), mask, f, t);
  }
  const int last = frames - 1;
  const cv::Mat img = sc.frame(last);
  const TimeSpan t = perception::frame_span(last, 40'000'000);
  const auto full = unit.match(img, {cv::Rect(0, 0, img.cols, img.rows)}, t);
  const long full_calls = unit.calls();
  check_hits(full, sc.objects(last));
  // Only in the regions of attention: the same objects at the same poses.
  const auto att = unit.match(img, regions, t);
  check_hits(att, sc.objects(last));
  long area = 0;
  for (const auto& r : regions) area += r.area();
  print_u64("regions of attention", regions.size());
  print_value("attended fraction of the frame", static_cast<double>(area) / static_cast<double>(img.total()));
  LIEACT_CHECK_LE(static_cast<double>(area), 0.5 * static_cast<double>(img.total()));
  LIEACT_CHECK(full_calls == 3 * 12);
  // Two workers over the regions give the same hits.
  WorkspaceUnit two(sc.templates, WorkspaceParams{12, 0.8, 2});
  const auto att2 = two.match(img, regions, t);
  LIEACT_CHECK(att2.size() == att.size());
  for (std::size_t i = 0; i < att.size(); ++i) {
    LIEACT_CHECK(att2[i].object == att[i].object);
    LIEACT_CHECK_NEAR(att2[i].centre.x, att[i].centre.x, 0.0);
    LIEACT_CHECK_NEAR(att2[i].score, att[i].score, 0.0);
  }
}

LIEACT_TEST(the_arm_inhibits_attention_where_it_moves) {
  WorkspaceScenario sc(kData);
  LIEACT_CHECK(sc.ok);
  // Closed form of the projection: a camera point (X, Y, Z) lands on (fx X / Z + cx, fy Y / Z + cy).
  const auto px = sc.arm_pixels(0);
  const auto pts = sc.arm_points(0);
  LIEACT_CHECK_NEAR(px[1].x, sc.k.fx * pts[1](0) / pts[1](2) + sc.k.cx, 0.5);
  for (const bool ior : {false, true}) {
    perception::SparseFlow flow;
    AttentionMap map(sc.background.size());
    std::vector<cv::Rect> regions;
    cv::Mat mask;
    for (int f = 0; f < 5; ++f) {
      mask = project_arm_mask(sc.arm_points(f), sc.k, sc.background.size(), WorkspaceScenario::kArmPx);
      regions = workspace_attention(flow, map, sc.frame(f), mask, f, perception::frame_span(f, 40'000'000), ior);
    }
    // Arm pixels inside regions of attention.
    long on_arm = 0;
    for (const auto& r : regions) on_arm += cv::countNonZero(mask(r));
    const double fraction = static_cast<double>(on_arm) / cv::countNonZero(mask);
    print_value(ior ? "arm fraction attended with self-inhibition" : "arm fraction attended without", fraction);
    if (ior) LIEACT_CHECK_LE(fraction, 0.05);
    else LIEACT_CHECK(fraction > 0.3);
  }
}
