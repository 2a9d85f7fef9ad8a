// DDS <-> wire link (include/lieact/host/transport/bridge.hpp).
#include <lieact/host/transport/bridge.hpp>

#include <lieact/host/stream/session.hpp>

#include <stdexcept>

namespace lieact::transport {

BridgeCounts run_bridge(host::stream::Link& link, const BridgeOptions& opt) {
  Participant pp(opt.domain, opt.security);
  const dds_entity_t feat_r = pp.reader(&lieact_msg_dds__Feature__desc, kActivationTopic, TopicKind::Activation);
  const dds_entity_t cmd_r = pp.reader(&lieact_msg_dds__Command__desc, kCommandTopic, TopicKind::Command);
  const dds_entity_t st_w = pp.writer(&lieact_msg_dds__ControllerStatus__desc, kStatusTopic, TopicKind::Status);
  const dds_entity_t js_w = pp.writer(&sensor_msgs_msg_dds__JointState__desc, kJointStateTopic, TopicKind::Telemetry);
  const dds_entity_t ps_w = pp.writer(&geometry_msgs_msg_dds__PoseStamped__desc, kToolPoseTopic, TopicKind::Telemetry);
  const dds_entity_t tw_w = pp.writer(&geometry_msgs_msg_dds__TwistStamped__desc, kToolTwistTopic, TopicKind::Telemetry);
  for (const dds_entity_t e : {feat_r, cmd_r, st_w, js_w, ps_w, tw_w})
    if (e < 0) throw std::runtime_error(std::string("bridge: DDS entity refused: ") + dds_strretcode(e));
  host::stream::SessionOptions so;
  so.status_csv = opt.status_csv;
  so.heartbeat = opt.heartbeat_ns;
  so.source_id = 0x0501;
  host::stream::StreamSession session(link, so);
  if (opt.on_session) opt.on_session(session);
  BridgeCounts c;
  c.clock_samples = session.sync_clock(8, 200'000'000);
  StatusMessages msgs;
  std::optional<wire::Status<double>> prev;
  session.on_status = [&](const wire::Status<double>& s, TimeNs host) {
    const bool twist = to_msgs(s, host, c.forwarded, msgs, prev ? &*prev : nullptr);
    dds_write(st_w, &msgs.status);
    dds_write(js_w, &msgs.joints);
    dds_write(ps_w, &msgs.pose);
    if (twist) dds_write(tw_w, &msgs.twist);
    prev = s;
    ++c.statuses;
  };
  using Send = host::stream::StreamSession::HostSend;
  auto count = [&c](Send r, std::uint64_t& sent) {
    if (r == Send::Sent) ++sent;
    else if (r == Send::Unsynced) ++c.unsynced;
    else ++c.invalid;
  };
  // Liveliness: once a writer of activation or commands was alive, losing all of them (lease
  // of 500 ms expired, or the writer left) sends a Stop: the arm must not go on towards
  // targets nobody stands behind any more (the bridge's own heartbeats would otherwise keep
  // the controller's deadman quiet).
  bool had_writer[2] = {false, false};
  auto watch = [&](int i, dds_entity_t r) {
    dds_liveliness_changed_status_t lv{};
    if (dds_get_liveliness_changed_status(r, &lv) != DDS_RETCODE_OK) return;
    if (lv.alive_count > 0) {
      had_writer[i] = true;
    } else if (had_writer[i]) {
      had_writer[i] = false;
      wire::Command<double> stop;
      stop.kind = wire::CommandKind::Stop;
      stop.stamp = monotonic_ns();
      ++c.publishers_lost;
      if (session.send_command_host_time(stop) == host::stream::StreamSession::HostSend::Sent) ++c.stops_sent;
    }
  };
  const std::int64_t start = monotonic_ns();
  const auto limit = static_cast<std::int64_t>(opt.seconds * 1e9);
  std::int64_t next_sync = start + 1'000'000'000;
  bool open = true;
  while (open && !(opt.stop != nullptr && opt.stop->load(std::memory_order_relaxed)) &&
         (limit <= 0 || monotonic_ns() - start < limit)) {
    void* ptr[64] = {nullptr};
    dds_sample_info_t info[64];
    dds_return_t n = dds_take(feat_r, ptr, info, 64, 64);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!info[k].valid_data) continue;
      count(session.send_feature_host_time(from_msg(*static_cast<lieact_msg_dds__Feature_*>(ptr[k]))), c.forwarded);
    }
    if (n > 0) dds_return_loan(feat_r, ptr, n);
    n = dds_take(cmd_r, ptr, info, 64, 64);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!info[k].valid_data) continue;
      count(session.send_command_host_time(from_msg(*static_cast<lieact_msg_dds__Command_*>(ptr[k]))), c.commands);
    }
    if (n > 0) dds_return_loan(cmd_r, ptr, n);
    watch(0, feat_r);
    watch(1, cmd_r);
    if (monotonic_ns() >= next_sync) {
      host::stream::Step st;
      st.kind = host::stream::StepKind::ClockSync;
      session.send_step(st);
      next_sync += 1'000'000'000;
    }
    open = session.pump(300'000);
  }
  return c;
}

}  // namespace lieact::transport
