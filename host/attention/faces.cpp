#include <lieact/host/attention/faces.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace lieact::attention {

Intrinsics Intrinsics::from_fov(cv::Size image, double horizontal_fov_rad) {
  Intrinsics k;
  k.fx = k.fy = 0.5 * image.width / std::tan(0.5 * horizontal_fov_rad);
  k.cx = 0.5 * image.width;
  k.cy = 0.5 * image.height;
  return k;
}

SE3<double> face_pose(const cv::Rect2d& box, const Intrinsics& k, double face_width_m) {
  const double z = k.fx * face_width_m / box.width;
  const double u = box.x + 0.5 * box.width, v = box.y + 0.5 * box.height;
  return SE3<double>(SO3<double>(), Vec3<double>((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z));
}

double iou(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double i = (a & b).area();
  const double u = a.area() + b.area() - i;
  return u > 0 ? i / u : 0.0;
}

namespace {

cv::Rect clip(const cv::Rect2d& r, cv::Size s) {
  return cv::Rect(static_cast<int>(std::lround(r.x)), static_cast<int>(std::lround(r.y)),
                  static_cast<int>(std::lround(r.width)), static_cast<int>(std::lround(r.height))) &
         cv::Rect(0, 0, s.width, s.height);
}

cv::Rect2d grow(const cv::Rect2d& r, double f) {
  return {r.x - f * r.width, r.y - f * r.height, r.width * (1 + 2 * f), r.height * (1 + 2 * f)};
}

void hue_backprojection(const cv::Mat& bgr_roi, const cv::Mat& hist, cv::Mat& bp) {
  cv::Mat hsv, mask;
  cv::cvtColor(bgr_roi, hsv, cv::COLOR_BGR2HSV);
  cv::inRange(hsv, cv::Scalar(0, 40, 30), cv::Scalar(180, 255, 255), mask);
  const int ch[] = {0};
  const float hr[] = {0, 180};
  const float* ranges[] = {hr};
  cv::calcBackProject(&hsv, 1, ch, hist, bp, ranges);
  bp &= mask;
}

/// The cascade's boxes in one order whatever OpenCV's threads did: detectMultiScale collects its
/// candidates from parallel stripes, so their order (and with it the order of the grouped boxes)
/// depends on the host's scheduling; the tracks take the boxes in order. Largest first (a new
/// track starts on the largest of nested boxes, as most runs before this ordering did), then
/// top to bottom, left to right.
std::vector<cv::Rect> in_scan_order(std::vector<cv::Rect> boxes) {
  std::sort(boxes.begin(), boxes.end(), [](const cv::Rect& a, const cv::Rect& b) {
    if (a.area() != b.area()) return a.area() > b.area();
    if (a.y != b.y) return a.y < b.y;
    if (a.x != b.x) return a.x < b.x;
    return a.width < b.width;
  });
  return boxes;
}

}  // namespace

double thread_cpu_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

FaceUnit::FaceUnit(FaceParams p, Intrinsics k) : p_(std::move(p)), k_(k) { cascade_.load(p_.cascade); }

void FaceUnit::warm_up(const cv::Mat& grey) {
  if (cascade_.empty()) return;
  std::vector<cv::Rect> unused;
  cascade_.detectMultiScale(grey, unused, p_.scale_factor, p_.min_neighbors, 0, cv::Size(p_.min_size, p_.min_size));
}

std::vector<cv::Rect> FaceUnit::detect_crop(const cv::Mat& grey, cv::Rect roi, int min_size) {
  std::vector<cv::Rect> out;
  roi &= cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < min_size || roi.height < min_size) return out;
  ++stats_.cascade_runs;
  stats_.cascade_pixels += roi.area();
  cascade_.detectMultiScale(grey(roi), out, p_.scale_factor, p_.min_neighbors, 0, cv::Size(min_size, min_size));
  for (auto& r : out) r += roi.tl();
  return in_scan_order(std::move(out));
}

