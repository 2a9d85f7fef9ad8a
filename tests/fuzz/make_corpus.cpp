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


// IPv4 frames for fuzz_ipv4 (records [tag][length, big-endian][bytes]; tag 0 a received
// frame, 2 a clock step of `length` ms, 3 a send of `length` bytes, tag >> 2 the destination).
// The stack is 10.0.0.2 / 02:00:00:00:00:02, the peer 10.0.0.1 / 52:54:00:12:34:56.
struct Records {
  std::uint8_t b[2048];
  std::size_t n = 0;
  void add(std::uint8_t tag, const std::uint8_t* d, std::size_t len) {
    b[n++] = tag;
    b[n++] = static_cast<std::uint8_t>(len >> 8);
    b[n++] = static_cast<std::uint8_t>(len);
    for (std::size_t k = 0; k < len && d != nullptr; ++k) b[n++] = d[k];
  }
};
void put16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
std::uint16_t inet_sum(const std::uint8_t* p, std::size_t n, std::uint32_t s = 0) {
  for (std::size_t k = 0; k < n; ++k) s += (k & 1u) == 0 ? static_cast<std::uint32_t>(p[k]) << 8 : p[k];
  while ((s >> 16) != 0) s = (s & 0xFFFFu) + (s >> 16);
  return static_cast<std::uint16_t>(s);
}
const std::uint8_t kUs[6] = {0x02, 0, 0, 0, 0, 0x02}, kPeer[6] = {0x52, 0x54, 0x00, 0x12, 0x34, 0x56};
const std::uint8_t kUsIp[4] = {10, 0, 0, 2}, kPeerIp[4] = {10, 0, 0, 1};
std::size_t arp_frame(std::uint8_t* f, std::uint32_t op) {
  const std::uint8_t all[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  for (int k = 0; k < 6; ++k) {
    f[k] = op == 1 ? all[k] : kUs[k];
    f[6 + k] = kPeer[k];
    f[22 + k] = kPeer[k];
    f[32 + k] = op == 1 ? 0 : kUs[k];
  }
  put16(f + 12, 0x0806);
  put16(f + 14, 1);
  put16(f + 16, 0x0800);
  f[18] = 6;
  f[19] = 4;
  put16(f + 20, op);
  for (int k = 0; k < 4; ++k) {
    f[28 + k] = kPeerIp[k];
    f[38 + k] = kUsIp[k];
  }
  return 42;
}
/// Ethernet + IPv4 (options: `opt` bytes of NOP/EOL) + an ICMP echo request or a UDP datagram.
std::size_t ip_frame(std::uint8_t* f, std::uint8_t proto, std::size_t opt, std::uint16_t port, std::size_t n) {
  for (int k = 0; k < 6; ++k) {
    f[k] = kUs[k];
    f[6 + k] = kPeer[k];
  }
  put16(f + 12, 0x0800);
  std::uint8_t* h = f + 14;
  const std::size_t hl = 20 + opt, pl = 8 + n;
  h[0] = static_cast<std::uint8_t>(0x40 | (hl / 4));
  h[1] = 0;
  put16(h + 2, static_cast<std::uint32_t>(hl + pl));
  put16(h + 4, 0x1c46);
  put16(h + 6, 0x4000);
  h[8] = 64;
  h[9] = proto;
  put16(h + 10, 0);
  for (int k = 0; k < 4; ++k) {
    h[12 + k] = kPeerIp[k];
    h[16 + k] = kUsIp[k];
  }
  for (std::size_t k = 0; k < opt; ++k) h[20 + k] = k + 1 < opt ? 1 : 0;
  put16(h + 10, static_cast<std::uint16_t>(~inet_sum(h, hl)));
  std::uint8_t* p = h + hl;
  for (std::size_t k = 0; k < n; ++k) p[8 + k] = static_cast<std::uint8_t>(0x20 + k);
  if (proto == 1) {
    p[0] = 8;
    p[1] = 0;
    put16(p + 2, 0);
    put16(p + 4, 0x4d2a);
    put16(p + 6, 1);
    put16(p + 2, static_cast<std::uint16_t>(~inet_sum(p, pl)));
  } else {
    put16(p, 10001);
    put16(p + 2, port);
    put16(p + 4, static_cast<std::uint32_t>(pl));
    put16(p + 6, 0);
    const std::uint32_t ps = (10u << 8) + 1 + (10u << 8) + 2 + 17 + static_cast<std::uint32_t>(pl);
    const std::uint16_t c = static_cast<std::uint16_t>(~inet_sum(p, pl, ps));
    put16(p + 6, c == 0 ? 0xFFFFu : c);
  }
  return 14 + hl + pl;
}

void write_ipv4() {
  std::uint8_t f[600];
  Records r;
  r.add(0, f, arp_frame(f, 1));
  write("ipv4", "arp_request", r.b, r.n);
  r = Records{};
  r.add(0, f, ip_frame(f, 1, 0, 0, 56));
  write("ipv4", "echo_request", r.b, r.n);
  r = Records{};
  r.add(0, f, ip_frame(f, 1, 4, 0, 32));
  write("ipv4", "echo_request_options", r.b, r.n);
  r = Records{};
  r.add(0, f, ip_frame(f, 17, 0, 10000, 196));
  write("ipv4", "udp_datagram", r.b, r.n);
  r = Records{};
  r.add(0, f, ip_frame(f, 17, 0, 4444, 20));
  write("ipv4", "udp_unbound_port", r.b, r.n);
  // A send to the unresolved peer (held, ARP request), 100 ms, the peer's ARP reply (the held
  // datagram goes out), a broadcast send, 3 s (past the give-up) and an off-subnet send.
  r = Records{};
  r.add(3, nullptr, 16);
  r.add(2, nullptr, 100);
  r.add(0, f, arp_frame(f, 2));
  r.add(3 | (1u << 2), nullptr, 40);
  r.add(2, nullptr, 3000);
  r.add(3 | (2u << 2), nullptr, 8);
  r.add(2, nullptr, 3000);
  r.add(0, f, ip_frame(f, 17, 0, 10000, 5));
  write("ipv4", "send_resolve_receive", r.b, r.n);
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
  write_ipv4();
  std::printf("corpus written to %s\n", g_dir);
  return 0;
}
