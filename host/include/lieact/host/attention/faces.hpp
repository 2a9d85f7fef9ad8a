#pragma once
/// Interaction partners (thesis 4.2.4): a cascade face detector that runs only in regions of
/// attention no tracked face inhibits, a tracker per face whose box feeds inhibition of return
/// back to the attention map, release of a lost track (its region is excited again), and the
/// face as an activation feature in the camera frame. Host only (OpenCV).
#include <lieact/host/attention/attention_map.hpp>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include <string>
#include <vector>

namespace lieact::attention {

/// Pinhole intrinsics (px). from_fov: principal point at the centre, square pixels.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  static Intrinsics from_fov(cv::Size image, double horizontal_fov_rad);
};

/// camera_T_face of a face box: depth Z = fx W / w (W the assumed face width in m, w the box
/// width in px), X = (u - cx) Z / fx, Y = (v - cy) Z / fy at the box centre (u, v). The face's
/// orientation is not estimated: the rotation is the identity (camera axes).
SE3<double> face_pose(const cv::Rect2d& box, const Intrinsics& k, double face_width_m);

enum class TrackerKind { CamShift, Ncc };

struct FaceParams {
  std::string cascade;          ///< path of an OpenCV cascade (Haar or LBP)
  double scale_factor = 1.1;
  int min_neighbors = 3;
  int min_size = 40;            ///< px, smallest face searched
  double face_width_m = 0.16;   ///< assumed face width
  TrackerKind tracker = TrackerKind::Ncc;  ///< NCC wins on Megamind.avi (docs/perception.md)
  /// One track per face: a track sharing a box (IoU >= 0.5) with an older track's boxes is
  /// merged into it (its boxes become the older's further boxes), and a found box re-fits only
  /// the track it overlaps most (docs/perception.md: two tracks of one face reported its boxes
  /// twice on Megamind.avi). false: the behaviour before.
  bool merge_tracks = true;
  bool check_downscale = true;  ///< checks of large tracks at half resolution
  double check_grow = 0.4;      ///< a check searches the box grown by this per side
  double verify_min = 0.45;     ///< a check searches faces from this fraction of the box
  int verify_every = 8;         ///< frames between cascade checks of a track (in its box)
  /// Region searches sampled exactly as the full-frame call (detect()) instead of running the
  /// cascade on the crop (detect_crop()): they then report the baseline's boxes there, at about
  /// a quarter more cascade CPU time per frame on Megamind.avi (docs/perception.md).
  bool exact_regions = false;
  int max_misses = 2;           ///< consecutive failed checks that release a track
  double roi_margin = 0.25;     ///< a region of attention is grown by this fraction per side
  double max_inhibited = 0.5;   ///< regions more inhibited than this are not searched
  double ior_strength = 50.0;   ///< IOR fed back per patch under a track
  double release_excitation = 10.0;  ///< VE put on the box of a released track
  double track_ior_grow = 0.5;  ///< IOR extent of a track: its box grown by this per side
                                ///< (the head and neck move with the face)
  /// A searched area where nothing new was found is fed back as IOR for this long (the
  /// detector "already knows" it; thesis 4.2.3, 4.2.5), then attention may return.
  double search_hold_s = 0.3;
  double search_hold_strength = 4.0;  ///< per frame: strong dynamics still break through
};

struct Face {
  int id = 0;
  cv::Rect box;             ///< px
  bool detected = false;    ///< this frame's box comes from the cascade (else the tracker)
  FeatureSE3<double> feature;  ///< p = camera_T_face (m), s = increment over t
};

/// This thread's CPU time in ms (CLOCK_THREAD_CPUTIME_ID): the stages' and the tracker's costs
/// on a shared machine.
double thread_cpu_ms();

struct FaceStats {
  int cascade_runs = 0;      ///< detectMultiScale calls this frame
  long cascade_pixels = 0;   ///< pixels they covered
  int released = 0;
  /// The tracker's own updates this frame (CamShift or NCC, one per track; the cascade checks
  /// of the tracks not included) and the thread CPU time they took: with the full-frame
  /// cascade's time they give the detection-to-tracking cost ratio (thesis 5.2.2: 12.7).
  int tracker_steps = 0;
  double tracker_cpu_ms = 0;
};