std::vector<cv::Rect> FaceUnit::detect(const cv::Mat& grey, cv::Rect roi, int min_size, int max_size) {
  std::vector<cv::Rect> out;
  const cv::Rect frame(0, 0, grey.cols, grey.rows);
  roi &= frame;
  min_size = std::max(min_size, p_.min_size);
  if (roi.width < min_size || roi.height < min_size) return out;
  ++stats_.cascade_runs;
  stats_.cascade_pixels += roi.area();
  if (roi == frame && max_size >= std::max(grey.cols, grey.rows)) {
    cascade_.detectMultiScale(grey, out, p_.scale_factor, p_.min_neighbors, 0, cv::Size(min_size, min_size));
    return in_scan_order(std::move(out));
  }
  // detectMultiScale on grey(roi) scales the crop (other sample positions, another window grid)
  // and reports other boxes than the full-frame call: on Megamind.avi, the cascade run every
  // frame on the pipeline's face boxes grown 40 % gave back 0.90 of the baseline's boxes there,
  // this way 0.975 (the rest: groups cut by the border). Instead each of the
  // full-frame call's scales is taken as it takes it (the whole frame resized to
  // round(size / s), INTER_LINEAR_EXACT), the part over roi is cut out on the window grid
  // (every 2nd position below s = 2, every position from 2 on) and the cascade runs on that
  // part at its base window only; the raw hits are mapped back as the full-frame call maps
  // them and grouped the same way.
  const cv::Size win0 = cascade_.getOriginalWindowSize();
  std::vector<cv::Rect> raw, hits;
  int step_index = 0;
  for (double factor = 1.0;; factor *= p_.scale_factor, ++step_index) {
    const int ww = cvRound(win0.width * factor), wh = cvRound(win0.height * factor);
    if (ww > grey.cols || wh > grey.rows) break;
    if (ww < min_size || wh < min_size) continue;
    if (ww > max_size || wh > max_size || ww > roi.width || wh > roi.height) break;
    const float s = static_cast<float>(factor);
    if (pyramid_.size() <= static_cast<std::size_t>(step_index)) pyramid_.resize(static_cast<std::size_t>(step_index) + 1);
    cv::Mat& scaled = pyramid_[static_cast<std::size_t>(step_index)];
    if (scaled.empty())
      cv::resize(grey, scaled, cv::Size(cvRound(static_cast<float>(grey.cols) / s), cvRound(static_cast<float>(grey.rows) / s)),
                 1.0 / static_cast<double>(s), 1.0 / static_cast<double>(s), cv::INTER_LINEAR_EXACT);
    const int step = s >= 2.0f ? 1 : 2;
    int x0 = static_cast<int>(std::floor(static_cast<float>(roi.x) / s)) / step * step;
    int y0 = static_cast<int>(std::floor(static_cast<float>(roi.y) / s)) / step * step;
    const int x1 = std::min(scaled.cols, static_cast<int>(std::ceil(static_cast<float>(roi.x + roi.width) / s)));
    const int y1 = std::min(scaled.rows, static_cast<int>(std::ceil(static_cast<float>(roi.y + roi.height) / s)));
    x0 = std::max(0, x0);
    y0 = std::max(0, y0);
    if (x1 - x0 < win0.width || y1 - y0 < win0.height) continue;
    const cv::Mat part = scaled(cv::Rect(x0, y0, x1 - x0, y1 - y0));
    hits.clear();
    int div = 1;
    if (step == 2) {
      // Scale 1 of the part: the cascade's own step there is 2, as the full frame's at s < 2.
      cascade_.detectMultiScale(part, hits, 1.1, 0, 0, win0, win0);
    } else {
      // Step 1 is the cascade's step from scale 2 on: the part doubled by pixel replication
      // and searched at scale 2 only is resized back to exactly the part (2x2 means of equal
      // pixels) and walked at step 1; its boxes are in doubled coordinates.
      cv::Mat doubled;
      cv::resize(part, doubled, cv::Size(2 * part.cols, 2 * part.rows), 0, 0, cv::INTER_NEAREST);
      cascade_.detectMultiScale(doubled, hits, 2.0, 0, 0, win0 * 2, win0 * 2);
      div = 2;
    }
    for (const cv::Rect& h : hits)
      raw.emplace_back(cvRound(static_cast<float>(x0 + h.x / div) * s), cvRound(static_cast<float>(y0 + h.y / div) * s), ww, wh);
  }
  cv::groupRectangles(raw, p_.min_neighbors, 0.2);
  return in_scan_order(std::move(raw));
}

