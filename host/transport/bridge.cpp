// DDS <-> wire link (include/lieact/host/transport/bridge.hpp).
#include <lieact/host/transport/bridge.hpp>

#include <lieact/host/stream/session.hpp>

#include <poll.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace lieact::transport {

namespace {

using Send = host::stream::StreamSession::HostSend;

/// What the bridge loop and the readers' listeners (Cyclone's receive threads) share: one mutex
/// serializes every use of the session, the direct inbox and the counts.
struct Shared {
  std::mutex lock;
  host::stream::StreamSession* session = nullptr;
  DirectInbox* inbox = nullptr;
  BridgeCounts c;
  std::int64_t last_item = 0;  ///< direct inbox: host time of the last item handed over
  std::string error;           ///< the first link failure inside a listener (the loop throws it)

  void count(Send r, std::uint64_t& sent) {
    if (r == Send::Sent) ++sent;
    else if (r == Send::Unsynced) ++c.unsynced;
    else ++c.invalid;
  }
  void count(DirectInbox::Result r, std::uint64_t& pushed) {
    last_item = monotonic_ns();
    if (r == DirectInbox::Result::Pushed) ++pushed;
    else if (r == DirectInbox::Result::Full) ++c.inbox_full;
    else ++c.invalid;
  }
  void feature(const lieact_msg_dds__Feature_& m) {
    if (inbox != nullptr) count(inbox->feature(from_msg(m), m.sent), c.forwarded);
    else count(session->send_feature_host_time(from_msg(m)), c.forwarded);
  }
  void command(const wire::Command<double>& cmd) {
    if (inbox != nullptr) count(inbox->command(cmd), c.commands);
    else count(session->send_command_host_time(cmd), c.commands);
  }
};

/// Takes every sample of `r` (lock held) and hands the valid ones to fn; a link failure is
/// kept for the loop, the loans are always returned.
template <class Msg, class Fn>
void take_all(dds_entity_t r, Shared& s, Fn&& fn) {
  for (;;) {
    void* ptr[64] = {nullptr};
    dds_sample_info_t info[64];
    const dds_return_t n = dds_take(r, ptr, info, 64, 64);
    if (n <= 0) return;
    for (dds_return_t k = 0; k < n; ++k) {
      if (!info[k].valid_data) continue;
      try {
        fn(*static_cast<const Msg*>(ptr[k]));
      } catch (const std::exception& e) {
        if (s.error.empty()) s.error = e.what();
      }
    }
    dds_return_loan(r, ptr, n);
    if (n < 64) return;
  }
}

void take_features(dds_entity_t r, Shared& s) {
  take_all<lieact_msg_dds__Feature_>(r, s, [&s](const lieact_msg_dds__Feature_& m) { s.feature(m); });
}
void take_commands(dds_entity_t r, Shared& s) {
  take_all<lieact_msg_dds__Command_>(r, s, [&s](const lieact_msg_dds__Command_& m) { s.command(from_msg(m)); });
}

void on_features(dds_entity_t r, void* arg) {
  auto& s = *static_cast<Shared*>(arg);
  const std::lock_guard<std::mutex> g(s.lock);
  take_features(r, s);
}
void on_commands(dds_entity_t r, void* arg) {
  auto& s = *static_cast<Shared*>(arg);
  const std::lock_guard<std::mutex> g(s.lock);
  take_commands(r, s);
}

/// Detaches the listeners before what they use goes away (dds_set_listener waits for a
/// callback in progress).
struct ListenerGuard {
  dds_entity_t a, b;
  ~ListenerGuard() {
    dds_set_listener(a, nullptr);
    dds_set_listener(b, nullptr);
  }
};

void listen(dds_entity_t r, dds_on_data_available_fn fn, Shared& s) {
  dds_listener_t* l = dds_create_listener(&s);
  dds_lset_data_available(l, fn);
  const dds_return_t rc = dds_set_listener(r, l);
  dds_delete_listener(l);
  if (rc != DDS_RETCODE_OK) throw std::runtime_error(std::string("bridge: listener refused: ") + dds_strretcode(rc));
}

}  // namespace

