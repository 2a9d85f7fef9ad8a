#pragma once
/// Uniform-motion regions (thesis 4.2.2, eq. 4.48 as corrected: docs/thesis-corrections.md). Host only.
///
/// Two moving points i, j (ego-motion removed) belong to the same region when they are
/// neighbours, |p_i - p_j| <= radius, and their motions s_i, s_j in t(2) agree:
///   c_ij = w_dir (1 - s_i.s_j / (|s_i||s_j|)) + w_diff |s_i - s_j| / max(|s_i|, |s_j|) <= tau,
/// with w_dir + w_diff = 1. The direction term is normalised (it is 2 for opposite motions,
/// where the thesis' cross product s_i x s_j vanishes as it does for equal directions) and the
/// difference term is relative, so neither scales with the speed. Regions are the connected
/// components of this relation with at least min_points points; overlapping components whose
/// mean motions satisfy the same criterion are merged (the thesis' merging of intermediate
/// regions, restricted so that opposite motions stay apart).
#include <lieact/host/perception/flow.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace lieact::perception {

struct RegionParams {
  double radius = 48.0;   ///< neighbourhood, full-res px
  double w_dir = 0.7;     ///< direction weight (w_dir + w_diff = 1; w_dir > w_diff, noise)
  double w_diff = 0.3;
  double tau = 0.3;       ///< criterion threshold
  int min_points = 3;
  int margin = 8;         ///< box margin, px
};

struct MotionRegion {
  cv::Rect box;                  ///< full-res px, clipped to the frame
  cv::Point2d centroid;
  cv::Point2d motion;            ///< mean residual displacement per frame interval (t(2))
  int points = 0;
  ImageFeature feature;          ///< s = motion in t(2), p = centroid, t = the interval
};

/// The corrected eq. 4.48 criterion c_ij for two motions (0 = identical; 2 for opposite
/// motions of equal length). Zero vectors: 0 when both are zero, else 2.
double motion_disagreement(cv::Point2d a, cv::Point2d b, const RegionParams& p) noexcept;

/// The thesis' eq. 4.48 as printed (kept for the test that shows why it was corrected):
/// w_x |a x b| + w_- |a - b|.
double motion_disagreement_thesis(cv::Point2d a, cv::Point2d b, const RegionParams& p) noexcept;

/// Clusters the moving points of a flow result; frame gives the clipping bounds.
std::vector<MotionRegion> cluster_regions(const std::vector<FlowPoint>& pts, cv::Size frame,
                                          TimeSpan t, const RegionParams& p = {});

}  // namespace lieact::perception