void FaceUnit::add_extra(Track& tr, const cv::Rect& f) {
  if (iou(tr.box, f) >= 0.5) return;
  const cv::Rect2d rel((f.x - tr.box.x) / tr.box.width, (f.y - tr.box.y) / tr.box.height, f.width / tr.box.width,
                       f.height / tr.box.height);
  for (const auto& e : tr.extra)
    if (iou(e, rel) >= 0.5) return;
  tr.extra.push_back(rel);
}

void FaceUnit::reinit(Track& tr, const cv::Mat& bgr, const cv::Mat& grey, const cv::Rect& box) {
  tr.box = box;
  tr.zoom = 1.0;
  tr.extra.clear();
  const cv::Rect b = clip(box, grey.size());
  if (p_.tracker == TrackerKind::CamShift) {
    // Hue histogram of the inner part of the box (less background at the corners).
    const cv::Rect inner = clip(grow(cv::Rect2d(b), -0.15), grey.size());
    cv::Mat hsv, mask;
    cv::cvtColor(bgr(inner), hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(0, 40, 30), cv::Scalar(180, 255, 255), mask);
    const int ch[] = {0};
    const int bins[] = {16};
    const float hr[] = {0, 180};
    const float* ranges[] = {hr};
    cv::calcHist(&hsv, 1, ch, mask, tr.hist, 1, bins, ranges);
    cv::normalize(tr.hist, tr.hist, 0, 255, cv::NORM_MINMAX);
    cv::Mat bp;
    hue_backprojection(bgr(b), tr.hist, bp);
    tr.ref_mass = cv::mean(bp)[0];
  } else {
    tr.templ = grey(b).clone();
    // Matched at about 40 px template width (cost ~ independent of the face size): the
    // template is scaled once here, the search area every frame.
    tr.templ_ds = std::max(1, static_cast<int>(std::lround(tr.templ.cols / 40.0)));
    if (tr.templ_ds > 1)
      cv::resize(tr.templ, tr.templ_small, cv::Size(tr.templ.cols / tr.templ_ds, tr.templ.rows / tr.templ_ds), 0, 0,
                 cv::INTER_AREA);
    else
      tr.templ_small = tr.templ;
  }
}

void FaceUnit::start(const cv::Mat& bgr, const cv::Mat& grey, const cv::Rect& box, long frame, TimeSpan t) {
  Track tr;
  tr.id = next_id_++;
  tr.prev = box;
  tr.detected = true;
  tr.last_check = frame;
  tr.t = t;
  reinit(tr, bgr, grey, box);
  tracks_.push_back(std::move(tr));
}

bool FaceUnit::step_camshift(Track& tr, const cv::Mat& bgr) {
  const cv::Rect search = clip(grow(tr.box, 0.75), bgr.size());
  if (search.width < 8 || search.height < 8) return false;
  cv::Mat bp;
  hue_backprojection(bgr(search), tr.hist, bp);
  cv::Rect win = clip(cv::Rect2d(tr.box.x - search.x, tr.box.y - search.y, tr.box.width, tr.box.height), bp.size());
  if (win.area() <= 0) return false;
  const cv::RotatedRect rr = cv::CamShift(bp, win, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 10, 1));
  if (win.area() <= 0) return false;
  // Centre from CamShift; size follows its adaptation slowly (the face box keeps its shape).
  const double cx = static_cast<double>(rr.center.x + static_cast<float>(search.x)),
               cy = static_cast<double>(rr.center.y + static_cast<float>(search.y));
  const double ratio = std::sqrt(std::max(1.0, static_cast<double>(win.area())) / tr.box.area());
  const double s = std::clamp(ratio, 0.9, 1.1);
  const double w = tr.box.width * s, h = tr.box.height * s;
  tr.box = {cx - 0.5 * w, cy - 0.5 * h, w, h};
  const cv::Rect now = clip(tr.box, bgr.size());
  if (now.area() <= 0) return false;
  cv::Mat bpn = bp((now - search.tl()) & cv::Rect(0, 0, bp.cols, bp.rows));
  const double mass = bpn.empty() ? 0.0 : cv::mean(bpn)[0];
  return mass >= 0.3 * tr.ref_mass;
}

