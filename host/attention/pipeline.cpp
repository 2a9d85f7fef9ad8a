#include <lieact/host/attention/pipeline.hpp>

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>

namespace lieact::attention {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point a) {
  return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
}

}  // namespace

Pipeline::Pipeline(cv::Size frame, PipelineParams p)
    : p_(std::move(p)),
      size_(frame),
      k_(Intrinsics::from_fov(frame, p_.horizontal_fov_rad)),
      flow_(p_.flow),
      map_(frame, p_.attention),
      faces_(p_.faces, k_) {
  // Warm-up at construction: OpenCV allocates and initialises on the first use of each call
  // (colour conversion, resizing, pyramids, FAST, LK, the cascade's buffers); done once here on a textured dummy frame,
  // so that the first frames of the stream cost what every frame costs. The flow starts over.
  if (frame.width >= 32 && frame.height >= 32) {
    cv::Mat dummy(frame, CV_8UC3);
    cv::randu(dummy, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::Mat grey;
    for (int i = 0; i < 2; ++i) {
      cv::cvtColor(dummy, grey, cv::COLOR_BGR2GRAY);
      (void)flow_.process(grey);
    }
    flow_.reset();
    faces_.warm_up(grey);
  }
}

void Pipeline::excite(const cv::Rect& box, double strength) {
  AttentionInput in;
  in.kind = Influence::Volitional;
  in.strength = strength;
  in.extent = box;
  in.feature = perception::translation_feature(box.x + 0.5 * box.width, box.y + 0.5 * box.height, 0, 0, TimeSpan{});
  pending_.push_back(in);
}

FrameResult Pipeline::process(const cv::Mat& bgr, long k, TimeSpan t) {
  FrameResult r;
  r.frame = k;
  r.t = t;
  faces_.begin_frame();
  const double cpu0 = thread_cpu_ms();
  auto t0 = Clock::now();
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  r.ms.convert = ms_since(t0);
  if (p_.full_frame) {
    t0 = Clock::now();
    faces_.detect_full(grey, t);
    r.ms.detect = ms_since(t0);
  } else {
    t0 = Clock::now();
    r.flow = flow_.process(grey);
    r.ms.flow = ms_since(t0);
    t0 = Clock::now();
    r.regions = perception::cluster_regions(r.flow.points, size_, t, p_.regions);
    // New view: the first frame or a cut (most tracked corners lost at once).
    const std::size_t survived = r.flow.points.size();
    cv::Mat thumb;
    cv::resize(grey, thumb, cv::Size(std::max(1, grey.cols / 8), std::max(1, grey.rows / 8)), 0, 0, cv::INTER_AREA);
    const double mad = thumb_.empty() ? 0.0 : cv::norm(thumb, thumb_, cv::NORM_L1) / static_cast<double>(thumb.total());
    thumb_ = thumb;
    const std::size_t now = survived + static_cast<std::size_t>(r.flow.seeded);
    // A cut (frame difference, lost corners) counts once: not again within 3 frames of the
    // last new view (fades and cuts span several frames).
    const bool cut = k - last_new_view_ > 3 &&
                     (mad > p_.new_view_difference ||
                      (tracked_before_ >= 40 &&
                       static_cast<double>(survived) < p_.new_view_survival * static_cast<double>(tracked_before_)));
    // The first frame is a new view only when it has texture (a dark opening frame is not
    // searched; the first textured frame after it is the new view).
    r.new_view = (k == 0 && now >= 40) || cut || (k > 0 && tracked_before_ < 40 && now >= 40);
    if (r.new_view) last_new_view_ = k;
    tracked_before_ = now;
    if (r.new_view) excite(cv::Rect(0, 0, size_.width, size_.height), p_.new_view_excitation);
    r.ms.regions = ms_since(t0);
    double mark = thread_cpu_ms();
    r.ms.cpu_motion = mark - cpu0;
    t0 = Clock::now();
    faces_.track(bgr, grey, k, t, r.new_view, r.flow.ego.valid ? r.flow.ego.scale : 1.0);
    r.ms.track = ms_since(t0);
    double now_cpu = thread_cpu_ms();
    r.ms.cpu_track = now_cpu - mark;
    mark = now_cpu;
    t0 = Clock::now();
    for (const ImageFeature& f : perception::flow_features(r.flow, t)) map_.add(AttentionInput{f, {}, Influence::SceneDynamics, 0});
    for (const auto& m : r.regions) map_.add(AttentionInput{m.feature, cv::Rect2d(m.box), Influence::SceneDynamics, 0});
    for (const auto& in : faces_.feedback(t)) map_.add(in);
    for (auto in : pending_) {
      in.feature.t = t;
      map_.add(in);
    }
    pending_.clear();
    map_.update(t);
    r.attention = map_.regions();
    r.ms.attention = ms_since(t0);
    now_cpu = thread_cpu_ms();
    r.ms.cpu_attention = now_cpu - mark;
    mark = now_cpu;
    t0 = Clock::now();
    faces_.detect_in(bgr, grey, r.attention, k, t, r.new_view);
    r.ms.detect = ms_since(t0);
    now_cpu = thread_cpu_ms();
    r.ms.cpu_detect = now_cpu - mark;
    r.ms.cpu_total = now_cpu - cpu0;
  }
  if (p_.full_frame) r.ms.cpu_total = r.ms.cpu_detect = thread_cpu_ms() - cpu0;
  r.faces = faces_.faces();
  r.face_stats = faces_.stats();
  // Features out: flow, ego-motion, regions, regions of attention, faces.
  for (const auto& f : perception::flow_features(r.flow, t)) r.features.emplace_back(FeatureSource::Flow, f);
  if (r.flow.ego.valid)
    r.features.emplace_back(FeatureSource::EgoMotion,
                            perception::se2_feature(r.flow.ego.twist(), SE2<double>(), t));
  for (const auto& m : r.regions) r.features.emplace_back(FeatureSource::Region, m.feature);
  for (const auto& a : r.attention) r.features.emplace_back(FeatureSource::Attention, a.feature);
  for (const auto& f : r.faces) r.features.emplace_back(FeatureSource::Face, f.feature);
  return r;
}

cv::Mat annotate(const cv::Mat& bgr, const FrameResult& r, const AttentionMap& map) {
  cv::Mat out = bgr.clone();
  const cv::Mat& a = map.level();
  const cv::Mat& inh = map.inhibition();
  const double th = map.params().threshold;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      const cv::Rect pr = map.patch_rect(x, y);
      if (pr.area() <= 0) continue;
      cv::Mat roi = out(pr);
      if (inh.at<double>(y, x) > 0) roi = 0.6 * roi + 0.4 * cv::Scalar(0, 0, 255);
      else if (a.at<double>(y, x) > 0.5 * th) roi = 0.7 * roi + 0.3 * cv::Scalar(0, 255, 255);
    }
  for (const auto& fp : r.flow.points)
    if (fp.moving) cv::arrowedLine(out, fp.from, fp.from + 3.0f * fp.residual, cv::Scalar(0, 255, 0), 1);
  for (const auto& m : r.regions) cv::rectangle(out, m.box, cv::Scalar(255, 255, 0), 1);
  char buf[64];
  for (const auto& ar : r.attention) {
    cv::rectangle(out, ar.box, cv::Scalar(255, 255, 255), 2);
    cv::rectangle(out, ar.box, cv::Scalar(0, 0, 255), 1);
    std::snprintf(buf, sizeof buf, "%.1f%s", ar.level, ar.inhibited > 0.5 ? " IOR" : "");
    cv::putText(out, buf, ar.box.tl() + cv::Point(2, 12), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1);
  }
  for (const auto& f : r.faces) {
    const cv::Scalar c = f.detected ? cv::Scalar(0, 255, 0) : cv::Scalar(255, 0, 0);
    cv::rectangle(out, f.box, c, 2);
    std::snprintf(buf, sizeof buf, "#%d z=%.2fm", f.id, f.feature.p.translation()(2));
    cv::putText(out, buf, f.box.tl() + cv::Point(0, -4), cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1);
  }
  std::snprintf(buf, sizeof buf, "frame %ld  %.1f ms", r.frame, r.ms.total());
  cv::putText(out, buf, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1);
  return out;
}

}  // namespace lieact::attention
