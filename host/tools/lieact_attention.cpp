// lieact_attention: perception and attention on a video file or a camera (thesis 4.2.2-4.2.4).
//
//   lieact_attention --video <file> | --camera <index> | --camera-device <path> --out <dir> [--full-frame]
//                    [--frames N] [--tracker ncc|camshift] [--verify-every N] [--cascade <xml>]
//                    [--exact-regions] [--no-video] [--quiet]
//
// Writes <dir>/faces.csv (frame,x,y,w,h,source; source detect|track), regions.csv,
// features.csv (every emitted feature, its values and its wire frame in hex), timing.csv
// (frame,total_ms,<stage>_ms...,io_ms,cpu_total_ms,cpu_motion_ms,cpu_track_ms,cpu_attention_ms,
// cpu_detect_ms,new_view,tracker_steps,cpu_tracker_ms; total_ms is the sum of the stage columns, wall clock; io_ms, the
// decoding and the outputs, is not part of it; cpu_* are the thread's CPU time of the whole
// frame and of its consecutive stages, which sum to cpu_total_ms; new_view 1 when the whole
// frame was excited; tracker_steps and cpu_tracker_ms the tracker's updates, one per track,
// and their CPU time, a part of cpu_track_ms without the tracks' cascade checks) and
// annotated.avi; a progress line on stderr.
// Exit status: 0 done, 1 bad input (file, codec, frames, camera), 2 bad usage (lieact_attention --help).
#include <lieact/host/cli.hpp>
#include <lieact/host/attention/pipeline.hpp>
#include <lieact/wire/codec.hpp>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#ifndef LIEACT_DEFAULT_CASCADE
#define LIEACT_DEFAULT_CASCADE "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml"
#endif

namespace {

using namespace lieact;
using namespace lieact::attention;

int fail(const std::string& msg) {
  std::fprintf(stderr, "lieact_attention: error: %s\n", msg.c_str());
  return 1;
}

const char* source_name(FeatureSource s) {
  switch (s) {
    case FeatureSource::Flow: return "flow";
    case FeatureSource::EgoMotion: return "ego";
    case FeatureSource::Region: return "region";
    case FeatureSource::Attention: return "attention";
    case FeatureSource::Inhibition: return "inhibition";
    case FeatureSource::Face: return "face";
    case FeatureSource::Object: return "object";
  }
  return "?";
}

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace cli = lieact::host::cli;
  std::string video, out_dir, cascade = LIEACT_DEFAULT_CASCADE, tracker = "ncc";
  int camera = -1;
  long max_frames = -1;
  int verify_every = 0;
  bool full = false, no_video = false, quiet = false, exact_regions = false;
  cli::App app("lieact_attention",
               "Perception and attention (thesis 4.2.2-4.2.4) on a video file or a camera: writes faces.csv,\n"
               "regions.csv, features.csv, timing.csv and annotated.avi into the output folder.",
               {{0, "done"}, {1, "bad input (the file, its codec, its frames, the camera, the cascade, the output folder)"}});
  CLI::Option* video_opt = app.add_option("--video", video, "the video file to read");
  CLI::Option* camera_opt =
      app.add_option("--camera", camera, "the V4L2 camera index to read (/dev/video<index>)")->transform(cli::whole(0, 1000))->excludes(video_opt);
  std::string device;
  CLI::Option* device_opt = app.add_option("--camera-device", device, "the V4L2 camera device to read, by path (e.g. /dev/v4l/by-id/...)")
                                ->excludes(video_opt)
                                ->excludes(camera_opt);
  app.add_option("--out", out_dir, "the output folder (created)")->required();
  app.add_flag("--full-frame", full, "no attention: detect faces on every whole frame (the baseline)");
  app.add_option("--frames", max_frames, "stop after this many frames (default: the whole video)")->transform(cli::count());
  app.add_option("--tracker", tracker, "the face tracker")->capture_default_str()->check(cli::one_of({"ncc", "camshift"}));
  app.add_option("--verify-every", verify_every, "frames between cascade checks of a tracked face (default: the pipeline's)")
      ->transform(cli::whole(1, 1'000'000));
  app.add_option("--cascade", cascade, "the Haar cascade XML of the face detector")->capture_default_str();
  app.add_flag("--exact-regions", exact_regions,
               "run the cascade in a region on the whole frame's own sampling grid (as the full-frame call samples it)");
  app.add_flag("--no-video", no_video, "do not write annotated.avi");
  app.add_flag("--quiet", quiet, "no progress line on stderr");
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  if (video_opt->count() == 0 && camera_opt->count() == 0 && device_opt->count() == 0)
    return app.usage_error("give one of --video <file>, --camera <index> and --camera-device <path>");
  if (video_opt->count() > 0 && video.empty()) return app.usage_error("--video needs a file");
  const bool write_video = !no_video;

