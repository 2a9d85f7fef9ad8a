// lieact_stream: streams a scenario of wire frames to a controller and logs its status.
//
//   lieact_stream --link <spec> [--scenario <name|file>] [--rate <Hz>] [--csv <file>] [--print]
//                 [--sync <rounds>] [--linger-ms <ms>] [--seed <n>] [--heartbeat-ms <ms>]
//                 --key <file> [--attack] | --insecure-v1
//   lieact_stream --list
//
// <spec>: unix:<path> | unix-listen:<path> | tcp:<port> | tcp-listen:<port> | udp:<port> |
// pty:<path> | /dev/<tty> (loopback only; see host/include/lieact/host/stream/link.hpp).
// The clock-offset exchange runs first (--sync rounds, default 8) so features carry controller
// time; a heartbeat command goes out whenever nothing was sent for --heartbeat-ms (default 100,
// 0 = off), so the controller's command-link deadman stays quiet between steps. Exit status: 0
// when the link worked, the whole scenario was sent and the controller answered at least one
// clock request (or --sync 0); 1 otherwise (also when the controller closed the link before
// the scenario's end, or the link failed, or --key and the controller did not accept the
// handshake within 2 s), 2 on bad usage (also neither or both of --key and --insecure-v1), 3
// when the scenario file or the key file cannot be used (lieact_stream --help).
// --key <file>: wire v2 (docs/wire.md): a handshake under the key of the file, then every frame
// sealed and every status authenticated; --insecure-v1: the old unauthenticated v1 stream.
// --attack (with --key): before the scenario, a forged stop (tag bit flipped), a replayed
// heartbeat and a reordered pair of heartbeats, for the refusal tests (run-v2-refused.sh).
#include <lieact/host/cli.hpp>
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/host/stream/session.hpp>
#ifdef LIEACT_HOST_V2
#include <lieact/host/secure_link.hpp>
#endif

#include <signal.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>

