#pragma once
/// The interaction-partner pipeline of thesis 4.2.4 on one camera stream: flow -> uniform
/// motion regions -> attention (scene dynamics, volitional excitation, IOR from the tracks)
/// -> the cascade only in non-inhibited regions of attention -> tracking. The full-frame
/// baseline (the cascade on every whole frame) runs through the same object. Host only.
#include <lieact/host/attention/attention_map.hpp>
#include <lieact/host/attention/faces.hpp>
#include <lieact/host/perception/flow.hpp>
#include <lieact/host/perception/regions.hpp>

#include <opencv2/core.hpp>

#include <utility>
#include <vector>

namespace lieact::attention {

using perception::FeatureSource;

struct PipelineParams {
  perception::FlowParams flow;
  perception::RegionParams regions;
  AttentionParams attention;
  FaceParams faces;
  double horizontal_fov_rad = 1.0471975511965976;  ///< 60 deg when no calibration is given
  bool full_frame = false;                          ///< the baseline
  /// A new view (the first frame, or a cut: fewer than this fraction of the tracked corners
  /// survive into the frame) gets volitional excitation over the whole frame, so that what
  /// does not move (a face sitting still) is searched once; strength new_view_excitation.
  double new_view_survival = 0.35;
  /// ... or the mean absolute grey difference to the previous frame (at 1/8 size) exceeds
  /// this (a cut the flow does not notice), or the previous frame had almost no corners.
  double new_view_difference = 25.0;
  double new_view_excitation = 6.0;  ///< above threshold once; decayed and held, below it next frame
};

/// Milliseconds per stage (wall clock); total() is their sum (the cost of the perception per
/// frame). cpu_* are the same in the thread's CPU time: on a shared machine the wall clock
/// also counts the time other processes held the core, the CPU time only this work.
/// cpu_motion + cpu_track + cpu_attention + cpu_detect = cpu_total (consecutive intervals of
/// the frame; the baseline's frame is all cpu_detect).
struct StageTimes {
  double convert = 0, flow = 0, regions = 0, attention = 0, detect = 0, track = 0;
  double cpu_motion = 0, cpu_track = 0, cpu_attention = 0, cpu_detect = 0, cpu_total = 0;
  double total() const noexcept { return convert + flow + regions + attention + detect + track; }
  /// Bottom-up motion activation alone: grey conversion, flow with ego-motion, clustering.
  double motion() const noexcept { return convert + flow + regions; }
};

struct FrameResult {
  long frame = 0;
  TimeSpan t{};
  perception::FlowResult flow;
  std::vector<perception::MotionRegion> regions;
  std::vector<AttentionRegion> attention;
  std::vector<Face> faces;
  FaceStats face_stats;
  StageTimes ms;
  /// Every feature this frame emits, with the module id it goes out under.
  std::vector<std::pair<FeatureSource, FeatureSE3<double>>> features;
  bool new_view = false;  ///< the whole frame was excited (first frame or a cut)
};

class Pipeline {
 public:
  Pipeline(cv::Size frame, PipelineParams p);
  bool ready() const { return faces_.loaded(); }
  /// Processes frame number k (from 0) covering the interval t.
  FrameResult process(const cv::Mat& bgr, long k, TimeSpan t);
  /// Volitional excitation of a box for the next frame (an operator or a task asks to look).
  void excite(const cv::Rect& box, double strength);
  const AttentionMap& map() const noexcept { return map_; }
  const Intrinsics& intrinsics() const noexcept { return k_; }

 private:
  PipelineParams p_;
  cv::Size size_;
  Intrinsics k_;
  perception::SparseFlow flow_;
  AttentionMap map_;
  FaceUnit faces_;
  std::vector<AttentionInput> pending_;
  std::size_t tracked_before_ = 0;
  cv::Mat thumb_;  ///< previous frame at 1/8 size (cut detection)
  long last_new_view_ = -1000;
};

/// Draws a frame's result on a copy of bgr: inhibited patches (red tint), attention levels
/// (yellow), regions of attention with their level (white box, red outline), uniform motion
/// regions (cyan), moving flow (green), faces (detect: green, track: blue) with their depth.
cv::Mat annotate(const cv::Mat& bgr, const FrameResult& r, const AttentionMap& map);

}  // namespace lieact::attention
