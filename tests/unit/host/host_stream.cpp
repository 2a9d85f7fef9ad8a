// Host streaming library: COBS framing over arbitrary chunking, the scenario format and the
// built-ins, and a whole session against a fake controller over a socketpair and over a pty
// (clock-offset exchange, features stamped in controller time, status decoding, malformed
// frames rejected with their reasons). Ordering and counting checks only; the one bound on
// the clock offset is the exchange's own guarantee (error <= delay / 2).
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact_test/test.hpp>

#include <fcntl.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <sstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace ls = lieact::host::stream;
namespace wire = lieact::wire;
using lieact::TimeNs;

constexpr TimeNs kTrueOffset = 5'000'000'000;  // fake controller clock = host clock + 5 s

/// A controller stand-in on the far end of a link: answers clock requests, decodes features
/// and commands, counts every rejection by reason, and answers each valid feature with a
/// status frame.
class FakeController {
 public:
  explicit FakeController(int fd, bool datagram = false) : link_(fd, datagram, "fake controller") {
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeController() { finish(); }
  void finish() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  struct Received {
    TimeNs ctrl_rx;
    wire::FeatureMessage<double> msg;
  };
  std::mutex mu;
  std::vector<Received> features;
  std::map<std::string, int> rejected;
  std::map<int, int> commands;
  int cobs_errors = 0;
  int sync_requests = 0;

 private:
  static TimeNs now() { return ls::host_now() + kTrueOffset; }
  void loop() {
    while (!stop_) {
      try {
        if (!link_.poll(
                2'000'000, [this](const std::uint8_t* f, std::size_t n) { on_frame(f, n); },
                [this](wire::CobsError) {
                  std::lock_guard<std::mutex> g(mu);
                  ++cobs_errors;
                }))
          return;
      } catch (const std::exception&) {
        return;
      }
    }
  }
  void on_frame(const std::uint8_t* f, std::size_t n) {
    const TimeNs t2 = now();
    std::lock_guard<std::mutex> g(mu);
    const wire::FrameView v = wire::check_frame(f, n);
    if (!v.ok()) {
      ++rejected[wire::to_string(v.error)];
      return;
    }
    std::uint8_t out[wire::kMaxFrameSize];
    if (v.header.type == wire::FrameType::ClockSyncRequest) {
      const auto q = wire::decode_clock_request(f, n);
      if (!q.ok()) {
        ++rejected[wire::to_string(q.error)];
        return;
      }
      ++sync_requests;
      const auto e = wire::encode_clock_response(wire::answer(q.value, t2, now()), q.sequence, out, sizeof out);
      if (e.ok()) link_.send_frame(out, e.size);
      return;
    }
    if (v.header.type == wire::FrameType::Command) {
      const auto c = wire::decode_command<double>(f, n);
      if (!c.ok()) ++rejected[wire::to_string(c.error)];
      else ++commands[static_cast<int>(c.value.kind)];
      return;
    }
    const auto d = wire::decode_feature<double>(f, n);
    if (!d.ok()) {
      ++rejected[wire::to_string(d.error)];
      return;
    }
    features.push_back({t2, d.value});
    wire::Status<double> st;
    st.time = now();
    st.state = wire::WireState::Moving;
    st.joint_count = 6;
    st.q[0] = 0.25;
    st.pose = d.value.feature.p;
    st.last_sequence = d.sequence;  // the frame just read (commands are read without a status)
    const auto e = wire::encode_status(st, seq_++, out, sizeof out);
    if (e.ok()) link_.send_frame(out, e.size);
  }

  ls::Link link_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::uint32_t seq_ = 1;
};

ls::SessionOptions quick_options() {
  ls::SessionOptions o;
  o.linger = 100'000'000;
  o.sync_timeout = 2'000'000'000;  // a hang guard only
  return o;
}

}  // namespace

