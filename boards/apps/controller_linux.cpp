// The controller on the Linux board (native x86-64 or aarch64): CLOCK_MONOTONIC with absolute
// deadlines, SCHED_FIFO and locked memory where permitted, the wire stream on a unix socket
// (the host tool listens; this process connects) or a pseudo-terminal. The simulated arm and
// gripper run in the process, as on the boards, unless --robot names a robot controller:
// `mxt:<ip>:<port>` drives a Mitsubishi CR controller (or lieact_mxt_sim) over the MXT
// protocol at the period (7.11 ms by default). `--link none` runs without a host: the node
// feeds itself a circle (self_feed), for the MXT fault runs. --dds (host builds with Cyclone
// DDS) takes the features from DDS instead: controller_dds.cpp, docs/transport.md.
//   lieact_controller --link unix:<path> | --pty | --link none | --dds <domain> [--secure <dir> <identity>]
//                     [--robot mxt:<ip>:<port>[:xyz]] [--key <file> | --insecure-v1] [cycles=<n>] [period_us=<p>] ...
// The words (cycles=, period_us=, deadman_ms=, watchdog_cycles=, mxt_lost_after=,
// mxt_deadline_cycles=) are controller_options.hpp's table, also written --cycles <n> and so on;
// every option with its unit, range and default and the exit statuses: lieact_controller --help.
#include "controller_node.hpp"
#include "controller_options.hpp"
#include "mxt_stamped_socket.hpp"
#include "wire_v2_linux.hpp"

#include <lieact/hal/mxt/chain_pose.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/posix/serial.hpp>
#include <lieact/hal/posix/udp_socket.hpp>

#include <lieact/control/timing.hpp>
#include <lieact/host/board_words.hpp>

#include <arpa/inet.h>
#include <poll.h>

#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

extern "C" void lieact_board_set_args(int argc, char** argv);
#ifdef LIEACT_CONTROLLER_DDS
namespace lieact::app {
/// Starts the DDS input thread (controller_dds.cpp): `fd` is the bridge's end of the socket
/// pair (clock exchange, status); features and commands go straight into `task`'s inbox.
void start_dds_input(int fd, Task& task, const hal::Clock& clock, unsigned domain, const char* sec_dir,
                     const char* sec_who);
void stop_dds_input();
}  // namespace lieact::app
#endif

namespace {

int connect_unix(const char* path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (std::strlen(path) >= sizeof a.sun_path) {
    ::close(fd);
    errno = ENAMETOOLONG;
    return -1;
  }
  std::strcpy(a.sun_path, path);
  for (int attempt = 0; attempt < 200; ++attempt) {  // the listener may still be starting
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    ::usleep(10000);
  }
  ::close(fd);
  return -1;
}


using StampedSocket = lieact::app::MxtStampedSocket<lieact::hal::UdpSocket>;

/// PosixClock whose wait polls the MXT socket until shortly before the deadline (collecting
/// replies as they arrive), then sleeps to the absolute deadline as PosixClock does.
class StampingClock final : public lieact::hal::Clock {
 public:
  explicit StampingClock(lieact::hal::PosixClock& c) noexcept : c_(c) {}
  void watch(StampedSocket* s) noexcept { s_ = s; }
  lieact::TimeNs now() const noexcept override { return c_.now(); }
  lieact::hal::HalStatus wait_until(lieact::TimeNs deadline) noexcept override {
    constexpr lieact::TimeNs kMargin = 300'000;  // the last 0.3 ms: clock_nanosleep only
    while (s_ != nullptr && s_->inner().fd() >= 0) {
      const lieact::TimeNs left = deadline - kMargin - c_.now();
      if (left <= 0) break;
      pollfd pf{s_->inner().fd(), POLLIN, 0};
      const timespec ts{static_cast<time_t>(left / 1'000'000'000), static_cast<long>(left % 1'000'000'000)};
      if (::ppoll(&pf, 1, &ts, nullptr) > 0) s_->collect();
    }
    return c_.wait_until(deadline);
  }