BridgeCounts run_bridge(host::stream::Link& link, const BridgeOptions& opt) {
  Participant pp(opt.domain, opt.security);
  const dds_entity_t st_w = pp.writer(&lieact_msg_dds__ControllerStatus__desc, kStatusTopic, TopicKind::Status);
  const dds_entity_t js_w = pp.writer(&sensor_msgs_msg_dds__JointState__desc, kJointStateTopic, TopicKind::Telemetry);
  const dds_entity_t ps_w = pp.writer(&geometry_msgs_msg_dds__PoseStamped__desc, kToolPoseTopic, TopicKind::Telemetry);
  const dds_entity_t tw_w = pp.writer(&geometry_msgs_msg_dds__TwistStamped__desc, kToolTwistTopic, TopicKind::Telemetry);
  for (const dds_entity_t e : {st_w, js_w, ps_w, tw_w})
    if (e < 0) throw std::runtime_error(std::string("bridge: DDS entity refused: ") + dds_strretcode(e));
  host::stream::SessionOptions so;
  so.status_csv = opt.status_csv;
  // A direct inbox gets its heartbeats from the loop below: the link then carries nothing the
  // controller's wire link would push into the inbox (its single producer is this bridge).
  so.heartbeat = opt.inbox != nullptr ? 0 : opt.heartbeat_ns;
  so.source_id = 0x0501;
  host::stream::StreamSession session(link, so);
  if (opt.on_session) opt.on_session(session);
  Shared sh;
  sh.session = &session;
  sh.inbox = opt.inbox;
  BridgeCounts& c = sh.c;
  {
    const std::lock_guard<std::mutex> g(sh.lock);
    c.clock_samples = session.sync_clock(8, 200'000'000);
  }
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
  // The readers only now, with the controller's clock known: a writer that waits for its
  // match (lieact_assoc, the benchmark) starts when the bridge can forward. From here on
  // features and commands are delivered in Cyclone's receive thread as they arrive; what came
  // before the listeners were set waits in the readers (keep all) and is taken once now.
  const dds_entity_t feat_r = pp.reader(&lieact_msg_dds__Feature__desc, kActivationTopic, TopicKind::Activation);
  const dds_entity_t cmd_r = pp.reader(&lieact_msg_dds__Command__desc, kCommandTopic, TopicKind::Command);
  for (const dds_entity_t e : {feat_r, cmd_r})
    if (e < 0) throw std::runtime_error(std::string("bridge: DDS entity refused: ") + dds_strretcode(e));
  const ListenerGuard guard{feat_r, cmd_r};
  listen(feat_r, on_features, sh);
  listen(cmd_r, on_commands, sh);
  {
    const std::lock_guard<std::mutex> g(sh.lock);
    take_features(feat_r, sh);
    take_commands(cmd_r, sh);
    sh.last_item = monotonic_ns();
  }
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
      const bool sent = opt.inbox != nullptr ? opt.inbox->command(stop) == DirectInbox::Result::Pushed
                                             : session.send_command_host_time(stop) == Send::Sent;
      if (sent) ++c.stops_sent;
    }
  };
  const std::int64_t start = monotonic_ns();
  const auto limit = static_cast<std::int64_t>(opt.seconds * 1e9);
  std::int64_t next_sync = start + 1'000'000'000;
  bool open = true;
  while (open && !(opt.stop != nullptr && opt.stop->load(std::memory_order_relaxed)) &&
         (limit <= 0 || monotonic_ns() - start < limit)) {
    // Wait for the controller's frames without the lock (the listeners never wait on the
    // loop), then handle them and the loop's own duties under it.
    pollfd pf{link.fd(), POLLIN, 0};
    static_cast<void>(::poll(&pf, 1, 10));
    const std::lock_guard<std::mutex> g(sh.lock);
    if (!sh.error.empty()) throw std::runtime_error("bridge: " + sh.error);
    watch(0, feat_r);
    watch(1, cmd_r);
    const std::int64_t now = monotonic_ns();
    if (now >= next_sync) {
      host::stream::Step st;
      st.kind = host::stream::StepKind::ClockSync;
      session.send_step(st);
      next_sync += 1'000'000'000;
    }
    if (opt.inbox != nullptr && opt.heartbeat_ns > 0 && now - sh.last_item >= opt.heartbeat_ns) {
      wire::Command<double> hb;
      hb.kind = wire::CommandKind::Heartbeat;
      hb.stamp = now;
      sh.last_item = now;
      static_cast<void>(opt.inbox->command(hb));
    }
    open = session.pump(0);
  }
  dds_set_listener(feat_r, nullptr);
  dds_set_listener(cmd_r, nullptr);
  const std::lock_guard<std::mutex> g(sh.lock);
  return c;
}

}  // namespace lieact::transport