LIEACT_TEST(host_stream_framing_survives_any_chunking) {
  auto rng = lieact::test::rng_for(11);
  lieact::test::print_u64("seed ", lieact::test::seed());
  std::vector<std::vector<std::uint8_t>> frames;
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 50; ++i) {
    std::vector<std::uint8_t> f(1 + rng.below(300));
    for (auto& b : f) b = rng.below(4) == 0 ? 0 : static_cast<std::uint8_t>(rng.below(256));
    if (f.size() > 500) f.resize(500);
    const auto enc = ls::cobs_frame(f.data(), f.size());
    LIEACT_CHECK(enc.front() == 0 && enc.back() == 0);  // delimiters on both sides
    for (std::size_t k = 1; k + 1 < enc.size(); ++k) LIEACT_CHECK(enc[k] != 0);
    stream.insert(stream.end(), enc.begin(), enc.end());
    frames.push_back(f);
  }
  stream.push_back(0);  // an empty frame is skipped
  const std::uint8_t broken[] = {0x05, 0x11, 0x22, 0x00};
  stream.insert(stream.end(), broken, broken + 4);
  ls::Deframer d;
  std::vector<std::vector<std::uint8_t>> got;
  int errors = 0;
  std::size_t i = 0;
  while (i < stream.size()) {
    const std::size_t chunk = 1 + rng.below(40);
    const std::size_t n = std::min(chunk, stream.size() - i);
    d.feed(stream.data() + i, n, [&](const std::uint8_t* f, std::size_t m) { got.emplace_back(f, f + m); },
           [&](wire::CobsError e) {
             ++errors;
             LIEACT_CHECK(e == wire::CobsError::Truncated);
           });
    i += n;
  }
  LIEACT_CHECK(got.size() == frames.size());
  LIEACT_CHECK(got == frames);
  LIEACT_CHECK(errors == 1);
}

// Defect 3: a frame sent after line noise (no trailing delimiter) is not merged into it.
LIEACT_TEST(host_stream_first_frame_after_noise_survives) {
  auto rng = lieact::test::rng_for(13);
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 200; ++i) stream.push_back(static_cast<std::uint8_t>(1 + rng.below(255)));  // no 0x00
  wire::Command<double> stop;
  stop.kind = wire::CommandKind::Stop;
  std::uint8_t f[wire::kMaxFrameSize];
  const auto e = wire::encode_command(stop, 42, f, sizeof f);
  LIEACT_CHECK(e.ok());
  const auto enc = ls::cobs_frame(f, e.size);
  stream.insert(stream.end(), enc.begin(), enc.end());
  // The controller's deframer (firmware) and the host's both see the stop.
  wire::CobsStreamDecoder<300> d;
  int stops = 0;
  for (std::uint8_t b : stream)
    if (d.feed(b) == decltype(d)::Event::Frame) {
      const auto c = wire::decode_command<float>(d.frame(), d.frame_size());
      if (c.ok() && c.value.kind == wire::CommandKind::Stop && c.sequence == 42u) ++stops;
    }
  LIEACT_CHECK(stops == 1);
}

// Defect 7: bad numbers and out-of-range times name the file and the line.
LIEACT_TEST(host_stream_scenario_errors_name_file_and_line) {
  for (const char* bad : {"1e300 stop\n", "10 feature 0.4 0 0.45 age=abc\n", "10 feature 0.4 0 0.45 span=1e300\n",
                          "-5 stop\n", "nan stop\n", "10 feature 0.4 0 nan\n"}) {
    std::string what;
    try {
      (void)ls::parse_scenario(std::string("# first line\n") + bad, "sc.txt");
    } catch (const std::runtime_error& e) {
      what = e.what();
    }
    LIEACT_CHECK(what.rfind("sc.txt:2: ", 0) == 0);
    lieact::test::print(what.c_str());
  }
  const ls::Scenario ok = ls::parse_scenario("1e8 stop\n5 heartbeat\n", "ok");
  LIEACT_CHECK(ok.steps.size() == 2 && ok.steps[0].kind == ls::StepKind::Heartbeat);
  LIEACT_CHECK(ok.duration() == 100'000'000'000'000);
}

