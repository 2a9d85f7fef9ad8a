/// Transport conversions (host/transport, docs/transport.md): Feature_ / Command_ round trips
/// (twist order (w, v), quaternion (x, y, z, w)), the exact ROS 2 type names, the status
/// messages and the flange twist against a closed form, the QoS of each topic kind, one
/// write/take through a loopback-only domain, and the bridge's direct inbox (features and
/// commands delivered in Cyclone's receive thread, serialized, nothing on the link).
#include <lieact/host/transport/bridge.hpp>
#include <lieact/host/transport/dds.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact_test/test.hpp>

#include <Eigen/Geometry>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include <sys/socket.h>

using namespace lieact;
namespace tr = lieact::transport;

namespace {

SE3<double> some_pose(double a) {
  return SE3<double>(SO3<double>::exp(Vec3<double>(0.3 * a, -0.2, 0.5 * a)), Vec3<double>(0.4, -0.1 * a, 0.6));
}

dds_domainid_t test_domain() {
  const char* env = std::getenv("LIEACT_DDS_DOMAIN");  // CTest: a domain of this build only
  return static_cast<dds_domainid_t>(env != nullptr ? std::strtoul(env, nullptr, 10) : 49u);
}

/// A DirectInbox that records what it is handed, by which thread, and whether two calls ever
/// overlapped.
class Recorder final : public tr::DirectInbox {
 public:
  struct Got {
    wire::FeatureMessage<double> f;
    std::int64_t sent = 0;
    std::thread::id thread;
  };
  Result feature(const wire::FeatureMessage<double>& m, std::int64_t sent_ns) override {
    enter();
    {
      const std::lock_guard<std::mutex> g(lock_);
      features_.push_back(Got{m, sent_ns, std::this_thread::get_id()});
    }
    leave();
    return Result::Pushed;
  }
  Result command(const wire::Command<double>& c) override {
    enter();
    {
      const std::lock_guard<std::mutex> g(lock_);
      commands_.push_back({c, std::this_thread::get_id()});
    }
    leave();
    return Result::Pushed;
  }
  std::vector<Got> features() {
    const std::lock_guard<std::mutex> g(lock_);
    return features_;
  }
  std::vector<std::pair<wire::Command<double>, std::thread::id>> commands() {
    const std::lock_guard<std::mutex> g(lock_);
    return commands_;
  }
  int overlaps() const { return overlaps_.load(); }

 private:
  void enter() {
    if (busy_.exchange(true)) overlaps_.fetch_add(1);
    std::this_thread::sleep_for(std::chrono::microseconds(50));  // widen the window for a racing call
  }
  void leave() { busy_.store(false); }
  std::mutex lock_;
  std::vector<Got> features_;
  std::vector<std::pair<wire::Command<double>, std::thread::id>> commands_;
  std::atomic<bool> busy_{false};
  std::atomic<int> overlaps_{0};
};

}  // namespace

LIEACT_TEST(transport_feature_and_command_round_trip) {
  FeatureSE3<double> f;
  f.s << 0.01, -0.02, 0.03, 0.004, 0.005, -0.006;
  f.p = some_pose(1.0);
  f.t = TimeSpan{123456789, 123556789};
  const lieact_msg_dds__Feature_ m = tr::to_msg(f, 0x0601, 77);
  LIEACT_CHECK(m.seq == 77u && m.source == 0x0601);
  LIEACT_CHECK_NEAR(m.w[2], 0.03, 0);  // rotation first
  LIEACT_CHECK_NEAR(m.v[0], 0.004, 0);
  // geometry_msgs order, w last; reference from the matrix (trace form, w > 0 here).
  const Mat3<double> R = f.p.rotation_matrix();
  const double qw = 0.5 * std::sqrt(1.0 + R(0, 0) + R(1, 1) + R(2, 2));
  const double sign = m.orientation[3] < 0 ? -1.0 : 1.0;
  LIEACT_CHECK_NEAR(sign * m.orientation[3], qw, 1e-15);
  LIEACT_CHECK_NEAR(sign * m.orientation[0], (R(2, 1) - R(1, 2)) / (4 * qw), 1e-15);
  LIEACT_CHECK_NEAR(sign * m.orientation[2], (R(1, 0) - R(0, 1)) / (4 * qw), 1e-15);
  const wire::FeatureMessage<double> back = tr::from_msg(m);
  LIEACT_CHECK_NEAR((back.feature.s - f.s).norm(), 0.0, 0.0);
  LIEACT_CHECK_NEAR((back.feature.p.matrix() - f.p.matrix()).norm(), 0.0, 1e-14);
  LIEACT_CHECK(back.feature.t == f.t && back.source == 0x0601);
  // From the network: a zero or garbage quaternion must not become the identity rotation.
  lieact_msg_dds__Feature_ bad = m;
  for (double& x : bad.orientation) x = 0.0;
  LIEACT_CHECK(!tr::from_msg(bad).feature.p.translation().allFinite());
  bad = m;
  bad.orientation[3] *= 1.5;
  LIEACT_CHECK(!tr::from_msg(bad).feature.p.translation().allFinite());
  bad = m;
  bad.orientation[0] += 1e-5;  // nearly unit: normalised
  LIEACT_CHECK(tr::from_msg(bad).feature.p.translation().allFinite());
  wire::Command<double> c;
  c.kind = wire::CommandKind::RelativeTarget;
  c.stamp = 42;
  c.increment << 0.1, 0, 0, 0, 0.02, 0;
  c.frame = wire::IncrementFrame::Tool;
  const wire::Command<double> cb = tr::from_msg(tr::to_msg(c, 5));
  LIEACT_CHECK(cb.kind == c.kind && cb.stamp == 42 && cb.frame == wire::IncrementFrame::Tool);
  LIEACT_CHECK_NEAR((cb.increment - c.increment).norm(), 0.0, 0.0);
}