 private:
  lieact::hal::PosixClock& c_;
  StampedSocket* s_ = nullptr;
};

/// `mxt:<ip>:<port>[:joint|:xyz]` -> endpoint and whether moves go as XYZ poses (send type 1)
/// instead of joints (the default); false when malformed.
bool parse_mxt(const char* spec, lieact::hal::Endpoint& out, bool* xyz = nullptr) {
  if (std::strncmp(spec, "mxt:", 4) != 0) return false;
  char buf[96];
  const std::size_t len = std::strlen(spec + 4);
  if (len >= sizeof buf) return false;
  std::memcpy(buf, spec + 4, len + 1);
  bool pose = false;
  for (const char* mode : {":xyz", ":joint"}) {
    const std::size_t m = std::strlen(mode);
    if (len > m && std::strcmp(buf + len - m, mode) == 0) {
      pose = mode[1] == 'x';
      buf[len - m] = '\0';
      break;
    }
  }
  char* colon = std::strrchr(buf, ':');
  if (colon == nullptr || colon == buf) return false;
  *colon = '\0';
  in_addr a{};
  if (::inet_pton(AF_INET, buf, &a) != 1) return false;
  char* end = nullptr;
  const unsigned long port = std::strtoul(colon + 1, &end, 10);
  if (end == colon + 1 || *end != '\0' || port == 0 || port > 65535) return false;
  out = lieact::hal::Endpoint{ntohl(a.s_addr), static_cast<std::uint16_t>(port)};
  if (xyz != nullptr) *xyz = pose;
  return true;
}

void print_mxt(const lieact::hal::mxt::MxtArm<lieact::app::Scalar, lieact::app::kJoints>& a) {
  const auto& c = a.counters();
  std::printf("mxt_sent: %llu\nmxt_replies: %llu\nmxt_misses: %llu\nmxt_late: %llu\nmxt_duplicates: %llu\n"
              "mxt_reordered: %llu\nmxt_unsolicited: %llu\nmxt_implausible: %llu\nmxt_lost_events: %llu\n"
              "mxt_tcount_changes: %llu\nmxt_error_replies: %llu\nmxt_refused_setpoints: %llu\nmxt_rate_limited: %llu\n",
              static_cast<unsigned long long>(c.sent), static_cast<unsigned long long>(c.replies),
              static_cast<unsigned long long>(c.misses), static_cast<unsigned long long>(c.late),
              static_cast<unsigned long long>(c.duplicates), static_cast<unsigned long long>(c.reordered),
              static_cast<unsigned long long>(c.unsolicited), static_cast<unsigned long long>(c.implausible),
              static_cast<unsigned long long>(c.lost_events), static_cast<unsigned long long>(c.tcount_changes),
              static_cast<unsigned long long>(c.error_replies), static_cast<unsigned long long>(c.refused_setpoints),
              static_cast<unsigned long long>(c.rate_limited));
  std::uint64_t bad = 0;
  for (std::size_t e = 0; e < lieact::hal::mxt::kDecodeErrorCount; ++e) {
    if (c.decode_errors[e] == 0) continue;
    bad += c.decode_errors[e];
    std::printf("mxt_decode_errors[%s]: %llu\n", lieact::hal::mxt::to_string(static_cast<lieact::hal::mxt::DecodeError>(e)),
                static_cast<unsigned long long>(c.decode_errors[e]));
  }
  std::printf("mxt_decode_errors: %llu\nmxt_fault_code: 0x%08x\n", static_cast<unsigned long long>(bad), a.fault_code());
  std::fflush(stdout);
}

void try_realtime() {
  sched_param sp{};
  sp.sched_priority = 80;
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    std::fprintf(stderr, "controller: SCHED_FIFO not permitted (%s): running at normal priority\n", std::strerror(errno));
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "controller: mlockall not permitted (%s)\n", std::strerror(errno));
}

/// The command line: the options on CLI11, the words of controller_options.hpp (kLinux) as
/// `--<word>` options too (and `word=value` as the scripts write them).
struct CommandLine {
  std::string link, robot, key;
  bool pty = false, insecure = false;
  std::vector<std::string> secure;  ///< --secure <dir> <identity>
  int dds_domain = -1;
};