LIEACT_TEST(host_stream_scenario_format) {
  const std::string text =
      "# comment\n"
      "\n"
      "20 feature 0.4 0 0.45  0 0 0  0.01 0 0  age=5 span=2 label=first\n"
      "10 target 0.5 0.1 0.3\n"
      "30 relative 0 0 0.1 0 0 0\n"
      "40 sync\n"
      "50 bad_crc   # malformed\n"
      "60 stop\n";
  const ls::Scenario sc = ls::parse_scenario(text, "inline");
  LIEACT_CHECK(sc.steps.size() == 6);
  LIEACT_CHECK(sc.steps[0].kind == ls::StepKind::AbsoluteTarget);  // sorted by time
  LIEACT_CHECK(sc.steps[1].kind == ls::StepKind::Feature);
  LIEACT_CHECK(sc.steps[1].label == "first");
  LIEACT_CHECK(sc.steps[1].age == 5'000'000 && sc.steps[1].span == 2'000'000);
  LIEACT_CHECK(sc.steps[1].s[3] == 0.01);
  LIEACT_CHECK(sc.steps[2].s[2] == 0.1);
  LIEACT_CHECK(ls::is_malformed(sc.steps[4].kind));
  LIEACT_CHECK(sc.duration() == 60'000'000);
  int thrown = 0;
  for (const char* bad : {"10 fly\n", "x feature 1 2 3\n", "10 feature 1 2\n", "10 stop 1\n", "10 target 1 2 q\n"}) {
    try {
      (void)ls::parse_scenario(bad);
    } catch (const std::runtime_error&) {
      ++thrown;
    }
  }
  LIEACT_CHECK(thrown == 5);

  const ls::Scenario all = ls::builtin_scenario("all", 100.0);
  std::map<std::string, int> labels;
  int malformed = 0;
  for (std::size_t k = 0; k < all.steps.size(); ++k) {
    ++labels[all.steps[k].label];
    if (ls::is_malformed(all.steps[k].kind)) ++malformed;
    if (k > 0) LIEACT_CHECK(all.steps[k].at >= all.steps[k - 1].at);
  }
  LIEACT_CHECK(labels["jump"] == 1 && labels["reverse"] == 1 && labels["move"] > 200);
  LIEACT_CHECK(labels["outside_workspace"] == 2 && labels["stale"] == 1 && labels["future"] == 1);
  LIEACT_CHECK(malformed == 18);
  LIEACT_CHECK(labels["stop"] == 1 && labels["reset"] == 1);
}

