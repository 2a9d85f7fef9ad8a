#pragma once
/// Bottom-up motion activation (thesis 4.2.2): sparse Lucas-Kanade flow on tracked corners,
/// the camera's ego-motion (a global flow) and its removal. Host only (OpenCV).
#include <lieact/host/perception/image_feature.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace lieact::perception {

struct FlowParams {
  /// Flow runs on the frame scaled by 1 / downscale (1 = full resolution); coordinates of the
  /// outputs are always in full-resolution pixels.
  int downscale = 2;
  int max_corners = 300;       ///< corners tracked at once
  int grid = 12;               ///< re-seeding: a corner per empty cell of a grid x grid mesh
  int reseed_every = 4;        ///< frames between re-seeding passes (also when < half remain)
  int fast_threshold = 20;     ///< FAST corner threshold (grey levels) of the seeding
  int window = 11;             ///< LK window (pixels of the scaled frame)
  int levels = 2;              ///< LK pyramid levels above the base
  double max_error = 30.0;     ///< LK residual above which a track is dropped
  /// A point moves when its ego-compensated displacement is at least this (full-res px).
  double min_motion = 1.0;
  /// Ego-motion is estimated when at least this many points are tracked and taken only when
  /// this fraction of them are RANSAC inliers (else the camera is assumed still).
  int ego_min_points = 20;
  double ego_min_inliers = 0.5;
  double ego_ransac_px = 1.5;  ///< RANSAC inlier threshold (full-res px)
  /// A zoom: the fitted similarity's scale is kept in the ego-motion (and removed from the
  /// points' motion) when it differs from 1 by at least this per frame; below, the scale is 1
  /// (a rigid camera motion fits a scale of 1 +- noise). <= 0: never (the scale is dropped).
  double ego_zoom_min = 0.01;
};

/// One tracked corner between the previous and the current frame.
struct FlowPoint {
  cv::Point2f from;      ///< previous frame, full-res px
  cv::Point2f to;        ///< current frame, full-res px
  cv::Point2f residual;  ///< to - ego(from): the point's own motion
  bool moving = false;   ///< |residual| >= min_motion
};

/// The global flow of a frame: x' = R(theta) x + d about the image origin, an SE(2) element.
struct EgoMotion {
  bool valid = false;  ///< estimated (else identity)
  double theta = 0.0;  ///< rad
  cv::Point2d d{0.0, 0.0};
  /// Zoom factor of the frame (1: none; FlowParams::ego_zoom_min). Not part of twist(): the
  /// ego-motion feature stays in se(2), the zoom only compensates the points' motion.
  double scale = 1.0;
  double inlier_fraction = 0.0;
  cv::Point2f apply(cv::Point2f p) const noexcept {
    const double c = scale * std::cos(theta), s = scale * std::sin(theta);
    const double x = static_cast<double>(p.x), y = static_cast<double>(p.y);
    return {static_cast<float>(c * x - s * y + d.x), static_cast<float>(s * x + c * y + d.y)};
  }
  /// As an se(2) twist (eq. 4.46 generalised to rotation): log of the group element.
  Twist2<double> twist() const noexcept { return twist_of(theta, d.x, d.y); }
};

struct FlowResult {
  std::vector<FlowPoint> points;  ///< every point tracked into this frame
  EgoMotion ego;
  int seeded = 0;  ///< corners added this frame
};

/// Sparse LK flow with re-seeding. Feed consecutive frames (BGR or grey, any size > 0; the
/// size must stay constant, else the tracker restarts).
class SparseFlow {
 public:
  explicit SparseFlow(FlowParams p = {}) : p_(p) {}
  FlowResult process(const cv::Mat& frame);
  const FlowParams& params() const noexcept { return p_; }
  void reset() { prev_.release(); pts_.clear(); frame_ = 0; }

 private:
  void seed(const cv::Mat& grey, int& added);
  FlowParams p_;
  cv::Mat prev_;                  ///< previous scaled grey frame
  std::vector<cv::Mat> prev_pyr_; ///< its pyramid
  std::vector<cv::Point2f> pts_;  ///< tracked corners in scaled px
  long frame_ = 0;
};

/// Ego-motion from point pairs (full-res): RANSAC on a partial affine model, kept as the rigid
/// part (rotation + translation; the scale is dropped). Exposed for tests.
EgoMotion estimate_ego_motion(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                              const FlowParams& p);

/// The flow features of the moving points (eq. 4.45-4.47): s in t(2) = the residual
/// displacement, p = the point in the previous frame, t = the frame interval.
std::vector<ImageFeature> flow_features(const FlowResult& r, TimeSpan t);

}  // namespace lieact::perception