std::optional<int> parse(int argc, char** argv, CommandLine& c,
                         lieact::host::cli::BoardWords<std::size(lieact::app::words::kLinux)>& words) {
  namespace cli = lieact::host::cli;
  cli::App app("lieact_controller",
               "The controller on a Linux PC: the control task at its period (CLOCK_MONOTONIC, absolute deadlines,\n"
               "SCHED_FIFO and locked memory where permitted), the wire stream on a unix socket or a pseudo-terminal,\n"
               "the simulated arm and gripper in the process unless --robot names a robot controller (MXT over UDP,\n"
               "docs/mxt.md). --link none: no host, the node feeds itself a circle. Prints its report at the end.",
               {{0, "the run ended and the limits were respected"},
                {1, "the controller's limit monitor saw a limit exceeded"},
                {3, "an error reported in one line (no connection, no pseudo-terminal, the key file, the node did not start)"},
                {64, "refusing to start: a host link without --key (wire v2) or --insecure-v1"}});
  CLI::Option* link = app.add_option("--link", c.link, "the host link: unix:<path> (connects to it) or none (self-fed)")
                          ->type_name("unix:<path>|none")
                          ->check(CLI::Validator(
                              [](std::string& v) -> std::string {
                                return v == "none" || (v.rfind("unix:", 0) == 0 && v.size() > 5) ? std::string()
                                                                                                : "'" + v + "' is not unix:<path> or none";
                              },
                              "", "link"));
  CLI::Option* pty = app.add_flag("--pty", c.pty, "the host link on a new pseudo-terminal (its name is printed)");
  CLI::Option* dds = app.add_option("--dds", c.dds_domain, "take the features from DDS in this domain")->transform(cli::dds_domain());
  app.add_option("--secure", c.secure, "DDS Security: the security folder and the identity")
      ->type_name("<dir> <identity>")
      ->type_size(2)  // one value of two words: none or one given is "--secure needs 2 values"
      ->expected(1)
      ->allow_extra_args(false)  // a third word is refused, not read as a second value
      ->needs(dds);
  link->excludes(pty)->excludes(dds);
  pty->excludes(dds);
  app.add_option("--robot", c.robot, "drive a robot controller over MXT (or lieact_mxt_sim) instead of the simulated arm")
      ->type_name("mxt:<ipv4>:<port>[:xyz]")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            lieact::hal::Endpoint ep{};
            return parse_mxt(v.c_str(), ep) ? std::string() : "'" + v + "' is not mxt:<ipv4>:<port>[:joint|:xyz]";
          },
          "", "robot"));
  cli::WireVersion wire;
  wire.add_to(app, "the unauthenticated v1 host link");
  words.add_to(app);
  words.rewrite(argc, argv);
  if (const auto rc = app.parse_args(words.argc(), words.argv())) return rc;
  if (const auto rc = words.read(app)) return rc;
#ifndef LIEACT_CONTROLLER_DDS
  if (dds->count() != 0) return app.usage_error("--dds: this build has no Cyclone DDS");
#endif
  if (link->count() == 0 && !c.pty && dds->count() == 0) return app.usage_error("one of --link, --pty and --dds is required");
  c.key = wire.key_file;
  c.insecure = wire.insecure_v1;
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  lieact_board_set_args(argc, argv);
  // A peer that closes the stream must not end the controller: writes then fail (counted).
  ::signal(SIGPIPE, SIG_IGN);
  CommandLine cl;
  lieact::host::cli::BoardWords<std::size(lieact::app::words::kLinux)> bw(lieact::app::words::kLinux);
  if (const auto rc = parse(argc, argv, cl, bw)) return *rc;
  const auto& w = bw.words();
  const char* link = cl.link.empty() ? nullptr : cl.link.c_str();
  const char* robot = cl.robot.empty() ? nullptr : cl.robot.c_str();
  const bool pty = cl.pty;
  const bool dds = cl.dds_domain >= 0;
  int dds_fd = -1;
#ifndef LIEACT_CONTROLLER_DDS
  static_cast<void>(dds_fd);
#endif
  lieact::app::NodeOptions opt;
  opt.period_ns = static_cast<lieact::TimeNs>(w.number("period_us")) * 1000;
  const std::uint32_t cycles = w.number("cycles");
  // The whole socket receive buffer (about 208 KiB by default) in one cycle, if need be.
  opt.link_bytes_per_cycle = 256u * 1024u;
  opt.command_timeout_ns = static_cast<lieact::TimeNs>(w.number("deadman_ms")) * 1'000'000;
  opt.watchdog_cycles = w.number("watchdog_cycles");

  std::unique_ptr<lieact::hal::FdSerialPort> fd_port;
  static lieact::app::NullPort null_port;
  lieact::hal::SerialPort* port = nullptr;
  if (link != nullptr && std::strcmp(link, "none") == 0) {
    port = &null_port;
    opt.self_feed = true;
  } else if (link != nullptr && std::strncmp(link, "unix:", 5) == 0) {
    const int fd = connect_unix(link + 5);
    if (fd < 0) {
      std::fprintf(stderr, "controller: cannot connect to %s: %s\n", link + 5, std::strerror(errno));
      return 3;
    }
    fd_port = std::make_unique<lieact::hal::FdSerialPort>(fd, true);
    port = fd_port.get();
  } else if (pty) {
    auto p = std::make_unique<lieact::hal::PtySerialPort>();
    if (p->start(115200) != lieact::hal::HalStatus::Ok) {
      std::fprintf(stderr, "controller: no pseudo-terminal\n");
      return 3;
    }
    std::printf("controller: pty %s\n", p->slave_name());
    fd_port = std::move(p);
    port = fd_port.get();
#ifdef LIEACT_CONTROLLER_DDS
  } else if (dds) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      std::fprintf(stderr, "controller: socketpair: %s\n", std::strerror(errno));
      return 3;
    }
    fd_port = std::make_unique<lieact::hal::FdSerialPort>(sv[0], true);
    port = fd_port.get();
    dds_fd = sv[1];  // the DDS input starts once the node (its inbox) exists, below