LIEACT_TEST(host_stream_session_against_a_fake_controller) {
  int sv[2];
  LIEACT_CHECK(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
  FakeController ctrl(sv[1]);
  ls::Link link(sv[0], false, "socketpair");
  ls::StreamSession session(link, quick_options());
  int statuses_seen = 0;
  session.on_status = [&](const wire::Status<double>& s, TimeNs) {
    ++statuses_seen;
    LIEACT_CHECK(s.joint_count == 6);
  };
  LIEACT_CHECK(session.sync_clock(8, 2'000'000'000) == 8);
  LIEACT_CHECK(session.clock().has_estimate());
  const auto best = session.clock().best();
  const TimeNs err = best.offset > kTrueOffset ? best.offset - kTrueOffset : kTrueOffset - best.offset;
  LIEACT_CHECK(err <= best.delay / 2 + 1);  // the exchange's guarantee

  ls::Scenario sc = ls::builtin_scenario("stale");
  const ls::Scenario bad = ls::builtin_scenario("malformed");
  for (ls::Step st : bad.steps) {
    st.at += 100'000'000;
    sc.steps.push_back(st);
  }
  ls::Step stop;
  stop.kind = ls::StepKind::Stop;
  stop.at = sc.duration() + 10'000'000;
  sc.steps.push_back(stop);
  session.run(sc);
  ctrl.finish();

  std::lock_guard<std::mutex> g(ctrl.mu);
  LIEACT_CHECK(ctrl.sync_requests == 8);
  LIEACT_CHECK(ctrl.features.size() == 3);  // stale, future, fresh: valid frames all
  LIEACT_CHECK(ctrl.rejected["bad crc"] == 3);
  LIEACT_CHECK(ctrl.rejected["truncated"] >= 3);
  LIEACT_CHECK(ctrl.rejected["wrong version"] >= 3);
  LIEACT_CHECK(ctrl.rejected["bad length"] == 3);
  int rejected = 0;
  for (const auto& [k, v] : ctrl.rejected) rejected += v;
  LIEACT_CHECK(rejected == 15);  // 5 malformed kinds x 3; garbage lands on some reason
  LIEACT_CHECK(ctrl.cobs_errors == 3);
  LIEACT_CHECK(ctrl.commands[static_cast<int>(wire::CommandKind::Stop)] == 1);
  const auto& c = session.counts();
  LIEACT_CHECK(c.status_frames == 3);
  LIEACT_CHECK(statuses_seen == 3);
  LIEACT_CHECK(c.unsynced_stamps == 0);
  LIEACT_CHECK(c.sent.at("feature") == 3 && c.sent.at("bad_cobs") == 3 && c.sent.at("sync") == 8);
  if (ctrl.features.size() == 3) {
    // Stamped in controller time: never later than the controller's clock at reception by
    // more than the offset's error bound; the stale one 2 s, the future one 2 s the other way.
    const auto& stale = ctrl.features[0];
    const auto& future = ctrl.features[1];
    const auto& fresh = ctrl.features[2];
    LIEACT_CHECK(fresh.msg.feature.t.end <= fresh.ctrl_rx + best.delay / 2 + 1);
    LIEACT_CHECK(stale.msg.feature.t.end <= stale.ctrl_rx - 2'000'000'000 + best.delay / 2 + 1);
    LIEACT_CHECK(future.msg.feature.t.end - stale.msg.feature.t.end >= 4'000'000'000);
    LIEACT_CHECK(stale.msg.feature.t.end < fresh.msg.feature.t.end);
  }
  std::ostringstream os;
  session.print_summary(os);
  lieact::test::print(os.str().c_str());
}

// Heartbeats with a controller clock (lieact_hil on the M4F: the clock of the status stream):
// the interval counts in that clock, not in host time, so a controller whose time runs slower
// than the host's (an emulator on a loaded host) gets no backlog of heartbeats. Without a
// controller clock the interval is host time (unchanged).
LIEACT_TEST(host_stream_heartbeat_in_controller_time) {
  int sv[2];
  LIEACT_CHECK(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
  FakeController ctrl(sv[1]);
  ls::Link link(sv[0], false, "socketpair");
  ls::SessionOptions o = quick_options();
  o.heartbeat = 100'000'000;
  std::atomic<TimeNs> ctrl_clock{0};
  bool use_clock = false;
  o.controller_clock = [&]() -> std::optional<TimeNs> {
    if (!use_clock) return std::nullopt;
    return ctrl_clock.load();
  };
  ls::StreamSession session(link, o);
  LIEACT_CHECK(session.sync_clock(4, 2'000'000'000) == 4);
  use_clock = true;
  ctrl_clock = session.clock().to_controller(ls::host_now()).value;
  auto heartbeats = [&]() {
    const auto it = session.counts().sent.find("heartbeat");
    return it == session.counts().sent.end() ? std::uint64_t{0} : it->second;
  };
  ls::Step f;
  f.kind = ls::StepKind::Feature;
  f.p[0] = 0.4;
  f.p[2] = 0.45;
  session.send_step(f);
  // The controller clock stands still: 350 ms of host time bring no heartbeat (host time
  // would have sent three); the feature's status (last_sequence) arrives meanwhile.
  LIEACT_CHECK(session.pump(350'000'000));
  LIEACT_CHECK(heartbeats() == 0);
  LIEACT_CHECK(session.last_status().has_value() &&
               session.last_status()->last_sequence == session.last_sequence_sent());
  // 150 ms of controller time later, with every frame read: one heartbeat.
  ctrl_clock = ctrl_clock.load() + 150'000'000;
  LIEACT_CHECK(session.pump(50'000'000));
  LIEACT_CHECK(heartbeats() == 1);
  // The controller clock stands still again: 250 ms of host time, no second one.
  LIEACT_CHECK(session.pump(250'000'000));
  LIEACT_CHECK(heartbeats() == 1);
  ctrl_clock = ctrl_clock.load() + 100'000'000;
  LIEACT_CHECK(session.pump(20'000'000));
  LIEACT_CHECK(heartbeats() == 2);
  // Without a controller clock, host time: 250 ms bring heartbeats again.
  use_clock = false;
  LIEACT_CHECK(session.pump(250'000'000));
  LIEACT_CHECK(heartbeats() >= 3);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the fake reads what was sent
  ctrl.finish();
  std::lock_guard<std::mutex> g(ctrl.mu);
  LIEACT_CHECK(ctrl.commands[static_cast<int>(wire::CommandKind::Heartbeat)] == static_cast<int>(heartbeats()));
}

// Items stamped in host time (the DDS bridge): nothing leaves before the clock is synced;
// afterwards the span arrives shifted by the estimated offset (5 s here, within the exchange's
// error bound); non-finite values and inverted spans, which come from the network, are
// refused and counted, never thrown, and take no sequence number.
LIEACT_TEST(host_stream_host_time_items) {
  int sv[2];
  LIEACT_CHECK(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
  FakeController ctrl(sv[1]);
  ls::Link link(sv[0], false, "socketpair");
  ls::StreamSession session(link, quick_options());
  using Send = ls::StreamSession::HostSend;
  wire::FeatureMessage<double> m;
  m.feature.s(0) = 0.01;
  const TimeNs now = ls::host_now();
  m.feature.t = lieact::TimeSpan{now - 2'000'000, now};
  LIEACT_CHECK(session.send_feature_host_time(m) == Send::Unsynced);
  LIEACT_CHECK(session.sync_clock(8, 2'000'000'000) == 8);
  LIEACT_CHECK(session.send_feature_host_time(m) == Send::Sent);
  wire::FeatureMessage<double> nan = m;
  nan.feature.s(4) = std::nan("");
  LIEACT_CHECK(session.send_feature_host_time(nan) == Send::Invalid);
  wire::FeatureMessage<double> inverted = m;
  inverted.feature.t = lieact::TimeSpan{now, now - 1};
  LIEACT_CHECK(session.send_feature_host_time(inverted) == Send::Invalid);
  wire::Command<double> c;
  c.kind = wire::CommandKind::Heartbeat;
  c.stamp = now;
  LIEACT_CHECK(session.send_command_host_time(c) == Send::Sent);
  LIEACT_CHECK(session.send_feature_host_time(m) == Send::Sent);
  session.pump(50'000'000);
  ctrl.finish();
  std::lock_guard<std::mutex> g(ctrl.mu);
  LIEACT_CHECK(ctrl.features.size() == 2);
  LIEACT_CHECK(ctrl.commands[static_cast<int>(wire::CommandKind::Heartbeat)] == 1);
  LIEACT_CHECK(session.counts().unsynced_stamps == 1 && session.counts().invalid_items == 2);
  int rejected = 0;
  for (const auto& [k, v] : ctrl.rejected) rejected += v;
  LIEACT_CHECK(rejected == 0);
  const TimeNs bound = session.clock().best().delay / 2 + 1;
  for (const auto& f : ctrl.features) {
    const TimeNs d = f.msg.feature.t.end - (now + kTrueOffset);
    LIEACT_CHECK((d < 0 ? -d : d) <= bound);
    LIEACT_CHECK(f.msg.feature.t.end - f.msg.feature.t.begin == 2'000'000);
  }
}

// A controller that exits with frames of ours still unread resets the connection (the kernel
// turns close with a non-empty receive queue into ECONNRESET for the peer). That is the end of
// the link like an orderly close, not an error: poll() returns false and does not throw
// (found by CI: hil_linux failed with "recv: Connection reset by peer" after a complete run).
// The one number reader of scenario files and tool options: whole tokens only.
LIEACT_TEST(host_stream_number_tokens) {
  LIEACT_CHECK(ls::parse_number("2.5") == 2.5);
  LIEACT_CHECK(ls::parse_number("-1e-3") == -1e-3);
  LIEACT_CHECK(ls::parse_number("1e300") == 1e300);
  for (const char* bad : {"", "abc", "1.5x", " 1", "nan", "inf", "-inf", "1e999"}) {
    LIEACT_CHECK(!ls::parse_number(bad).has_value());
  }
  LIEACT_CHECK(ls::parse_unsigned("42") == 42u);
  LIEACT_CHECK(ls::parse_unsigned("18446744073709551615") == 18446744073709551615ull);
  for (const char* bad : {"", "-1", "+1", "12abc", "18446744073709551616", "1.5", "abc"}) {
    LIEACT_CHECK(!ls::parse_unsigned(bad).has_value());
  }
}

LIEACT_TEST(host_stream_peer_reset_is_a_close) {
  int sv[2];
  LIEACT_CHECK(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
  ls::Link link(sv[0], false, "socketpair");
  const std::uint8_t bytes[64] = {1, 2, 3};
  link.send_raw(bytes, sizeof bytes);  // left unread by the peer
  ::close(sv[1]);
  bool threw = false;
  bool open = true;
  try {
    open = link.poll(100'000'000, [](const std::uint8_t*, std::size_t) {}, [](lieact::wire::CobsError) {});
  } catch (const std::exception&) {
    threw = true;
  }
  LIEACT_CHECK(!threw);
  LIEACT_CHECK(!open);
}

LIEACT_TEST(host_stream_over_a_pty) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  LIEACT_CHECK(master >= 0);
  if (master < 0) return;
  LIEACT_CHECK(grantpt(master) == 0 && unlockpt(master) == 0);
  const std::string slave = ptsname(master);
  auto link = ls::open_link("pty:" + slave);
  {
    // Raw mode on the controller side too, so no byte is translated.
    termios t{};
    tcgetattr(master, &t);
    cfmakeraw(&t);
    tcsetattr(master, TCSANOW, &t);
  }
  FakeController ctrl(master);
  ls::StreamSession session(*link, quick_options());
  LIEACT_CHECK(session.sync_clock(3, 2'000'000'000) == 3);
  ls::Scenario sc = ls::parse_scenario("0 feature 0.4 0 0.45\n5 feature 0.41 0 0.45 0 0 0 0.01 0 0\n10 bad_crc\n");
  session.run(sc);
  ctrl.finish();
  std::lock_guard<std::mutex> g(ctrl.mu);
  LIEACT_CHECK(ctrl.features.size() == 2);
  LIEACT_CHECK(ctrl.rejected["bad crc"] == 1);
  LIEACT_CHECK(session.counts().status_frames == 2);
  LIEACT_CHECK(session.last_status().has_value());
}

LIEACT_TEST(host_stream_link_specs) {
  int thrown = 0;
  for (const char* spec : {"carrier-pigeon:1", "tcp:0", "tcp:70000", "unix:/nonexistent/lieact.sock"}) {
    try {
      (void)ls::open_link(spec);
    } catch (const std::exception&) {
      ++thrown;
    }
  }
  LIEACT_CHECK(thrown == 4);
}