  cv::VideoCapture cap;
  std::string name;
  if (!video.empty()) {
    name = video;
    std::error_code ec;
    if (!std::filesystem::exists(video, ec)) return fail("cannot open video '" + video + "': no such file");
    if (!std::filesystem::is_regular_file(video, ec)) return fail("cannot open video '" + video + "': not a regular file");
    if (!cap.open(video, cv::CAP_FFMPEG) && !cap.open(video))
      return fail("cannot open video '" + video + "': no decoder understands it (unreadable container or codec)");
  } else {
    // An index is the device /dev/video<index>; both open the same way, by path.
    if (device.empty()) {
      device = "/dev/video" + std::to_string(camera);
      name = "camera at index " + std::to_string(camera);
    } else {
      name = "camera device " + device;
    }
    std::error_code ec;
    const auto st = std::filesystem::status(device, ec);
    if (!std::filesystem::exists(st)) return fail("no " + name + " (" + device + " does not exist)");
    if (!std::filesystem::is_character_file(st)) return fail("no " + name + " (" + device + " is not a device)");
    if (!cap.open(device, cv::CAP_V4L2)) return fail("no " + name + " (" + device + " cannot be opened as a V4L2 camera)");
  }
  cv::Mat frame;
  if (!cap.read(frame) || frame.empty())
    return fail("'" + name + "' gives no decodable frame (unreadable codec or empty stream)");
  if (frame.cols <= 0 || frame.rows <= 0) return fail("'" + name + "' gives zero-size frames");
  if (frame.channels() == 1) cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
  if (frame.type() != CV_8UC3) return fail("'" + name + "' gives frames of an unsupported pixel type");

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail("cannot create '" + out_dir + "': " + ec.message());

  PipelineParams pp;
  pp.full_frame = full;
  pp.faces.cascade = cascade;
  pp.faces.tracker = tracker == "ncc" ? TrackerKind::Ncc : TrackerKind::CamShift;
  if (verify_every > 0) pp.faces.verify_every = verify_every;
  pp.faces.exact_regions = exact_regions;
  Pipeline pipe(frame.size(), pp);
  if (!pipe.ready()) return fail("cannot load the cascade '" + cascade + "' (install opencv-data)");

  double fps = cap.get(cv::CAP_PROP_FPS);
  if (!(fps > 1.0 && fps < 1000.0)) fps = 25.0;
  const std::int64_t dt_ns = static_cast<std::int64_t>(1e9 / fps);
  const long total = video.empty() ? -1 : static_cast<long>(cap.get(cv::CAP_PROP_FRAME_COUNT));