static int tool_main(int argc, char** argv) {
  namespace ls = lieact::host::stream;
  namespace cli = lieact::host::cli;
  std::string link_spec;
  cli::WireVersion wire;
  bool attack = false;
  std::string scenario = "all";
  double rate = 100.0;
  ls::SessionOptions opt;
  opt.heartbeat = 100'000'000;
  // A controller that exits closes the stream: writes then fail with EPIPE (reported), instead
  // of killing this process silently.
  ::signal(SIGPIPE, SIG_IGN);
  double linger_ms = 300, heartbeat_ms = 100;
  bool list = false;
  cli::App app("lieact_stream",
               "Streams a scenario of wire frames to a controller and logs its status. The clock-offset exchange runs\n"
               "first (--sync rounds) so features carry controller time; a heartbeat goes out whenever nothing was sent\n"
               "for --heartbeat-ms. The link is wire v2 with --key (docs/wire.md: a handshake within 2 s, every frame\n"
               "sealed, every status authenticated), the old unauthenticated v1 only with --insecure-v1: exactly one.\n"
               "<spec>: unix:<path> | unix-listen:<path> | tcp:<port> | tcp-listen:<port> | udp:<port> | pty:<path> |\n"
               "/dev/<tty> (loopback only).",
               {{0, "the link worked, the whole scenario was sent and the controller answered a clock request (or --sync 0)"},
                {1, "otherwise: the link failed, the controller closed it before the scenario's end, did not answer the clock,\n"
                    "     or did not accept the wire v2 handshake"},
                {3, "an error reported in one line before the link (a scenario file or a key file that cannot be used)"}});
  app.add_option("--link", link_spec, "the link to the controller, <spec> below");
  app.add_option("--scenario", scenario, "a builtin scenario (--list) or a scenario file")->capture_default_str();
  app.add_option("--rate", rate, "the feature rate of the builtin scenarios, Hz")->capture_default_str()->check(cli::real(1e-3, 10000));
  app.add_option("--csv", opt.status_csv, "write every status frame to this CSV file");
  app.add_flag("--print", opt.print_status, "print each status line on stdout");
  app.add_option("--sync", opt.sync_rounds, "clock-offset requests before the scenario (0: none)")
      ->capture_default_str()
      ->transform(cli::whole(0, 1000));
  app.add_option("--linger-ms", linger_ms, "keep receiving this long after the last step, ms")
      ->capture_default_str()
      ->check(cli::real(0, 1e7));
  app.add_option("--seed", opt.seed, "seed of the garbage bytes of malformed steps")->capture_default_str()->transform(cli::whole(0));
  app.add_option("--heartbeat-ms", heartbeat_ms, "a heartbeat after this long without a frame sent, ms (0: none)")
      ->capture_default_str()
      ->check(cli::real(0, 1e6));
  wire.add_to(app, "the old unauthenticated v1 stream");
  app.add_flag("--attack", attack, "before the scenario: a forged stop, a replayed and a reordered heartbeat (refusal tests)")
      ->needs(wire.key);
  app.add_flag("--list", list, "print the builtin scenarios' names and exit");
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  if (list) {
    for (const auto& n : ls::builtin_scenario_names()) std::cout << n << "\n";
    return 0;
  }
  if (link_spec.empty()) return app.usage_error("--link is required");
#ifdef LIEACT_HOST_V2
  if (const auto rc = wire.check(app, true)) return *rc;
#else
  if (const auto rc = wire.check(app, false)) return *rc;
#endif
  opt.linger = static_cast<lieact::TimeNs>(linger_ms * 1e6);
  opt.heartbeat = static_cast<lieact::TimeNs>(heartbeat_ms * 1e6);

  // Before the link: a scenario that cannot be read is an error of its own (3).
  bool builtin = false;
  for (const auto& n : ls::builtin_scenario_names()) builtin = builtin || n == scenario;
  const ls::Scenario sc = builtin ? ls::builtin_scenario(scenario, rate) : ls::load_scenario_file(scenario);
  try {
    std::cout << "lieact_stream: scenario " << sc.name << " (" << sc.steps.size() << " steps, "
              << static_cast<double>(sc.duration()) * 1e-6 << " ms), seed " << opt.seed << "\n";
    auto link = ls::open_link(link_spec);
    ls::StreamSession session(*link, opt);
#ifdef LIEACT_HOST_V2
    lieact::host::SecureStart secure;
    if (!wire.key_file.empty()) {
      secure = lieact::host::start_secure_link(*link, session, wire.key_file, 2'000'000'000);
      if (secure.failure != 0) {
        std::cerr << "lieact_stream: " << secure.error << (secure.error.back() == '\n' ? "" : "\n");
        return secure.failure == 2 ? lieact::host::kExitError : cli::kExitFail;
      }
      std::cout << "lieact_stream: wire v2 session, key id " << secure.key_id << "\n";
    }
#endif
    int samples = 0;
    if (opt.sync_rounds > 0) {
      samples = session.sync_clock(opt.sync_rounds, opt.sync_timeout);
      std::cout << "lieact_stream: clock sync " << samples << "/" << opt.sync_rounds << " answered\n";
    }
#ifdef LIEACT_HOST_V2
    if (attack && secure.link) {
      // Before the scenario: a forged stop, a replayed heartbeat and a reordered pair; the
      // controller must refuse the forged, the second copy and the held-back frame.
      using T = lieact::host::SecureLink::Tamper;
      auto send = [&](T t, ls::StepKind k) {
        secure.link->tamper_next(t);
        ls::Step st;
        st.kind = k;
        session.send_step(st);
      };
      send(T::Forge, ls::StepKind::Stop);
      session.forget_pending_stop();  // its repeat would go sealed, and be honoured
      send(T::Replay, ls::StepKind::Heartbeat);
      send(T::Reorder, ls::StepKind::Heartbeat);
      send(T::None, ls::StepKind::Heartbeat);
      std::cout << "lieact_stream: attacks sent: forged 1, replayed 1, reordered 1\n";
    }
#endif
    session.run(sc);
    session.print_summary(std::cout);
#ifdef LIEACT_HOST_V2
    if (secure.link) secure.link->print_counters(std::cout);
#endif
    if (session.closed_early()) {
      std::cerr << "lieact_stream: the controller closed the link before the scenario's end\n";
      return 1;
    }
    return (opt.sync_rounds == 0 || samples > 0) ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "lieact_stream: " << e.what() << "\n";
    return 1;
  }
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_stream", [&] { return tool_main(argc, argv); });
}
