// lieact_bridge: DDS <-> a board's wire link (docs/transport.md "The bridge").
//   lieact_bridge --link <spec> [--domain <id>] [--secure <dir> <identity>] [--status-csv <file>]
//                 [--seconds <s>] [--heartbeat-ms <ms>]  --key <file> | --insecure-v1
// --key <file>: the board link is wire v2 (docs/wire.md): a handshake under the key of the
// file, every frame sealed, every status authenticated; --insecure-v1: the old v1 link, by
// name; exactly one of them (else a usage error, exit 2). Exit 1 when the controller refuses
// the handshake, 3 for an unusable key file or link (lieact_bridge --help).
// Link specs as lieact_stream (unix-listen:<path> for the Linux controller, unix:/pty:/udp:
// for the boards). Ends when the link closes, after --seconds, or on SIGINT / SIGTERM.
#include <lieact/host/cli.hpp>
#include <lieact/host/transport/bridge.hpp>
#ifdef LIEACT_HOST_V2
#include <lieact/host/secure_link.hpp>
#endif

#include <csignal>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace cli = lieact::host::cli;
  std::string link_spec, status_csv;
  cli::WireVersion wire;
  long long domain = 0, heartbeat_ms = 100;
  double seconds = 0;
  std::vector<std::string> secure_args;
  lieact::transport::BridgeOptions opt;
  cli::App app("lieact_bridge",
               "DDS <-> a board's wire link (docs/transport.md, \"The bridge\"): the clock-offset exchange, then every\n"
               "feature and command from DDS forwarded as a wire frame and every status frame published on DDS.\n"
               "Ends when the link closes, after --seconds, or on SIGINT / SIGTERM. The board link is wire v2 with\n"
               "--key, v1 only with --insecure-v1: exactly one of them.",
               {{0, "the link closed or the time was up"},
                {1, "the controller refused the wire v2 handshake (wrong key or key id, a v1 controller)"},
                {3, "an error reported in one line (a key file or link that cannot be used, DDS refused an entity)"}});
  app.add_option("--link", link_spec, "the board link, as lieact_stream: unix-listen:<path>, unix:<path>, pty:<path>, udp:...")
      ->required();
  app.add_option("--domain", domain, "the DDS domain")->capture_default_str()->transform(cli::dds_domain());
  app.add_option("--secure", secure_args, "DDS Security: the folder of the governance, permissions and certificates, and the identity")
      ->expected(2)
      ->type_name("<dir> <identity>");
  app.add_option("--status-csv", status_csv, "write every status frame to this CSV file");
  app.add_option("--seconds", seconds, "stop after this long, s (0: until the link closes)")
      ->capture_default_str()
      ->check(cli::real(0, 1e7));
  app.add_option("--heartbeat-ms", heartbeat_ms, "a heartbeat after this long without traffic, ms (the controller's deadman; 0: none)")
      ->capture_default_str()
      ->transform(cli::whole(0, 60'000));
  wire.add_to(app, "the old v1 board link");
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
#ifdef LIEACT_HOST_V2
  if (const auto rc = wire.check(app, true)) return *rc;
#else
  if (const auto rc = wire.check(app, false)) return *rc;
#endif
  opt.domain = static_cast<dds_domainid_t>(domain);
  opt.status_csv = status_csv;
  opt.seconds = seconds;
  opt.heartbeat_ns = heartbeat_ms * 1'000'000;
  if (!secure_args.empty()) opt.security = lieact::transport::security_from_dir(secure_args[0], secure_args[1]);
#ifdef LIEACT_HOST_V2
  lieact::host::SecureStart secure;
  int secure_failure = 0;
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
    if (!wire.key_file.empty()) {
      opt.on_session = [&](lieact::host::stream::StreamSession& session) {
        secure = lieact::host::start_secure_link(*link, session, wire.key_file, 5'000'000'000);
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
    if (secure_failure == 1) return cli::kExitFail;
#endif
    return lieact::host::kExitError;
  }
#ifdef LIEACT_HOST_V2
  if (secure.link) secure.link->print_counters(std::cerr);
#endif
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_bridge", [&] { return tool_main(argc, argv); });
}
