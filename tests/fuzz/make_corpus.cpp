/// Writes the committed seed corpus (tests/fuzz/corpus/<decoder>/) from the encoders:
/// valid frames of every type and command kind, edge values, and COBS encodings of them.
/// Usage: fuzz_make_corpus <corpus-dir>   (host tool; the output is committed, not generated
/// at test time, so a change of the seeds is a visible diff).

#include <lieact/lie/lie.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/codec.hpp>

#include <cstdio>

using namespace lieact;
using namespace lieact::wire;

namespace {

const char* g_dir = ".";

void write(const char* decoder, const char* name, const std::uint8_t* data, std::size_t n) {
  char path[512];
  std::snprintf(path, sizeof path, "%s/%s/%s", g_dir, decoder, name);
  std::FILE* f = std::fopen(path, "wb");
  if (f == nullptr) {
    std::fprintf(stderr, "cannot write %s\n", path);
    return;
  }
  std::fwrite(data, 1, n, f);
  std::fclose(f);
}

void write_cobs(const char* name, const std::uint8_t* data, std::size_t n) {
  std::uint8_t enc[700];
  const CobsResult e = cobs_encode(data, n, enc, sizeof enc);
  if (e.ok()) write("cobs", name, enc, e.size);
}

Twist<double> twist(double a, double b, double c, double d, double e, double f) {
  Twist<double> x;
  x << a, b, c, d, e, f;
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) g_dir = argv[1];
  std::uint8_t out[kMaxFrameSize];

  FeatureMessage<double> fm;
  fm.source = 3;
  fm.feature.s = twist(0.1, -0.2, 0.3, 0.01, 0.02, -0.5);
  fm.feature.p = SE3<double>::exp(twist(3.0, 0.1, 0.0, 1.0, 2.0, 3.0));
  fm.feature.t = TimeSpan{1000000, 1500000};
  Encoded e = encode_feature(fm, 1, out, sizeof out);
  write("feature", "valid", out, e.size);
  write_cobs("feature_frame", out, e.size);
  fm.feature.p = SE3<double>::exp(twist(0.0, 0.0, 3.14159, 0, 0, 0));
  fm.feature.t = TimeSpan::at(kTimeMax);
  e = encode_feature(fm, 0xFFFFFFFFu, out, sizeof out);
  write("feature", "near_pi_time_max", out, e.size);

  Command<double> c;
  const CommandKind kinds[] = {CommandKind::AbsoluteTarget, CommandKind::RelativeTarget,
                               CommandKind::JointJog, CommandKind::Gripper, CommandKind::Stop,
                               CommandKind::Reset};
  const char* names[] = {"absolute", "relative", "jog", "gripper", "stop", "reset"};
  c.stamp = 123456789;
  c.target = SE3<double>::exp(twist(0.2, 0.1, -0.3, 0.4, 0.0, 0.3));
  c.increment = twist(0.0, 0.0, 0.01, 0.001, 0.0, 0.0);
  c.frame = IncrementFrame::Tool;
  c.joint_count = 6;
  for (std::size_t k = 0; k < 6; ++k) c.joint_velocity[k] = 0.1 * static_cast<double>(k);
  c.jog_duration = 200000000;
  c.gripper_width = 0.04;
  c.gripper_speed = 0.1;
  c.gripper_force = 30.0;
  for (int i = 0; i < 6; ++i) {
    c.kind = kinds[i];
    e = encode_command(c, static_cast<std::uint32_t>(i), out, sizeof out);
    write("command", names[i], out, e.size);
    if (i == 1) write_cobs("command_frame", out, e.size);
  }

  Status<double> s;
  s.time = 42000000000ll;
  s.state = WireState::Moving;
  s.joint_count = 6;
  s.faults = fault::kSingularity;
  for (std::size_t k = 0; k < 6; ++k) {
    s.q[k] = 0.2 * static_cast<double>(k) - 0.5;
    s.qd[k] = 0.01 * static_cast<double>(k);
  }
  s.pose = SE3<double>::exp(twist(0.0, 1.5, 0.0, 0.3, 0.0, 0.5));
  s.gripper_width = 0.02;
  e = encode_status(s, 77, out, sizeof out);
  write("status", "moving", out, e.size);
  write_cobs("status_frame", out, e.size);
  s = Status<double>{};
  e = encode_status(s, 0, out, sizeof out);
  write("status", "init", out, e.size);

  e = encode_clock_request(ClockSyncRequest{5000}, 9, out, sizeof out);
  write("clock_sync", "request", out, e.size);
  write_cobs("clock_request_frame", out, e.size);
  e = encode_clock_response(ClockSyncResponse{5000, 900000000, 900001000}, 9, out, sizeof out);
  write("clock_sync", "response", out, e.size);
  e = encode_clock_response(ClockSyncResponse{kTimeMax, 0, kTimeMax}, 1, out, sizeof out);
  write("clock_sync", "response_extremes", out, e.size);

  std::uint8_t runs[600];
  for (std::size_t i = 0; i < sizeof runs; ++i) runs[i] = static_cast<std::uint8_t>(i % 7 == 0 ? 0 : i);
  write_cobs("mixed_zeros", runs, sizeof runs);
  for (std::size_t i = 0; i < sizeof runs; ++i) runs[i] = 0x5A;
  write_cobs("run_254", runs, 254);
  write_cobs("run_255", runs, 255);
  write_cobs("run_600", runs, 600);
  std::printf("corpus written to %s\n", g_dir);
  return 0;
}
