#pragma once
/// The generated workspace scenario shared by test_workspace and lieact_workspace_bench:
/// three templates cut from one real still (baboon.jpg) pasted at known centres and rotations
/// onto another (fruits.jpg), moving a few pixels per frame, and a robot arm (a bar through
/// projected joint positions) sweeping across the scene. Ground truth is known exactly.
#include <lieact/host/attention/pipeline.hpp>
#include <lieact/host/attention/workspace.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace lieact::attention {

struct WorkspaceScenario {
  cv::Mat background;
  std::vector<cv::Mat> templates;
  Intrinsics k;
  bool ok = false;

  explicit WorkspaceScenario(const std::string& data_dir) {
    cv::Mat bg = cv::imread(data_dir + "/fruits.jpg", cv::IMREAD_GRAYSCALE);
    cv::Mat src = cv::imread(data_dir + "/baboon.jpg", cv::IMREAD_GRAYSCALE);
    if (bg.empty() || src.empty()) return;
    background = bg;
    for (cv::Point at : {cv::Point(60, 40), cv::Point(300, 330), cv::Point(380, 60)})
      templates.push_back(src(cv::Rect(at, cv::Size(72, 72))).clone());
    k = Intrinsics::from_fov(background.size(), 1.0);
    ok = true;
  }
  /// Objects at frame f: centre moves (3, 2) px per frame; orientations fixed multiples of 30 deg.
  std::vector<SceneObject> objects(int f) const {
    return {{0, {120.0 + 3 * f, 110.0 + 2 * f}, 2 * M_PI * 2 / 12},
            {1, {330.0 + 3 * f, 300.0 + 2 * f}, 2 * M_PI * 7 / 12},
            {2, {380.0 - 3 * f, 120.0 + 2 * f}, 2 * M_PI * 10 / 12}};
  }
  /// The arm's joints in the camera frame at frame f (camera 1.2 m above the table): a
  /// shoulder at the image's bottom-left, an elbow swinging, a wrist.
  std::vector<Vec3<double>> arm_points(int f) const {
    const double z = 1.2, a = 0.35 + 0.04 * f;
    const Vec3<double> shoulder(-0.45, 0.40, z);
    const Vec3<double> elbow = shoulder + Vec3<double>(0.30 * std::cos(a), -0.30 * std::sin(a), 0);
    const Vec3<double> wrist = elbow + Vec3<double>(0.25 * std::cos(a + 0.6), -0.25 * std::sin(a + 0.6), 0);
    return {shoulder, elbow, wrist};
  }
  std::vector<cv::Point> arm_pixels(int f) const {
    std::vector<cv::Point> px;
    for (const auto& p : arm_points(f))
      px.emplace_back(static_cast<int>(std::lround(k.fx * p(0) / p(2) + k.cx)), static_cast<int>(std::lround(k.fy * p(1) / p(2) + k.cy)));
    return px;
  }
  static constexpr int kArmPx = 18;
  cv::Mat frame(int f) const { return make_scene(background, templates, objects(f), arm_pixels(f), kArmPx); }
};

/// Regions of attention of a workspace frame: flow since the previous frame, uniform-motion
/// regions as scene dynamics, the arm mask (grown by a margin) as IOR, decayed accumulation.
inline std::vector<cv::Rect> workspace_attention(perception::SparseFlow& flow, AttentionMap& map, const cv::Mat& grey,
                                                 const cv::Mat& arm_mask, long k, TimeSpan t, bool arm_ior = true) {
  const auto fr = flow.process(grey);
  for (const auto& f : perception::flow_features(fr, t)) map.add(AttentionInput{f, {}, Influence::SceneDynamics, 0});
  for (const auto& m : perception::cluster_regions(fr.points, grey.size(), t))
    map.add(AttentionInput{m.feature, cv::Rect2d(m.box), Influence::SceneDynamics, 0});
  if (arm_ior && !arm_mask.empty()) {
    cv::Mat grown;
    cv::dilate(arm_mask, grown, cv::Mat(), cv::Point(-1, -1), 6);
    for (const auto& in : arm_inhibition(grown, map.params().patch, 100.0, t)) map.add(in);
  }
  (void)k;
  map.update(t);
  std::vector<cv::Rect> out;
  for (const auto& r : map.regions())
    if (r.inhibited < 0.5) out.push_back(r.box);
  return out;
}

}  // namespace lieact::attention