LIEACT_TEST(transport_ros2_type_names) {
  LIEACT_CHECK(std::strcmp(lieact_msg_dds__Feature__desc.m_typename, "lieact::msg::dds_::Feature_") == 0);
  LIEACT_CHECK(std::strcmp(sensor_msgs_msg_dds__JointState__desc.m_typename, "sensor_msgs::msg::dds_::JointState_") == 0);
  LIEACT_CHECK(std::strcmp(geometry_msgs_msg_dds__PoseStamped__desc.m_typename, "geometry_msgs::msg::dds_::PoseStamped_") == 0);
  LIEACT_CHECK(std::strcmp(geometry_msgs_msg_dds__TwistStamped__desc.m_typename, "geometry_msgs::msg::dds_::TwistStamped_") == 0);
  LIEACT_CHECK(std::strncmp(tr::kActivationTopic, "rt/lieact/", 10) == 0);
}

LIEACT_TEST(transport_status_messages_and_flange_twist) {
  // The flange turns at w about an axis through c and translates at u: over dt the pose goes
  // T1 = exp(xi dt) T0 with the spatial twist xi = (w, u - w x c); ROS sees angular w and the
  // origin's velocity v + w x p1.
  const Vec3<double> w(0.1, -0.2, 0.3), cpt(0.2, 0.1, 0.5), u(0.01, 0.02, -0.03);
  Twist<double> xi;
  xi << w, u - w.cross(cpt);
  const double dt = 0.00711;
  wire::Status<double> s0, s1;
  s0.time = 1'000'000'000;
  s1.time = s0.time + 7'110'000;
  s0.pose = some_pose(0.5);
  s1.pose = SE3<double>::exp(Twist<double>(xi * dt)) * s0.pose;
  s1.joint_count = 6;
  for (int i = 0; i < 6; ++i) s1.q[static_cast<std::size_t>(i)] = 0.1 * i;
  s1.rejected = 3;
  tr::StatusMessages m;
  LIEACT_CHECK(!tr::to_msgs(s0, 5, 0, m));  // no previous: no twist
  LIEACT_CHECK(tr::to_msgs(s1, 2'500'000'123, 9, m, &s0));
  LIEACT_CHECK(m.joints.position._length == 6u && m.joints.name._length == 6u);
  LIEACT_CHECK_NEAR(m.joints.position._buffer[5], 0.5, 1e-15);
  LIEACT_CHECK(std::strcmp(m.joints.name._buffer[0], "joint1") == 0);
  LIEACT_CHECK(m.joints.header.stamp.sec == 2 && m.joints.header.stamp.nanosec == 500'000'123u);
  LIEACT_CHECK(m.status.rejected == 3u && m.status.features_received == 9u && m.status.q._length == 6u);
  LIEACT_CHECK_NEAR(m.pose.pose.position.z, s1.pose.translation()(2), 0);
  const Vec3<double> v = xi.tail<3>() + w.cross(s1.pose.translation());
  LIEACT_CHECK_NEAR(m.twist.twist.angular.x, w(0), 1e-12);
  LIEACT_CHECK_NEAR(m.twist.twist.angular.z, w(2), 1e-12);
  LIEACT_CHECK_NEAR(m.twist.twist.linear.x, v(0), 1e-12);
  LIEACT_CHECK_NEAR(m.twist.twist.linear.y, v(1), 1e-12);
  LIEACT_CHECK_NEAR(m.twist.twist.linear.z, v(2), 1e-12);
}

LIEACT_TEST(transport_qos_per_topic) {
  struct Want {
    tr::TopicKind k;
    dds_reliability_kind_t rel;
    dds_history_kind_t hist;
    bool deadline;
  };
  const Want wants[] = {{tr::TopicKind::Activation, DDS_RELIABILITY_RELIABLE, DDS_HISTORY_KEEP_ALL, false},
                        {tr::TopicKind::Command, DDS_RELIABILITY_RELIABLE, DDS_HISTORY_KEEP_ALL, false},
                        {tr::TopicKind::Status, DDS_RELIABILITY_BEST_EFFORT, DDS_HISTORY_KEEP_LAST, true},
                        {tr::TopicKind::Telemetry, DDS_RELIABILITY_BEST_EFFORT, DDS_HISTORY_KEEP_LAST, true}};
  for (const Want& w : wants) {
    dds_qos_t* q = tr::qos_for(w.k);
    dds_reliability_kind_t rel{};
    dds_duration_t block = 0, lease = 0, deadline = DDS_INFINITY;
    dds_history_kind_t hist{};
    int32_t depth = 0;
    dds_liveliness_kind_t live{};
    LIEACT_CHECK(dds_qget_reliability(q, &rel, &block) && rel == w.rel);
    LIEACT_CHECK(dds_qget_history(q, &hist, &depth) && hist == w.hist);
    LIEACT_CHECK(dds_qget_liveliness(q, &live, &lease) && live == DDS_LIVELINESS_AUTOMATIC && lease == DDS_MSECS(500));
    const bool has_deadline = dds_qget_deadline(q, &deadline) && deadline != DDS_INFINITY;
    LIEACT_CHECK(has_deadline == w.deadline);
    dds_delete_qos(q);
  }
}

LIEACT_TEST(transport_loopback_write_take) {
  // One participant (writer and reader in the same process: local delivery) in a
  // loopback-only domain; the domain XML names 127.0.0.1 and no multicast.
  const std::string xml = tr::domain_xml(std::nullopt);
  LIEACT_CHECK(xml.find("127.0.0.1") != std::string::npos && xml.find("<AllowMulticast>false") != std::string::npos);
  const dds_domainid_t domain = test_domain();
  lieact::test::print_u64("transport test DDS domain", domain);
  tr::Participant pp(domain);
  const dds_entity_t r = pp.reader(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  const dds_entity_t w = pp.writer(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  LIEACT_CHECK(r > 0 && w > 0);
  LIEACT_CHECK(tr::wait_matched_writer(w, 1, 5'000'000'000));
  FeatureSE3<double> f;
  for (std::uint32_t i = 1; i <= 50; ++i) {
    f.s(0) = 0.001 * i;
    const lieact_msg_dds__Feature_ m = tr::to_msg(f, 1, i);
    LIEACT_CHECK(dds_write(w, &m) == DDS_RETCODE_OK);
  }
  std::uint32_t got = 0, in_order = 0;
  const std::int64_t end = tr::monotonic_ns() + 5'000'000'000;
  while (got < 50 && tr::monotonic_ns() < end) {
    if (!tr::wait_data(r, DDS_MSECS(100))) continue;
    void* p[64] = {nullptr};
    dds_sample_info_t in[64];
    const dds_return_t n = dds_take(r, p, in, 64, 64);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!in[k].valid_data) continue;
      const auto* m = static_cast<const lieact_msg_dds__Feature_*>(p[k]);
      ++got;
      if (m->seq == got && std::fabs(m->w[0] - 0.001 * got) < 1e-15) ++in_order;
    }
    if (n > 0) dds_return_loan(r, p, n);
  }
  LIEACT_CHECK(got == 50u && in_order == 50u);
}

LIEACT_TEST(transport_bridge_direct_inbox) {
  // run_bridge with a DirectInbox (lieact_controller --dds): the controller end of the socket
  // pair answers the clock exchange (as a controller's wire link does) and counts any feature
  // or command frame, of which there must be none: everything goes to the inbox, from
  // Cyclone's receive thread (not the bridge loop's), one call at a time, in order, with the
  // publisher's send stamp; the loop adds heartbeats.
  int sv[2];
  LIEACT_CHECK(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) == 0);
  std::atomic<bool> stop{false};
  std::atomic<int> link_items{0}, clock_answers{0};
  std::thread controller([&] {
    host::stream::Link link(sv[0], false, "test controller");
    const host::stream::Deframer::FrameFn frame = [&](const std::uint8_t* f, std::size_t n) {
      const wire::FrameView v = wire::check_frame(f, n);
      if (!v.ok()) return;
      if (v.header.type == wire::FrameType::Feature || v.header.type == wire::FrameType::Command) link_items.fetch_add(1);
      if (v.header.type != wire::FrameType::ClockSyncRequest) return;
      const auto req = wire::decode_clock_request(f, n);
      const TimeNs now = tr::monotonic_ns();
      std::uint8_t out[wire::kMaxFrameSize];
      const wire::Encoded e = wire::encode_clock_response(wire::answer(req.value, now, now), req.sequence, out, sizeof out);
      if (req.ok() && e.ok()) {
        link.send_frame(out, e.size);
        clock_answers.fetch_add(1);
      }
    };
    while (!stop.load() && link.poll(5'000'000, frame, [](wire::CobsError) {})) {
    }
  });
  Recorder inbox;
  tr::BridgeOptions o;
  o.domain = test_domain();
  o.inbox = &inbox;
  o.stop = &stop;
  o.heartbeat_ns = 20'000'000;
  tr::BridgeCounts counts;
  std::thread::id loop_thread;
  std::thread bridge([&] {
    loop_thread = std::this_thread::get_id();
    host::stream::Link link(sv[1], false, "test bridge");
    counts = tr::run_bridge(link, o);
  });
  tr::Participant pp(o.domain);
  const dds_entity_t w = pp.writer(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  const dds_entity_t wc = pp.writer(&lieact_msg_dds__Command__desc, tr::kCommandTopic, tr::TopicKind::Command);
  LIEACT_CHECK(tr::wait_matched_writer(w, 1, 10'000'000'000) && tr::wait_matched_writer(wc, 1, 10'000'000'000));
  dds_sleepfor(DDS_MSECS(300));  // the reader's side matches the writers too (docs/transport.md)
  FeatureSE3<double> f;
  f.p = some_pose(0.5);
  std::vector<std::int64_t> sent;
  for (std::uint32_t i = 1; i <= 50; ++i) {
    f.s(0) = 0.001 * i;
    f.t = TimeSpan{1'000'000 * i, 1'000'000 * i + 500};
    const lieact_msg_dds__Feature_ m = tr::to_msg(f, 3, i);
    sent.push_back(m.sent);
    LIEACT_CHECK(dds_write(w, &m) == DDS_RETCODE_OK);
    if (i == 25) {
      wire::Command<double> c;
      c.kind = wire::CommandKind::AbsoluteTarget;
      c.stamp = 4242;
      c.target = some_pose(0.2);
      const lieact_msg_dds__Command_ cm = tr::to_msg(c, 1);
      LIEACT_CHECK(dds_write(wc, &cm) == DDS_RETCODE_OK);
    }
  }
  const std::int64_t end = tr::monotonic_ns() + 5'000'000'000;
  while (inbox.features().size() < 50 && tr::monotonic_ns() < end) dds_sleepfor(DDS_MSECS(10));
  dds_sleepfor(DDS_MSECS(100));  // at least one heartbeat period without traffic
  stop.store(true);
  bridge.join();
  controller.join();
  const auto got = inbox.features();
  LIEACT_CHECK(got.size() == 50u);
  std::uint32_t in_order = 0, stamped = 0, off_loop = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double want = 0.001 * static_cast<double>(i + 1);
    if (std::fabs(got[i].f.feature.s(0) - want) < 1e-15 && got[i].f.source == 3 &&
        got[i].f.feature.t == TimeSpan{static_cast<TimeNs>(1'000'000 * (i + 1)), static_cast<TimeNs>(1'000'000 * (i + 1) + 500)} &&
        (got[i].f.feature.p.matrix() - f.p.matrix()).norm() < 1e-12)
      ++in_order;
    if (got[i].sent == sent[i]) ++stamped;
    if (got[i].thread != loop_thread) ++off_loop;
  }
  LIEACT_CHECK(in_order == 50u && stamped == 50u);
  LIEACT_CHECK(off_loop == 50u);  // delivered by Cyclone's thread, not by the loop's poll
  int targets = 0, heartbeats = 0, heartbeats_from_loop = 0;
  for (const auto& c : inbox.commands()) {
    if (c.first.kind == wire::CommandKind::AbsoluteTarget && c.first.stamp == 4242) ++targets;
    if (c.first.kind == wire::CommandKind::Heartbeat) {
      ++heartbeats;
      if (c.second == loop_thread) ++heartbeats_from_loop;
    }
  }
  LIEACT_CHECK(targets == 1 && heartbeats >= 1 && heartbeats_from_loop == heartbeats);
  LIEACT_CHECK(inbox.overlaps() == 0);
  LIEACT_CHECK(link_items.load() == 0 && clock_answers.load() >= 8);
  LIEACT_CHECK(counts.forwarded == 50u && counts.commands == 1u && counts.invalid == 0u && counts.clock_samples == 8);
}