  std::ofstream faces(out_dir + "/faces.csv"), regions(out_dir + "/regions.csv"), features(out_dir + "/features.csv"),
      timing(out_dir + "/timing.csv");
  if (!faces || !regions || !features || !timing) return fail("cannot write into '" + out_dir + "'");
  faces << "frame,x,y,w,h,source\n";
  regions << "frame,kind,x,y,w,h,level,inhibited,vx,vy,points\n";
  features << "frame,source,wx,wy,wz,vx,vy,vz,qw,qx,qy,qz,px,py,pz,t_begin,t_end,wire\n";
  timing << "frame,total_ms,convert_ms,flow_ms,regions_ms,attention_ms,detect_ms,track_ms,cascade_runs,cascade_pixels,io_ms,cpu_total_ms,cpu_motion_ms,"
            "cpu_track_ms,cpu_attention_ms,cpu_detect_ms,new_view,tracker_steps,cpu_tracker_ms\n";
  cv::VideoWriter writer;
  if (write_video) {
    writer.open(out_dir + "/annotated.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, frame.size());
    if (!writer.isOpened()) return fail("cannot write '" + out_dir + "/annotated.avi'");
  }

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  long k = 0;
  std::uint32_t seq = 0;
  double io_ms = 0;
  for (;;) {
    TimeSpan t = perception::frame_span(k, dt_ns);
    if (!video.empty()) {
    } else {
      const std::int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count();
      t = TimeSpan{k > 0 ? now - dt_ns : 0, now};
    }
    const FrameResult r = pipe.process(frame, k, t);
    const auto io0 = Clock::now();
    for (const Face& f : r.faces)
      faces << k << ',' << f.box.x << ',' << f.box.y << ',' << f.box.width << ',' << f.box.height << ','
            << (f.detected ? "detect" : "track") << '\n';
    for (const auto& m : r.regions)
      regions << k << ",motion," << m.box.x << ',' << m.box.y << ',' << m.box.width << ',' << m.box.height << ",0,0,"
              << m.motion.x << ',' << m.motion.y << ',' << m.points << '\n';
    for (const auto& a : r.attention)
      regions << k << ",attention," << a.box.x << ',' << a.box.y << ',' << a.box.width << ',' << a.box.height << ','
              << a.level << ',' << a.inhibited << ',' << a.feature.s(3) << ',' << a.feature.s(4) << ',' << a.patches << '\n';
    char hex[2 * wire::kMaxFrameSize + 1];
    std::uint8_t buf[wire::kMaxFrameSize];
    for (const auto& [src, f] : r.features) {
      wire::FeatureMessage<double> m;
      m.source = static_cast<std::uint16_t>(src);
      m.feature = f;
      const wire::Encoded e = wire::encode_feature(m, seq++, buf, sizeof buf);
      if (e.error != wire::WireError::None) return fail("a feature does not encode (" + std::to_string(static_cast<int>(e.error)) + ")");
      for (std::size_t i = 0; i < e.size; ++i) std::snprintf(hex + 2 * i, 3, "%02x", buf[i]);
      const Quaternion<double> q = Quaternion<double>::from_rotation_matrix(f.p.rotation().matrix());
      features << k << ',' << source_name(src);
      for (int i = 0; i < 6; ++i) features << ',' << f.s(i);
      features << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
      for (int i = 0; i < 3; ++i) features << ',' << f.p.translation()(i);
      features << ',' << f.t.begin << ',' << f.t.end << ',' << hex << '\n';
    }
    if (writer.isOpened()) writer.write(annotate(frame, r, pipe.map()));
    io_ms += std::chrono::duration<double, std::milli>(Clock::now() - io0).count();
    timing << k << ',' << r.ms.total() << ',' << r.ms.convert << ',' << r.ms.flow << ',' << r.ms.regions << ','
           << r.ms.attention << ',' << r.ms.detect << ',' << r.ms.track << ',' << r.face_stats.cascade_runs << ','
           << r.face_stats.cascade_pixels << ',';
    ++k;
    if (!quiet && (k % 10 == 0)) {
      const double el = std::chrono::duration<double>(Clock::now() - start).count();
      if (total > 0) std::fprintf(stderr, "\rlieact_attention: frame %ld/%ld  %.1f fps  faces %zu   ", k, total, k / el, r.faces.size());
      else std::fprintf(stderr, "\rlieact_attention: frame %ld  %.1f fps  faces %zu   ", k, k / el, r.faces.size());
    }
    const auto cpu_columns = [&] {
      return "," + std::to_string(r.ms.cpu_total) + "," + std::to_string(r.ms.cpu_motion) + "," + std::to_string(r.ms.cpu_track) +
             "," + std::to_string(r.ms.cpu_attention) + "," + std::to_string(r.ms.cpu_detect) + "," + (r.new_view ? "1" : "0") + "," +
             std::to_string(r.face_stats.tracker_steps) + "," + std::to_string(r.face_stats.tracker_cpu_ms) + "\n";
    };
    if (max_frames > 0 && k >= max_frames) { timing << io_ms << cpu_columns(); break; }
    const auto d0 = Clock::now();
    const bool more = cap.read(frame);
    io_ms += std::chrono::duration<double, std::milli>(Clock::now() - d0).count();
    timing << io_ms << cpu_columns();
    io_ms = 0;
    if (!more || frame.empty()) break;
    if (frame.channels() == 1) cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
    if (frame.size() != pipe.map().level().size() && frame.cols * frame.rows == 0) return fail("zero-size frame in '" + name + "'");
  }
  if (!quiet) std::fprintf(stderr, "\rlieact_attention: %ld frames of '%s' done -> %s\n", k, name.c_str(), out_dir.c_str());
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_attention", [&] { return tool_main(argc, argv); });
}
