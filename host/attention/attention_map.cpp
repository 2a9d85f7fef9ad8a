#include <lieact/host/attention/attention_map.hpp>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace lieact::attention {

AttentionMap::AttentionMap(cv::Size frame, AttentionParams p) : p_(p), frame_(frame) {
  const int gw = (frame.width + p_.patch - 1) / p_.patch;
  const int gh = (frame.height + p_.patch - 1) / p_.patch;
  a_ = cv::Mat::zeros(gh, gw, CV_64F);
  i_ = cv::Mat::zeros(gh, gw, CV_64F);
  mx_ = cv::Mat::zeros(gh, gw, CV_64F);
  my_ = cv::Mat::zeros(gh, gw, CV_64F);
}

cv::Rect AttentionMap::patch_rect(int gx, int gy) const {
  return cv::Rect(gx * p_.patch, gy * p_.patch, p_.patch, p_.patch) & cv::Rect(0, 0, frame_.width, frame_.height);
}

void AttentionMap::update(TimeSpan t) {
  const double dt = static_cast<double>(t.duration()) * 1e-9;
  const double lambda = dt > 0.0 ? std::exp(-dt / p_.tau_s) : 1.0;
  a_ *= lambda;
  mx_ *= lambda;
  my_ *= lambda;
  i_.setTo(0.0);
  tests_ = 0;
  last_ = t;
  const double half_diag = 0.5 * std::sqrt(2.0) * p_.patch;
  const int gw = a_.cols, gh = a_.rows;
  cv::Mat add = cv::Mat::zeros(a_.size(), CV_64F);
  for (const AttentionInput& in : inputs_) {
    const Vec3<double> c = in.feature.p.translation();
    cv::Rect2d ext = in.extent;
    if (ext.width <= 0 || ext.height <= 0) ext = cv::Rect2d(c(0), c(1), 0, 0);
    // Candidate patches: those the extent touches; correspondence decides.
    const int gx0 = std::clamp(static_cast<int>(std::floor(ext.x / p_.patch)), 0, gw - 1);
    const int gy0 = std::clamp(static_cast<int>(std::floor(ext.y / p_.patch)), 0, gh - 1);
    const int gx1 = std::clamp(static_cast<int>(std::floor((ext.x + ext.width) / p_.patch)), 0, gw - 1);
    const int gy1 = std::clamp(static_cast<int>(std::floor((ext.y + ext.height) / p_.patch)), 0, gh - 1);
    CorrespondenceThresholds<double> th;
    th.min_overlap = -p_.tolerance_ns;
    th.max_rotation = 3.2;  // orientation does not matter in the image plane
    // A patch corresponds when its centre lies within the extent's half diagonal from the
    // feature's centre (plus half a patch): the spatial patch of section 3.2.1.
    th.max_translation = 0.5 * std::hypot(ext.width, ext.height) + half_diag;
    double a = in.strength;
    if (in.kind == Influence::SceneDynamics) a = p_.sd_gain * std::hypot(in.feature.s(3), in.feature.s(4));
    const double sign = in.kind == Influence::InhibitionOfReturn ? -1.0 : 1.0;
    for (int gy = gy0; gy <= gy1; ++gy)
      for (int gx = gx0; gx <= gx1; ++gx) {
        ImageFeature patch;
        patch.p = SE3<double>(SO3<double>(), Vec3<double>((gx + 0.5) * p_.patch, (gy + 0.5) * p_.patch, 0.0));
        patch.t = t;
        ++tests_;
        // Extent features apply to every patch they touch; the correspondence test also
        // rejects stale feedback (older than the tolerance).
        const Correspondence<double> co = correspondence(patch, in.feature, th);
        if (!co.corresponds) continue;
        add.at<double>(gy, gx) += sign * a;
        if (in.kind == Influence::InhibitionOfReturn && in.known) i_.at<double>(gy, gx) += a;
        if (in.kind == Influence::SceneDynamics) {
          mx_.at<double>(gy, gx) += in.feature.s(3);
          my_.at<double>(gy, gx) += in.feature.s(4);
        }
      }
  }
  inputs_.clear();
  a_ += add;
  cv::max(a_, 0.0, a_);
  cv::min(a_, p_.a_max, a_);
}

std::vector<AttentionRegion> AttentionMap::regions() const {
  cv::Mat mask = a_ > p_.threshold;
  cv::Mat labels, stats, cent;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cent, 8, CV_32S);
  std::vector<AttentionRegion> out(static_cast<std::size_t>(std::max(0, n - 1)));
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l == 0) continue;
      AttentionRegion& r = out[static_cast<std::size_t>(l - 1)];
      const double a = a_.at<double>(y, x);
      r.level = std::max(r.level, a);
      r.mean += a;
      r.inhibited += i_.at<double>(y, x) > 0.0 ? 1.0 : 0.0;
      r.feature.s(3) += mx_.at<double>(y, x);
      r.feature.s(4) += my_.at<double>(y, x);
      ++r.patches;
    }
  for (int l = 1; l < n; ++l) {
    AttentionRegion& r = out[static_cast<std::size_t>(l - 1)];
    const int* s = stats.ptr<int>(l);
    r.box = cv::Rect(s[cv::CC_STAT_LEFT] * p_.patch, s[cv::CC_STAT_TOP] * p_.patch, s[cv::CC_STAT_WIDTH] * p_.patch,
                     s[cv::CC_STAT_HEIGHT] * p_.patch) &
            cv::Rect(0, 0, frame_.width, frame_.height);
    r.mean /= std::max(1, r.patches);
    r.inhibited /= std::max(1, r.patches);
    r.feature.t = last_;
    r.feature.p = SE3<double>(SO3<double>(), Vec3<double>(r.box.x + 0.5 * r.box.width, r.box.y + 0.5 * r.box.height, 0.0));
  }
  return out;
}

}  // namespace lieact::attention
