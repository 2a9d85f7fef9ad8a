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
// handshake within 2 s), 2 on bad usage (also neither --key nor --insecure-v1).
// --key <file>: wire v2 (docs/wire.md): a handshake under the key of the file, then every frame
// sealed and every status authenticated; --insecure-v1: the old unauthenticated v1 stream.
// --attack (with --key): before the scenario, a forged stop (tag bit flipped), a replayed
// heartbeat and a reordered pair of heartbeats, for the refusal tests (run-v2-refused.sh).
#include <lieact/host/tool_main.hpp>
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

namespace {

int usage(const char* msg) {
  if (msg != nullptr) std::cerr << "lieact_stream: " << msg << "\n";
  std::cerr << "usage: lieact_stream --link <spec> [--scenario <name|file>] [--rate <Hz>] [--csv <file>] [--print]\n"
               "                     [--sync <rounds>] [--linger-ms <ms>] [--seed <n>] [--heartbeat-ms <ms>]\n"
               "                     --key <file> [--attack] | --insecure-v1\n"
               "       lieact_stream --list\n";
  return 2;
}

/// A whole-token number of an option, or an error naming the option and the value.
double number_arg(const std::string& opt, const std::string& v, double lo, double hi) {
  const std::optional<double> x = lieact::host::stream::parse_number(v);
  if (!x || *x < lo || *x > hi)
    throw std::runtime_error("bad value '" + v + "' for " + opt + " (a number in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "])");
  return *x;
}

std::uint64_t unsigned_arg(const std::string& opt, const std::string& v) {
  const std::optional<std::uint64_t> x = lieact::host::stream::parse_unsigned(v);
  if (!x) throw std::runtime_error("bad value '" + v + "' for " + opt + " (an unsigned integer)");
  return *x;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace ls = lieact::host::stream;
  std::string link_spec;
  std::string key_file;
  bool insecure = false;
  bool attack = false;
  std::string scenario = "all";
  double rate = 100.0;
  ls::SessionOptions opt;
  opt.heartbeat = 100'000'000;
  // A controller that exits closes the stream: writes then fail with EPIPE (reported), instead
  // of killing this process silently.
  ::signal(SIGPIPE, SIG_IGN);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--link") link_spec = value();
      else if (a == "--scenario") scenario = value();
      else if (a == "--rate") rate = number_arg(a, value(), 1e-3, 10000.0);
      else if (a == "--csv") opt.status_csv = value();
      else if (a == "--print") opt.print_status = true;
      else if (a == "--sync") opt.sync_rounds = static_cast<int>(number_arg(a, value(), 0, 1000));
      else if (a == "--linger-ms") opt.linger = static_cast<lieact::TimeNs>(number_arg(a, value(), 0, 1e7) * 1e6);
      else if (a == "--heartbeat-ms") opt.heartbeat = static_cast<lieact::TimeNs>(number_arg(a, value(), 0, 1e6) * 1e6);
      else if (a == "--seed") opt.seed = unsigned_arg(a, value());
      else if (a == "--key") key_file = value();
      else if (a == "--insecure-v1") insecure = true;
      else if (a == "--attack") attack = true;
      else if (a == "--list") {
        for (const auto& n : ls::builtin_scenario_names()) std::cout << n << "\n";
        return 0;
      } else if (a == "--help" || a == "-h") {
        return usage(nullptr);
      } else {
        return usage(("unknown argument " + a).c_str());
      }
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  if (link_spec.empty()) return usage("--link is required");
  if (key_file.empty() == !insecure)
    return usage("give --key <file> (wire v2) or --insecure-v1 (unauthenticated v1), one of them");
#ifndef LIEACT_HOST_V2
  if (!key_file.empty()) return usage("--key: this build has no wire v2 (mbedTLS not found)");
#endif
  if (attack && key_file.empty()) return usage("--attack needs --key (it tampers with sealed frames)");

  try {
    bool builtin = false;
    for (const auto& n : ls::builtin_scenario_names()) builtin = builtin || n == scenario;
    const ls::Scenario sc = builtin ? ls::builtin_scenario(scenario, rate) : ls::load_scenario_file(scenario);
    std::cout << "lieact_stream: scenario " << sc.name << " (" << sc.steps.size() << " steps, "
              << static_cast<double>(sc.duration()) * 1e-6 << " ms), seed " << opt.seed << "\n";
    auto link = ls::open_link(link_spec);
    ls::StreamSession session(*link, opt);
#ifdef LIEACT_HOST_V2
    lieact::host::SecureStart secure;
    if (!key_file.empty()) {
      secure = lieact::host::start_secure_link(*link, session, key_file, 2'000'000'000);
      if (secure.failure != 0) {
        std::cerr << "lieact_stream: " << secure.error << (secure.error.back() == '\n' ? "" : "\n");
        return secure.failure;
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
