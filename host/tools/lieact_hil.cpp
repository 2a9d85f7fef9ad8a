// lieact_hil: the hardware-in-the-loop run. Starts the controller firmware (the Cortex-M4F
// image under QEMU with UART0 on a unix socket, or the Linux controller process), streams a
// scripted activation scenario to it in controller time, reads its status stream, and checks:
//   - the arm follows the moving target (lag while moving, error after settling);
//   - no joint position / velocity limit is exceeded in the measured status, and the
//     controller's own monitor reports commanded velocity, acceleration and jerk within limits;
//   - every malformed frame and every rejected feature is counted with its reason;
//   - a stop command stops the arm (reaction time, time to rest, no motion until reset) and a
//     reset resumes.
// Writes a Markdown report with figures (CSV + matplotlib SVG) when --report is given. Exit 0 when every check passed.
//
//   lieact_hil --board m4f --qemu-run <qemu-run.sh> --image <lieact_controller.elf> [opts]
//   lieact_hil --board linux --controller <lieact_controller> [opts]
//   opts (every option with its unit and default: lieact_hil --help): --report <dir>, --seed,
//   --speed, --controller-arg <word> (repeatable), --pace controller|host (controller: the
//   scenario advances with the controller's own time, read from the status stream's stamps, so
//   a loaded host that delays the stream delays the scenario with it), --m4f-clock
//   idle|instructions (docs/hil.md, "Under load"), --period-us (--board m4f: the image's
//   period_us=; the run is 32 s of controller time at any period).
//   link: --key <file> (wire v2, docs/wire.md: the Linux controller gets the same --key, the
//         host end is a SecureLink; the M4F image gets key=<file> and boot=<file>.boot, its
//         persistent boot counter beside the key) or --insecure-v1 (the unauthenticated v1
//         stream); one of them is required.
// Exit status: 0 every check passed; 1 a check failed; 2 usage error; 3 an error reported in
// one line (no controller, no connection, no sync; the link lost or the controller reset during
// the scenario: the checks and the report cover what was received).
#include <lieact/host/child_process.hpp>
#include <lieact/host/cli.hpp>
#include <lieact/host/report.hpp>
#include <lieact/host/tool_main.hpp>
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact/kinematics/models/rv6s.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#ifdef LIEACT_HOST_V2
#include <lieact/host/secure_link.hpp>
#endif
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <exception>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace {

using lieact::TimeNs;
namespace st = lieact::host::stream;
namespace rep = lieact::host;

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kS = 1'000'000'000;

struct Options {
  std::string board = "linux";
  std::string qemu_run, image, controller, report_dir;
  std::vector<std::string> controller_args;
  std::uint64_t seed = 20261213;
  double speed = 0.05;
  bool pace_host = false;  ///< --pace host: the scenario in host real time
  bool clock_instructions = false;  ///< --m4f-clock instructions (docs/hil.md, "Under load")
  int icount_shift = 0;             ///< --icount-shift: 2^shift ns of board time per instruction (idle 3, instructions 0)
  std::uint32_t idle_spin = 200;    ///< --idle-spin: the image's delay-loop idle under the instruction clock
  bool udp = false;                 ///< --link udp (--board m4f): the wire stream over the LAN9118 (docs/hil.md, "The UDP link")
  std::uint64_t period_us = 7110;  ///< --period-us (--board m4f): the image's control period
  std::string key_file;    ///< --key: wire v2
  bool insecure = false;   ///< --insecure-v1
};

/// The temporary directory of the UART socket: removed on every exit path (die() included).
std::string g_tmp_dir;
std::string g_sock_path;
void remove_tmp() {
  if (!g_sock_path.empty()) ::unlink(g_sock_path.c_str());
  if (!g_tmp_dir.empty()) ::rmdir(g_tmp_dir.c_str());
  g_sock_path.clear();
  g_tmp_dir.clear();
}

/// An error after the command line (no controller, no connection, no sync): one line, status 3.
[[noreturn]] void die(const std::string& m) {
  std::cerr << "lieact_hil: " << m << "\n";
  remove_tmp();
  std::exit(lieact::host::kExitError);
}

namespace cli = lieact::host::cli;

/// A UDP port on 127.0.0.1 free a moment ago (QEMU binds it for the host forward).
int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0)
    die("no free UDP port on 127.0.0.1");
  ::close(fd);
  return ntohs(a.sin_port);
}

