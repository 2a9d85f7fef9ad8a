#pragma once
// The command-line words of the controller images (lieact/board/options.hpp): every word any
// controller takes is defined once here, and each image's table lists the ones it reads.
// The MPS2 images read them from the semihosting command line (`refuse_bad_words` ends the
// image with exit 64, EX_USAGE, on a bad word); the Linux controller turns its table into
// CLI11 options (controller_linux.cpp: `lieact_controller --help`).
#include <lieact/board/board.hpp>
#include <lieact/board/options.hpp>

namespace lieact::app::words {

using board::options::Kind;
using board::options::Option;

/// A word's help text, for lieact_controller --help: the bare-metal images (LIEACT_BOARD_CPU_HZ)
/// never print it and keep the flash (about 0.5 KiB in the production image).
constexpr const char* help(const char* text) noexcept {
#ifdef LIEACT_BOARD_CPU_HZ
  static_cast<void>(text);
  return "";
#else
  return text;
#endif
}

inline constexpr Option kCycles{"cycles", "cycles", 1400, 1, 1'000'000'000, help("control cycles to run (1400: about 10 s at the MXT period)"), Kind::Number};
inline constexpr Option kPeriodUs{"period_us", "us", 7110, 250, 100'000, help("the control period (7110: the MXT period)"), Kind::Number};
inline constexpr Option kDeadmanMs{"deadman_ms", "ms", 500, 0, 60'000, help("the command link's deadman (0: off)"), Kind::Number};
inline constexpr Option kWatchdogCycles{"watchdog_cycles", "cycles", 8, 1, 100'000, help("the task's feedback watchdog"), Kind::Number};
inline constexpr Option kMxtLostAfter{"mxt_lost_after", "cycles", 3, 1, 10'000, help("MXT: the link is lost after this many missed replies in a row"), Kind::Number};
inline constexpr Option kMxtDeadlineCycles{"mxt_deadline_cycles", "cycles", 2, 1, 100, help("MXT: a reply's deadline"), Kind::Number};
inline constexpr Option kSelfFeed{"selffeed", "", 0, 0, 1, help("1: no host, the node moves its own target on a circle"), Kind::Number};
inline constexpr Option kStatusEvery{"status_every", "cycles", 2, 1, 1000, help("a status frame every this many cycles"), Kind::Number};
inline constexpr Option kIdleSpin{"idle_spin", "iterations", 0, 0, 1'000'000, help("idle in a delay loop of n iterations instead of WFI (0: WFI)"), Kind::Number};
inline constexpr Option kOverrunStop{"overrun_stop", "cycles", 3, 1, 1'000'000'000, help("consecutive overruns before the late-cycle stop"), Kind::Number};
inline constexpr Option kKey{"key", "", 0, 0, 0, help("wire v2: the key file (read over semihosting)"), Kind::Text};
inline constexpr Option kBoot{"boot", "", 0, 0, 0, help("wire v2: the persistent boot counter file"), Kind::Text};
inline constexpr Option kInsecureV1{"insecure-v1", "", 0, 0, 1, help("the unauthenticated v1 link, by name"), Kind::Flag};
inline constexpr Option kIp{"ip", "", 0, 0, 0, help("the board's IPv4 address (10.0.0.2)"), Kind::Text};
inline constexpr Option kMask{"mask", "", 0, 0, 0, help("the netmask (255.255.255.0)"), Kind::Text};
inline constexpr Option kLink{"link", "", 0, 0, 0, help("the wire stream's link: uart (UART0, the default) or udp (LAN9118 + lwIP, 10.0.2.15)"), Kind::Text};
inline constexpr Option kUdpPort{"udp_port", "port", 5700, 1, 65535, help("link=udp: the board's UDP port"), Kind::Number};
inline constexpr Option kRobot{"robot", "", 0, 0, 0, help("the robot controller, <ip>[:<port>][:joint|:xyz] (10.0.0.1:10000, joint moves)"), Kind::Text};

/// The M4F / M3 controller image (controller_mps2.cpp).
inline constexpr Option kMps2[] = {kCycles, kPeriodUs, kSelfFeed, kStatusEvery, kDeadmanMs, kOverrunStop, kIdleSpin, kKey, kBoot,
                                   kInsecureV1, kLink, kUdpPort};
/// The production MXT image (controller_mps2_mxt.cpp): runs until reset unless cycles= is given.
inline constexpr Option kMps2Mxt[] = {Option{"cycles", "cycles", 0, 0, 1'000'000'000, help("control cycles to run (0: until reset)"), Kind::Number}, kPeriodUs, kDeadmanMs, kOverrunStop, kIp, kMask, kRobot,
                                      kKey, kBoot, kInsecureV1};
/// The MXT HIL image (controller_mps2_mxt_test.cpp).
inline constexpr Option kMps2MxtTest[] = {kCycles, kPeriodUs, kOverrunStop, kIp, kMask, kRobot};
/// The Linux controller's words (controller_linux.cpp; its --options are CLI11's own).
inline constexpr Option kLinux[] = {kCycles, kPeriodUs, kDeadmanMs, kWatchdogCycles, kMxtLostAfter, kMxtDeadlineCycles};

/// The robot controller of robot= on the MXT images: its address, port and how moves are sent,
/// spelt as the Linux controller's --robot mxt:<ip>:<port>[:joint|:xyz] after its "mxt:".
struct RobotWord {
  std::uint32_t ip = 0x0A000001u;  ///< 10.0.0.1, host byte order
  std::uint16_t port = 10000;      ///< the MXT port (hal::mxt::kDefaultPort)
  bool xyz = false;                ///< moves as XYZ poses (send type 1) instead of joints (2)
};

/// The whole of v[0..n) is an IPv4 address a.b.c.d (four decimal parts of 1-3 digits, 0..255
/// each) followed, when `endpoint`, by [:<port>][:joint|:xyz] (port 1..65535, at most 5 digits;
/// port and mode default to RobotWord's): into `out`; false, `out` unchanged, for anything else
/// (a bad address or port, an unknown mode, anything after the address, port or mode).
constexpr bool parse_address(const char* v, std::size_t n, RobotWord& out, bool endpoint) noexcept {
  RobotWord r;
  r.ip = 0;
  std::size_t k = 0;
  const auto digit = [&](std::size_t i) noexcept { return i < n && v[i] >= '0' && v[i] <= '9'; };
  // Parts 0-3: the address, each after a '.' but the first; part 4: the port, after a ':'.
  for (int part = 0; part < 5; ++part) {
    if (part == 4 && !(endpoint && k < n && v[k] == ':' && digit(k + 1))) break;
    if (part > 0 && (k == n || v[k++] != (part < 4 ? '.' : ':'))) return false;
    std::uint32_t x = 0;
    std::size_t digits = 0;
    for (; digit(k) && digits < (part < 4 ? 3u : 5u); ++k, ++digits) x = x * 10u + static_cast<std::uint32_t>(v[k] - '0');
    if (digits == 0 || x > (part < 4 ? 255u : 65535u)) return false;
    if (part < 4) {
      r.ip = (r.ip << 8) | x;
    } else {
      if (x == 0) return false;
      r.port = static_cast<std::uint16_t>(x);
    }
  }
  if (k < n) {
    if (!endpoint || v[k] != ':') return false;
    const std::size_t m = n - k - 1;
    r.xyz = board::options::detail::same(v + k + 1, m, "xyz");
    if (!r.xyz && !board::options::detail::same(v + k + 1, m, "joint")) return false;
  }
  out = r;
  return true;
}

/// robot=: <a.b.c.d>[:<port>][:joint|:xyz], the whole of v[0..n) (parse_address).
constexpr bool parse_robot(const char* v, std::size_t n, RobotWord& out) noexcept { return parse_address(v, n, out, true); }

/// ip=, mask=: the whole of v[0..n) is one address a.b.c.d, in host byte order into `out`.
constexpr bool parse_ipv4(const char* v, std::size_t n, std::uint32_t& out) noexcept {
  RobotWord r;
  if (!parse_address(v, n, r, false)) return false;
  out = r.ip;
  return true;
}

/// The semihosting command line into `cmd`; 0, or 64 after a line saying it does not fit (the
/// debug host refuses a buffer too small: the words would otherwise all be lost silently).
inline int read_cmdline(char* cmd, std::size_t cap) noexcept {
  if (lieact_board_cmdline(cmd, cap) >= 0) return 0;
  board::write("controller: the command line does not fit the image's buffer (or cannot be read)\n");
  return 64;
}

/// Reads the image's words from `cmd` (the semihosting command line: the image's name first).
/// On a bad word prints it (a bad number with its word's form, range and default:
/// describe_error) and the names of the words the image takes, and returns 64 (the image exits
/// with it); 0 to go on.
template <std::size_t N>
int refuse_bad_words(board::options::Words<N>& w, const char* cmd) noexcept {
  if (w.parse(cmd, true) == board::options::Error::None) return 0;
  char line[160];
  w.describe_error(line, sizeof line);
  board::write("controller: ");
  board::write(line);
  board::write("\ncontroller: the words:");
  for (std::size_t i = 0; i < N; ++i) {
    board::write(" ");
    board::write(w.option(i).name);
  }
  board::write("\n");
  return 64;
}

}  // namespace lieact::app::words