class FaceUnit {
 public:
  FaceUnit(FaceParams p, Intrinsics k);
  bool loaded() const { return !cascade_.empty(); }
  /// One cascade run over a frame of the stream's size (its buffers are allocated then, not in
  /// the first frame); no state is kept.
  void warm_up(const cv::Mat& grey);

  /// The cascade on roi of a grey frame (boxes in frame coordinates), windows from min_size to
  /// max_size px. Sampled exactly as the full-frame call samples these pixels (same scales,
  /// same scaled images, same window grid), so inside roi it reports what the baseline reports
  /// there (up to groups cut by the roi's border). The scaled frames are computed once per
  /// frame and shared by all regions and checks (begin_frame() drops them).
  std::vector<cv::Rect> detect(const cv::Mat& grey, cv::Rect roi, int min_size, int max_size = 1 << 20);
  /// The cascade on the crop grey(roi) as it is (its own scaling of the crop).
  std::vector<cv::Rect> detect_crop(const cv::Mat& grey, cv::Rect roi, int min_size);
  /// Advances every track to this frame (bgr, grey) and checks due tracks with the cascade
  /// (all of them when check_all, e.g. on a new view).
  /// zoom: the camera's zoom since the previous frame (the ego-motion's scale, 1 = none):
  /// every track's box is scaled by it about its centre before the tracker step, and the NCC
  /// template is matched at the scaled size.
  void track(const cv::Mat& bgr, const cv::Mat& grey, long frame, TimeSpan t, bool check_all = false,
             double zoom = 1.0);
  /// Searches the non-inhibited regions of attention; new faces start tracks.
  /// Searched areas are held (IOR) for search_hold_s; after a new view's search the hold only
  /// lowers the level, otherwise it also marks the area inhibited (known: nothing new there).
  void detect_in(const cv::Mat& bgr, const cv::Mat& grey, const std::vector<AttentionRegion>& regions, long frame,
                 TimeSpan t, bool new_view = false);
  /// Baseline: the cascade on the whole frame, no tracking (faces() = this frame's detections).
  void detect_full(const cv::Mat& grey, TimeSpan t);
  /// Feedback for the next attention update: IOR on every track, VE where tracks were released.
  std::vector<AttentionInput> feedback(TimeSpan t) const;

  std::vector<Face> faces() const;
  const FaceStats& stats() const noexcept { return stats_; }
  void begin_frame() { stats_ = {}; released_.clear(); pyramid_.clear(); }

 private:
  struct Track {
    int id = 0;
    cv::Rect2d box;
    cv::Rect2d prev;
    bool detected = false;
    long last_check = 0;
    int misses = 0;
    /// Further cascade boxes of the last check around this face (the detector reports a face
    /// at several scales), relative to box (x, y in box sizes from its corner; w, h in box
    /// sizes): carried with the track so its output reproduces the detector's.
    std::vector<cv::Rect2d> extra;
    cv::Mat hist;       ///< CamShift hue histogram
    cv::Mat templ;      ///< NCC template (grey)
    cv::Mat templ_small;  ///< templ scaled by 1 / templ_ds (about 40 px wide), as matched
    int templ_ds = 1;
    double zoom = 1.0;  ///< the box's size over the template's (the camera zoomed since reinit)
    double ref_mass = 0;
    TimeSpan t{};
  };
  void start(const cv::Mat& bgr, const cv::Mat& grey, const cv::Rect& box, long frame, TimeSpan t);
  void reinit(Track& tr, const cv::Mat& bgr, const cv::Mat& grey, const cv::Rect& box);
  static void add_extra(Track& tr, const cv::Rect& found);
  void merge_tracks();
  bool step_camshift(Track& tr, const cv::Mat& bgr);
  bool step_ncc(Track& tr, const cv::Mat& grey);
  FaceParams p_;
  Intrinsics k_;
  cv::CascadeClassifier cascade_;
  std::vector<Track> tracks_;
  std::vector<cv::Rect2d> released_;
  struct Searched { cv::Rect2d box; TimeSpan hold; bool known; };
  std::vector<Searched> searched_;
  std::vector<cv::Mat> pyramid_;  ///< this frame scaled per cascade scale (index = scale step)
  std::vector<Face> full_;  ///< baseline detections of this frame
  bool full_mode_ = false;
  int next_id_ = 1;
  FaceStats stats_;
};

double iou(const cv::Rect2d& a, const cv::Rect2d& b);

}  // namespace lieact::attention
