#include <lieact/host/attention/workspace.hpp>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <thread>

namespace lieact::attention {

namespace {

/// The template rotated by angle (counter-clockwise in the image as displayed, i.e. the
/// rotation of eq. SO(2) with y down) about its centre, same size.
cv::Mat rotate(const cv::Mat& t, double angle) {
  const cv::Point2f c(0.5f * static_cast<float>(t.cols - 1), 0.5f * static_cast<float>(t.rows - 1));
  const cv::Mat a = cv::getRotationMatrix2D(c, angle * 180.0 / M_PI, 1.0);
  cv::Mat out;
  cv::warpAffine(t, out, a, t.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

WorkspaceUnit::WorkspaceUnit(const std::vector<cv::Mat>& templates, WorkspaceParams p) : p_(p) {
  for (const cv::Mat& t : templates) {
    std::vector<cv::Mat> rs;
    const int side = static_cast<int>(std::floor(t.cols / std::sqrt(2.0))) & ~1;
    const cv::Rect inner((t.cols - side) / 2, (t.rows - side) / 2, side, side);
    for (int r = 0; r < p_.rotations; ++r) rs.push_back(rotate(t, 2 * M_PI * r / p_.rotations)(inner).clone());
    rotated_.push_back(std::move(rs));
  }
}

std::vector<ObjectHit> WorkspaceUnit::match(const cv::Mat& grey, const std::vector<cv::Rect>& regions, TimeSpan t) const {
  const std::size_t n_obj = rotated_.size();
  std::vector<ObjectHit> slots(regions.size() * n_obj);
  std::atomic<std::size_t> next{0};
  std::atomic<long> calls{0};
  auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= regions.size()) return;
      for (std::size_t o = 0; o < n_obj; ++o) {
        const int side = rotated_[o][0].cols;
        const cv::Rect roi = cv::Rect(regions[i].x - side / 2, regions[i].y - side / 2, regions[i].width + side,
                                      regions[i].height + side) &
                             cv::Rect(0, 0, grey.cols, grey.rows);
        if (roi.width < side || roi.height < side) continue;
        ObjectHit best;
        for (int r = 0; r < static_cast<int>(rotated_[o].size()); ++r) {
          cv::Mat res;
          // The correlation coefficient (eq. 4.51 with the means removed; docs/perception.md).
          cv::matchTemplate(grey(roi), rotated_[o][static_cast<std::size_t>(r)], res, cv::TM_CCOEFF_NORMED);
          ++calls;
          double mx;
          cv::Point at;
          cv::minMaxLoc(res, nullptr, &mx, nullptr, &at);
          if (mx > best.score) {
            best.score = mx;
            best.object = static_cast<int>(o);
            best.angle = 2 * M_PI * r / static_cast<double>(rotated_[o].size());
            best.centre = {roi.x + at.x + 0.5 * (side - 1), roi.y + at.y + 0.5 * (side - 1)};
          }
        }
        if (best.score >= p_.min_score) {
          // The image's y axis points down, so the displayed counter-clockwise angle is a
          // negative rotation of the image plane's SE(2).
          best.feature = perception::se2_feature(Twist2<double>::Zero(),
                                                 SE2<double>(SO2<double>::exp(-best.angle), Vec2<double>(best.centre.x, best.centre.y)), t);
          slots[i * n_obj + o] = best;
        }
      }
    }
  };
  const int n = std::max(1, p_.threads);
  std::vector<std::thread> pool;
  for (int w = 1; w < n; ++w) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  calls_ = calls.load();
  std::vector<ObjectHit> out;
  for (const auto& h : slots)
    if (h.object >= 0) {
      bool dup = false;  // an object seen from two overlapping regions counts once
      for (auto& o : out)
        if (o.object == h.object && std::hypot(o.centre.x - h.centre.x, o.centre.y - h.centre.y) < 4.0) {
          dup = true;
          if (h.score > o.score) o = h;
        }
      if (!dup) out.push_back(h);
    }
  return out;
}

cv::Mat project_arm_mask(const std::vector<Vec3<double>>& camera_points, const Intrinsics& k, cv::Size image,
                         int thickness_px) {
  cv::Mat mask = cv::Mat::zeros(image, CV_8U);
  std::vector<cv::Point> px;
  for (const auto& p : camera_points) {
    if (!(p(2) > 1e-6)) continue;
    px.emplace_back(static_cast<int>(std::lround(k.fx * p(0) / p(2) + k.cx)), static_cast<int>(std::lround(k.fy * p(1) / p(2) + k.cy)));
  }
  for (std::size_t i = 1; i < px.size(); ++i) cv::line(mask, px[i - 1], px[i], cv::Scalar(255), thickness_px);
  if (px.size() == 1) cv::circle(mask, px[0], thickness_px / 2, cv::Scalar(255), -1);
  return mask;
}

std::vector<AttentionInput> arm_inhibition(const cv::Mat& mask, int patch, double strength, TimeSpan t) {
  std::vector<AttentionInput> out;
  for (int y = 0; y < mask.rows; y += patch)
    for (int x = 0; x < mask.cols; x += patch) {
      const cv::Rect r = cv::Rect(x, y, patch, patch) & cv::Rect(0, 0, mask.cols, mask.rows);
      if (cv::countNonZero(mask(r)) == 0) continue;
      AttentionInput in;
      in.kind = Influence::InhibitionOfReturn;
      in.strength = strength;
      in.extent = cv::Rect2d(r);
      in.feature = perception::translation_feature(x + 0.5 * patch, y + 0.5 * patch, 0, 0, t);
      out.push_back(in);
    }
  return out;
}

cv::Mat make_scene(const cv::Mat& background, const std::vector<cv::Mat>& templates,
                   const std::vector<SceneObject>& objects, const std::vector<cv::Point>& arm, int arm_px) {
  cv::Mat scene = background.clone();
  for (const SceneObject& o : objects) {
    const cv::Mat& t = templates[static_cast<std::size_t>(o.object)];
    const cv::Mat r = rotate(t, o.angle);
    // Paste the disc of the rotated template (its corners would carry replicated border).
    cv::Mat disc = cv::Mat::zeros(t.size(), CV_8U);
    cv::circle(disc, cv::Point(t.cols / 2, t.rows / 2), t.cols / 2, cv::Scalar(255), -1);
    const cv::Point tl(static_cast<int>(std::lround(o.centre.x - 0.5 * (t.cols - 1))),
                       static_cast<int>(std::lround(o.centre.y - 0.5 * (t.rows - 1))));
    const cv::Rect dst(tl, t.size());
    r.copyTo(scene(dst), disc);
  }
  for (std::size_t i = 1; i < arm.size(); ++i) cv::line(scene, arm[i - 1], arm[i], cv::Scalar(90), arm_px);
  return scene;
}

}  // namespace lieact::attention