/// The command line (cli.hpp on CLI11): empty to go on, else the exit status (2: usage).
std::optional<int> parse(int argc, char** argv, Options& o) {
  long long seed = static_cast<long long>(o.seed), period_us = static_cast<long long>(o.period_us);
  std::string pace = "controller", clock = "idle", link = "uart";
  long long icount_shift = 0, idle_spin = 200;
  cli::App app("lieact_hil",
               "The hardware-in-the-loop run: starts the controller (the M4F image under QEMU with UART0 on a\n"
               "unix socket, or the Linux controller process), streams the scripted activation scenario to it\n"
               "in controller time, reads its status stream and checks tracking, limits, rejections, the stop\n"
               "and the reset (docs/hil.md). Writes a Markdown report with figures with --report.",
               {{0, "every check passed"},
                {1, "a check failed"},
                {3, "an error reported in one line: no controller, no connection or sync, the link lost or the "
                    "controller reset during the scenario (the checks and the report cover what was received)"}});
  app.add_option("--board", o.board, "the controller: m4f (QEMU) or linux (a process)")
      ->capture_default_str()
      ->check(cli::one_of({"m4f", "linux"}));
  CLI::Option* qemu = app.add_option("--qemu-run", o.qemu_run, "the QEMU runner script (--board m4f)");
  CLI::Option* image = app.add_option("--image", o.image, "the controller image (--board m4f)");
  CLI::Option* ctl = app.add_option("--controller", o.controller, "the lieact_controller program (--board linux)");
  app.add_option("--controller-arg", o.controller_args, "a word passed on to the Linux controller (repeatable)")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--report", o.report_dir, "the report folder (hil.md, CSV, figures)");
  app.add_option("--seed", seed, "seed of the scenario's noise")->capture_default_str()->transform(cli::whole(0));
  app.add_option("--speed", o.speed, "the target's speed, m/s")->capture_default_str()->check(cli::real(1e-6, 0.3));
  app.add_option("--pace", pace, "the scenario's clock: the controller's time or host real time")
      ->capture_default_str()
      ->check(cli::one_of({"controller", "host"}));
  app.add_option("--m4f-clock", clock,
                 "the emulated board's clock under controller pacing: -icount shift=3 with WFI, or shift=0,sleep=off "
                 "with a delay-loop idle (docs/hil.md, \"Under load\")")
      ->capture_default_str()
      ->check(cli::one_of({"idle", "instructions"}));
  CLI::Option* shift = app.add_option("--icount-shift", icount_shift,
                                      "-icount shift=<n> of the board (2^n ns of board time per instruction; default 3 with "
                                      "--m4f-clock idle, 0 with instructions)")
                           ->transform(cli::whole(0, 10));
  app.add_option("--idle-spin", idle_spin, "--m4f-clock instructions: the image's idle delay loop, iterations (idle_spin=)")
      ->capture_default_str()
      ->transform(cli::whole(1, 100'000));
  CLI::Option* link_opt = app.add_option("--link", link,
                                         "--board m4f: the wire stream over UART0, or over UDP through the emulated LAN9118 "
                                         "(QEMU user-mode network, a host forward on 127.0.0.1; docs/hil.md, \"The UDP link\")")
                              ->capture_default_str()
                              ->check(cli::one_of({"uart", "udp"}));
  CLI::Option* period = app.add_option("--period-us", period_us, "the image's control period, us (--board m4f)")
                            ->capture_default_str()
                            ->transform(cli::whole(500, 20'000));
  cli::WireVersion wire;
  wire.add_to(app, "the unauthenticated v1 stream");
#ifdef LIEACT_HOST_V2
  constexpr bool kV2 = true;
#else
  constexpr bool kV2 = false;
#endif
  if (const auto rc = app.parse_args(argc, argv)) return rc;
  if (const auto rc = wire.check(app, kV2)) return rc;
  o.key_file = wire.key_file;
  o.insecure = wire.insecure_v1;
  o.seed = static_cast<std::uint64_t>(seed);
  o.period_us = static_cast<std::uint64_t>(period_us);
  o.pace_host = pace == "host";
  o.clock_instructions = clock == "instructions";
  o.icount_shift = shift->count() != 0 ? static_cast<int>(icount_shift) : o.clock_instructions ? 0 : 3;
  o.idle_spin = static_cast<std::uint32_t>(idle_spin);
  o.udp = link == "udp";
  if (o.board != "m4f" && link_opt->count() != 0) return app.usage_error("--link is for --board m4f");
  if (o.pace_host && shift->count() != 0) return app.usage_error("--icount-shift is for --pace controller (the board on host time has none)");
  if (o.board == "m4f" && (qemu->count() == 0 || image->count() == 0)) return app.usage_error("--board m4f needs --qemu-run and --image");
  if (o.board == "linux" && ctl->count() == 0) return app.usage_error("--board linux needs --controller");
  if (o.board != "m4f" && period->count() != 0) return app.usage_error("--period-us is for --board m4f");
  // A missing file is one line here, not a controller that never answers the handshake.
  for (const auto& [opt, f] : {std::pair<const char*, const std::string*>{"--image", &o.image}, {"--qemu-run", &o.qemu_run},
                               {"--controller", &o.controller}, {"--key", &o.key_file}})
    if (!f->empty() && ::access(f->c_str(), R_OK) != 0) return app.usage_error(std::string(opt) + " " + *f + ": " + std::strerror(errno));
  return std::nullopt;
}

/// The controller process: started with its stdout on a pipe that a thread collects.

struct StatusRow {
  TimeNs host = 0;
  std::uint32_t seq = 0;  ///< the status frame's sequence number (one per status_every cycles)
  lieact::wire::Status<double> s;
  Eigen::Vector3d tool;  ///< tool origin from the measured joints (host FK)
  Eigen::Matrix3d rot;
};

struct SentTarget {
  TimeNs ctrl = 0;  ///< controller time stamp (end of the feature's span)
  Eigen::Vector3d p;
  std::string phase;
  std::uint32_t seq = 0;  ///< its frame's sequence (its arrival shows in a status's last_sequence)
};

struct Check {
  std::string name;
  double value = 0;
  double limit = 0;
  std::string unit;
  bool pass = false;
  std::string note;
};

/// The report line "key: value" of the controller, or fallback.
double report_value(const std::string& out, const std::string& key, double fallback = -1) {
  const std::string k = key + ": ";
  const auto at = out.find(k);
  if (at == std::string::npos) return fallback;
  return std::strtod(out.c_str() + at + k.size(), nullptr);
}

std::string phase_at(double t) {
  if (t < 0.5) return "hold";
  if (t < 2.5) return "move -x";
  if (t < 3.5) return "jump +y, move -x";
  if (t < 5.5) return "reverse +x";
  if (t < 7.0) return "settle";
  if (t < 7.5) return "rejections";
  if (t < 8.0) return "move +z";
  if (t < 9.0) return "stop";
  if (t < 9.2) return "reset";
  return "return";
}

}  // namespace

int run(int argc, char** argv) {
  Options o;
  if (const auto rc = parse(argc, argv, o)) return *rc;
  std::printf("lieact_hil: board %s, seed %llu, target speed %.3f m/s, paced by %s time\n", o.board.c_str(),
              static_cast<unsigned long long>(o.seed), o.speed, o.pace_host ? "host" : "controller");
  ::signal(SIGPIPE, SIG_IGN);

  char dir_tmpl[] = "/tmp/lieact-hil-XXXXXX";
  if (::mkdtemp(dir_tmpl) == nullptr) die("mkdtemp");
  g_tmp_dir = dir_tmpl;
  const std::string sock_path = std::string(dir_tmpl) + "/uart.sock";
  g_sock_path = sock_path;
  const int lfd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, sock_path.c_str(), sizeof a.sun_path - 1);
  if (lfd < 0 || ::bind(lfd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(lfd, 1) != 0)
    die("cannot listen on " + sock_path);

  // Scenario length: ~17 s of controller time after the sync (11.5 s tracking, stop, reset;
  // then three floods, each waiting for Stopped / Idle); the controller runs a little longer
  // (32 s of its own time: the M4F flow control waits for a clear link) and then exits.
  const double period_s = static_cast<double>(o.period_us) * 1e-6;
  const int cycles = static_cast<int>(32.0 / period_s);
  std::vector<std::string> args, env;
  int udp_port = 0;
  if (o.board == "m4f") {
    args = {o.qemu_run, "mps2-an386", o.image, "cycles=" + std::to_string(cycles)};
    if (o.period_us != 7110) args.push_back("period_us=" + std::to_string(o.period_us));
    // Wire v2: the image reads the key file and its boot counter (beside the key) over
    // semihosting at boot (docs/wire.md, "Wire v2 on the M4F image").
    if (o.insecure) args.push_back("insecure-v1");
    else
      args.insert(args.end(), {"key=" + std::filesystem::absolute(o.key_file).string(),
                               "boot=" + std::filesystem::absolute(o.key_file).string() + ".boot"});
    if (o.udp) {
      // The board at 10.0.2.15 on QEMU's user-mode network (slirp), its UDP port forwarded
      // from 127.0.0.1:<udp_port> only (nothing listens elsewhere). restrict=on would drop the
      // board's replies to the forward's peer (10.0.2.2) too, so it stays off: the image only
      // ever sends to the sender of the datagrams it received. UART0 stays unattached.
      udp_port = free_udp_port();
      args.push_back("link=udp");
      env = {"LIEACT_QEMU_NIC=user,model=lan9118,net=10.0.2.0/24,ipv6=off,hostfwd=udp:127.0.0.1:" +
                 std::to_string(udp_port) + "-10.0.2.15:5700",
             "LIEACT_QEMU_TIMEOUT=1200"};
    } else {
      env = {"LIEACT_QEMU_UART=unix:" + sock_path, "LIEACT_QEMU_TIMEOUT=1200"};
    }
    // Paced by controller time, the emulated board keeps its own time (docs/hil.md, "Under
    // load"). --m4f-clock idle (default): -icount shift=3 (8 ns per instruction; --icount-shift) and WFI; the
    // idle guest's clock follows host time (QEMU warps it by the host time slept). --m4f-clock
    // instructions: -icount shift=0,sleep=off and the image idles in a delay loop instead of
    // WFI (idle_spin=), so its clock advances only by the instructions QEMU executes (1 ns
    // each): a starved emulator slows the board's time instead of letting it run on while the
    // main loop, which moves one UART byte per iteration, falls behind. The real-time run
    // (--pace host) keeps QEMU on the host clock and WFI.
    if (!o.pace_host && o.clock_instructions) {
      env.push_back("LIEACT_QEMU_ICOUNT=" + std::to_string(o.icount_shift) + ",sleep=off");
      args.push_back("idle_spin=" + std::to_string(o.idle_spin));
    } else if (!o.pace_host) {
      env.push_back("LIEACT_QEMU_ICOUNT=" + std::to_string(o.icount_shift));
    }
  } else {
    args = {o.controller, "--link", "unix:" + sock_path, "cycles=" + std::to_string(cycles)};
    args.insert(args.end(), o.controller_args.begin(), o.controller_args.end());
    if (o.insecure) args.push_back("--insecure-v1");
    else args.insert(args.end(), {"--key", o.key_file});
  }
  std::optional<lieact::host::ChildProcess> child;
  // A link that fails outside the scenario (the controller exited or reset the connection
  // during the clock sync or the final drain) leaves run() by an exception: the controller's
  // output is shown before the child goes (guarded_main then prints the one line, exit 3).
  struct OutputOnError {
    std::optional<lieact::host::ChildProcess>& c;
    int uncaught = std::uncaught_exceptions();
    ~OutputOnError() {
      if (!c || std::uncaught_exceptions() <= uncaught) return;
      try {
        static_cast<void>(c->wait(5 * kS));
        std::cerr << c->output();
      } catch (...) {  // nothing more to show; the exception in flight says what ended the run
      }
    }
  } output_on_error{child};
  try {
    child.emplace(args, env);
  } catch (const std::exception& e) {
    die(e.what());
  }

  int cfd = -1;
  if (o.udp) {
    // No connection to wait for: the image says when its socket is open (its lwIP answers
    // from then on); the board learns its peer from the first datagram.
    ::close(lfd);
    remove_tmp();
    const TimeNs ready_by = st::host_now() + (o.clock_instructions ? 200 : 20) * kS;
    while (child->output().find("controller: ready") == std::string::npos) {
      if (child->exited() || st::host_now() > ready_by) {
        std::cerr << child->output();
        die("the controller image did not say ready (link=udp)");
      }
      ::usleep(20'000);
    }
    cfd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(udp_port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (cfd < 0 || ::connect(cfd, reinterpret_cast<const sockaddr*>(&to), sizeof to) != 0)
      die("cannot reach 127.0.0.1:" + std::to_string(udp_port));
    std::printf("lieact_hil: link udp 127.0.0.1:%d -> board 10.0.2.15:5700 (QEMU user-mode network)\n", udp_port);
  } else {
    pollfd pf{lfd, POLLIN, 0};
    if (::poll(&pf, 1, 20000) != 1) {
      std::cerr << child->output();
      die("the controller did not connect to " + sock_path);
    }
    cfd = ::accept4(lfd, nullptr, nullptr, SOCK_CLOEXEC);
    if (cfd < 0) die("accept");
    ::close(lfd);
    remove_tmp();
  }

  st::Link link(cfd, false, "hil:" + o.board + (o.udp ? ":udp" : ""), o.udp);
  st::SessionOptions so;
  so.seed = o.seed;
  if (!o.report_dir.empty()) {  // every status and every frame sent, for a failed run's story
    std::filesystem::create_directories(o.report_dir);
    so.status_csv = o.report_dir + "/hil_status.csv";
    so.sent_csv = o.report_dir + "/hil_sent.csv";
  }
  so.heartbeat = 100 * kMs;  // the controller's deadman is 500 ms
  // Once the scenario runs paced by controller time, the M4F's stamps come from the same clock.
  std::function<std::optional<TimeNs>()> status_clock;
  so.controller_clock = [&status_clock]() -> std::optional<TimeNs> {
    if (status_clock) return status_clock();
    return std::nullopt;
  };
  st::StreamSession session(link, so);
  const bool v2 = !o.key_file.empty();
#ifdef LIEACT_HOST_V2
  lieact::host::SecureStart secure;
  if (v2) {
    secure = lieact::host::start_secure_link(link, session, o.key_file, (o.clock_instructions ? 50 : 5) * kS);
    if (secure.failure == 2) die(secure.error);
    if (secure.failure != 0) {
      std::cerr << secure.error;
      if (child->exited()) {
        std::cerr << child->output();
        die("wire v2: the controller exited before the handshake (status " + std::to_string(child->wait(0)) + ")");
      }
      die("wire v2: the controller did not accept the handshake");
    }
    std::printf("lieact_hil: wire v2 session, key id %u\n", static_cast<unsigned>(secure.key_id));
  }
#endif

  // A UDP link never closes: the controller's exit ends it (as a closed stream does).
  auto pump = [&](TimeNs timeout) { return session.pump(timeout) && !(o.udp && child->exited()); };
  const auto model = lieact::models::rv6s<double>();
  std::vector<StatusRow> rows;
  session.on_status = [&](const lieact::wire::Status<double>& s, TimeNs host) {
    StatusRow r;
    r.host = host;
    r.seq = session.last_status_sequence();
    r.s = s;
    Eigen::Matrix<double, 6, 1> q;
    for (int i = 0; i < 6; ++i) q(i) = s.q[static_cast<std::size_t>(i)];
    const auto tool = model.chain.forward_tool(q);
    r.tool = tool.translation();
    r.rot = tool.rotation_matrix();
    rows.push_back(r);
  };

  // The setup's bounds are host time. With the instruction-driven M4F clock a loaded host runs
  // the board at a twentieth of host time or less (three loaded runs and two hogs: a clock-sync
  // ping then went unanswered within 300 ms, 2 of 8 answered), so they are 10 times longer
  // there: they only bound a board that never answers.
  const TimeNs setup_scale = o.clock_instructions ? 10 : 1;
  const TimeNs setup_t0 = st::host_now();
  const int answered = session.sync_clock(8, setup_scale * 300 * kMs);
  const TimeNs setup_t1 = st::host_now();
  if (answered < 4) die("clock sync: only " + std::to_string(answered) + " of 8 answered");
  // Wait until the task synced to the arm (state Idle).
  const TimeNs wait_end = st::host_now() + setup_scale * 5 * kS;
  while (st::host_now() < wait_end &&
         !(!rows.empty() && rows.back().s.state == lieact::wire::WireState::Idle))
    if (!pump(10 * kMs)) die("link closed before the controller was idle");
  if (rows.empty() || rows.back().s.state != lieact::wire::WireState::Idle) {
    std::cerr << child->output();
    session.print_summary(std::cerr);
    die("the controller never became idle (" + std::to_string(rows.size()) + " status frames, last state " +
        std::to_string(rows.empty() ? -1 : static_cast<int>(rows.back().s.state)) + ", faults " + std::to_string(rows.empty() ? 0u : rows.back().s.faults) + ")");
  }
  std::printf("lieact_hil: setup: clock sync %.2f s, until idle %.2f s of host time; %zu status frames, controller time %.2f s since the first\n",
              static_cast<double>(setup_t1 - setup_t0) * 1e-9, static_cast<double>(st::host_now() - setup_t1) * 1e-9,
              rows.size(), static_cast<double>(rows.back().s.time - rows.front().s.time) * 1e-9);
  const Eigen::Vector3d p0 = rows.back().tool;
  const Eigen::Quaterniond q0(rows.back().rot);
  std::printf("lieact_hil: start pose tool origin (%.4f, %.4f, %.4f) m\n", p0.x(), p0.y(), p0.z());

  // ---- the scenario, played in controller time (or host time, --pace host), features
  // stamped in controller time ----
  std::vector<SentTarget> sent;
  auto ctrl_now = [&]() { return session.controller_now().value_or(0); };
  // The controller's progress as its status stream shows it: the newest status stamp plus the
  // host time since it arrived, at most two status intervals (so the clock stops with the
  // stream when the controller or its link falls behind, and the scenario waits for it).
  const TimeNs status_gap = (o.board == "m4f" ? 2 : 1) * static_cast<TimeNs>(period_s * 1e9);
  // The host time since that status counts at the rate controller time advanced against host
  // time over the last 40 status frames: the M4F's instruction-driven clock (-icount
  // sleep=off, below) runs at a fraction of host time on a loaded host, and a host-time
  // extrapolation stamped features in the controller's future (max lead 5 ms).
  auto status_extrapolated = [&](TimeNs most) -> TimeNs {
    if (o.pace_host || rows.empty()) return st::host_now();
    const StatusRow& r = rows.back();
    const TimeNs since = st::host_now() - r.host;
    double rate = 1.0;
    if (rows.size() > 40) {
      const StatusRow& older = rows[rows.size() - 41];
      if (r.host > older.host)
        rate = std::clamp(static_cast<double>(r.s.time - older.s.time) / static_cast<double>(r.host - older.host), 0.0, 4.0);
    }
    return r.s.time + std::min(static_cast<TimeNs>(static_cast<double>(since) * rate), most);
  };
  auto pace_now = [&]() { return status_extrapolated(2 * status_gap); };
  // Stamps (M4F): at most one control period past the newest status: a frame sent after that
  // status is read in a later cycle, so its stamp never leads the controller's clock (max lead
  // 5 ms); extrapolating by two status intervals made features "future" when the statuses
  // reached the host in bursts.
  const TimeNs period_ns = static_cast<TimeNs>(period_s * 1e9);
  auto stamp_now = [&]() { return status_extrapolated(period_ns); };
  const TimeNs t_start = pace_now();
  // Stamps: the M4F under -icount keeps its own time, which only the status stream shows; the
  // Linux controller keeps host time, where the offset estimate is exact (the status clock
  // would stamp features old by the host's own receive delay when the host is loaded).
  if (!o.pace_host && o.board == "m4f") status_clock = [&]() -> std::optional<TimeNs> { return stamp_now(); };
  const TimeNs c_start = o.pace_host ? 0 : t_start;  // controller time of the scenario's start
  std::string link_lost;  ///< what ended the link during the scenario (empty: it held)
  // Flow control by the controller's progress (--pace controller): a target feature is not sent
  // while frames wait unread on the link (sent sequence minus the status's last_sequence): more
  // than 4 on Linux, more than 1 on the M4F, whose emulated UART moves one byte per receive
  // interrupt through QEMU's main loop, so a loaded host slows it in controller time too (a
  // 117-byte v2 feature took 105 ms p50 of controller time behind 4 queued ones beside two CPU
  // hogs). The next feature is newer anyway; a link slowed by a loaded host never builds a
  // backlog of features that would arrive stale. Commands and the deliberate rejections wait
  // (in controller time, bounded) for a clear link on the M4F, so they arrive fresh too.
  std::size_t skipped = 0;
  auto unread = [&]() -> std::int32_t {
    if (rows.empty()) return 0;
    return static_cast<std::int32_t>(session.last_sequence_sent() - rows.back().s.last_sequence);
  };
  const bool m4f_flow = o.board == "m4f" && !o.pace_host;
  auto link_backed_up = [&]() {
    if (o.pace_host) return false;
    return unread() > (m4f_flow && !o.udp ? 1 : 4);
  };
  // Returns false when flow control held the feature back (the features during the stop too:
  // a backlog of them made the reset behind them arrive stale).
  auto feature = [&](const Eigen::Vector3d& p, TimeNs age, const std::string& label) {
    const bool flow = label.rfind("target", 0) == 0 || label == "flood approach" || label == "stopped_feature";
    if (age == 0 && flow && link_backed_up()) {
      ++skipped;
      return false;
    }
    st::Step s;
    s.kind = st::StepKind::Feature;
    for (int i = 0; i < 3; ++i) s.p[i] = p(i);
    s.q[0] = q0.w();
    s.q[1] = q0.x();
    s.q[2] = q0.y();
    s.q[3] = q0.z();
    s.age = age;
    s.label = label;
    session.send_step(s);
    if (age == 0 && label.rfind("target", 0) == 0) sent.push_back({ctrl_now(), p, label, session.last_sequence_sent()});
    return true;
  };
  auto simple = [&](st::StepKind k) {
    st::Step s;
    s.kind = k;
    session.send_step(s);
  };
  const double v = o.speed;
  Eigen::Vector3d target = p0;
  TimeNs stop_sent_ctrl = 0, reset_sent_ctrl = 0, gripper_close_ctrl = 0, gripper_open_ctrl = 0;
  int malformed_sent = 0, stop_phase_features = 0;
  std::uint32_t stop_marker = 0, reset_marker = 0;  ///< heartbeats sent just before the stop / reset
  bool rejections_sent = false, stop_sent = false, reset_sent = false;
  const TimeNs tick = 10 * kMs;  // 100 Hz features
  struct Flood {
    std::string name;
    TimeNs stop_ctrl = 0;   ///< controller time when the write of the stop had returned
    TimeNs start_ctrl = 0;  ///< controller time when the burst began
    std::uint32_t marker_seq = 0;  ///< heartbeat sent just before the stop (its arrival is seen in last_sequence)
    bool overtook = false;         ///< the stop acted before the marker left the inbox
    std::size_t bytes = 0;
    double reaction_ms = 1e9;
    int reaction_cycles = -1;      ///< M4F: controller cycles, from the status frames' numbers
  };
  std::vector<Flood> floods;
  // The end of a burst's write in controller time: the clock-offset estimate on Linux (the
  // controller keeps host time; the status stream is behind the burst), the status clock on
  // the M4F (its emulated time is its own; the reaction counts from the stop's arrival there).
  auto burst_now = [&]() -> TimeNs {
    if (o.board == "m4f") return ctrl_now();
    const auto c = session.clock().to_controller(st::host_now());
    return c.ok() ? c.value : ctrl_now();
  };
  std::optional<lieact::wire::Status<double>> before_floods;
  auto wait_until = [&](TimeNs due) {
    for (TimeNs now = pace_now(); now < due; now = pace_now())
      if (!pump(std::min<TimeNs>(due - now, 5 * kMs)))
        throw st::LinkError(child->exited() ? "the controller exited during the scenario"
                                            : "the controller closed the link during the scenario");
  };
  // M4F: until every frame sent was read (status last_sequence), at most `most` of controller time.
  auto wait_link_clear = [&](TimeNs most) {
    if (!m4f_flow) return;
    const TimeNs until = pace_now() + most;
    while (unread() > 0 && pace_now() < until) wait_until(pace_now() + 2 * kMs);
  };
  // Everything sent so far read by the controller: a heartbeat (counted in the status's
  // last_sequence, unlike stops and the session's repeats of them), then until a status shows
  // it read, at most `most`. Before a reset that follows a stop: a repeat still on the link
  // would meet the reset in one cycle, and there the stop wins (issue 13), the reset is lost.
  auto drain_link = [&](TimeNs most) {
    simple(st::StepKind::Heartbeat);
    const TimeNs until = pace_now() + most;
    while (unread() > 0 && pace_now() < until) wait_until(pace_now() + 2 * kMs);
  };
  try {
  for (TimeNs k = 0;; ++k) {
    wait_until(t_start + k * tick);
    const double t = static_cast<double>(k * tick) * 1e-9;
    if (t >= 11.5) break;
    if (t < 0.5) target = p0;
    else if (t < 2.5) target = p0 + Eigen::Vector3d(-v * (t - 0.5), 0, 0);
    else if (t < 3.5) target = p0 + Eigen::Vector3d(-v * (t - 0.5), 0.04, 0);
    else if (t < 5.5) target = p0 + Eigen::Vector3d(-v * 3.0 + v * (t - 3.5), 0.04, 0);
    else if (t < 7.5) target = p0 + Eigen::Vector3d(-v * 1.0, 0.04, 0);
    else if (t < 9.2) target = p0 + Eigen::Vector3d(-v * 1.0, 0.04, v * (t - 7.5));
    else target = p0;

    if (t >= 7.0 && t < 7.5) {
      if (!rejections_sent) {
        rejections_sent = true;
        wait_link_clear(100 * kMs);
        feature(Eigen::Vector3d(5.0, 0.0, 0.45), 0, "outside_workspace");
        feature(target, 2 * kS, "stale");
        feature(target, -2 * kS, "future");
        wait_link_clear(100 * kMs);  // the too-large one is stamped now: it must not arrive stale
        st::Step big;
        big.kind = st::StepKind::Feature;
        for (int i = 0; i < 3; ++i) big.p[i] = target(i);
        big.q[0] = q0.w(); big.q[1] = q0.x(); big.q[2] = q0.y(); big.q[3] = q0.z();
        big.s[3] = 0.5;  // |v| 0.5 m above the 0.2 m bound of one feature
        session.send_step(big);
        for (int round = 0; round < 3; ++round)
          for (st::StepKind m : {st::StepKind::BadCrc, st::StepKind::Truncated, st::StepKind::WrongVersion,
                                 st::StepKind::BadLength, st::StepKind::Garbage, st::StepKind::BadCobs}) {
            simple(m);
            ++malformed_sent;
          }
      }
      continue;  // no valid target features while the rejections go in
    }
    if (t >= 8.0 && !stop_sent) {
      stop_sent = true;
      wait_link_clear(100 * kMs);
      simple(st::StepKind::Heartbeat);  // marker: its arrival shows in the status last_sequence
      stop_marker = session.last_sequence_sent();
      stop_sent_ctrl = ctrl_now();
      simple(st::StepKind::Stop);
    }
    if (t >= 9.0 && t < 9.2 && !reset_sent) {
      // Reset once at rest (the controller refuses a reset while the stop runs).
      reset_sent = true;
      if (session.counts().stop_repeats != 0) drain_link(500 * kMs);
      wait_link_clear(100 * kMs);
      simple(st::StepKind::Heartbeat);
      reset_marker = session.last_sequence_sent();
      reset_sent_ctrl = ctrl_now();
      simple(st::StepKind::Reset);
    }
    if (t >= 8.0 && t < 9.2) {
      if (t < 9.0) {
        if (feature(target, 0, "stopped_feature")) ++stop_phase_features;
      }
      continue;
    }
    if (k == 560 || k == 930) {  // t = 5.6 s: close to 40 mm; t = 9.3 s: open again
      wait_link_clear(100 * kMs);
      st::Step g;
      g.kind = st::StepKind::Gripper;
      g.gripper[0] = k == 560 ? 0.040 : 0.085;
      g.gripper[1] = 0.1;
      session.send_step(g);
      (k == 560 ? gripper_close_ctrl : gripper_open_ctrl) = ctrl_now();
    }
    feature(target, 0, "target " + phase_at(t));
  }
  // ---- floods (issue 13: a stop always wins): each while the arm moves toward a target 10 cm
  // away, one burst of input and a stop behind it; the reaction is measured from the moment the
  // host's write of the stop returned. A reset and a pause follow each one.
  before_floods = session.last_status();
  std::uint64_t rng = o.seed ^ 0x9E3779B97F4A7C15ull;
  auto next_rand = [&rng]() {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
  };
  auto pump_for = [&](TimeNs d) { wait_until(pace_now() + d); };
  for (int f = 0; f < 3; ++f) {
    Flood fl;
    // The Linux controller reads its socket at memory speed: the flood sizes. The M4F
    // gets its bytes through the emulated UART (one byte per receive interrupt, slower than
    // the 921600 baud line it stands for): floods of about 2 UART rings, which the line itself
    // would carry in under 40 ms.
    const bool m4f = o.board == "m4f";
    const int n_features = m4f ? 48 : 4200;
    const std::size_t n_noise = m4f ? 4096 : 200 * 1024;
    const int n_targets = m4f ? 48 : 2000;
    fl.name = f == 0   ? "features (" + std::to_string(n_features) + " frames)"
              : f == 1 ? "line noise (" + std::to_string(n_noise) + " B)"
                       : "commands (30 resets, " + std::to_string(n_targets) + " targets)";
    // 10 cm away: with the model's own Cartesian limits (2 m/s^2, 20 m/s^3) the arm is still
    // accelerating when the burst goes in.
    const Eigen::Vector3d goal = p0 + Eigen::Vector3d(f % 2 == 0 ? 0.10 : -0.10, 0, 0);
    // 200 ms of approach, then until a status shows the arm Moving (at most 2 s of controller
    // time): beside a loaded host the flow control holds approach features back, or the reset
    // before them is still in transit, and a fixed 200 ms once let the command flood find the
    // arm Idle (1 of 1 loaded runs).
    for (int k = 0; k < 200; ++k) {
      feature(goal, 0, "flood approach");
      pump_for(10 * kMs);
      if (k >= 19 && !rows.empty() && rows.back().s.state == lieact::wire::WireState::Moving) break;
    }
    const std::uint64_t sent0 = link.bytes_sent();
    fl.start_ctrl = burst_now();
    std::printf("lieact_hil: flood of %s at controller time %.2f s (scenario start %.2f s after the first status)\n",
                fl.name.c_str(), static_cast<double>(ctrl_now() - c_start) * 1e-9,
                static_cast<double>(c_start - rows.front().s.time) * 1e-9);
    if (f == 0) {
      for (int k = 0; k < n_features; ++k) feature(goal, 0, "flood");
    } else if (f == 1) {
      std::vector<std::uint8_t> noise(n_noise);
      for (auto& b : noise) b = static_cast<std::uint8_t>(next_rand());
      link.send_raw(noise.data(), noise.size());
    } else {
      for (int k = 0; k < 30; ++k) simple(st::StepKind::Reset);
      st::Step tg;
      tg.kind = st::StepKind::AbsoluteTarget;
      for (int i = 0; i < 3; ++i) tg.p[i] = goal(i);
      tg.q[0] = q0.w(); tg.q[1] = q0.x(); tg.q[2] = q0.y(); tg.q[3] = q0.z();
      for (int k = 0; k < n_targets; ++k) session.send_step(tg);
    }
    simple(st::StepKind::Heartbeat);
    fl.marker_seq = session.last_sequence_sent();
    simple(st::StepKind::Stop);
    fl.stop_ctrl = burst_now();
    fl.bytes = static_cast<std::size_t>(link.bytes_sent() - sent0);
    // The stop runs to rest (the joints within their own limits: up to a few hundred ms more
    // than the Cartesian stop), then a reset and 200 ms: each waited for in controller time.
    auto wait_state = [&](lieact::wire::WireState want, TimeNs most) {
      const TimeNs until = pace_now() + most;
      while (pace_now() < until && !(!rows.empty() && rows.back().s.state == want)) wait_until(pace_now() + 5 * kMs);
    };
    pump_for(300 * kMs);
    wait_state(lieact::wire::WireState::Stopped, 3 * kS);
    drain_link(1 * kS);
    simple(st::StepKind::Reset);
    wait_state(lieact::wire::WireState::Idle, 1 * kS);
    pump_for(200 * kMs);
    floods.push_back(fl);
  }
  } catch (const std::exception& e) {
    link_lost = e.what();
    std::fflush(stdout);
    std::fprintf(stderr, "lieact_hil: link lost during the scenario: %s (checks and report cover what was received)\n",
                 link_lost.c_str());
  }
  // Let the controller finish its cycles and print its report.
  try {
    while (link_lost.empty() && !child->exited()) {
      if (!session.pump(50 * kMs)) break;
    }
  } catch (const std::exception& e) {
    link_lost = e.what();
  }
  const int code = child->wait(60 * kS);
  const std::string out = child->output();
  std::printf("%s", out.c_str());

  // ---- analysis ----
  std::vector<Check> checks;
  auto add = [&](const std::string& name, double value, double limit, const std::string& unit, bool pass,
                 const std::string& note = "") { checks.push_back({name, value, limit, unit, pass, note}); };

  // The target in force at each status: the newest target feature stamped at or before it.
  auto target_at = [&](TimeNs ctrl) -> const SentTarget* {
    const SentTarget* best = nullptr;
    for (const auto& s : sent)
      if (s.ctrl <= ctrl) best = &s;
    return best;
  };
  // The target the controller had received at each status: the newest target feature whose
  // frame the status's last_sequence shows read. The tracking-lag check compares the arm with
  // it, so it measures the lag the controller adds on top of its input's delay; the input's
  // transit (the link's, which a loaded host stretches) is measured on its own below.
  auto received_at = [&](std::uint32_t last_seq) -> const SentTarget* {
    const SentTarget* best = nullptr;
    for (const auto& s : sent) {
      if (static_cast<std::int32_t>(last_seq - s.seq) < 0) break;
      best = &s;
    }
    return best;
  };
  double lag_input_age = 0, input_age_max = 0;  // controller time since the received target's stamp (ms)
  double lag_max = 0, lag_e2e_max = 0, settle_err = 1e9, return_err = 1e9, q_margin = 1e9, qd_ratio = 0;
  TimeNs first_stopping = -1, first_stopped = -1, first_idle_after_reset = -1;
  std::map<std::string, double> phase_err;
  double width_closed = -1, width_open = -1;  // gripper width 1 s after each command
  std::vector<double> wt, ww;
  double moved_while_stopped = 0;
  bool have_rest = false;
  Eigen::Vector3d stopped_at = Eigen::Vector3d::Zero();
  std::vector<double> ts, ex, ey, ez, ax, ay, az, err;
  std::vector<double> qd_of[6];  // measured joint rate / the model's limit, per status (at wt)
  // Scenario time of a status: controller time since the start (host time with --pace host).
  auto t_of = [&](const StatusRow& r) {
    return static_cast<double>(o.pace_host ? r.host - t_start : r.s.time - c_start) * 1e-9;
  };
  for (const auto& r : rows) {
    const double th = t_of(r);
    for (int i = 0; i < 6; ++i) {
      const double q = r.s.q[static_cast<std::size_t>(i)], qd = r.s.qd[static_cast<std::size_t>(i)];
      q_margin = std::min({q_margin, q - model.limits.lower(i), model.limits.upper(i) - q});
      qd_ratio = std::max(qd_ratio, std::fabs(qd) / model.limits.velocity(i));
    }
    const SentTarget* tg = target_at(r.s.time);
    if (th < 0) continue;
    wt.push_back(th);
    ww.push_back(r.s.gripper_width * 1e3);
    for (int i = 0; i < 6; ++i)
      qd_of[i].push_back(r.s.qd[static_cast<std::size_t>(i)] / model.limits.velocity(i));
    if (gripper_close_ctrl > 0 && width_closed < 0 && r.s.time >= gripper_close_ctrl + kS) width_closed = r.s.gripper_width;
    if (gripper_open_ctrl > 0 && width_open < 0 && r.s.time >= gripper_open_ctrl + kS) width_open = r.s.gripper_width;
    if (tg != nullptr) {
      const double e = (r.tool - tg->p).norm();
      ts.push_back(th);
      ex.push_back(tg->p.x()); ey.push_back(tg->p.y()); ez.push_back(tg->p.z());
      ax.push_back(r.tool.x()); ay.push_back(r.tool.y()); az.push_back(r.tool.z());
      err.push_back(e * 1e3);
      // Lag while moving at constant speed: after a 1 s transient of each move phase; against
      // the target received (the check) and against the newest target sent (end to end).
      if ((th > 1.5 && th < 2.5) || (th > 4.5 && th < 5.5)) {
        lag_e2e_max = std::max(lag_e2e_max, e);
        // Only an input of this move phase: a status stamped just before the jump (t = 2.5 s)
        // can already show the jumped target read (features go out paced up to two status
        // intervals ahead of the newest status); over UDP the 40 mm jump then counted as lag
        // (1 of 20 loaded runs).
        const SentTarget* rx = received_at(r.s.last_sequence);
        if (rx != nullptr && rx->phase == "target " + phase_at(th)) {
          const double e_rx = (r.tool - rx->p).norm();
          if (e_rx > lag_max) {
            lag_max = e_rx;
            lag_input_age = static_cast<double>(r.s.time - rx->ctrl) * 1e-6;
          }
          input_age_max = std::max(input_age_max, static_cast<double>(r.s.time - rx->ctrl) * 1e-6);
        }
      }
      phase_err[phase_at(th)] = std::max(phase_err[phase_at(th)], e);
      if (th > 6.9 && th < 7.0) settle_err = std::min(settle_err, e);
      if (th > 11.3 && th < 11.5) return_err = std::min(return_err, e);
    }
    const auto state = r.s.state;
    if (stop_sent_ctrl > 0 && r.s.time >= stop_sent_ctrl) {
      if (first_stopping < 0 && (state == lieact::wire::WireState::Stopping || state == lieact::wire::WireState::Stopped))
        first_stopping = r.s.time;
      if (first_stopped < 0 && state == lieact::wire::WireState::Stopped) first_stopped = r.s.time;
      // The set-point is at rest once Stopped; the servo (lag 4 ms, one cycle latency) settles
      // within 50 ms. From then on the measured arm must not move until the reset.
      if (first_stopped >= 0 && state == lieact::wire::WireState::Stopped && r.s.time >= first_stopped + 50 * kMs &&
          (reset_sent_ctrl == 0 || r.s.time < reset_sent_ctrl)) {
        if (!have_rest) {
          stopped_at = r.tool;
          have_rest = true;
        }
        moved_while_stopped = std::max(moved_while_stopped, (r.tool - stopped_at).norm());
      }
    }
    if (reset_sent_ctrl > 0 && r.s.time >= reset_sent_ctrl && first_idle_after_reset < 0 &&
        (state == lieact::wire::WireState::Idle || state == lieact::wire::WireState::Moving))
      first_idle_after_reset = r.s.time;
  }

  {
    std::map<std::string, int> bad_input;
    for (const auto& r : rows)
      if ((r.s.faults & lieact::wire::fault::kBadInput) != 0u)
        ++bad_input[phase_at(t_of(r))];
    if (rows.size() > 10) {
      const auto& f = rows[5];
      const auto& l = rows.back();
      const double drift = (static_cast<double>(l.s.time - f.s.time) - static_cast<double>(l.host - f.host)) * 1e-6;
      std::printf("lieact_hil: controller clock drift against the host over %.1f s: %.1f ms\n",
                  static_cast<double>(l.host - f.host) * 1e-9, drift);
    }
    std::printf("lieact_hil: largest arm-target distance by phase:");
    for (const auto& [ph, e] : phase_err) std::printf(" [%s] %.2f mm", ph.c_str(), e * 1e3);
    std::printf("\n");
    std::printf("lieact_hil: cycles with rejected input, by scenario phase:");
    for (const auto& [ph, n] : bad_input) std::printf(" [%s] %d", ph.c_str(), n);
    std::printf("\n");
    const double worst_t = report_value(out, "limit_worst_time_ns");
    for (const auto& r : rows)
      if (static_cast<double>(r.s.time) >= worst_t) {
        std::printf("lieact_hil: largest commanded-rate ratio at t = %.3f s (%s)\n",
                    t_of(r), phase_at(t_of(r)).c_str());
        break;
      }
  }
  // Transit of the target features in controller time: from the stamp to the first status
  // whose last_sequence shows the frame read (an upper bound by one status interval).
  rep::Percentiles transit{};
  std::size_t in_transit_at_end = 0;
  {
    std::vector<double> ms;
    std::size_t ri = 0;
    for (const auto& f : sent) {
      while (ri < rows.size() && static_cast<std::int32_t>(rows[ri].s.last_sequence - f.seq) < 0) ++ri;
      if (ri == rows.size()) {
        ++in_transit_at_end;
        continue;
      }
      ms.push_back(static_cast<double>(rows[ri].s.time - f.ctrl) * 1e-6);
    }
    if (!ms.empty()) transit = rep::percentiles(ms);
    std::printf("lieact_hil: target feature transit in controller time (stamp to read): n %zu p50 %.1f p99 %.1f max %.1f ms"
                " (max age 150 ms)\n", ms.size(), transit.p50, transit.p99, transit.max);
  }
  const double lag_tol = 0.25 * o.speed + 0.005;  // 0.25 s of travel plus 5 mm
  add("link held to the end of the scenario", link_lost.empty() ? 0 : 1, 0, "", link_lost.empty(),
      link_lost.empty() ? "" : "lost: " + link_lost);
  add("controller exit status", code, 0, "", code == 0, "0 = its own limit monitor saw no excess");
  add("status frames received", static_cast<double>(rows.size()), 1000, "", rows.size() >= 1000);
  std::printf("lieact_hil: tracking lag end to end (arm against the newest target sent, the input's transit in it): %.2f mm;"
              " against the target received %.2f mm (its input %.1f ms old in controller time; oldest while moving %.1f ms)\n",
              lag_e2e_max * 1e3, lag_max * 1e3, lag_input_age, input_age_max);
  {
    const st::SessionCounts& sc = session.counts();
    const auto stops = sc.sent.find("stop");
    std::printf("lieact_hil: stops: %llu frames, %llu of them repeats (no status showed the stop in time),"
                " %llu confirmed, %llu given up\n",
                static_cast<unsigned long long>(stops == sc.sent.end() ? 0 : stops->second),
                static_cast<unsigned long long>(sc.stop_repeats), static_cast<unsigned long long>(sc.stops_confirmed),
                static_cast<unsigned long long>(sc.stops_given_up));
  }
  add("tracking lag while moving (against the target received)", lag_max * 1e3, lag_tol * 1e3, "mm", lag_max <= lag_tol,
      "target moving at the set speed, after 1 s of each phase; the input's transit is not in it");
  add("error after settling (t = 7 s)", settle_err * 1e3, 1.0, "mm", settle_err <= 1e-3);
  add("error after reset and return (t = 11.5 s)", return_err * 1e3, 1.0, "mm", return_err <= 1e-3);
  add("closest approach to a joint position limit", q_margin, 0.0, "rad", q_margin > 0.0, "measured q");
  add("measured joint velocity / limit", qd_ratio, 1.0, "", qd_ratio <= 1.0 + 1e-3);
  const double rv = report_value(out, "limit_ratio_velocity"), ra = report_value(out, "limit_ratio_acceleration"),
               rj = report_value(out, "limit_ratio_jerk");
  add("commanded joint velocity / limit", rv, 1.0, "", rv >= 0 && rv <= 1.001, "controller monitor, finite differences");
  add("commanded joint acceleration / limit", ra, 1.0, "", ra >= 0 && ra <= 1.001);
  add("commanded joint jerk / limit", rj, 1.0, "", rj >= 0 && rj <= 1.001);
  auto rejected = [&](const std::string& what) { return report_value(out, what, 0); };
  for (const char* k : {"rejected_wire[bad crc]", "rejected_wire[truncated]", "rejected_wire[bad length]"})
    add(std::string(k), rejected(k), 3, "", rejected(k) >= 3, "3 sent (more from the noise flood)");
  // Before the floods, from the status frames' own counter. Wire v2: the broken-COBS bytes go
  // to the link raw; the controller's session layer refuses them (v2_cobs_errors in its
  // report) and its refusals count in every status frame's link_errors too.
  const double wire_total = before_floods ? static_cast<double>(before_floods->link_errors) : -1.0;
  const auto bad_cobs = session.counts().sent.find("bad_cobs");
  const int raw_sent = v2 && bad_cobs != session.counts().sent.end() ? static_cast<int>(bad_cobs->second) : 0;
  add("malformed frames accounted (status link_errors before the floods)", wire_total, malformed_sent, "",
      wire_total == malformed_sent,
      v2 ? "wire v2: sealed malformed v1 frames plus the raw broken COBS the session layer refused"
         : "garbage frames end as wrong version or COBS errors");
  if (v2) {
    const double sessions = report_value(out, "v2_sessions"), cobs = report_value(out, "v2_cobs_errors");
    add("wire v2: one authenticated session (controller v2_sessions)", sessions, 1, "", sessions == 1);
    add("wire v2: raw broken COBS and noise refused by the session layer (controller v2_cobs_errors)", cobs, raw_sent,
        "", cobs >= raw_sent + 1, "the 3 broken frames and the noise flood");
  }
  for (const char* k : {"rejected_task[out of workspace]", "rejected_task[stale]", "rejected_task[future]",
                        "rejected_task[too large]"}) {
    // On the M4F the flood bursts trickle through the emulated UART for longer than the
    // features' max age: those arrive stale (and are counted so); the deliberate one is then
    // among them.
    const bool timing = std::string(k) == "rejected_task[stale]" || std::string(k) == "rejected_task[future]";
    const bool m4f_floods = o.board == "m4f" && timing;
    add(std::string(k), rejected(k), 1, "", m4f_floods ? rejected(k) >= 1 : rejected(k) == 1,
        m4f_floods ? "1 sent, plus flood features that arrived late through the emulated UART" : "1 sent");
  }
  add("features refused during the stop", rejected("rejected_task[bad state]"), stop_phase_features, "",
      rejected("rejected_task[bad state]") >= 1, "and the floods' input behind their stops");
  // M4F: the emulated UART's latency is the host's, not the controller's: the reactions count
  // from the arrival of the heartbeat sent just before the command (the first status whose
  // last_sequence shows it), i.e. in controller time from the command's arrival.
  auto arrival = [&](std::uint32_t marker, TimeNs fallback) {
    if (o.board != "m4f" || marker == 0) return fallback;
    for (const auto& r : rows)
      if (static_cast<std::int32_t>(r.s.last_sequence - marker) >= 0) return r.s.time;
    return fallback;
  };
  stop_sent_ctrl = arrival(stop_marker, stop_sent_ctrl);
  reset_sent_ctrl = arrival(reset_marker, reset_sent_ctrl);
  const double react_ms = first_stopping >= 0 ? static_cast<double>(first_stopping - stop_sent_ctrl) * 1e-6 : 1e9;
  add("stop: reaction (command stamp to first stopping status)", react_ms, 50.0, "ms", react_ms <= 50.0);
  const double rest_ms = first_stopped >= 0 ? static_cast<double>(first_stopped - stop_sent_ctrl) * 1e-6 : 1e9;
  add("stop: at rest after", rest_ms, 1000.0, "ms", rest_ms <= 1000.0, "jerk-limited stop from the set speed");
  add("stop: motion while stopped (from 50 ms after rest)", moved_while_stopped * 1e3, 0.01, "mm",
      have_rest && moved_while_stopped <= 1e-5);
  add("gripper: width 1 s after 'move to 40 mm'", width_closed * 1e3, 40.0, "mm", std::fabs(width_closed - 0.040) <= 1e-3,
      "0.1 m/s from 85 mm: 0.45 s");
  add("gripper: width 1 s after 'open'", width_open * 1e3, 85.0, "mm", std::fabs(width_open - 0.085) <= 1e-3);
  const double resume_ms = first_idle_after_reset >= 0 ? static_cast<double>(first_idle_after_reset - reset_sent_ctrl) * 1e-6 : 1e9;
  add("reset: leaves the stop after", resume_ms, 50.0, "ms", resume_ms <= 50.0);
  // Floods: the first stopping status after the burst began; the reaction counts from the
  // moment the host's write of the stop had returned (the stop can be read earlier: 0).
  // M4F: the controller's cycles between two statuses, from their frame numbers (one per
  // status_every cycles, numbered whether sent or not). The cadence is measured: the median
  // time between consecutive statuses in periods.
  int status_cycles = 1;
  if (o.board == "m4f") {
    std::vector<double> gaps;
    for (std::size_t i = 1; i < rows.size(); ++i)
      if (rows[i].seq == rows[i - 1].seq + 1)
        gaps.push_back(static_cast<double>(rows[i].s.time - rows[i - 1].s.time) * 1e-9 / period_s);
    if (!gaps.empty()) {
      std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
      status_cycles = std::max(1, static_cast<int>(std::lround(gaps[gaps.size() / 2])));
    }
  }
  for (auto& fl : floods) {
    // Linux: in time, from the moment the host's write of the stop had returned (the stop can
    // be read earlier: 0); bound two periods (one cycle plus the stop frame's own transfer, and
    // the status that reports it).
    // M4F: the emulated UART delivers the burst over a few hundred ms, so from the first status
    // showing that the heartbeat sent just before the stop was accepted (last_sequence), i.e.
    // from the stop frame's arrival; when the latched stop overtook that heartbeat still queued
    // in the inbox (stop priority), from the status before the stopping one (the stop arrived
    // after it was made). Counted in controller cycles, from the status frames' numbers: a
    // loaded host can hand the emulated UART a whole burst at once, faster than its 921 600 baud
    // line could, and decoding that in one poll overruns the cycle (the overrun is the board's
    // deadline count, not the stop's reaction). Bound three cycles: the stop's cycle, and the
    // status every status_every (2) cycles that reports it. The time is printed beside.
    const bool m4f = o.board == "m4f";
    TimeNs from = fl.stop_ctrl;
    std::uint32_t from_seq = 0;
    bool arrived = !m4f;
    bool moving = false;
    int first_state = -1;
    const StatusRow* prev = nullptr;
    for (const auto& r : rows) {
      if (r.s.time < fl.start_ctrl) {  // the state the burst found: the last status before it
        moving = r.s.state == lieact::wire::WireState::Moving;
        first_state = static_cast<int>(r.s.state);
        prev = &r;
        continue;
      }
      if (m4f && !arrived && static_cast<std::int32_t>(r.s.last_sequence - fl.marker_seq) >= 0) {
        arrived = true;
        from = r.s.time;
        from_seq = r.seq;
      }
      if (r.s.state == lieact::wire::WireState::Stopping || r.s.state == lieact::wire::WireState::Stopped) {
        if (!m4f) {
          fl.reaction_ms = std::max(0.0, static_cast<double>(r.s.time - from) * 1e-6);
        } else if (arrived) {
          fl.reaction_ms = std::max(0.0, static_cast<double>(r.s.time - from) * 1e-6);
          fl.reaction_cycles = static_cast<int>(r.seq - from_seq) * status_cycles;
        } else if (prev != nullptr) {
          fl.reaction_ms = std::max(0.0, static_cast<double>(r.s.time - prev->s.time) * 1e-6);
          fl.reaction_cycles = static_cast<int>(r.seq - prev->seq) * status_cycles;
          fl.overtook = true;
        }
        break;
      }
      prev = &r;
    }
    const bool m4f_ok = fl.reaction_cycles >= 0 && fl.reaction_cycles <= 3;
    const bool ok = moving && (m4f ? m4f_ok : fl.reaction_ms <= 2.0 * period_s * 1e3);
    const std::string what = std::to_string(fl.bytes) + " B written before the stop" +
                             (moving ? "" : "; NOT moving at the burst (state " + std::to_string(first_state) + ")");
    if (m4f) {
      char t[96];
      std::snprintf(t, sizeof t, "; %.2f ms of controller time, a status every %d cycles", fl.reaction_ms, status_cycles);
      add("stop behind a flood of " + fl.name + ": reaction", fl.reaction_cycles, 3, "cycles", ok,
          what + (fl.overtook ? "; the stop overtook the queued marker: from the status before it"
                              : "; from the stop frame's arrival") + t);
    } else {
      add("stop behind a flood of " + fl.name + ": reaction", fl.reaction_ms, 2.0 * period_s * 1e3, "ms", ok,
          what + "; from the end of the write");
    }
    // A failed flood check prints its story (CI keeps only a failed run's output): every status
    // from the last one before the burst to the first stopping one, at most 40 at each end,
    // times in ms of controller time from the end of the stop's write.
    if (!ok) {
      std::vector<const StatusRow*> story;
      const StatusRow* before = nullptr;
      for (const auto& r : rows) {
        if (r.s.time < fl.start_ctrl) {
          before = &r;
          continue;
        }
        if (story.empty() && before != nullptr) story.push_back(before);
        story.push_back(&r);
        if (r.s.state == lieact::wire::WireState::Stopping || r.s.state == lieact::wire::WireState::Stopped) break;
      }
      std::printf("lieact_hil: flood of %s failed: marker seq %u, %zu statuses from the burst to the first stop "
                  "(status number, t ms from the stop's write, state, last_sequence, link_errors, inbox_dropped, input_lost, "
                  "rejected):\n",
                  fl.name.c_str(), fl.marker_seq, story.size());
      for (std::size_t i = 0; i < story.size(); ++i) {
        if (story.size() > 80 && i == 40) std::printf("lieact_hil:   ... %zu more ...\n", story.size() - 80);
        if (story.size() > 80 && i >= 40 && i < story.size() - 40) continue;
        const auto& s = story[i]->s;
        std::printf("lieact_hil:   %u %9.2f %d %u %u %u %u %u\n", story[i]->seq, static_cast<double>(s.time - fl.stop_ctrl) * 1e-6,
                    static_cast<int>(s.state), s.last_sequence, static_cast<unsigned>(s.link_errors),
                    static_cast<unsigned>(s.inbox_dropped), static_cast<unsigned>(s.input_lost),
                    static_cast<unsigned>(s.rejected));
      }
    }
  }
  {
    const auto& last = rows.empty() ? lieact::wire::Status<double>{} : rows.back().s;
    const double dropped = last.inbox_dropped;
    const double errs = last.link_errors - (before_floods ? before_floods->link_errors : 0u);
    // The emulated UART trickles the burst in (no inbox overflow on the M4F): Linux only.
    if (o.board != "m4f")
      add("floods: inbox overflow visible in the status (inbox_dropped)", dropped, 1, "", dropped >= 1,
          "features and targets beyond the 16-slot inbox");
    // Wire v2: the session layer refuses the noise; its refusals are in link_errors as well.
    add("floods: link errors visible in the status (link_errors during the noise)", errs, 1, "", errs >= 1);
    bool flagged = false;
    for (const auto& r : rows) flagged = flagged || (r.s.faults & lieact::wire::fault::kInputDropped) != 0u;
    if (o.board != "m4f") add("floods: input-dropped flag seen in a status", flagged ? 1 : 0, 1, "", flagged);
  }

  int failed = 0;
  std::ostringstream md;
  md << "# Hardware-in-the-loop run: " << (o.board == "m4f" ? "Cortex-M4F (QEMU mps2-an386)" : "Linux controller")
     << "\n\nRV-6S model, simulated arm (servo lag, one cycle latency) and gripper in the controller; "
     << "features at 100 Hz over " << (o.board == "m4f" ? (o.udp ? "UDP (LAN9118, QEMU user-mode network)" : "UART0") : "a unix socket")
     << ", stamped in controller time (clock offset exchange). Target speed " << o.speed
     << " m/s; seed " << o.seed << ".\n\n| check | measured | limit | unit | result | note |\n|---|---:|---:|---|---|---|\n";
  for (const auto& c : checks) {
    if (!c.pass) ++failed;
    char vb[64], lb[64];
    std::snprintf(vb, sizeof vb, "%.4g", c.value);
    std::snprintf(lb, sizeof lb, "%.4g", c.limit);
    md << "| " << c.name << " | " << vb << " | " << lb << " | " << c.unit << " | " << (c.pass ? "pass" : "**FAIL**")
       << " | " << c.note << " |\n";
  }
  md << "\n## Controller report\n\n```\n" << out << "```\n";
  std::printf("\nlieact_hil: %zu status frames, %zu target features (%zu not sent: link backed up)\n", rows.size(),
              sent.size(), skipped);
  for (const auto& c : checks) {
    std::printf("  %-4s %-58s %10.4g  (limit %g %s)\n", c.pass ? "ok" : "FAIL", c.name.c_str(), c.value, c.limit,
                c.unit.c_str());
    if (!c.pass && !c.note.empty()) std::printf("       (%s)\n", c.note.c_str());
  }
  if (!o.report_dir.empty()) {
    std::filesystem::create_directories(o.report_dir);
    md << "\n## Figures\n\n![tool origin: target and arm](hil_position.svg)\n\n![tracking error](hil_error.svg)\n\n"
          "![joint rates against their limits](hil_joint_rates.svg)\n\n![gripper](hil_gripper.svg)\n\n"
          "(data: the `.csv` files beside each figure)\n";
    rep::LinePlot pos{"Tool origin: target (features, dashed) and arm (measured joints, FK)", "scenario time (s)",
                      {"x (m)", "y (m)", "z (m)"}, ts, {}, {}};
    const std::vector<double>* target_axes[3] = {&ex, &ey, &ez};
    const std::vector<double>* arm_axes[3] = {&ax, &ay, &az};
    for (std::size_t k = 0; k < 3; ++k) {
      const std::string axis(1, static_cast<char>('x' + k));
      pos.series.push_back({"target " + axis, *target_axes[k], k, true});
      pos.series.push_back({"arm " + axis, *arm_axes[k], k, false});
    }
    rep::LinePlot error{"Distance arm - target in force", "scenario time (s)", {"distance (mm)"}, ts,
                        {{"distance", err, 0, false}}, {}};
    rep::LinePlot rates{"Measured joint rates against the model's velocity limits", "scenario time (s)",
                        {"joint rate / limit"}, wt, {}, {{0, 1.0, "+limit"}, {0, -1.0, "-limit"}}};
    for (std::size_t i = 0; i < 6; ++i) rates.series.push_back({"joint " + std::to_string(i + 1), qd_of[i], 0, false});
    rep::LinePlot grip{"Gripper width (status)", "scenario time (s)", {"width (mm)"}, wt, {{"width", ww, 0, false}}, {}};
    const bool data_ok = rep::write_plot(o.report_dir, "hil_position", pos) &&
                         rep::write_plot(o.report_dir, "hil_error", error) &&
                         rep::write_plot(o.report_dir, "hil_joint_rates", rates) &&
                         rep::write_plot(o.report_dir, "hil_gripper", grip);
    std::string perr;
    if (!data_ok) std::fprintf(stderr, "lieact_hil: cannot write the figures' data in %s\n", o.report_dir.c_str());
    else if (rep::draw_plots(o.report_dir, perr) < 0) std::fprintf(stderr, "lieact_hil: %s\n", perr.c_str());
    rep::write_text_file(o.report_dir + "/hil.md", md.str());
    std::printf("lieact_hil: report %s/hil.md\n", o.report_dir.c_str());
  }
  std::printf(failed == 0 ? "lieact_hil: PASS (%d checks)\n" : "lieact_hil: FAIL (%d checks failed)\n",
              failed == 0 ? static_cast<int>(checks.size()) : failed);
  if (!link_lost.empty()) return 3;
  return failed == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  // Line-buffered even into a file or a pipe: the progress lines (setup, floods, link lost)
  // show as they happen in a log or behind tee (tests/hil/run-killed.sh waits for one).
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  // An exception out of run() is one line and exit 3 (guarded_main), not an uncaught
  // exception; the controller's output was shown on the way out (OutputOnError in run()).
  const int rc = lieact::host::guarded_main("lieact_hil", [&] { return run(argc, argv); });
  remove_tmp();
  return rc;
}
