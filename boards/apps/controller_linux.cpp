// The controller on the Linux board (native x86-64 or aarch64): CLOCK_MONOTONIC with absolute
// deadlines, SCHED_FIFO and locked memory where permitted, the wire stream on a unix socket
// (the host tool listens; this process connects) or a pseudo-terminal. The simulated arm and
// gripper run in the process, as on the boards.
//   lieact_controller --link unix:<path> | --pty | --dds <domain> [--secure <dir> <identity>]
//                     [cycles=<n>] [period_us=<p>] [deadman_ms=<t>]
// --dds (host builds with Cyclone DDS): controller_dds.cpp, docs/transport.md.
#include "controller_node.hpp"

#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/posix/serial.hpp>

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
#include <memory>

extern "C" void lieact_board_set_args(int argc, char** argv);
#ifdef LIEACT_CONTROLLER_DDS
namespace lieact::app {
void start_dds_input(int fd, unsigned domain, const char* sec_dir, const char* sec_who);
void stop_dds_input();
}  // namespace lieact::app
#endif

namespace {

std::uint32_t arg(int argc, char** argv, const char* word, std::uint32_t fallback) {
  const std::size_t n = std::strlen(word);
  for (int i = 1; i < argc; ++i)
    if (std::strncmp(argv[i], word, n) == 0) return static_cast<std::uint32_t>(std::strtoul(argv[i] + n, nullptr, 10));
  return fallback;
}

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

void try_realtime() {
  sched_param sp{};
  sp.sched_priority = 80;
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    std::fprintf(stderr, "controller: SCHED_FIFO not permitted (%s): running at normal priority\n", std::strerror(errno));
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "controller: mlockall not permitted (%s)\n", std::strerror(errno));
}

}  // namespace

int main(int argc, char** argv) {
  lieact_board_set_args(argc, argv);
  // A peer that closes the stream must not end the controller: writes then fail (counted).
  ::signal(SIGPIPE, SIG_IGN);
  const char* link = nullptr;
  bool pty = false;
  const char* dds = nullptr;
  const char* sec[2] = {nullptr, nullptr};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--link") == 0 && i + 1 < argc) link = argv[++i];
    if (std::strcmp(argv[i], "--pty") == 0) pty = true;
    if (std::strcmp(argv[i], "--dds") == 0 && i + 1 < argc) dds = argv[++i];
    if (std::strcmp(argv[i], "--secure") == 0 && i + 2 < argc) {
      sec[0] = argv[++i];
      sec[1] = argv[++i];
    }
  }
  lieact::app::NodeOptions opt;
  opt.period_ns = static_cast<lieact::TimeNs>(arg(argc, argv, "period_us=", 7110u)) * 1000;
  const std::uint32_t cycles = arg(argc, argv, "cycles=", 1400u);
  // The whole socket receive buffer (about 208 KiB by default) in one cycle, if need be.
  opt.link_bytes_per_cycle = 256u * 1024u;
  opt.command_timeout_ns = static_cast<lieact::TimeNs>(arg(argc, argv, "deadman_ms=", 500u)) * 1'000'000;

  std::unique_ptr<lieact::hal::FdSerialPort> port;
  if (link != nullptr && std::strncmp(link, "unix:", 5) == 0) {
    const int fd = connect_unix(link + 5);
    if (fd < 0) {
      std::fprintf(stderr, "controller: cannot connect to %s: %s\n", link + 5, std::strerror(errno));
      return 2;
    }
    port = std::make_unique<lieact::hal::FdSerialPort>(fd, true);
  } else if (pty) {
    auto p = std::make_unique<lieact::hal::PtySerialPort>();
    if (p->start(115200) != lieact::hal::HalStatus::Ok) {
      std::fprintf(stderr, "controller: no pseudo-terminal\n");
      return 2;
    }
    std::printf("controller: pty %s\n", p->slave_name());
    port = std::move(p);
#ifdef LIEACT_CONTROLLER_DDS
  } else if (dds != nullptr) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      std::fprintf(stderr, "controller: socketpair: %s\n", std::strerror(errno));
      return 2;
    }
    port = std::make_unique<lieact::hal::FdSerialPort>(sv[0], true);
    lieact::app::start_dds_input(sv[1], static_cast<unsigned>(std::strtoul(dds, nullptr, 10)), sec[0], sec[1]);
#endif
  } else {
    std::fprintf(stderr, "usage: %s --link unix:<path> | --pty | --dds <domain> [cycles=<n>] [period_us=<p>]\n", argv[0]);
    return 64;
  }
  if (port->run_state() != lieact::hal::RunState::Started && port->start(115200) != lieact::hal::HalStatus::Ok) {
    std::fprintf(stderr, "controller: stream did not start\n");
    return 2;
  }
  try_realtime();
  static lieact::hal::PosixClock clock;
  // Constructed before the loop: the cycle itself never allocates (tests/unit/control_noalloc).
  static lieact::app::ControllerNode node(clock, *port, opt);
  if (!node.start()) {
    static_cast<void>(node.report());
    return 3;
  }
  lieact::board::write("controller: ready\n");
  for (std::uint32_t i = 0; i < cycles; ++i) {
    node.cycle();
    static_cast<void>(node.wait_next());
  }
#ifdef LIEACT_CONTROLLER_DDS
  if (dds != nullptr) lieact::app::stop_dds_input();
#endif
  return node.report() == 0 ? 0 : 1;
}