#endif
  } else {
    return 2;  // (the command line has one of the three)
  }
  // The robot: MXT over UDP when named (the loopback guard is lifted only for a robot address
  // given explicitly outside 127.0.0.0/8), else the simulated arm in process.
  lieact::hal::Endpoint robot_ep{};
  bool robot_xyz = false;
  if (robot != nullptr) static_cast<void>(parse_mxt(robot, robot_ep, &robot_xyz));  // checked by parse
  using MxtArm = lieact::hal::mxt::MxtArm<lieact::app::Scalar, lieact::app::kJoints>;
  const bool remote = robot != nullptr && !lieact::hal::UdpSocket::is_loopback(robot_ep.address);
  static lieact::hal::UdpSocket robot_udp(remote);
  std::unique_ptr<MxtArm> mxt;
  if (port->run_state() != lieact::hal::RunState::Started && port->start(115200) != lieact::hal::HalStatus::Ok) {
    std::fprintf(stderr, "controller: stream did not start\n");
    return 3;
  }
  try_realtime();
  static lieact::hal::PosixClock posix_clock;
  static StampingClock clock(posix_clock);
  static StampedSocket robot_sock(robot_udp, posix_clock);
  if (robot != nullptr) {
    clock.watch(&robot_sock);
    static const auto model = lieact::models::rv6s<lieact::app::Scalar>();
    MxtArm::Config c;
    c.robot = robot_ep;
    c.local = remote ? lieact::hal::Endpoint{0, 0} : lieact::hal::Endpoint::loopback(0);
    c.period_ns = opt.period_ns;
    c.lost_after_misses = static_cast<int>(w.number("mxt_lost_after"));
    c.reply_deadline_cycles = static_cast<int>(w.number("mxt_deadline_cycles"));
    // Nothing beyond the model's range ever leaves the controller; the step guard stays above
    // the task's own velocity limit (it only acts on a jump).
    c.check_limits = true;
    c.q_min = model.limits.lower;
    c.q_max = model.limits.upper;
    c.limit_step = true;
    c.qd_max = model.limits.velocity;
    if (robot_xyz) {
      c.command_mode = lieact::hal::mxt::CommandMode::Pose;
      c.pose = lieact::hal::mxt::ChainPose<lieact::app::Scalar, lieact::app::kJoints>::pose;
      c.pose_ctx = &model.chain;
    }
    mxt = std::make_unique<MxtArm>(robot_sock, clock, c);
    std::printf("controller: robot %s (MXT %s moves, deadline %d cycles, lost after %d misses, task watchdog %u cycles)\n",
                robot, robot_xyz ? "XYZ" : "joint", c.reply_deadline_cycles, c.lost_after_misses, static_cast<unsigned>(opt.watchdog_cycles));
    std::fflush(stdout);
  }
  // Wire v2 (--key) or the explicit insecure v1 (--insecure-v1) on a host link.
  static lieact::app::WireV2Linux v2;
  const int v2_rc = v2.setup(cl.key.empty() ? nullptr : cl.key.c_str(), cl.insecure, port, port == &null_port || dds);
  if (v2_rc != 0) return v2_rc;
  // Constructed before the loop: the cycle itself never allocates (tests/unit/control/control_noalloc).
  static lieact::app::ControllerNode node(clock, *port, opt, mxt.get());
  v2.on_new_session([] { node.restart_sequence(); });
  if (!node.start()) {
    static_cast<void>(node.report());
    return 3;
  }
#ifdef LIEACT_CONTROLLER_DDS
  if (dds_fd >= 0)
    lieact::app::start_dds_input(dds_fd, node.inbox_producer(), clock, static_cast<unsigned>(cl.dds_domain),
                                 cl.secure.size() == 2 ? cl.secure[0].c_str() : nullptr,
                                 cl.secure.size() == 2 ? cl.secure[1].c_str() : nullptr);
#endif
  lieact::board::write("controller: ready\n");
  for (std::uint32_t i = 0; i < cycles; ++i) {
    node.cycle();
    static_cast<void>(node.wait_next());
  }
  node.stop();
  const int bad = node.report();
  v2.report();
  if (mxt) {
    print_mxt(*mxt);
    const auto& r = robot_sock.rtt();
    std::printf("mxt_rtt_us: n %llu p50 %.1f p99 %.1f max %.1f\n", static_cast<unsigned long long>(r.count()),
                static_cast<double>(r.p50()) * 1e-3, static_cast<double>(r.p99()) * 1e-3, static_cast<double>(r.max()) * 1e-3);
  }
#ifdef LIEACT_CONTROLLER_DDS
  if (dds) lieact::app::stop_dds_input();
#endif
  return bad == 0 ? 0 : 1;
}
