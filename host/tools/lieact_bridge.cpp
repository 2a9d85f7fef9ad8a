// lieact_bridge: DDS <-> a board's wire link (docs/transport.md).
//   lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] [--status-csv <file>]
//                 [--seconds <s>] [--heartbeat-ms <ms>]
// Link specs as lieact_stream (unix-listen:<path> for the Linux controller, unix:/pty:/udp:
// for the boards). Features on rt/lieact/activation and commands on rt/lieact/command (stamped
// in host CLOCK_MONOTONIC) go to the link in controller time through the clock-offset
// exchange (re-synced every second); every status frame goes out on rt/lieact/status,
// rt/lieact/joint_states and rt/lieact/tool_pose. Ends when the link closes or after --seconds.
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact/host/transport/dds.hpp>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

using namespace lieact;
namespace tr = lieact::transport;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

int main(int argc, char** argv) {
  std::string link_spec, status_csv;
  dds_domainid_t domain = 0;
  std::optional<tr::Security> sec;
  double seconds = 0;
  long heartbeat_ms = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--link" && i + 1 < argc) link_spec = argv[++i];
    else if (a == "--domain" && i + 1 < argc) domain = static_cast<dds_domainid_t>(std::stoul(argv[++i]));
    else if (a == "--secure" && i + 2 < argc) {
      const std::string dir = argv[++i];
      sec = tr::security_from_dir(dir, argv[++i]);
    } else if (a == "--status-csv" && i + 1 < argc) status_csv = argv[++i];
    else if (a == "--seconds" && i + 1 < argc) seconds = std::stod(argv[++i]);
    else if (a == "--heartbeat-ms" && i + 1 < argc) heartbeat_ms = std::stol(argv[++i]);
    else {
      std::fprintf(stderr, "usage: lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] "
                           "[--status-csv <file>] [--seconds <s>] [--heartbeat-ms <ms>]\n");
      return 64;
    }
  }
  if (link_spec.empty()) {
    std::fprintf(stderr, "lieact_bridge: --link is required\n");
    return 64;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    tr::Participant pp(domain, sec);
    const dds_entity_t feat_r = pp.reader(&lieact_msg_dds__Feature__desc, tr::kActivationTopic, tr::TopicKind::Activation);
    const dds_entity_t cmd_r = pp.reader(&lieact_msg_dds__Command__desc, tr::kCommandTopic, tr::TopicKind::Command);
    const dds_entity_t st_w =
        pp.writer(&lieact_msg_dds__ControllerStatus__desc, tr::kStatusTopic, tr::TopicKind::Status);
    const dds_entity_t js_w =
        pp.writer(&sensor_msgs_msg_dds__JointState__desc, tr::kJointStateTopic, tr::TopicKind::Telemetry);
    const dds_entity_t ps_w =
        pp.writer(&geometry_msgs_msg_dds__PoseStamped__desc, tr::kToolPoseTopic, tr::TopicKind::Telemetry);
    if (feat_r < 0 || cmd_r < 0 || st_w < 0 || js_w < 0 || ps_w < 0) {
      std::fprintf(stderr, "lieact_bridge: DDS entities refused (%s)\n",
                   dds_strretcode(feat_r < 0 ? feat_r : cmd_r < 0 ? cmd_r : st_w < 0 ? st_w : js_w < 0 ? js_w : ps_w));
      return 3;
    }
    std::fprintf(stderr, "lieact_bridge: DDS domain %u ready, waiting for the link %s\n", static_cast<unsigned>(domain),
                 link_spec.c_str());
    std::unique_ptr<host::stream::Link> link = host::stream::open_link(link_spec);
    host::stream::SessionOptions so;
    so.status_csv = status_csv;
    so.heartbeat = heartbeat_ms * 1'000'000;
    so.source_id = 0x0501;
    host::stream::StreamSession session(*link, so);
    const int samples = session.sync_clock(8, 200'000'000);
    std::fprintf(stderr, "lieact_bridge: clock offset from %d samples\n", samples);
    std::uint64_t forwarded = 0, commands = 0, unsynced = 0, statuses = 0;
    tr::StatusMessages msgs;
    session.on_status = [&](const wire::Status<double>& s, TimeNs host) {
      tr::to_msgs(s, host, forwarded, msgs);
      dds_write(st_w, &msgs.status);
      dds_write(js_w, &msgs.joints);
      dds_write(ps_w, &msgs.pose);
      ++statuses;
    };
    const std::int64_t start = tr::monotonic_ns();
    std::int64_t next_sync = start + 1'000'000'000;
    bool open = true;
    while (open && g_stop == 0 && (seconds <= 0 || tr::monotonic_ns() - start < static_cast<std::int64_t>(seconds * 1e9))) {
      void* ptr[64] = {nullptr};
      dds_sample_info_t info[64];
      dds_return_t n = dds_take(feat_r, ptr, info, 64, 64);
      for (dds_return_t k = 0; k < n; ++k) {
        if (!info[k].valid_data) continue;
        if (session.send_feature_host_time(tr::from_msg(*static_cast<lieact_msg_dds__Feature_*>(ptr[k])))) ++forwarded;
        else ++unsynced;
      }
      if (n > 0) dds_return_loan(feat_r, ptr, n);
      void* cptr[16] = {nullptr};
      dds_sample_info_t cinfo[16];
      n = dds_take(cmd_r, cptr, cinfo, 16, 16);
      for (dds_return_t k = 0; k < n; ++k) {
        if (!cinfo[k].valid_data) continue;
        if (session.send_command_host_time(tr::from_msg(*static_cast<lieact_msg_dds__Command_*>(cptr[k])))) ++commands;
        else ++unsynced;
      }
      if (n > 0) dds_return_loan(cmd_r, cptr, n);
      if (tr::monotonic_ns() >= next_sync) {
        host::stream::Step st;
        st.kind = host::stream::StepKind::ClockSync;
        session.send_step(st);
        next_sync += 1'000'000'000;
      }
      open = session.pump(300'000);
    }
    std::fprintf(stderr, "lieact_bridge: features forwarded %llu, commands %llu, unsynced %llu, status published %llu\n",
                 static_cast<unsigned long long>(forwarded), static_cast<unsigned long long>(commands),
                 static_cast<unsigned long long>(unsynced), static_cast<unsigned long long>(statuses));
    session.print_summary(std::cerr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lieact_bridge: %s\n", e.what());
    return 2;
  }
  return 0;
}
