#include <lieact/host/perception/flow.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

namespace lieact::perception {

namespace {

cv::Mat to_scaled_grey(const cv::Mat& frame, int downscale) {
  cv::Mat grey;
  if (frame.channels() == 3) cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  else if (frame.channels() == 4) cv::cvtColor(frame, grey, cv::COLOR_BGRA2GRAY);
  else grey = frame;
  if (downscale <= 1) return grey.clone();
  cv::Mat small;
  cv::resize(grey, small, cv::Size(grey.cols / downscale, grey.rows / downscale), 0, 0, cv::INTER_AREA);
  return small;
}

}  // namespace

void SparseFlow::seed(const cv::Mat& grey, int& added) {
  const int g = std::max(1, p_.grid);
  const float cw = static_cast<float>(grey.cols) / static_cast<float>(g);
  const float ch = static_cast<float>(grey.rows) / static_cast<float>(g);
  std::vector<int> count(static_cast<std::size_t>(g * g), 0);
  auto cell = [&](cv::Point2f q) {
    const int cx = std::clamp(static_cast<int>(q.x / cw), 0, g - 1);
    const int cy = std::clamp(static_cast<int>(q.y / ch), 0, g - 1);
    return static_cast<std::size_t>(cy * g + cx);
  };
  for (const auto& q : pts_) ++count[cell(q)];
  const int per_cell = std::max(1, p_.max_corners / (g * g));
  std::vector<cv::KeyPoint> kps;
  cv::FAST(grey, kps, p_.fast_threshold, true);
  std::sort(kps.begin(), kps.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  const float border = static_cast<float>(p_.window);
  for (const auto& k : kps) {
    if (static_cast<int>(pts_.size()) >= p_.max_corners) break;
    if (k.pt.x < border || k.pt.y < border || k.pt.x > static_cast<float>(grey.cols) - border ||
        k.pt.y > static_cast<float>(grey.rows) - border)
      continue;
    const std::size_t c = cell(k.pt);
    if (count[c] >= per_cell) continue;
    ++count[c];
    pts_.push_back(k.pt);
    ++added;
  }
}

FlowResult SparseFlow::process(const cv::Mat& frame) {
  FlowResult r;
  if (frame.empty()) return r;
  cv::Mat grey = to_scaled_grey(frame, p_.downscale);
  const float sc = static_cast<float>(std::max(1, p_.downscale));
  if (!prev_.empty() && prev_.size() != grey.size()) reset();
  std::vector<cv::Mat> pyr;
  const cv::Size win(p_.window, p_.window);
  cv::buildOpticalFlowPyramid(grey, pyr, win, p_.levels);
  if (!prev_.empty() && !pts_.empty()) {
    std::vector<cv::Point2f> next;
    std::vector<unsigned char> status;
    std::vector<float> err;
    cv::calcOpticalFlowPyrLK(prev_pyr_, pyr, pts_, next, status, err, win, p_.levels,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.03));
    std::vector<cv::Point2f> from, to, kept;
    from.reserve(pts_.size());
    to.reserve(pts_.size());
    for (std::size_t i = 0; i < pts_.size(); ++i) {
      if (!status[i] || static_cast<double>(err[i]) > p_.max_error) continue;
      const cv::Point2f q = next[i];
      if (q.x < 0 || q.y < 0 || q.x >= static_cast<float>(grey.cols) || q.y >= static_cast<float>(grey.rows)) continue;
      from.push_back(pts_[i] * sc);
      to.push_back(q * sc);
      kept.push_back(q);
    }
    r.ego = estimate_ego_motion(from, to, p_);
    r.points.resize(from.size());
    const double min2 = p_.min_motion * p_.min_motion;
    for (std::size_t i = 0; i < from.size(); ++i) {
      FlowPoint& fp = r.points[i];
      fp.from = from[i];
      fp.to = to[i];
      fp.residual = to[i] - r.ego.apply(from[i]);
      fp.moving = static_cast<double>(fp.residual.dot(fp.residual)) >= min2;
    }
    pts_ = std::move(kept);
  } else {
    pts_.clear();
  }
  if (frame_ % std::max(1, p_.reseed_every) == 0 || static_cast<int>(pts_.size()) < p_.max_corners / 2)
    seed(grey, r.seeded);
  prev_ = grey;
  prev_pyr_ = std::move(pyr);
  ++frame_;
  return r;
}

EgoMotion estimate_ego_motion(const std::vector<cv::Point2f>& from, const std::vector<cv::Point2f>& to,
                              const FlowParams& p) {
  EgoMotion e;
  if (static_cast<int>(from.size()) < p.ego_min_points) return e;
  std::vector<unsigned char> inl;
  const cv::Mat a = cv::estimateAffinePartial2D(from, to, inl, cv::RANSAC, p.ego_ransac_px, 200, 0.99, 10);
  if (a.empty()) return e;
  const double n = static_cast<double>(std::count(inl.begin(), inl.end(), 1));
  e.inlier_fraction = n / static_cast<double>(from.size());
  if (e.inlier_fraction < p.ego_min_inliers) return e;
  e.valid = true;
  e.theta = std::atan2(a.at<double>(1, 0), a.at<double>(0, 0));
  e.d = {a.at<double>(0, 2), a.at<double>(1, 2)};
  const double zoom = std::hypot(a.at<double>(0, 0), a.at<double>(1, 0));
  if (p.ego_zoom_min > 0 && std::abs(zoom - 1.0) >= p.ego_zoom_min) e.scale = zoom;
  // A still camera gives a near-identity model; keep it exact so still scenes add no noise.
  if (e.scale == 1.0 && std::abs(e.theta) < 1e-4 && std::hypot(e.d.x, e.d.y) < 0.25) {
    e.theta = 0.0;
    e.d = {0.0, 0.0};
  }
  return e;
}

std::vector<ImageFeature> flow_features(const FlowResult& r, TimeSpan t) {
  std::vector<ImageFeature> out;
  for (const auto& fp : r.points)
    if (fp.moving)
      out.push_back(translation_feature(static_cast<double>(fp.from.x), static_cast<double>(fp.from.y),
                                        static_cast<double>(fp.residual.x), static_cast<double>(fp.residual.y), t));
  return out;
}

}  // namespace lieact::perception
