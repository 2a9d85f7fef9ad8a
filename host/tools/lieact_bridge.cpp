// lieact_bridge: DDS <-> a board's wire link (docs/transport.md "The bridge").
//   lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] [--status-csv <file>]
//                 [--seconds <s>] [--heartbeat-ms <ms>]
// Link specs as lieact_stream (unix-listen:<path> for the Linux controller, unix:/pty:/udp:
// for the boards). Ends when the link closes, after --seconds, or on SIGINT / SIGTERM.
#include <lieact/host/tool_main.hpp>
#include <lieact/host/transport/bridge.hpp>

#include <csignal>
#include <cstdio>
#include <string>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

static int tool_main(int argc, char** argv) {
  std::string link_spec;
  lieact::transport::BridgeOptions opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--link" && i + 1 < argc) link_spec = argv[++i];
    else if (a == "--domain" && i + 1 < argc) opt.domain = static_cast<dds_domainid_t>(std::stoul(argv[++i]));
    else if (a == "--secure" && i + 2 < argc) {
      const std::string dir = argv[++i];
      opt.security = lieact::transport::security_from_dir(dir, argv[++i]);
    } else if (a == "--status-csv" && i + 1 < argc) opt.status_csv = argv[++i];
    else if (a == "--seconds" && i + 1 < argc) opt.seconds = std::stod(argv[++i]);
    else if (a == "--heartbeat-ms" && i + 1 < argc) opt.heartbeat_ns = std::stoll(argv[++i]) * 1'000'000;
    else {
      link_spec.clear();
      break;
    }
  }
  if (link_spec.empty()) {
    std::fprintf(stderr, "usage: lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] "
                         "[--status-csv <file>] [--seconds <s>] [--heartbeat-ms <ms>]\n");
    return 64;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  opt.stop = &g_stop;
  try {
    std::fprintf(stderr, "lieact_bridge: waiting for the link %s (DDS domain %u)\n", link_spec.c_str(),
                 static_cast<unsigned>(opt.domain));
    std::unique_ptr<lieact::host::stream::Link> link = lieact::host::stream::open_link(link_spec);
    const lieact::transport::BridgeCounts c = lieact::transport::run_bridge(*link, opt);
    std::fprintf(stderr,
                 "lieact_bridge: clock samples %d, features forwarded %llu, commands %llu, unsynced %llu, "
                 "invalid %llu, publishers lost %llu, stops sent %llu, status published %llu\n",
                 c.clock_samples, static_cast<unsigned long long>(c.forwarded),
                 static_cast<unsigned long long>(c.commands), static_cast<unsigned long long>(c.unsynced),
                 static_cast<unsigned long long>(c.invalid),
                 static_cast<unsigned long long>(c.publishers_lost), static_cast<unsigned long long>(c.stops_sent),
                 static_cast<unsigned long long>(c.statuses));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lieact_bridge: %s\n", e.what());
    return 2;
  }
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_bridge", [&] { return tool_main(argc, argv); });
}