bool FaceUnit::step_ncc(Track& tr, const cv::Mat& grey) {
  const cv::Rect search = clip(grow(tr.box, 0.35), grey.size());
  if (search.width <= tr.zoom * tr.templ.cols || search.height <= tr.zoom * tr.templ.rows) return false;
  const int ds = tr.templ_ds;
  cv::Mat s = grey(search);
  const cv::Mat& t = tr.templ_small;
  // After a zoom the face is tr.zoom times the template's size: the search area is scaled by
  // 1 / (ds zoom) so that the face has the template's size there.
  const double f = tr.zoom * ds;
  if (tr.zoom != 1.0) {
    const cv::Size to(static_cast<int>(std::lround(s.cols / f)), static_cast<int>(std::lround(s.rows / f)));
    if (to.width <= t.cols || to.height <= t.rows) return false;
    cv::resize(s, s, to, 0, 0, cv::INTER_AREA);
  } else if (ds > 1) {
    cv::resize(s, s, cv::Size(s.cols / ds, s.rows / ds), 0, 0, cv::INTER_AREA);
  }
  cv::Mat r;
  cv::matchTemplate(s, t, r, cv::TM_CCOEFF_NORMED);
  double best;
  cv::Point at;
  cv::minMaxLoc(r, nullptr, &best, nullptr, &at);
  tr.box.x = search.x + at.x * f;
  tr.box.y = search.y + at.y * f;
  return best >= 0.5;
}

// Two tracks on one face (the detector reports a face as nested boxes of several scales; a
// box of one track is among the other's boxes): the older keeps the younger's boxes among
// its further boxes and the younger goes, without the release's excitation (the face is
// still tracked).
void FaceUnit::merge_tracks() {
  if (!p_.merge_tracks) return;
  const auto boxes = [](const Track& a) {
    std::vector<cv::Rect2d> out{a.box};
    for (const auto& e : a.extra)
      out.emplace_back(a.box.x + e.x * a.box.width, a.box.y + e.y * a.box.height, e.width * a.box.width, e.height * a.box.height);
    return out;
  };
  const auto share = [&](const Track& a, const Track& b) {
    const auto bb = boxes(b);
    for (const auto& x : boxes(a))
      for (const auto& y : bb)
        if (iou(x, y) >= 0.5) return true;
    return false;
  };
  std::vector<Track> merged;
  for (Track& tr : tracks_) {
    Track* older = nullptr;
    for (Track& o : merged)
      if (share(o, tr)) { older = &o; break; }
    if (older == nullptr) { merged.push_back(std::move(tr)); continue; }
    for (const auto& b : boxes(tr))
      add_extra(*older, cv::Rect(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                                 static_cast<int>(std::lround(b.width)), static_cast<int>(std::lround(b.height))));
  }
  tracks_ = std::move(merged);
}

