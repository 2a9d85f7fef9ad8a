// lieact_assoc --dds: the association layer live on DDS (docs/association.md, transport.md).
// Actuator feedback from rt/lieact/joint_states; the recorded sensor, intention and
// anti-features replayed in real time (their times shifted to now; recorded joint lines are
// ignored: the real arm's feedback replaces them); every admitted output written to
// rt/lieact/activation in host time. After the recording, the tool pose is watched on
// rt/lieact/tool_pose for `linger` seconds and printed.
#include <lieact/host/association/association.hpp>
#include <lieact/host/transport/dds.hpp>

#include <cstdio>
#include <thread>

namespace lieact::association {

int run_dds(Layer& layer, const std::vector<Record>& records, dds_domainid_t domain,
            const std::optional<transport::Security>& sec, double linger_s, std::vector<Output>& outs) {
  namespace tr = lieact::transport;
  tr::Participant pp(domain, sec);
  const dds_entity_t js_r = pp.reader(&sensor_msgs_msg_dds__JointState__desc, tr::kJointStateTopic, tr::TopicKind::Telemetry);
  const dds_entity_t ps_r = pp.reader(&geometry_msgs_msg_dds__PoseStamped__desc, tr::kToolPoseTopic, tr::TopicKind::Telemetry);
  const dds_entity_t fw = pp.writer(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
  if (js_r < 0 || ps_r < 0 || fw < 0) {
    std::fprintf(stderr, "lieact_assoc: DDS entities refused (%s)\n", dds_strretcode(fw < 0 ? fw : js_r < 0 ? js_r : ps_r));
    return 3;
  }
  std::optional<Vec3<double>> first_pose, last_pose;
  std::uint64_t joint_msgs = 0;
  auto drain = [&]() {
    void* p[16] = {nullptr};
    dds_sample_info_t in[16];
    dds_return_t n = dds_take(js_r, p, in, 16, 16);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!in[k].valid_data) continue;
      const auto* m = static_cast<const sensor_msgs_msg_dds__JointState_*>(p[k]);
      if (m->position._length != static_cast<std::uint32_t>(kJoints)) continue;
      JointSample j;
      j.t = static_cast<TimeNs>(m->header.stamp.sec) * 1'000'000'000 + m->header.stamp.nanosec;
      for (int i = 0; i < kJoints; ++i) j.q(i) = m->position._buffer[i];
      layer.joints(j);
      ++joint_msgs;
    }
    if (n > 0) dds_return_loan(js_r, p, n);
    n = dds_take(ps_r, p, in, 16, 16);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!in[k].valid_data) continue;
      const auto* m = static_cast<const geometry_msgs_msg_dds__PoseStamped_*>(p[k]);
      last_pose = Vec3<double>(m->pose.position.x, m->pose.position.y, m->pose.position.z);
      if (!first_pose) first_pose = last_pose;
    }
    if (n > 0) dds_return_loan(ps_r, p, n);
  };
  // Feedback first: the layer's target starts at the arm's pose.
  const std::int64_t wait_end = tr::monotonic_ns() + 20'000'000'000;
  while (!layer.target() && tr::monotonic_ns() < wait_end) {
    drain();
    dds_sleepfor(DDS_MSECS(2));
  }
  if (!layer.target()) {
    std::fprintf(stderr, "lieact_assoc: no joint states on %s\n", tr::kJointStateTopic);
    return 4;
  }
  if (!tr::wait_matched_writer(fw, 1, 5'000'000'000)) {
    std::fprintf(stderr, "lieact_assoc: nobody reads %s\n", tr::kActivationTopic);
    return 4;
  }
  // Matching is not symmetric: the writer sees the reader before the reader has matched the
  // writer, and a volatile reader drops what arrives from a writer it does not know yet (found
  // by hil_assoc_dds under load: the first feature lost). Give discovery time to complete.
  for (int i = 0; i < 150; ++i) {
    drain();
    dds_sleepfor(DDS_MSECS(2));
  }
  std::optional<TimeNs> r0;
  for (const Record& r : records) {
    const TimeNs rt = r.kind == Record::Kind::Tick ? r.t
                      : r.kind == Record::Kind::Pixel ? r.pixel.t.begin
                      : r.kind == Record::Kind::TrackedPose ? r.pose.t.begin
                      : r.kind == Record::Kind::Intention ? r.intention.t.begin
                                                          : -1;
    if (rt >= 0 && !r0) r0 = rt;
  }
  if (!r0) return 0;
  const TimeNs shift = tr::monotonic_ns() + 50'000'000 - *r0;
  auto wait_until = [&](TimeNs t) {  // receiving feedback meanwhile
    while (tr::monotonic_ns() < t) {
      drain();
      dds_sleepfor(DDS_USECS(500));
    }
    drain();
  };
  auto moved = [shift](TimeSpan t) { return TimeSpan{t.begin + shift, t.end + shift}; };
  std::uint32_t seq = 0;
  for (const Record& r : records) {
    switch (r.kind) {
      case Record::Kind::Joints: break;
      case Record::Kind::Pixel: {
        PixelFeature f = r.pixel;
        f.t = moved(f.t);
        wait_until(f.t.end);
        layer.pixel(f);
        break;
      }
      case Record::Kind::TrackedPose: {
        PoseFeature f = r.pose;
        f.t = moved(f.t);
        wait_until(f.t.end);
        layer.pose(f);
        break;
      }
      case Record::Kind::Intention: {
        IntentionFeature f = r.intention;
        f.t = moved(f.t);
        wait_until(f.t.end);
        layer.intention(f);
        break;
      }
      case Record::Kind::Anti: layer.anti(r.anti); break;
      case Record::Kind::Tick: {
        wait_until(r.t + shift);
        if (auto o = layer.tick(tr::monotonic_ns())) {
          outs.push_back(*o);
          if (o->sent) {
            const lieact_msg_dds__Feature_ m = tr::to_msg(o->feature, 0x0601, ++seq);
            dds_write(fw, &m);
          }
        }
        break;
      }
    }
  }
  const std::int64_t end = tr::monotonic_ns() + static_cast<std::int64_t>(linger_s * 1e9);
  while (tr::monotonic_ns() < end) {
    drain();
    dds_sleepfor(DDS_MSECS(2));
  }
  std::printf("dds: joint_states %llu, features written %u\n", static_cast<unsigned long long>(joint_msgs), seq);
  if (first_pose && last_pose) {
    std::printf("dds: first_pose %.9f %.9f %.9f\n", (*first_pose)(0), (*first_pose)(1), (*first_pose)(2));
    std::printf("dds: final_pose %.9f %.9f %.9f\n", (*last_pose)(0), (*last_pose)(1), (*last_pose)(2));
    const Vec3<double> t = layer.target()->translation();
    std::printf("dds: target_in_force %.9f %.9f %.9f\n", t(0), t(1), t(2));
  }
  return 0;
}

}  // namespace lieact::association
