// Attention (host/attention) and the lieact_attention tool: eq. 4.50 accumulation with its
// stated decay, IOR and volitional excitation through spatio-temporal correspondence, the face
// pose from intrinsics, faces found and tracked on Megamind.avi only where attention is, and the
// tool's outputs and errors (features.csv decodes with the wire codec).
#include <lieact_test/test.hpp>

#include <lieact/host/attention/pipeline.hpp>
#include <lieact/wire/codec.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace lieact;
using namespace lieact::attention;
using namespace lieact::test;

namespace {

const std::string kData = LIEACT_OPENCV_DATA;
const std::string kTool = LIEACT_ATTENTION_TOOL;
constexpr TimeNs kDt = 40'000'000;  // 25 fps

AttentionInput input(Influence kind, cv::Rect2d box, double strength, TimeSpan t) {
  AttentionInput in;
  in.kind = kind;
  in.extent = box;
  in.strength = strength;
  in.feature = perception::translation_feature(box.x + 0.5 * box.width, box.y + 0.5 * box.height, 0, 0, t);
  return in;
}

/// Runs the tool; returns its exit status, stderr in err.
int run_tool(const std::string& args, std::string& err) {
  const std::string log = std::filesystem::temp_directory_path() / ("lieact_attention_test_" + std::to_string(::getpid()) + ".log");
  const int rc = std::system((kTool + " " + args + " 2>" + log).c_str());
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  err = ss.str();
  std::filesystem::remove(log);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string temp_dir(const char* name) {
  const auto d = std::filesystem::temp_directory_path() / (std::string("lieact_att_") + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

LIEACT_TEST(attention_decays_with_the_stated_time_constant) {
  AttentionParams p;
  AttentionMap map(cv::Size(160, 128), p);
  map.add(input(Influence::Volitional, cv::Rect2d(40, 40, 8, 8), 20.0, perception::frame_span(0, kDt)));
  map.update(perception::frame_span(0, kDt));
  const cv::Point g(40 / p.patch, 40 / p.patch);
  LIEACT_CHECK_NEAR(map.level().at<double>(g), 20.0, 1e-12);
  for (int k = 1; k <= 10; ++k) {
    map.update(perception::frame_span(k, kDt));
    // A_k = exp(-k dt / tau) A_0 (eq. 4.50 with no inputs).
    LIEACT_CHECK_NEAR(map.level().at<double>(g), 20.0 * std::exp(-k * 0.04 / p.tau_s), 1e-9);
  }
  // Far patches never received anything.
  LIEACT_CHECK_NEAR(map.level().at<double>(7, 9), 0.0, 0.0);
}

LIEACT_TEST(inhibition_of_return_cancels_dynamics_and_marks_the_region) {
  AttentionParams p;
  AttentionMap map(cv::Size(320, 240), p);
  const cv::Rect2d box(96, 64, 48, 48);
  // Scene dynamics: a moving feature of |s| = 5 px per interval at each patch of the box.
  const TimeSpan t1 = perception::frame_span(1, kDt);
  for (int y = 64; y < 112; y += 16)
    for (int x = 96; x < 144; x += 16)
      map.add(AttentionInput{perception::translation_feature(x + 8, y + 8, 3, 4, t1), {}, Influence::SceneDynamics, 0});
  map.update(t1);
  auto regions = map.regions();
  LIEACT_CHECK(regions.size() == 1);
  LIEACT_CHECK(regions[0].box == cv::Rect(96, 64, 48, 48));
  LIEACT_CHECK_NEAR(regions[0].level, 5.0, 1e-9);
  LIEACT_CHECK_NEAR(regions[0].inhibited, 0.0, 0.0);
  // The accumulated motion (eq. 4.49) is the sum of the s_i: 9 patches x (3, 4).
  LIEACT_CHECK_NEAR(regions[0].feature.s(3), 27.0, 1e-9);
  // A track on the same box feeds IOR back: the level goes to 0 and the patches are inhibited.
  const TimeSpan t2 = perception::frame_span(2, kDt);
  map.add(input(Influence::InhibitionOfReturn, box, 50.0, t2));
  map.update(t2);
  LIEACT_CHECK(map.regions().empty());
  LIEACT_CHECK_NEAR(map.inhibition().at<double>(5, 7), 50.0, 1e-12);
  // Volitional excitation elsewhere makes a region of attention there.
  const TimeSpan t3 = perception::frame_span(3, kDt);
  map.add(input(Influence::Volitional, cv::Rect2d(224, 160, 32, 32), 8.0, t3));
  map.update(t3);
  regions = map.regions();
  LIEACT_CHECK(regions.size() == 1);
  LIEACT_CHECK(regions[0].box.contains(cv::Point(240, 176)));
}

LIEACT_TEST(stale_feedback_does_not_correspond) {
  AttentionParams p;
  AttentionMap map(cv::Size(160, 128), p);
  const TimeSpan now = perception::frame_span(20, kDt);
  // IOR that ended 200 ms before this interval (tolerance 50 ms): no effect.
  const TimeSpan old{now.begin - 200'000'000, now.begin - 200'000'000};
  map.add(input(Influence::Volitional, cv::Rect2d(16, 16, 32, 32), 10.0, now));
  map.add(input(Influence::InhibitionOfReturn, cv::Rect2d(16, 16, 32, 32), 50.0, old));
  map.update(now);
  LIEACT_CHECK_NEAR(map.level().at<double>(1, 1), 10.0, 1e-12);
  // Feedback held over a span that covers now (a searched area, faces.hpp) does apply.
  map.add(input(Influence::InhibitionOfReturn, cv::Rect2d(16, 16, 32, 32), 4.0, TimeSpan{now.begin - kDt, now.end + kDt}));
  map.update(now);  // one more interval: decay, then -4
  LIEACT_CHECK_NEAR(map.level().at<double>(1, 1), 10.0 * std::exp(-0.04 / p.tau_s) - 4.0, 1e-12);
}

LIEACT_TEST(face_pose_follows_the_pinhole_model) {
  const Intrinsics k = Intrinsics::from_fov(cv::Size(720, 528), M_PI / 3);
  LIEACT_CHECK_NEAR(k.fx, 360.0 / std::tan(M_PI / 6), 1e-9);
  // A 0.16 m face 100 px wide centred on the principal point is fx 0.16 / 100 m away.
  const SE3<double> c = face_pose(cv::Rect2d(310, 214, 100, 100), k, 0.16);
  LIEACT_CHECK_NEAR(c.translation()(2), k.fx * 0.16 / 100, 1e-12);
  LIEACT_CHECK_NEAR(c.translation()(0), 0.0, 1e-12);
  // Off centre by 200 px to the right and 50 px down: X = 200 Z / fx, Y = 50 Z / fy.
  const SE3<double> o = face_pose(cv::Rect2d(510, 264, 100, 100), k, 0.16);
  LIEACT_CHECK_NEAR(o.translation()(0), 200 * o.translation()(2) / k.fx, 1e-12);
  LIEACT_CHECK_NEAR(o.translation()(1), 50 * o.translation()(2) / k.fy, 1e-12);
  // Half the width: twice the depth.
  LIEACT_CHECK_NEAR(face_pose(cv::Rect2d(335, 239, 50, 50), k, 0.16).translation()(2), 2 * c.translation()(2), 1e-12);
}

LIEACT_TEST(region_cascade_reports_what_the_full_frame_cascade_reports_there) {
  // Reference: OpenCV's detectMultiScale on the whole frame (the baseline's call). FaceUnit::
  // detect on a region must give exactly the baseline's boxes whose neighbourhood (grown 30 %)
  // lies inside the region; the cascade on the crop (detect_crop) is printed beside it.
  cv::VideoCapture cap(kData + "/Megamind.avi");
  LIEACT_CHECK(cap.isOpened());
  FaceParams fp;
  fp.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
  FaceUnit unit(fp, Intrinsics{});
  cv::CascadeClassifier reference(fp.cascade);
  LIEACT_CHECK(unit.loaded() && !reference.empty());
  cv::Mat frame, grey;
  std::size_t expected = 0, exact = 0, crop = 0;
  for (int k = 0; k < 60 && cap.read(frame); ++k) {
    if (k % 20 != 10) continue;  // frames 10, 30, 50
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    std::vector<cv::Rect> full;
    reference.detectMultiScale(grey, full, fp.scale_factor, fp.min_neighbors, 0, cv::Size(fp.min_size, fp.min_size));
    // Two regions: the frame less a 24 px border (everything but the margin), and the left half.
    for (const cv::Rect region : {cv::Rect(24, 24, grey.cols - 48, grey.rows - 48), cv::Rect(0, 0, grey.cols / 2, grey.rows)}) {
      unit.begin_frame();
      const std::vector<cv::Rect> got = unit.detect(grey, region, fp.min_size);
      const std::vector<cv::Rect> cropped = unit.detect_crop(grey, region, fp.min_size);
      for (const cv::Rect& b : full) {
        const cv::Rect around(b.x - b.width * 3 / 10, b.y - b.height * 3 / 10, b.width * 16 / 10, b.height * 16 / 10);
        if ((around & region) != around) continue;
        ++expected;
        exact += static_cast<std::size_t>(std::count(got.begin(), got.end(), b));
        crop += static_cast<std::size_t>(std::count(cropped.begin(), cropped.end(), b));
      }
      // Nothing that the full frame does not report inside the region.
      for (const cv::Rect& g : got) {
        const cv::Rect around(g.x - g.width * 3 / 10, g.y - g.height * 3 / 10, g.width * 16 / 10, g.height * 16 / 10);
        if ((around & region) == around) LIEACT_CHECK(std::count(full.begin(), full.end(), g) == 1);
      }
    }
  }
  print_u64("baseline boxes inside the regions", expected);
  print_u64("same box from detect (exact sampling)", exact);
  print_u64("same box from the cascade on the crop", crop);
  LIEACT_CHECK(expected >= 6);
  LIEACT_CHECK(exact == expected);
}

LIEACT_TEST(faces_are_found_in_attention_and_tracked_on_megamind) {
  cv::VideoCapture cap(kData + "/Megamind.avi");
  LIEACT_CHECK(cap.isOpened());
  cv::Mat frame;
  LIEACT_CHECK(cap.read(frame));
  PipelineParams pp;
  pp.faces.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
  Pipeline pipe(frame.size(), pp);
  int detects = 0, tracks = 0, inhibited_frames = 0;
  long pixels = 0;
  const long frames = 40;
  for (long k = 0; k < frames && !frame.empty(); ++k) {
    const FrameResult r = pipe.process(frame, k, perception::frame_span(k, kDt));
    pixels += r.face_stats.cascade_pixels;
    for (const Face& f : r.faces) {
      (f.detected ? detects : tracks) += 1;
      // Every face is an activation feature in the camera frame, in front of the camera.
      LIEACT_CHECK(f.feature.p.translation()(2) > 0.1);
      LIEACT_CHECK(f.feature.t == r.t);
      // Tracked faces feed IOR back: the patch under the face centre is inhibited.
      const int gx = (f.box.x + f.box.width / 2) / pipe.map().params().patch;
      const int gy = (f.box.y + f.box.height / 2) / pipe.map().params().patch;
      if (!f.detected && gx < pipe.map().grid().width && gy < pipe.map().grid().height &&
          pipe.map().inhibition().at<double>(gy, gx) > 0)
        ++inhibited_frames;
    }
    cap.read(frame);
  }
  print_u64("detections", static_cast<std::uint64_t>(detects));
  print_u64("tracked", static_cast<std::uint64_t>(tracks));
  print_value("cascade pixels per frame / frame area", static_cast<double>(pixels) / frames / frame.total());
  LIEACT_CHECK(detects >= 1);
  LIEACT_CHECK(tracks >= 10);
  LIEACT_CHECK(inhibited_frames >= tracks / 2);
  // The cascade covered well under a third of what the full-frame baseline would.
  LIEACT_CHECK_LE(static_cast<double>(pixels), 0.33 * frames * static_cast<double>(frame.total()));
}

namespace {

/// Frames 0..last of Megamind.avi through the pipeline; per frame of first..last, the number of
/// pairs of reported faces with IoU >= 0.8 (one face reported twice) and of faces.
std::pair<int, int> duplicate_faces(bool merge, long first, long last) {
  cv::VideoCapture cap(kData + "/Megamind.avi");
  cv::Mat frame;
  if (!cap.read(frame)) return {-1, -1};
  PipelineParams pp;
  pp.faces.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
  pp.faces.merge_tracks = merge;
  Pipeline pipe(frame.size(), pp);
  int pairs = 0, faces = 0;
  for (long k = 0; k <= last && !frame.empty(); ++k) {
    const FrameResult r = pipe.process(frame, k, perception::frame_span(k, kDt));
    if (k >= first) {
      faces += static_cast<int>(r.faces.size());
      for (std::size_t i = 0; i < r.faces.size(); ++i)
        for (std::size_t j = i + 1; j < r.faces.size(); ++j)
          if (iou(cv::Rect2d(r.faces[i].box), cv::Rect2d(r.faces[j].box)) >= 0.8) ++pairs;
    }
    cap.read(frame);
  }
  return {pairs, faces};
}

}  // namespace

// Megamind.avi, frames 83-97: the detector reports the woman's face as nested boxes of four
// scales (about 75, 123, 203 and 248 px) and the new view of frame 83 starts a second track on
// one of them; without merging, both tracks report the face's boxes (the case is there), with
// it every face is reported once and the face is still reported in every frame.
LIEACT_TEST(one_track_per_face_when_the_detector_reports_nested_boxes) {
  const auto [pairs_off, faces_off] = duplicate_faces(false, 83, 97);
  const auto [pairs_on, faces_on] = duplicate_faces(true, 83, 97);
  print_u64("duplicate pairs without merging", static_cast<std::uint64_t>(pairs_off));
  print_u64("duplicate pairs with merging", static_cast<std::uint64_t>(pairs_on));
  print_u64("faces reported with merging (frames 83-97)", static_cast<std::uint64_t>(faces_on));
  LIEACT_CHECK(pairs_off >= 15);
  LIEACT_CHECK(pairs_on == 0);
  LIEACT_CHECK(faces_on >= 2 * 15 && faces_on < faces_off);
}

LIEACT_TEST(tool_writes_outputs_whose_features_decode) {
  const std::string out = temp_dir("out");
  std::string err;
  LIEACT_CHECK(run_tool("--video " + kData + "/Megamind.avi --out " + out + " --frames 12", err) == 0);
  LIEACT_CHECK(err.find("12 frames") != std::string::npos);  // the progress / final line
  for (const char* f : {"faces.csv", "regions.csv", "features.csv", "timing.csv", "annotated.avi"})
    LIEACT_CHECK(std::filesystem::exists(out + "/" + f));
  const auto faces = read_csv(out + "/faces.csv");
  LIEACT_CHECK(!faces.empty() && faces[0].size() == 6 && faces[0][5] == "source");
  for (std::size_t i = 1; i < faces.size(); ++i) LIEACT_CHECK(faces[i][5] == "detect" || faces[i][5] == "track");
  const auto timing = read_csv(out + "/timing.csv");
  int new_views = 0;
  LIEACT_CHECK(timing.size() == 13 && timing[0][1] == "total_ms" && timing[0].size() == 19 && timing[0][11] == "cpu_total_ms" &&
               timing[0][16] == "new_view" && timing[0][17] == "tracker_steps" && timing[0][18] == "cpu_tracker_ms");
  int tracker_steps = 0;
  for (std::size_t i = 1; i < timing.size(); ++i) {
    LIEACT_CHECK(std::stol(timing[i][0]) == static_cast<long>(i - 1));  // frames from 0
    double sum = 0;
    for (int c = 2; c <= 7; ++c) sum += std::stod(timing[i][static_cast<std::size_t>(c)]);
    LIEACT_CHECK_NEAR(std::stod(timing[i][1]), sum, 1e-3 * (1 + sum));
    // CPU time of the frame: positive, the motion stages part of it.
    LIEACT_CHECK(timing[i].size() == 19);
    const double cpu = std::stod(timing[i][11]), motion = std::stod(timing[i][12]);
    LIEACT_CHECK(cpu > 0 && motion > 0 && motion <= cpu + 1e-3);
    // The stages' CPU times are consecutive intervals of the frame's: they sum to it (each
    // printed with 6 decimals), none negative.
    double parts = 0;
    for (int c = 12; c <= 15; ++c) {
      const double v = std::stod(timing[i][static_cast<std::size_t>(c)]);
      LIEACT_CHECK(v >= 0);
      parts += v;
    }
    LIEACT_CHECK_NEAR(parts, cpu, 1e-5);
    LIEACT_CHECK(timing[i][16] == "0" || timing[i][16] == "1");
    new_views += timing[i][16] == "1" ? 1 : 0;
    // The tracker's own updates: a part of the track stage's CPU time (its cascade checks the
    // rest), none without a track to update.
    const int steps = std::stoi(timing[i][17]);
    const double tracker = std::stod(timing[i][18]);
    LIEACT_CHECK(steps >= 0 && tracker >= 0 && tracker <= std::stod(timing[i][13]) + 1e-5);
    LIEACT_CHECK(steps > 0 || tracker == 0);
    tracker_steps += steps;
  }
  LIEACT_CHECK(tracker_steps > 0);  // the face of Megamind.avi is tracked within 12 frames
  LIEACT_CHECK(new_views == 1);  // the first textured frame of Megamind.avi, no cut in 12 frames
  // Every emitted feature: its wire frame decodes to the values in the row.
  const auto feats = read_csv(out + "/features.csv");
  LIEACT_CHECK(feats.size() > 50 && feats[0].size() == 18);
  for (std::size_t i = 1; i < feats.size(); ++i) {
    const auto& r = feats[i];
    LIEACT_CHECK(r.size() == 18);
    std::vector<std::uint8_t> bytes;
    for (std::size_t j = 0; j + 1 < r[17].size(); j += 2) bytes.push_back(static_cast<std::uint8_t>(std::stoul(r[17].substr(j, 2), nullptr, 16)));
    const auto d = wire::decode_feature<double>(bytes.data(), bytes.size());
    LIEACT_CHECK(d.ok());
    for (int c = 0; c < 6; ++c) {
      const double v = std::stod(r[static_cast<std::size_t>(2 + c)]);
      LIEACT_CHECK_NEAR(d.value.feature.s(c), v, 1e-4 * (1 + std::abs(v)));
    }
    for (int c = 0; c < 3; ++c) {
      const double v = std::stod(r[static_cast<std::size_t>(12 + c)]);
      LIEACT_CHECK_NEAR(d.value.feature.p.translation()(c), v, 1e-4 * (1 + std::abs(v)));
    }
    LIEACT_CHECK(d.value.feature.t.begin == std::stoll(r[15]) && d.value.feature.t.end == std::stoll(r[16]));
  }
  std::filesystem::remove_all(out);
}

LIEACT_TEST(tool_refuses_bad_input_clearly) {
  const std::string out = temp_dir("bad");
  std::string err;
  // Missing file.
  LIEACT_CHECK(run_tool("--video /nonexistent/x.avi --out " + out, err) == 1);
  LIEACT_CHECK(err.find("no such file") != std::string::npos);
  // Not a video (seeded random bytes): no decoder understands it.
  {
    Rng rng = rng_for(1919);
    std::ofstream f(out + "/garbage.avi", std::ios::binary);
    for (int i = 0; i < 65536; ++i) f.put(static_cast<char>(rng.below(256)));
  }
  LIEACT_CHECK(run_tool("--video " + out + "/garbage.avi --out " + out + "/o1", err) == 1);
  LIEACT_CHECK(err.find("error:") != std::string::npos);
  // A truncated real video: the header survives, the frames do not.
  {
    std::ifstream in(kData + "/Megamind.avi", std::ios::binary);
    std::vector<char> head(4096);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream f(out + "/truncated.avi", std::ios::binary);
    f.write(head.data(), static_cast<std::streamsize>(head.size()));
  }
  LIEACT_CHECK(run_tool("--video " + out + "/truncated.avi --out " + out + "/o2", err) == 1);
  // An empty file.
  { std::ofstream f(out + "/empty.avi"); }
  LIEACT_CHECK(run_tool("--video " + out + "/empty.avi --out " + out + "/o3", err) == 1);
  // A directory instead of a file.
  LIEACT_CHECK(run_tool("--video " + out + " --out " + out + "/o4", err) == 1);
  // No camera at that index.
  LIEACT_CHECK(run_tool("--camera 97 --out " + out + "/o5", err) == 1);
  LIEACT_CHECK(err.find("no camera at index 97") != std::string::npos);
  // A camera by its device path, opened as an index is: a device that is not a V4L2 camera
  // (/dev/null, a character device on every Linux host), a regular file, a missing path.
  LIEACT_CHECK(run_tool("--camera-device /dev/null --out " + out + "/o6", err) == 1);
  LIEACT_CHECK(err.find("/dev/null cannot be opened as a V4L2 camera") != std::string::npos);
  LIEACT_CHECK(run_tool("--camera-device " + out + "/empty.avi --out " + out + "/o7", err) == 1);
  LIEACT_CHECK(err.find("empty.avi is not a device") != std::string::npos);
  LIEACT_CHECK(run_tool("--camera-device " + out + "/video0 --out " + out + "/o8", err) == 1);
  LIEACT_CHECK(err.find("video0 does not exist") != std::string::npos);
  // Usage errors exit 2.
  LIEACT_CHECK(run_tool("--out " + out, err) == 2);
  LIEACT_CHECK(run_tool("--video a --camera 0 --out " + out, err) == 2);
  LIEACT_CHECK(run_tool("--camera x --out " + out, err) == 2);
  LIEACT_CHECK(run_tool("--camera 0 --camera-device /dev/null --out " + out, err) == 2);
  LIEACT_CHECK(run_tool("--video " + kData + "/Megamind.avi", err) == 2);
  std::filesystem::remove_all(out);
}

LIEACT_TEST(still_scene_is_searched_once_then_only_tracked) {
  // visp-images-data: a still with 1927's Solvay conference and ground-truth face boxes (four
  // corners each, row col). Frame 0 is a new view (whole frame searched); the same still again
  // has no motion, so no region is searched again: faces are only tracked and checked.
  const std::string dir = LIEACT_VISP_IMAGES "/faces";
  cv::Mat img = cv::imread(dir + "/1280px-Solvay_conference_1927.png", cv::IMREAD_COLOR);
  LIEACT_CHECK(!img.empty());
  std::vector<cv::Rect> truth;
  {
    std::ifstream f(dir + "/ground_truth_detection.txt");
    std::string name;
    while (f >> name) {
      int r[4], c[4];
      for (int i = 0; i < 4; ++i) f >> r[i] >> c[i];
      const int x0 = std::min({c[0], c[1], c[2], c[3]}), x1 = std::max({c[0], c[1], c[2], c[3]});
      const int y0 = std::min({r[0], r[1], r[2], r[3]}), y1 = std::max({r[0], r[1], r[2], r[3]});
      truth.emplace_back(x0, y0, x1 - x0, y1 - y0);
    }
  }
  LIEACT_CHECK(truth.size() >= 10);
  PipelineParams pp;
  pp.faces.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
  Pipeline pipe(img.size(), pp);
  long later_pixels = 0, first_pixels = 0;
  std::size_t found = 0, tracked_last = 0;
  for (long k = 0; k < 6; ++k) {
    const FrameResult r = pipe.process(img, k, perception::frame_span(k, kDt));
    if (k == 0) {
      first_pixels = r.face_stats.cascade_pixels;
      for (const cv::Rect& t : truth)
        for (const Face& f : r.faces)
          if (iou(t, f.box) >= 0.4) {
            ++found;
            break;
          }
    } else {
      later_pixels += r.face_stats.cascade_pixels;
      tracked_last = r.faces.size();
    }
  }
  print_u64("ground-truth faces", truth.size());
  print_u64("found on the new view (IoU >= 0.4)", found);
  print_value("cascade pixels per later frame / first frame", static_cast<double>(later_pixels) / 5.0 / static_cast<double>(first_pixels));
  LIEACT_CHECK(first_pixels == static_cast<long>(img.total()));
  LIEACT_CHECK(found * 10 >= truth.size() * 7);  // the cascade's own recall on this still
  LIEACT_CHECK(tracked_last >= found);
  // Nothing moves: later frames only run the tracks' checks (every 8 frames: none in 1..5).
  LIEACT_CHECK_LE(static_cast<double>(later_pixels), 0.05 * static_cast<double>(first_pixels));
}

LIEACT_TEST(a_camera_zoom_is_followed_not_searched) {
  // The Solvay still (as above), then zoomed in (and, second, out) by 2 % a frame about
  // (600, 420) for 7 frames: a camera zoom. Its ego-motion keeps the scale
  // (FlowParams::ego_zoom_min), so nothing moves on its own and no region is searched again,
  // and every track's box is scaled with the image: after 7 frames the tracked faces of frame
  // 0 lie at their boxes mapped through the zoom (x' = z^7 (x - c) + c, the closed form),
  // IoU >= 0.8 (boxes of frame 0's size would have at most 1 / 1.02^14 = 0.76). With the
  // scale dropped from the ego-motion (ego_zoom_min = 0, the SE(2) model alone) the zoom is
  // motion everywhere and regions are searched again.
  const std::string dir = LIEACT_VISP_IMAGES "/faces";
  const cv::Mat img = cv::imread(dir + "/1280px-Solvay_conference_1927.png", cv::IMREAD_COLOR);
  LIEACT_CHECK(!img.empty());
  const double cx = 600, cy = 420;
  for (const double z : {1.02, 1 / 1.02}) {
    const auto frame = [&](int k) {
      const double s = std::pow(z, k);
      cv::Mat a = (cv::Mat_<double>(2, 3) << s, 0, cx * (1 - s), 0, s, cy * (1 - s));
      cv::Mat out;
      cv::warpAffine(img, out, a, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
      return out;
    };
    for (const double zoom_min : {0.01, 0.0}) {
      PipelineParams pp;
      pp.faces.cascade = std::string(LIEACT_OPENCV_CASCADES) + "/haarcascades/haarcascade_frontalface_default.xml";
      pp.flow.ego_zoom_min = zoom_min;
      Pipeline pipe(img.size(), pp);
      std::vector<std::pair<int, cv::Rect>> first;  // track id, box in frame 0
      long later_region_pixels = 0;
      std::size_t followed = 0, still_tracked = 0;
      for (int k = 0; k < 8; ++k) {
        const FrameResult r = pipe.process(frame(k), k, perception::frame_span(k, kDt));
        LIEACT_CHECK(k == 0 || !r.new_view);
        std::vector<int> seen;
        for (const Face& f : r.faces) {
          if (std::find(seen.begin(), seen.end(), f.id) != seen.end()) continue;  // a track's further boxes
          seen.push_back(f.id);
          if (k == 0) first.emplace_back(f.id, f.box);
          if (k != 7) continue;
          for (const auto& [id, b] : first) {
            if (id != f.id) continue;
            ++still_tracked;
            const double s = std::pow(z, 7);
            const cv::Rect2d want(s * (b.x - cx) + cx, s * (b.y - cy) + cy, s * b.width, s * b.height);
            if (iou(want, cv::Rect2d(f.box)) >= 0.8) ++followed;
          }
        }
        if (k > 0) later_region_pixels += r.face_stats.cascade_pixels;
      }
      print_value("zoom a frame", z);
      print_value("ego_zoom_min", zoom_min);
      print_u64("tracks of frame 0", first.size());
      print_u64("tracked in frame 7", still_tracked);
      print_u64("at their zoomed box (IoU >= 0.8)", followed);
      print_value("cascade pixels in frames 1-7 / frame area", static_cast<double>(later_region_pixels) / static_cast<double>(img.total()));
      if (zoom_min > 0) {
        LIEACT_CHECK(first.size() >= 20);
        LIEACT_CHECK(still_tracked * 10 >= first.size() * 9);
        LIEACT_CHECK(followed * 10 >= still_tracked * 9);
        // Only the tracks' own checks (every 8 frames: none in 1..7, or one where NCC lost).
        LIEACT_CHECK_LE(static_cast<double>(later_region_pixels), 0.1 * static_cast<double>(img.total()));
      } else {
        LIEACT_CHECK_LE(0.3 * static_cast<double>(img.total()), static_cast<double>(later_region_pixels));
        LIEACT_CHECK(followed * 2 <= still_tracked);
      }
    }
  }
}