void FaceUnit::track(const cv::Mat& bgr, const cv::Mat& grey, long frame, TimeSpan t, bool check_all, double zoom) {
  full_mode_ = false;
  std::vector<Track> kept;
  for (Track& tr : tracks_) {
    tr.prev = tr.box;
    tr.detected = false;
    tr.t = t;
    if (zoom != 1.0) {
      // The camera zoomed: the face grew (shrank) by the same factor about the box's centre.
      const double cx = tr.box.x + 0.5 * tr.box.width, cy = tr.box.y + 0.5 * tr.box.height;
      tr.box = {cx - 0.5 * zoom * tr.box.width, cy - 0.5 * zoom * tr.box.height, zoom * tr.box.width,
                zoom * tr.box.height};
      tr.zoom *= zoom;
    }
    const double cpu0 = thread_cpu_ms();
    const bool ok = p_.tracker == TrackerKind::CamShift ? step_camshift(tr, bgr) : step_ncc(tr, grey);
    stats_.tracker_cpu_ms += thread_cpu_ms() - cpu0;
    ++stats_.tracker_steps;
    bool keep = ok;
    if (frame - tr.last_check >= p_.verify_every || !ok || check_all) {
      // Check the track with the cascade in its own neighbourhood (cheap: one small ROI).
      tr.last_check = frame;
      const int ms = std::max(p_.min_size, static_cast<int>(p_.verify_min * std::min(tr.box.width, tr.box.height)));
      const cv::Rect roi = clip(grow(tr.box, p_.check_grow), grey.size());
      std::vector<cv::Rect> found;
      if (p_.check_downscale && ms >= 2 * p_.min_size) {
        // Large faces are checked at half resolution (same cascade, half the minimum size): a
        // quarter of the pixels; the boxes are scaled back.
        cv::Mat half;
        cv::resize(grey(roi), half, cv::Size(roi.width / 2, roi.height / 2), 0, 0, cv::INTER_AREA);
        found = detect_crop(half, cv::Rect(0, 0, half.cols, half.rows), ms / 2);
        for (auto& f : found) f = cv::Rect(roi.x + 2 * f.x, roi.y + 2 * f.y, 2 * f.width, 2 * f.height);
      } else {
        found = detect_crop(grey, roi, ms);
      }
      int best = -1;
      double bi = 0.2;
      for (int i = 0; i < static_cast<int>(found.size()); ++i) {
        const double v = iou(found[static_cast<std::size_t>(i)], tr.box);
        if (v > bi) { bi = v; best = i; }
      }
      if (best >= 0) {
        reinit(tr, bgr, grey, found[static_cast<std::size_t>(best)]);
        for (const auto& f : found) add_extra(tr, f);
        tr.detected = true;
        tr.misses = 0;
        keep = true;
      } else {
        ++tr.misses;
        keep = ok && tr.misses < p_.max_misses;
      }
    }
    if (keep) kept.push_back(std::move(tr));
    else {
      released_.push_back(tr.prev);
      ++stats_.released;
      // A released region is no longer known: lift the search hold over it.
      std::erase_if(searched_, [&](const Searched& s) { return (s.box & tr.prev).area() > 0; });
    }
  }
  tracks_ = std::move(kept);
  merge_tracks();
}

void FaceUnit::detect_in(const cv::Mat& bgr, const cv::Mat& grey, const std::vector<AttentionRegion>& regions,
                         long frame, TimeSpan t, bool new_view) {
  // Search areas: the non-inhibited regions grown by the margin (and to at least 2 faces of
  // the smallest size), overlapping areas merged so no pixel is searched twice.
  std::vector<cv::Rect> rois;
  for (const AttentionRegion& r : regions) {
    if (r.inhibited > p_.max_inhibited) continue;
    cv::Rect2d g = grow(cv::Rect2d(r.box), p_.roi_margin);
    const double need = 2.0 * p_.min_size;
    if (g.width < need) { g.x -= 0.5 * (need - g.width); g.width = need; }
    if (g.height < need) { g.y -= 0.5 * (need - g.height); g.height = need; }
    rois.push_back(clip(g, grey.size()));
  }
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t a = 0; a < rois.size() && !merged; ++a)
      for (std::size_t b = a + 1; b < rois.size() && !merged; ++b)
        if ((rois[a] & rois[b]).area() > 0) {
          rois[a] |= rois[b];
          rois.erase(rois.begin() + static_cast<std::ptrdiff_t>(b));
          merged = true;
        }
  }
  const TimeNs hold = static_cast<TimeNs>(p_.search_hold_s * 1e9);
  std::erase_if(searched_, [&](const Searched& s) { return s.hold.end < t.begin; });
  for (const cv::Rect& roi : rois) {
    searched_.push_back(Searched{cv::Rect2d(roi), TimeSpan{t.end, t.end + hold}, !new_view});
    for (const cv::Rect& f : p_.exact_regions ? detect(grey, roi, p_.min_size) : detect_crop(grey, roi, p_.min_size)) {
      bool known = false;
      // With merge_tracks a found box re-fits only the track it overlaps most (re-fitting every
      // track near it made two tracks of one face).
      const Track* best = nullptr;
      double best_iou = -1;
      for (const Track& tr : tracks_)
        if (iou(tr.box, f) > best_iou) { best_iou = iou(tr.box, f); best = &tr; }
      for (Track& tr : tracks_)
        if (iou(tr.box, f) > 0.2 || tr.box.contains(cv::Point2d(f.x + 0.5 * f.width, f.y + 0.5 * f.height))) {
          known = true;
          if (!tr.detected && (!p_.merge_tracks || &tr == best)) {
            reinit(tr, bgr, grey, f);
            tr.detected = true;
            tr.misses = 0;
            tr.last_check = frame;
          } else if (tr.detected) {
            add_extra(tr, f);
          }
        }
      if (!known) start(bgr, grey, f, frame, t);
    }
  }
  merge_tracks();
}

