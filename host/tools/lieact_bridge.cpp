// lieact_bridge: DDS <-> a board's wire link (docs/transport.md "The bridge").
//   lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] [--status-csv <file>]
//                 [--seconds <s>] [--heartbeat-ms <ms>]  --key <file> | --insecure-v1
// --key <file>: the board link is wire v2 (docs/wire.md): a handshake under the key of the
// file, every frame sealed, every status authenticated; --insecure-v1: the old v1 link, by
// name; one of them is required (exit 64). Exit 1 when the controller refuses the handshake,
// 2 for an unusable key file or link.
// Link specs as lieact_stream (unix-listen:<path> for the Linux controller, unix:/pty:/udp:
// for the boards). Ends when the link closes, after --seconds, or on SIGINT / SIGTERM.
#include <lieact/host/tool_main.hpp>
#include <lieact/host/transport/bridge.hpp>
#ifdef LIEACT_HOST_V2
#include <lieact/host/secure_link.hpp>
#endif

#include <csignal>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

static int tool_main(int argc, char** argv) {
  std::string link_spec, key_file;
  bool insecure = false;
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
    else if (a == "--key" && i + 1 < argc) key_file = argv[++i];
    else if (a == "--insecure-v1") insecure = true;
    else {
      link_spec.clear();
      break;
    }
  }
  if (link_spec.empty() || key_file.empty() == !insecure) {
    std::fprintf(stderr, "usage: lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] "
                         "[--status-csv <file>] [--seconds <s>] [--heartbeat-ms <ms>] --key <file> | --insecure-v1\n");
    return 64;
  }
#ifdef LIEACT_HOST_V2
  lieact::host::SecureStart secure;
  int secure_failure = 0;
#else
  if (!key_file.empty()) {
    std::fprintf(stderr, "lieact_bridge: --key: this build has no wire v2 (mbedTLS not found)\n");
    return 64;
  }
#endif
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  opt.stop = &g_stop;
  try {
    std::fprintf(stderr, "lieact_bridge: waiting for the link %s (DDS domain %u)\n", link_spec.c_str(),
                 static_cast<unsigned>(opt.domain));
    std::unique_ptr<lieact::host::stream::Link> link = lieact::host::stream::open_link(link_spec);
#ifdef LIEACT_HOST_V2
    if (!key_file.empty()) {
      opt.on_session = [&](lieact::host::stream::StreamSession& session) {
        secure = lieact::host::start_secure_link(*link, session, key_file, 5'000'000'000);
        secure_failure = secure.failure;
        if (secure.failure != 0) throw std::runtime_error(secure.error);
        std::fprintf(stderr, "lieact_bridge: wire v2 session, key id 0x%08x\n", static_cast<unsigned>(secure.key_id));
      };
    }
#endif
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
#ifdef LIEACT_HOST_V2
    if (secure_failure == 1) return 1;
#endif
    return 2;
  }
#ifdef LIEACT_HOST_V2
  if (secure.link) secure.link->print_counters(std::cerr);
#endif
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_bridge", [&] { return tool_main(argc, argv); });
}
