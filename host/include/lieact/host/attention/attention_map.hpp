#pragma once
/// Accumulated activation per spatio-temporal patch (thesis 4.2.3, eq. 4.49-4.50). Host only.
///
/// The image is cut into square patches of `patch` pixels; a patch's spatio-temporal context is
/// the feature {0, centre, current frame interval}. Each frame, every input feature that
/// corresponds to a patch (lieact::correspondence, section 3.2.1: time spans overlapping by at
/// least -tolerance, context within the feature's extent plus half a patch diagonal)
/// contributes its strength with the sign of its kind, and the level decays:
///   A_k = lambda A_{k-1} + sum_SD a_i + sum_VE a_i - sum_IOR a_i,  clamped to [0, a_max],
///   lambda = exp(-dt / tau),
/// where a_i = |s_i| (pixels per interval) for scene-dynamics features and the stated strength
/// of volitional excitation and inhibition-of-return features (their s is the identity on a
/// tracked or known object, thesis 4.2.4). The vector sum of the scene-dynamics s_i (eq. 4.49,
/// t(2)) is accumulated beside the level with the same decay. Regions of attention are the
/// 8-connected components of patches with A > threshold, each with its level (maximum A), its
/// mean and the fraction of its patches inhibited this frame.
#include <lieact/activation/correspondence.hpp>
#include <lieact/host/perception/image_feature.hpp>

#include <opencv2/core.hpp>

#include <vector>

namespace lieact::attention {

using perception::ImageFeature;

enum class Influence { SceneDynamics, Volitional, InhibitionOfReturn };

struct AttentionInput {
  ImageFeature feature;   ///< image-plane feature (its p is the centre)
  cv::Rect2d extent;      ///< the area it covers (px); empty = the point p
  Influence kind = Influence::SceneDynamics;
  double strength = 0.0;  ///< used for Volitional and InhibitionOfReturn; SD uses |s|
  /// IOR only: true when it comes from a known object (a track, the arm), which marks the
  /// patches inhibited; false for a detector's "already searched" hold, which only lowers A.
  bool known = true;
};

struct AttentionParams {
  int patch = 16;              ///< px
  double tau_s = 0.25;         ///< decay time constant, s
  double threshold = 3.0;      ///< level above which a patch attends
  double a_max = 30.0;
  double sd_gain = 1.0;        ///< weight of |s| of scene-dynamics features
  TimeNs tolerance_ns = 50'000'000;  ///< feedback may be up to this old and still correspond
};

struct AttentionRegion {
  cv::Rect box;               ///< px, clipped to the frame
  double level = 0.0;         ///< max A over the patches
  double mean = 0.0;
  double inhibited = 0.0;     ///< fraction of its patches under IOR this frame
  int patches = 0;
  ImageFeature feature;       ///< s = accumulated SD motion (t(2)), p = box centre
};

class AttentionMap {
 public:
  AttentionMap(cv::Size frame, AttentionParams p = {});

  /// Queues an input for the next update.
  void add(const AttentionInput& in) { inputs_.push_back(in); }
  /// Applies decay and the queued inputs for the interval t; clears the queue.
  void update(TimeSpan t);
  /// Regions of attention after the last update.
  std::vector<AttentionRegion> regions() const;

  const cv::Mat& level() const noexcept { return a_; }       ///< CV_64F, grid size
  const cv::Mat& inhibition() const noexcept { return i_; }  ///< CV_64F, this frame's IOR sum
  cv::Size grid() const noexcept { return a_.size(); }
  const AttentionParams& params() const noexcept { return p_; }
  cv::Rect patch_rect(int gx, int gy) const;
  /// Number of correspondence tests of the last update (cost accounting).
  long tests() const noexcept { return tests_; }

 private:
  AttentionParams p_;
  cv::Size frame_;
  cv::Mat a_, i_, mx_, my_;
  std::vector<AttentionInput> inputs_;
  long tests_ = 0;
  TimeSpan last_{};
};

}  // namespace lieact::attention
