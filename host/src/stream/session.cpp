// StreamSession (include/lieact/host/stream/session.hpp).
#include <lieact/host/stream/session.hpp>

#include <Eigen/Geometry>
#include <time.h>

#include <cstring>
#include <iostream>
#include <sstream>
#include <stdexcept>

namespace lieact::host::stream {
namespace {

std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void put_crc(std::uint8_t* frame, std::size_t body) {
  const std::uint32_t c = wire::crc32c(frame, body);
  for (int i = 0; i < 4; ++i) frame[body + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c >> (8 * i));
}

const char* state_name(wire::WireState s) {
  switch (s) {
    case wire::WireState::Init: return "init";
    case wire::WireState::Idle: return "idle";
    case wire::WireState::Moving: return "moving";
    case wire::WireState::Stopping: return "stopping";
    case wire::WireState::Stopped: return "stopped";
    case wire::WireState::Fault: return "fault";
  }
  return "?";
}

}  // namespace

TimeNs host_now() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

StreamSession::StreamSession(Link& link, SessionOptions opt)
    : link_(link), opt_(std::move(opt)), seq_(opt_.first_sequence), rng_(opt_.seed) {
  if (!opt_.status_csv.empty()) {
    csv_.open(opt_.status_csv);
    if (!csv_) throw std::runtime_error("cannot write " + opt_.status_csv);
    csv_ << "host_rx_ns,seq,time_ns,state,faults,joints";
    for (int i = 0; i < 8; ++i) csv_ << ",q" << i;
    for (int i = 0; i < 8; ++i) csv_ << ",qd" << i;
    csv_ << ",qw,qx,qy,qz,x,y,z,gripper_width,inbox_dropped,link_errors,input_lost,rejected,last_sequence\n";
  }
  if (!opt_.sent_csv.empty()) {
    sent_csv_.open(opt_.sent_csv);
    if (!sent_csv_) throw std::runtime_error("cannot write " + opt_.sent_csv);
    sent_csv_ << "host_ns,controller_ns,last_sequence_sent,kind,bytes\n";
  }
}

std::optional<TimeNs> StreamSession::controller_now() const {
  if (opt_.controller_clock) {
    const std::optional<TimeNs> t = opt_.controller_clock();
    if (t) return t;
  }
  const auto c = clock_.to_controller(host_now());
  if (!c.ok()) return std::nullopt;
  return c.value;
}

void StreamSession::send_frame(const std::uint8_t* f, std::size_t n, const char* kind) {
  if (channel_.send) channel_.send(f, n);
  else link_.send_frame(f, n);
  last_sent_ = host_now();
  last_sent_ctrl_ = opt_.controller_clock ? opt_.controller_clock() : std::nullopt;
  ++counts_.frames_sent;
  ++counts_.sent[kind];
  if (sent_csv_.is_open()) {
    sent_csv_ << last_sent_ << ',';
    const std::optional<TimeNs> c = controller_now();
    if (c) sent_csv_ << *c;
    sent_csv_ << ',' << last_sequence_sent() << ',' << kind << ',' << n << '\n' << std::flush;
  }
}

void StreamSession::send_heartbeat_if_due() {
  // Only in controller time (a heartbeat is stamped like any command).
  if (opt_.heartbeat <= 0 || !clock_.has_estimate()) return;
  // With a controller clock (controller_clock gives a time) the interval counts in that clock:
  // the deadman it feeds counts there too, and on a link slowed by a loaded host (the M4F's
  // emulated UART, whose controller time then runs at a fraction of host time) heartbeats at a
  // host-time interval were much of the backlog that made features arrive stale.
  const std::optional<TimeNs> ctrl = opt_.controller_clock ? opt_.controller_clock() : std::nullopt;
  if (ctrl && last_sent_ctrl_) {
    if (*ctrl - *last_sent_ctrl_ < opt_.heartbeat) return;
  } else if (host_now() - last_sent_ < opt_.heartbeat) {
    return;
  }
  Step hb;
  hb.kind = StepKind::Heartbeat;
  send_step(hb);
}

StreamSession::HostSend StreamSession::send_feature_host_time(const wire::FeatureMessage<double>& m) {
  const auto b = clock_.to_controller(m.feature.t.begin);
  const auto e = clock_.to_controller(m.feature.t.end);
  if (!b.ok() || !e.ok()) {
    ++counts_.unsynced_stamps;
    return HostSend::Unsynced;
  }
  wire::FeatureMessage<double> c = m;
  c.feature.t = TimeSpan{b.value, e.value};
  std::uint8_t buf[wire::kMaxFrameSize + 8];
  const auto r = wire::encode_feature(c, seq_, buf, sizeof buf);
  if (!r.ok() || !c.feature.t.valid()) {
    ++counts_.invalid_items;
    return HostSend::Invalid;
  }
  next_seq();
  send_frame(buf, r.size, "feature");
  return HostSend::Sent;
}

StreamSession::HostSend StreamSession::send_command_host_time(const wire::Command<double>& cmd) {
  const auto s = clock_.to_controller(cmd.stamp);
  if (!s.ok()) {
    ++counts_.unsynced_stamps;
    return HostSend::Unsynced;
  }
  wire::Command<double> c = cmd;
  c.stamp = s.value;
  std::uint8_t buf[wire::kMaxFrameSize + 8];
  const auto r = wire::encode_command(c, seq_, buf, sizeof buf);
  if (!r.ok()) {
    ++counts_.invalid_items;
    return HostSend::Invalid;
  }
  const std::uint32_t seq = next_seq();
  send_frame(buf, r.size, "command");
  command_sent(c.kind, seq);
  return HostSend::Sent;
}

int StreamSession::sync_clock(int rounds, TimeNs timeout_each) {
  const std::uint64_t before = counts_.clock_samples;
  for (int i = 0; i < rounds; ++i) {
    std::uint8_t buf[wire::kMaxFrameSize];
    pending_sync_seq_ = next_seq();
    sync_answered_ = false;
    pending_sync_t1_ = host_now();
    const auto e = wire::encode_clock_request({pending_sync_t1_}, pending_sync_seq_, buf, sizeof buf);
    if (!e.ok()) throw std::runtime_error("encode clock request failed");
    send_frame(buf, e.size, "sync");
    const TimeNs until = host_now() + timeout_each;
    while (!sync_answered_) {
      const TimeNs left = until - host_now();
      if (left <= 0) break;
      if (!pump(left < 5'000'000 ? left : 5'000'000)) return static_cast<int>(counts_.clock_samples - before);
    }
  }
  return static_cast<int>(counts_.clock_samples - before);
}

namespace {
/// The step's orientation as a rotation (the quaternion is normalised; a zero one is identity).
SO3<double> step_rotation(const Step& st) {
  Eigen::Quaterniond q(st.q[0], st.q[1], st.q[2], st.q[3]);
  if (!(q.norm() > 0.0)) return SO3<double>();
  q.normalize();
  return SO3<double>::from_matrix(q.toRotationMatrix());
}
}  // namespace

void StreamSession::send_step(const Step& st) {
  std::uint8_t buf[wire::kMaxFrameSize + 8];
  const TimeNs host = host_now();
  TimeNs ctrl = host;
  const std::optional<TimeNs> c = controller_now();
  const bool synced = c.has_value();
  if (synced) ctrl = *c;

  auto make_feature = [&](std::uint8_t* out, std::size_t cap) -> std::size_t {
    if (!synced) ++counts_.unsynced_stamps;
    wire::FeatureMessage<double> m;
    m.source = opt_.source_id;
    for (int i = 0; i < 6; ++i) m.feature.s(i) = st.s[i];
    m.feature.p = SE3<double>(step_rotation(st), Eigen::Vector3d(st.p[0], st.p[1], st.p[2]));
    TimeNs end = ctrl - st.age;
    if (end < 0) end = 0;
    if (end > kTimeMax) end = kTimeMax;
    TimeNs begin = end - st.span;
    if (begin < 0) begin = 0;
    m.feature.t = TimeSpan{begin, end};
    const auto e = wire::encode_feature(m, next_seq(), out, cap);
    if (!e.ok()) throw std::runtime_error(std::string("encode feature: ") + wire::to_string(e.error));
    return e.size;
  };

  switch (st.kind) {
    case StepKind::Feature: {
      const std::size_t n = make_feature(buf, sizeof buf);
      send_frame(buf, n, "feature");
      return;
    }
    case StepKind::AbsoluteTarget:
    case StepKind::RelativeTarget:
    case StepKind::Stop:
    case StepKind::Reset:
    case StepKind::Heartbeat:
    case StepKind::Gripper: {
      wire::Command<double> cmd;
      cmd.stamp = ctrl;
      if (st.kind == StepKind::AbsoluteTarget) {
        cmd.kind = wire::CommandKind::AbsoluteTarget;
        cmd.target = SE3<double>(step_rotation(st), Eigen::Vector3d(st.p[0], st.p[1], st.p[2]));
      } else if (st.kind == StepKind::RelativeTarget) {
        cmd.kind = wire::CommandKind::RelativeTarget;
        for (int i = 0; i < 6; ++i) cmd.increment(i) = st.s[i];
      } else if (st.kind == StepKind::Gripper) {
        cmd.kind = wire::CommandKind::Gripper;
        cmd.gripper_width = st.gripper[0];
        cmd.gripper_speed = st.gripper[1];
        cmd.gripper_force = st.gripper[2];
      } else if (st.kind == StepKind::Heartbeat) {
        cmd.kind = wire::CommandKind::Heartbeat;
      } else {
        cmd.kind = st.kind == StepKind::Stop ? wire::CommandKind::Stop : wire::CommandKind::Reset;
      }
      const std::uint32_t seq = next_seq();
      const auto e = wire::encode_command(cmd, seq, buf, sizeof buf);
      if (!e.ok()) throw std::runtime_error(std::string("encode command: ") + wire::to_string(e.error));
      send_frame(buf, e.size, to_string(st.kind));
      command_sent(cmd.kind, seq);
      return;
    }
    case StepKind::ClockSync: {
      pending_sync_seq_ = next_seq();
      sync_answered_ = false;
      pending_sync_t1_ = host;
      const auto e = wire::encode_clock_request({host}, pending_sync_seq_, buf, sizeof buf);
      if (!e.ok()) throw std::runtime_error("encode clock request failed");
      send_frame(buf, e.size, "sync");
      return;
    }
    case StepKind::BadCrc: {
      const std::size_t n = make_feature(buf, sizeof buf);
      buf[n - 1] ^= 0xA5u;
      send_frame(buf, n, "bad_crc");
      return;
    }
    case StepKind::Truncated: {
      const std::size_t n = make_feature(buf, sizeof buf);
      send_frame(buf, n - 5, "truncated");
      return;
    }
    case StepKind::WrongVersion: {
      const std::size_t n = make_feature(buf, sizeof buf);
      buf[0] = static_cast<std::uint8_t>(wire::kWireVersion + 1);
      put_crc(buf, n - wire::kCrcSize);
      send_frame(buf, n, "wrong_version");
      return;
    }
    case StepKind::BadLength: {
      // One payload byte more than a feature has, with a correct CRC: BadLength.
      const std::size_t n = make_feature(buf, sizeof buf);
      const std::size_t body = n - wire::kCrcSize;
      buf[body] = 0;
      const auto len = static_cast<std::uint16_t>(body + 1 - wire::kHeaderSize);
      buf[2] = static_cast<std::uint8_t>(len & 0xFFu);
      buf[3] = static_cast<std::uint8_t>(len >> 8);
      put_crc(buf, body + 1);
      send_frame(buf, n + 1, "bad_length");
      return;
    }
    case StepKind::Garbage: {
      std::uint8_t g[24];
      for (auto& b : g) b = static_cast<std::uint8_t>(splitmix(rng_));
      send_frame(g, sizeof g, "garbage");
      return;
    }
    case StepKind::BadCobs: {
      // A code byte announcing 4 data bytes followed by 2 and the delimiter: COBS Truncated.
      static const std::uint8_t bad[] = {0x05, 0x11, 0x22, 0x00};
      link_.send_raw(bad, link_.datagram() ? 3 : sizeof bad);
      ++counts_.frames_sent;
      ++counts_.sent["bad_cobs"];
      return;
    }
  }
}

void StreamSession::run(const Scenario& sc) {
  const TimeNs start = host_now();
  for (const Step& st : sc.steps) {
    for (;;) {
      const TimeNs left = start + st.at - host_now();
      if (left <= 0) break;
      if (!pump(left)) {
        closed_early_ = true;
        return;
      }
    }
    send_step(st);
    if (!pump(0)) {
      closed_early_ = true;
      return;
    }
  }
  const TimeNs until = host_now() + opt_.linger;
  for (;;) {
    const TimeNs left = until - host_now();
    if (left <= 0) break;
    if (!pump(left)) return;  // closing while lingering is the controller's normal end
  }
}

bool StreamSession::pump(TimeNs duration) {
  const TimeNs until = host_now() + duration;
  bool first = true;
  for (;;) {
    const TimeNs left = until - host_now();
    if (!first && left <= 0) return true;
    first = false;
    send_heartbeat_if_due();
    TimeNs wait = left > 0 ? left : 0;
    if (opt_.heartbeat > 0 && wait > opt_.heartbeat / 2) wait = opt_.heartbeat / 2;
    const Deframer::FrameFn frame = [this](const std::uint8_t* f, std::size_t n) { on_frame(f, n); };
    const Deframer::ErrorFn error = [this](wire::CobsError) { ++counts_.cobs_errors; };
    const bool open = channel_.poll ? channel_.poll(wait, frame, error) : link_.poll(wait, frame, error);
    if (!open) return false;
    if (left <= 0) return true;
  }
}

void StreamSession::on_frame(const std::uint8_t* f, std::size_t n) {
  const TimeNs t4 = host_now();
  const wire::FrameView v = wire::check_frame(f, n);
  if (!v.ok()) {
    ++counts_.rejected[wire::to_string(v.error)];
    return;
  }
  if (v.header.type == wire::FrameType::ClockSyncResponse) {
    const auto r = wire::decode_clock_response(f, n);
    if (!r.ok()) {
      ++counts_.rejected[wire::to_string(r.error)];
      return;
    }
    ++counts_.clock_responses;
    const auto s = wire::clock_sample(r.value, t4);
    if (s.ok()) {
      clock_.add(s.value);
      ++counts_.clock_samples;
    } else {
      ++counts_.rejected[wire::to_string(s.error)];
    }
    // The answer to the pending request: its sequence number and its echo of the request's t1
    // (a late answer to an earlier request, timed out, is a sample but not this answer).
    if (r.sequence == pending_sync_seq_ && r.value.t1 == pending_sync_t1_) sync_answered_ = true;
    return;
  }
  if (v.header.type != wire::FrameType::Status) {
    ++counts_.other_frames;
    return;
  }
  const auto st = wire::decode_status<double>(f, n);
  if (!st.ok()) {
    ++counts_.rejected[wire::to_string(st.error)];
    return;
  }
  ++counts_.status_frames;
  const wire::Status<double>& s = st.value;
  last_status_ = s;
  last_status_seq_ = st.sequence;
  if (csv_.is_open() || opt_.print_status) {
    std::ostringstream line;
    line.precision(9);
    line << t4 << ',' << st.sequence << ',' << s.time << ',' << state_name(s.state) << ',' << s.faults << ','
         << static_cast<int>(s.joint_count);
    for (double q : s.q) line << ',' << q;
    for (double qd : s.qd) line << ',' << qd;
    const Eigen::Quaterniond q(s.pose.rotation().matrix());
    const auto& t = s.pose.translation();
    line << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << ',' << t.x() << ',' << t.y() << ','
         << t.z() << ',' << s.gripper_width << ',' << s.inbox_dropped << ',' << s.link_errors << ',' << s.input_lost
         << ',' << s.rejected << ',' << s.last_sequence << '\n';
    if (csv_.is_open()) csv_ << line.str() << std::flush;  // a tool may end by exit()
    if (opt_.print_status) std::cout << "status," << line.str();
  }
  if (on_status) on_status(s, t4);
  check_pending_stop(s);  // after on_status: a Reset sent from there leaves nothing to repeat
}

void StreamSession::command_sent(wire::CommandKind kind, std::uint32_t sequence) {
  if (kind == wire::CommandKind::Reset) {
    stop_.reset();
    return;
  }
  if (kind != wire::CommandKind::Stop) return;
  PendingStop p;
  p.sequence = sequence;
  p.sent_host = host_now();
  p.sent_controller = controller_now();
  stop_ = p;
}

void StreamSession::check_pending_stop(const wire::Status<double>& s) {
  if (!stop_) return;
  switch (s.state) {
    case wire::WireState::Stopping:
    case wire::WireState::Stopped:
    case wire::WireState::Fault:
      // Sampled before the stop left: the controller's past (a Reset of ours may have been on
      // its way), not its answer; a later status of the same state confirms.
      if (stop_->sent_controller && s.time < *stop_->sent_controller) return;
      ++counts_.stops_confirmed;
      stop_.reset();
      return;
    case wire::WireState::Init:
      return;  // a stop is refused before the first feedback (nothing commanded): wait
    case wire::WireState::Idle:
    case wire::WireState::Moving:
      break;
  }
  if (opt_.stop_retry <= 0) return;
  // The controller read a frame sent after the stop: in serial-number order at or past the
  // stop and not past the newest frame sent (a controller that has read nothing shows 0).
  const bool overtaken = static_cast<std::int32_t>(s.last_sequence - stop_->sequence) >= 0 &&
                         static_cast<std::int32_t>(last_sequence_sent() - s.last_sequence) >= 0;
  if (!overtaken) {
    const std::optional<TimeNs> ctrl = stop_->sent_controller ? controller_now() : std::nullopt;
    const TimeNs age = ctrl ? *ctrl - *stop_->sent_controller : host_now() - stop_->sent_host;
    if (age < opt_.stop_retry) return;
  }
  if (stop_->repeats >= opt_.stop_retry_max) {
    ++counts_.stops_given_up;
    stop_.reset();
    return;
  }
  const int repeats = stop_->repeats + 1;
  Step stop;
  stop.kind = StepKind::Stop;
  send_step(stop);  // the new pending stop
  stop_->repeats = repeats;
  ++counts_.stop_repeats;
}

void StreamSession::print_summary(std::ostream& os) const {
  os << "link " << link_.description() << ": " << link_.bytes_sent() << " B sent, " << link_.bytes_received()
     << " B received\n";
  os << "sent " << counts_.frames_sent << " frames:";
  for (const auto& [k, v] : counts_.sent) os << ' ' << k << '=' << v;
  os << "\nreceived: status=" << counts_.status_frames << " clock_responses=" << counts_.clock_responses
     << " clock_samples=" << counts_.clock_samples << " other=" << counts_.other_frames
     << " cobs_errors=" << counts_.cobs_errors;
  for (const auto& [k, v] : counts_.rejected) os << " rejected[" << k << "]=" << v;
  os << '\n';
  if (clock_.has_estimate()) {
    const auto b = clock_.best();
    os << "clock offset (controller - host) " << b.offset << " ns, within +-" << b.delay / 2 << " ns\n";
  } else {
    os << "clock offset: no estimate\n";
  }
  if (counts_.stop_repeats + counts_.stops_confirmed + counts_.stops_given_up > 0 || stop_)
    os << "stops: confirmed=" << counts_.stops_confirmed << " repeats=" << counts_.stop_repeats
       << " given_up=" << counts_.stops_given_up << (stop_ ? " (one pending)" : "") << '\n';
  if (counts_.unsynced_stamps > 0) os << "features stamped without an offset: " << counts_.unsynced_stamps << '\n';
}

}  // namespace lieact::host::stream
