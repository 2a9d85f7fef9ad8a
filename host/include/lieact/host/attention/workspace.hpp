#pragma once
/// Workspace surveillance (thesis 4.2.5): object templates matched by normalised correlation
/// (eq. 4.51) in several rotations, only inside regions of attention, the regions processed in
/// parallel; the robot's own arm, projected into the image from its joint feedback and the
/// camera calibration, inhibits attention where it is (so the robot does not attend to itself).
/// Also the generator of test scenes with known ground truth. Host only (OpenCV).
#include <lieact/host/attention/attention_map.hpp>
#include <lieact/host/attention/faces.hpp>

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace lieact::attention {

struct WorkspaceParams {
  int rotations = 12;        ///< template orientations, 2 pi / rotations apart
  double min_score = 0.8;    ///< a match needs this correlation
  int threads = 1;           ///< workers over the regions (1 = in the calling thread)
};

/// A found object: template index, centre (px), orientation (rad, a multiple of the step),
/// correlation, and its activation feature (s = 0, p = SE2(angle, centre) embedded, t).
struct ObjectHit {
  int object = -1;
  cv::Point2d centre;
  double angle = 0.0;
  double score = 0.0;
  FeatureSE3<double> feature;
};

class WorkspaceUnit {
 public:
  /// Templates: square grey images (CV_8U), side >= 16. Each is stored in `rotations`
  /// orientations, cropped to the square inscribed in its disc (side / sqrt 2) so that every
  /// rotated version has only valid pixels.
  WorkspaceUnit(const std::vector<cv::Mat>& templates, WorkspaceParams p = {});
  /// Matches every template in every rotation in each region (grown by half a template), the
  /// regions spread over params().threads workers; at most one hit per (region, object).
  std::vector<ObjectHit> match(const cv::Mat& grey, const std::vector<cv::Rect>& regions, TimeSpan t) const;
  /// Number of matchTemplate calls of the last match() (regions x objects x rotations).
  long calls() const noexcept { return calls_; }
  const WorkspaceParams& params() const noexcept { return p_; }
  void set_threads(int n) noexcept { p_.threads = n; }

 private:
  WorkspaceParams p_;
  std::vector<std::vector<cv::Mat>> rotated_;  ///< [object][rotation]
  mutable long calls_ = 0;
};

/// The arm's image mask: the polyline through the projections of camera-frame points (joint
/// positions from forward kinematics, expressed in the camera frame by the calibration),
/// drawn thickness_px wide. Points behind the camera are skipped.
cv::Mat project_arm_mask(const std::vector<Vec3<double>>& camera_points, const Intrinsics& k, cv::Size image,
                         int thickness_px);

/// Ego-motion inhibition: one IOR input per attention patch the mask covers (strength each).
std::vector<AttentionInput> arm_inhibition(const cv::Mat& mask, int patch, double strength, TimeSpan t);

/// A generated workspace scene: templates pasted at known centres and rotations onto a real
/// background, optionally an "arm" bar drawn from image points.
struct SceneObject {
  int object = 0;
  cv::Point2d centre;
  double angle = 0.0;  ///< rad
};
cv::Mat make_scene(const cv::Mat& background, const std::vector<cv::Mat>& templates,
                   const std::vector<SceneObject>& objects, const std::vector<cv::Point>& arm = {}, int arm_px = 0);

}  // namespace lieact::attention
