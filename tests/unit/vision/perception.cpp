// Perception (host/perception): the image-plane embedding, LK flow and ego-motion on a real
// still moved by known amounts, the corrected eq. 4.48 clustering, and the features the tool
// emits decoding with the wire codec.
#include <lieact_test/test.hpp>

#include <lieact/host/attention/pipeline.hpp>
#include <lieact/host/perception/flow.hpp>
#include <lieact/host/perception/regions.hpp>
#include <lieact/wire/codec.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace lieact;
using namespace lieact::perception;
using namespace lieact::test;

namespace {

const std::string kData = LIEACT_OPENCV_DATA;

cv::Mat still() {
  cv::Mat m = cv::imread(kData + "/fruits.jpg", cv::IMREAD_GRAYSCALE);
  LIEACT_CHECK(!m.empty());
  return m;
}

/// The still moved by (dx, dy) with sub-pixel interpolation, cropped to a 400x300 window.
cv::Mat shifted(const cv::Mat& src, double dx, double dy) {
  cv::Mat a = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(src, out, a, src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out(cv::Rect(60, 60, 400, 300)).clone();
}

}  // namespace

LIEACT_TEST(embedding_is_a_homomorphism) {
  Rng rng = rng_for(19);
  for (int i = 0; i < 200; ++i) {
    const Twist2<double> a(rng.uniform(-3, 3), rng.uniform(-50, 50), rng.uniform(-50, 50));
    const Twist2<double> b(rng.uniform(-3, 3), rng.uniform(-50, 50), rng.uniform(-50, 50));
    // exp / compose / log in SE(3) of the embedded twists equals the planar result embedded.
    const Twist<double> z3 = (SE3<double>::exp(embed(a)) * SE3<double>::exp(embed(b))).log();
    const Twist2<double> z2 = (SE2<double>::exp(a) * SE2<double>::exp(b)).log();
    LIEACT_CHECK_LE((z3 - embed(z2)).norm(), 1e-8 * (1 + z2.norm()));
    const SE2<double> p = SE2<double>::exp(a);
    const SE2<double> q = planar(embed(p));
    LIEACT_CHECK_NEAR(q.translation()(0), p.translation()(0), 1e-9);
    LIEACT_CHECK_NEAR(q.translation()(1), p.translation()(1), 1e-9);
    LIEACT_CHECK_NEAR(q.rotation().log()(0), p.rotation().log()(0), 1e-9);
  }
}

LIEACT_TEST(flow_recovers_a_known_global_shift_as_ego_motion) {
  const cv::Mat src = still();
  SparseFlow flow;
  (void)flow.process(shifted(src, 0, 0));
  const FlowResult r = flow.process(shifted(src, 2.5, -1.5));
  LIEACT_CHECK(r.points.size() >= 50);
  LIEACT_CHECK(r.ego.valid);
  LIEACT_CHECK_NEAR(r.ego.d.x, 2.5, 0.15);
  LIEACT_CHECK_NEAR(r.ego.d.y, -1.5, 0.15);
  LIEACT_CHECK_NEAR(r.ego.theta, 0.0, 2e-3);
  // With the ego-motion removed, the still scene has (almost) no moving points.
  int moving = 0;
  for (const auto& p : r.points) moving += p.moving ? 1 : 0;
  LIEACT_CHECK_LE(moving, static_cast<int>(r.points.size()) / 20);
  // The ego-motion feature is the se(2) log of the rigid motion.
  const Twist2<double> s = r.ego.twist();
  LIEACT_CHECK_NEAR(s(1), r.ego.d.x, 1e-2);
}

LIEACT_TEST(a_zoom_is_removed_from_the_points_motion) {
  // The still zoomed by 1.04 about (230, 170) of the 400x300 window (a camera zoom): x' =
  // 1.04 (x - c) + c. The ego-motion keeps the scale (closed form: 1.04, rotation 0,
  // d = c (1 - 1.04)) and no point of the still scene moves on its own; with the scale dropped
  // (the SE(2) model alone), the zoom's 0.04 |x - c| is left in almost every point's motion.
  const cv::Mat src = still();
  const double z = 1.04, cx = 230 + 60, cy = 170 + 60;  // in the uncropped still
  cv::Mat a = (cv::Mat_<double>(2, 3) << z, 0, cx * (1 - z), 0, z, cy * (1 - z));
  cv::Mat zoomed;
  cv::warpAffine(src, zoomed, a, src.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const cv::Mat f0 = shifted(src, 0, 0), f1 = zoomed(cv::Rect(60, 60, 400, 300)).clone();
  for (const double zoom_min : {0.01, 0.0}) {
    FlowParams p;
    p.ego_zoom_min = zoom_min;
    SparseFlow flow(p);
    (void)flow.process(f0);
    const FlowResult r = flow.process(f1);
    LIEACT_CHECK(r.points.size() >= 50);
    LIEACT_CHECK(r.ego.valid);
    int moving = 0;
    for (const auto& q : r.points) moving += q.moving ? 1 : 0;
    print_value("zoom_min", zoom_min);
    print_value("moving", static_cast<double>(moving));
    print_value("points", static_cast<double>(r.points.size()));
    if (zoom_min > 0) {
      LIEACT_CHECK_NEAR(r.ego.scale, z, 0.005);
      LIEACT_CHECK_NEAR(r.ego.theta, 0.0, 2e-3);
      LIEACT_CHECK_NEAR(r.ego.d.x, 230 * (1 - z), 1.0);
      LIEACT_CHECK_NEAR(r.ego.d.y, 170 * (1 - z), 1.0);
      LIEACT_CHECK_LE(moving, static_cast<int>(r.points.size()) / 20);
    } else {
      LIEACT_CHECK(r.ego.scale == 1.0);
      LIEACT_CHECK_LE(static_cast<int>(r.points.size()) / 2, moving);
    }
  }
}

LIEACT_TEST(moving_patch_becomes_one_region_with_its_own_motion) {
  // Background moves by (2, 0) (camera pan); a textured patch of another real image moves by
  // (-3, 4) in the image, so its own motion after ego removal is (-5, 4).
  const cv::Mat src = still();
  cv::Mat other = cv::imread(kData + "/baboon.jpg", cv::IMREAD_GRAYSCALE);
  LIEACT_CHECK(!other.empty());
  const cv::Mat patch = other(cv::Rect(100, 100, 90, 90)).clone();
  auto scene = [&](double bx, int px, int py) {
    cv::Mat f = shifted(src, bx, 0);
    patch.copyTo(f(cv::Rect(px, py, patch.cols, patch.rows)));
    return f;
  };
  SparseFlow flow;
  (void)flow.process(scene(0, 150, 100));
  const FlowResult r = flow.process(scene(2, 147, 104));
  LIEACT_CHECK(r.ego.valid);
  LIEACT_CHECK_NEAR(r.ego.d.x, 2.0, 0.2);
  const auto regions = cluster_regions(r.points, cv::Size(400, 300), TimeSpan{0, 40'000'000});
  int inside = 0;
  for (const auto& m : regions) {
    if (m.points < 5) continue;
    ++inside;
    LIEACT_CHECK(m.box.contains(cv::Point(195, 145)));
    LIEACT_CHECK_NEAR(m.motion.x, -5.0, 0.5);
    LIEACT_CHECK_NEAR(m.motion.y, 4.0, 0.5);
    // Its feature: t(2) translation at the centroid over the interval.
    LIEACT_CHECK_NEAR(m.feature.s(3), m.motion.x, 1e-12);
    LIEACT_CHECK(m.feature.t.end == 40'000'000);
  }
  LIEACT_CHECK(inside == 1);
}

LIEACT_TEST(corrected_criterion_keeps_opposite_motions_apart) {
  RegionParams p;
  // Opposite motions: the thesis' cross product is 0 and, for small motions, the printed
  // criterion is below any useful threshold; the corrected one is 2 (its maximum).
  LIEACT_CHECK_LE(motion_disagreement_thesis({0.4, 0}, {-0.4, 0}, p), p.tau);
  LIEACT_CHECK_NEAR(motion_disagreement({0.4, 0}, {-0.4, 0}, p), 2.0, 1e-12);
  LIEACT_CHECK_NEAR(motion_disagreement({40, 0}, {-40, 0}, p), 2.0, 1e-12);
  // Equal motions 0; same direction, 10 % speed difference merges; perpendicular does not.
  LIEACT_CHECK_NEAR(motion_disagreement({3, 1}, {3, 1}, p), 0.0, 1e-12);
  LIEACT_CHECK_LE(motion_disagreement({2, 0}, {2.2, 0}, p), p.tau);
  LIEACT_CHECK(motion_disagreement({2, 0}, {0, 2}, p) > p.tau);
  // Scale invariance: the same angle at 10x the speed gives the same value.
  LIEACT_CHECK_NEAR(motion_disagreement({1, 0.2}, {1, -0.1}, p), motion_disagreement({10, 2}, {10, -1}, p), 1e-12);

  // Two interleaved groups moving in opposite directions (noise +-0.1 px, seeded) stay two
  // regions; one group moving alike is one.
  Rng rng = rng_for(48);
  std::vector<FlowPoint> pts;
  for (int i = 0; i < 40; ++i) {
    FlowPoint f;
    f.from = cv::Point2f(static_cast<float>(100 + rng.uniform(0, 60)), static_cast<float>(100 + rng.uniform(0, 60)));
    const float dir = (i % 2 == 0) ? 1.0f : -1.0f;
    f.residual = cv::Point2f(dir * 1.5f + static_cast<float>(rng.uniform(-0.1, 0.1)), static_cast<float>(rng.uniform(-0.1, 0.1)));
    f.to = f.from + f.residual;
    f.moving = true;
    pts.push_back(f);
  }
  const auto two = cluster_regions(pts, cv::Size(320, 240), TimeSpan{}, p);
  LIEACT_CHECK(two.size() == 2);
  for (const auto& m : two) LIEACT_CHECK_NEAR(std::abs(m.motion.x), 1.5, 0.1);
  for (auto& f : pts) f.residual.x = std::abs(f.residual.x);
  LIEACT_CHECK(cluster_regions(pts, cv::Size(320, 240), TimeSpan{}, p).size() == 1);
}

LIEACT_TEST(pipeline_features_decode_with_the_wire_codec) {
  cv::VideoCapture cap(kData + "/vtest.avi");
  LIEACT_CHECK(cap.isOpened());
  cv::Mat frame;
  LIEACT_CHECK(cap.read(frame));
  attention::PipelineParams pp;
  pp.faces.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
  attention::Pipeline pipe(frame.size(), pp);
  LIEACT_CHECK(pipe.ready());
  std::size_t n = 0, flows = 0, regions = 0;
  for (long k = 0; k < 12 && !frame.empty(); ++k) {
    const auto r = pipe.process(frame, k, frame_span(k, 40'000'000));
    for (const auto& [src, f] : r.features) {
      wire::FeatureMessage<double> m{static_cast<std::uint16_t>(src), f};
      std::uint8_t buf[wire::kMaxFrameSize];
      const wire::Encoded e = wire::encode_feature(m, static_cast<std::uint32_t>(n), buf, sizeof buf);
      LIEACT_CHECK(e.ok());
      const auto d = wire::decode_feature<double>(buf, e.size);
      LIEACT_CHECK(d.ok());
      LIEACT_CHECK(d.value.source == m.source);
      for (int i = 0; i < 6; ++i) LIEACT_CHECK_NEAR(d.value.feature.s(i), f.s(i), 1e-6 * (1 + std::abs(f.s(i))));
      LIEACT_CHECK_LE((d.value.feature.p.translation() - f.p.translation()).norm(), 1e-4 * (1 + f.p.translation().norm()));
      LIEACT_CHECK(d.value.feature.t == f.t);
      ++n;
      flows += src == FeatureSource::Flow ? 1 : 0;
      regions += src == FeatureSource::Region ? 1 : 0;
    }
    cap.read(frame);
  }
  print_u64("features encoded and decoded", n);
  LIEACT_CHECK(flows > 100);   // people walk in vtest.avi
  LIEACT_CHECK(regions > 5);
}