void FaceUnit::detect_full(const cv::Mat& grey, TimeSpan t) {
  full_mode_ = true;
  full_.clear();
  for (const cv::Rect& f : detect(grey, cv::Rect(0, 0, grey.cols, grey.rows), p_.min_size)) {
    Face face;
    face.id = 0;
    face.box = f;
    face.detected = true;
    face.feature.p = face_pose(f, k_, p_.face_width_m);
    face.feature.t = t;
    full_.push_back(face);
  }
}

std::vector<AttentionInput> FaceUnit::feedback(TimeSpan t) const {
  std::vector<AttentionInput> out;
  for (const Track& tr : tracks_) {
    AttentionInput in;
    in.kind = Influence::InhibitionOfReturn;
    in.strength = p_.ior_strength;
    in.extent = grow(tr.box, p_.track_ior_grow);
    // The track's feedback: identity activation on the track's box (thesis 4.2.4).
    in.feature = perception::translation_feature(tr.box.x + 0.5 * tr.box.width, tr.box.y + 0.5 * tr.box.height, 0, 0, t);
    out.push_back(in);
  }
  for (const Searched& s : searched_) {
    if (s.hold.end < t.begin) continue;
    AttentionInput in;
    in.kind = Influence::InhibitionOfReturn;
    in.strength = p_.search_hold_strength;
    in.known = s.known;
    in.extent = s.box;
    in.feature = perception::translation_feature(s.box.x + 0.5 * s.box.width, s.box.y + 0.5 * s.box.height, 0, 0, s.hold);
    out.push_back(in);
  }
  for (const cv::Rect2d& r : released_) {
    AttentionInput in;
    in.kind = Influence::Volitional;
    in.strength = p_.release_excitation;
    in.extent = r;
    in.feature = perception::translation_feature(r.x + 0.5 * r.width, r.y + 0.5 * r.height, 0, 0, t);
    out.push_back(in);
  }
  return out;
}

std::vector<Face> FaceUnit::faces() const {
  if (full_mode_) return full_;
  std::vector<Face> out;
  for (const Track& tr : tracks_) {
    Face f;
    f.id = tr.id;
    f.box = cv::Rect(static_cast<int>(std::lround(tr.box.x)), static_cast<int>(std::lround(tr.box.y)),
                     static_cast<int>(std::lround(tr.box.width)), static_cast<int>(std::lround(tr.box.height)));
    f.detected = tr.detected;
    const SE3<double> now = face_pose(tr.box, k_, p_.face_width_m);
    const SE3<double> before = face_pose(tr.prev, k_, p_.face_width_m);
    f.feature.p = before;
    // The spatial increment that takes the previous pose to this one: exp(s) p = p'.
    f.feature.s = (now * before.inverse()).log();
    f.feature.t = tr.t;
    out.push_back(f);
    for (const auto& e : tr.extra) {
      Face g = f;
      const cv::Rect2d b(tr.box.x + e.x * tr.box.width, tr.box.y + e.y * tr.box.height, e.width * tr.box.width,
                         e.height * tr.box.height);
      g.box = cv::Rect(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                       static_cast<int>(std::lround(b.width)), static_cast<int>(std::lround(b.height)));
      g.feature.p = face_pose(b, k_, p_.face_width_m);
      g.feature.s = Twist<double>::Zero();
      out.push_back(g);
    }

  }
  return out;
}

}  // namespace lieact::attention
