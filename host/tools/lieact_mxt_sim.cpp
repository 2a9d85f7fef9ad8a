// lieact_mxt_sim: plays a Mitsubishi CR controller running `Mxt 1,1,<filter>` for an external
// controller (docs/mxt.md): binds UDP, answers every datagram with the monitor data it asks
// for (commanded, after the filter, encoder; joints, pulses, or XYZ: the model's tool pose of
// those joints, x y z in mm and A B C with R = Rz(C) Ry(B) Rx(A), docs/mxt.md), keeps the RV-6S joint range
// and per-cycle speed (a move beyond them is refused: error state, the arm holds), counts
// failed cycles (TCount) when the client is late, ends the session on command 255.
// Faults are seeded and reproducible. Every datagram is a line of the CSV log.
//
//   lieact_mxt_sim [--port 10000] [--log file.csv] [--drop P] [--drop-burst N@K] ... (--help)
//   P: probability per reply in [0, 1]; --speed-scale X: the controller's per-cycle limit is X
//   times the model's (a slower arm: it refuses moves a normal RV-6S accepts, the refusal run).
// Prints a summary on exit. Options, units, defaults and exit statuses: lieact_mxt_sim --help
// (0 pass, 1 a move was refused, 2 usage, 3 an error, 4 exited as if killed).
#include <lieact/host/cli.hpp>
#include <lieact/host/tool_main.hpp>
#include <lieact/hal/mxt/chain_pose.hpp>
#include <lieact/hal/mxt/sim_peer.hpp>
#include <lieact/hal/posix/udp_socket.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>

#include <arpa/inet.h>
#include <poll.h>
#include <signal.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace {

using lieact::TimeNs;
namespace mxt = lieact::hal::mxt;

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

TimeNs now_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<TimeNs>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

struct Options {
  std::string bind = "127.0.0.1";
  std::uint16_t port = mxt::kDefaultPort;
  std::string robot = "rv6s";
  float filter_ms = 0.0f;
  TimeNs period_ns = 7'110'000;
  std::uint64_t seed = 1;
  std::string log;
  mxt::PeerFaults faults;
  std::uint64_t burst_n = 0, burst_at = 0;
  std::uint64_t exit_after = 0;
  std::uint64_t sessions = 1;
  double speed_scale = 1.0;
  bool allow_any = false;
  bool quiet = false;
};

namespace cli = lieact::host::cli;

/// `--drop-burst N@K`: N replies dropped from the K-th datagram on (N >= 1, K >= 1).
bool read_burst(const std::string& v, long long& n, long long& at) {
  const auto sep = v.find('@');
  return sep != std::string::npos && cli::read_whole(v.substr(0, sep), 10, n) && cli::read_whole(v.substr(sep + 1), 10, at) &&
         n >= 1 && n <= 1'000'000 && at >= 1;
}

/// The command line (cli.hpp on CLI11): empty to go on, else the exit status.
std::optional<int> parse(int argc, char** argv, Options& o) {
  long long port = o.port, filter_ms = 0, period_us = 7110, seed = 1, delay_cycles = 0, late_us = 0, silent_after = 0,
            exit_after = 0, sessions = 1;
  double drop = 0, duplicate = 0, reorder = 0, corrupt = 0;
  std::string burst;
  cli::App app("lieact_mxt_sim",
               "Plays a Mitsubishi CR controller running `Mxt 1,1,<filter>` (docs/mxt.md) on UDP: answers every\n"
               "datagram with the monitor data it asks for, keeps the robot's joint range and per-cycle speed\n"
               "(a move beyond them is refused), counts late cycles (TCount) and ends the session on command\n"
               "255. Faults are seeded and reproducible; every datagram is a line of the CSV log (--log).\n"
               "Prints a summary at the exit.",
               {{0, "the sessions ended (--sessions) or a signal stopped it, no move refused"},
                {1, "a move was refused (the log says why)"},
                {3, "an error reported in one line (the address cannot be bound, the log cannot be written)"},
                {4, "exited as if killed (--exit-after)"}});
  app.add_option("--bind", o.bind, "the IPv4 address to bind")->capture_default_str();
  app.add_option("--port", port, "the UDP port")->capture_default_str()->transform(cli::whole(1, 65'535));
  app.add_option("--robot", o.robot, "the robot model")->capture_default_str()->check(cli::one_of({"rv6s", "rv6sl"}));
  app.add_option("--filter-ms", filter_ms, "the controller's filter time constant, ms (Mxt 1,1,<F>)")
      ->capture_default_str()
      ->transform(cli::whole(0, 10'000));
  app.add_option("--period-us", period_us, "the communication period, us")->capture_default_str()->transform(cli::whole(1, 1'000'000));
  app.add_option("--seed", seed, "seed of the faults")->capture_default_str()->transform(cli::whole(0));
  app.add_option("--log", o.log, "the CSV log of every datagram (none by default)");
  app.add_option("--drop", drop, "probability of dropping a reply")->capture_default_str()->check(cli::real(0, 1));
  app.add_option("--drop-burst", burst, "drop N replies from the K-th datagram on")
      ->type_name("<N>@<K>")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            long long n = 0, k = 0;
            return read_burst(v, n, k) ? std::string() : "'" + v + "' is not <N>@<K> (whole numbers >= 1)";
          },
          "", "burst"));
  app.add_option("--delay-cycles", delay_cycles, "every reply delayed by this many periods")
      ->capture_default_str()
      ->transform(cli::whole(0, 1000));
  app.add_option("--late-us", late_us, "every reply delayed by this many microseconds more")
      ->capture_default_str()
      ->transform(cli::whole(0, 10'000'000));
  app.add_option("--duplicate", duplicate, "probability of sending a reply twice")->capture_default_str()->check(cli::real(0, 1));
  app.add_option("--reorder", reorder, "probability of swapping a reply with the next")->capture_default_str()->check(cli::real(0, 1));
  app.add_option("--corrupt", corrupt, "probability of corrupting a reply")->capture_default_str()->check(cli::real(0, 1));
  app.add_option("--silent-after", silent_after, "stop answering after this many datagrams (keeps logging; 0: never)")
      ->capture_default_str()
      ->transform(cli::whole(0));
  app.add_option("--exit-after", exit_after, "exit as if killed after this many datagrams (0: never)")
      ->capture_default_str()
      ->transform(cli::whole(0));
  app.add_option("--sessions", sessions, "exit after the N-th end command (0: run until a signal)")
      ->capture_default_str()
      ->transform(cli::whole(0));
  app.add_option("--speed-scale", o.speed_scale, "the per-cycle speed limit as a fraction of the model's, in (0, 1]")
      ->capture_default_str()
      ->check(cli::real(1e-6, 1));
  app.add_flag("--allow-non-loopback", o.allow_any, "bind an address outside 127.0.0.0/8");
  app.add_flag("--quiet", o.quiet, "no line on stderr when a move is refused");
  if (const auto rc = app.parse_args(argc, argv)) return rc;
  in_addr addr{};
  if (::inet_pton(AF_INET, o.bind.c_str(), &addr) != 1) return app.usage_error("--bind: '" + o.bind + "' is not an IPv4 address");
  o.port = static_cast<std::uint16_t>(port);
  o.filter_ms = static_cast<float>(filter_ms);
  o.period_ns = static_cast<TimeNs>(period_us) * 1000;
  o.seed = static_cast<std::uint64_t>(seed);
  o.faults.drop = drop;
  o.faults.duplicate = duplicate;
  o.faults.reorder = reorder;
  o.faults.corrupt = corrupt;
  o.faults.silent_after = static_cast<std::uint64_t>(silent_after);
  o.exit_after = static_cast<std::uint64_t>(exit_after);
  o.sessions = static_cast<std::uint64_t>(sessions);
  if (!burst.empty()) {
    long long n = 0, k = 0;
    (void)read_burst(burst, n, k);
    o.burst_n = static_cast<std::uint64_t>(n);
    o.burst_at = static_cast<std::uint64_t>(k);
  }
  o.faults.delay_ns = static_cast<TimeNs>(delay_cycles) * o.period_ns + static_cast<TimeNs>(late_us) * 1000;
  return std::nullopt;
}

/// Order statistics of a sample (p50, p99, max), for the summary.
struct Stats {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  double q(double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  }
};

struct Logger {
  std::FILE* csv = nullptr;
  const mxt::SimPeer<>* peer = nullptr;
  const Options* opt = nullptr;
  int axes = 6;
  TimeNs t0 = -1, last_rx = -1;
  Stats interval_err_us;     ///< arrival interval minus the period, move datagrams of a session
  double max_step_ratio = 0; ///< accepted |step| / (qd_max period), worst joint
  double min_margin = 1e9;   ///< closest move sent to a joint limit (rad; < 0: beyond)
  double max_follow = 0;     ///< max |commanded - encoder| (rad)
  std::uint16_t last_error = 0;
  std::array<float, mxt::kAxes> prev_cmd{};
  bool have_prev = false;
  std::uint64_t ends = 0;
  std::uint64_t xyz_moves = 0;  ///< moves sent as XYZ poses (send type 1)

  static void seen(void* ctx, TimeNs now, const mxt::Datagram& d, std::size_t n, mxt::Fate f) {
    static_cast<Logger*>(ctx)->line(now, d, n, f);
  }

  void line(TimeNs now, const mxt::Datagram& d, std::size_t n, mxt::Fate fate) {
    const mxt::ControllerModel& m = peer->model();
    const mxt::ControllerConfig& c = m.config();
    if (t0 < 0) t0 = now;
    const TimeNs interval = last_rx >= 0 ? now - last_rx : 0;
    last_rx = now;
    const bool move = n == mxt::kDatagramSize && d.command == 1;
    if (move && have_prev && m.session() == mxt::Session::Active)
      interval_err_us.add(std::fabs(static_cast<double>(interval - opt->period_ns)) * 1e-3);
    const bool xyz = move && d.send_type == static_cast<std::uint16_t>(mxt::DataType::Pose);
    if (xyz) ++xyz_moves;
    // Every joint move sent, refused or not, and every accepted XYZ move (its joints are the
    // model's solution; a refused pose has none): how close to a joint limit.
    if (move && (!xyz || m.error() == mxt::ControllerError::None)) {
      for (int i = 0; i < axes; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double q = static_cast<double>(xyz ? m.commanded()[k] : d.payload.real(i));
        min_margin = std::min({min_margin, q - static_cast<double>(c.q_min[k]), static_cast<double>(c.q_max[k]) - q});
      }
    }
    if (move && m.error() == mxt::ControllerError::None) {
      for (int i = 0; i < axes; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double q = static_cast<double>(m.commanded()[k]);
        if (have_prev) {
          const double step = std::fabs(q - static_cast<double>(prev_cmd[k])) / (static_cast<double>(c.qd_max[k]) * static_cast<double>(opt->period_ns) * 1e-9);
          max_step_ratio = std::max(max_step_ratio, step);
        }
        max_follow = std::max(max_follow, std::fabs(q - static_cast<double>(m.encoder()[k])));
      }
      prev_cmd = m.commanded();
      have_prev = true;
    }
    if (n == mxt::kDatagramSize && d.command == 255) {
      ++ends;
      have_prev = false;
    }
    if (m.error() != mxt::ControllerError::None && last_error == 0 && !opt->quiet)
      std::fprintf(stderr, "lieact_mxt_sim: move refused (%s) at datagram %llu, ccount %u\n", mxt::to_string(m.error()),
                   static_cast<unsigned long long>(peer->counters().received), d.ccount);
    last_error = static_cast<std::uint16_t>(m.error());
    if (csv == nullptr) return;
    std::fprintf(csv, "%.6f,%llu,%u,%u,%u,%s,%s,%u,%.1f", static_cast<double>(now - t0) * 1e-9,
                 static_cast<unsigned long long>(peer->counters().received), d.ccount, d.command, static_cast<unsigned>(n),
                 mxt::to_string(fate), mxt::to_string(m.error()), m.tcount(), static_cast<double>(interval) * 1e-3);
    for (int i = 0; i < axes; ++i) std::fprintf(csv, ",%.7f", static_cast<double>(n == mxt::kDatagramSize ? d.payload.real(i) : 0.0f));
    for (int i = 0; i < axes; ++i) std::fprintf(csv, ",%.7f", static_cast<double>(m.commanded()[static_cast<std::size_t>(i)]));
    for (int i = 0; i < axes; ++i) std::fprintf(csv, ",%.7f", static_cast<double>(m.encoder()[static_cast<std::size_t>(i)]));
    std::fprintf(csv, "\n");
  }

  void header() {
    if (csv == nullptr) return;
    std::fprintf(csv, "t_s,datagram,ccount,command,size,fate,error,tcount,interval_us");
    for (const char* g : {"sent", "cmd", "enc"})
      for (int i = 1; i <= axes; ++i) std::fprintf(csv, ",%s_j%d", g, i);
    std::fprintf(csv, "\n");
  }
};

template <typename Model>
mxt::ControllerConfig config_for(const Model& m, const Options& o, const lieact::RobotModel<double, 6>& kin) {
  mxt::ControllerConfig c = mxt::controller_config(m.limits, m.ready, o.period_ns, o.filter_ms);
  // XYZ feedback (reply types 1, 4, 7) and XYZ moves (send type 1): the model's tool pose in
  // double, x, y, z (mm) and A, B, C (rad), and the joints of a commanded pose next to the
  // commanded joints (docs/mxt.md).
  c.pose = mxt::ChainPose<double, 6>::pose;
  c.pose_ctx = &kin.chain;
  c.joints = mxt::ChainPose<double, 6>::joints;
  c.joints_ctx = &kin.chain;
  return c;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  Options o;
  if (const auto rc = parse(argc, argv, o)) return *rc;
  mxt::ControllerConfig cfg;
  static lieact::RobotModel<double, 6> kin;
  if (o.robot == "rv6s") {
    kin = lieact::models::rv6s<double>();
    cfg = config_for(lieact::models::rv6s<float>(), o, kin);
  } else {  // rv6sl (the parser takes no other word)
    kin = lieact::models::rv6sl<double>();
    cfg = config_for(lieact::models::rv6sl<float>(), o, kin);
  }
  for (auto& v : cfg.qd_max) v = static_cast<float>(static_cast<double>(v) * o.speed_scale);

  in_addr addr{};
  static_cast<void>(::inet_pton(AF_INET, o.bind.c_str(), &addr));  // checked by parse
  lieact::hal::UdpSocket sock(o.allow_any);
  static mxt::SimPeer<> peer(sock, cfg, o.seed);
  peer.faults = o.faults;
  const lieact::hal::Endpoint local{ntohl(addr.s_addr), o.port};
  if (sock.open(local) != lieact::hal::HalStatus::Ok) {
    std::fprintf(stderr, "lieact_mxt_sim: cannot bind %s:%u (%s)%s\n", o.bind.c_str(), o.port, std::strerror(sock.last_errno()),
                 lieact::hal::UdpSocket::is_loopback(local.address) || o.allow_any ? "" : ": not loopback (--allow-non-loopback)");
    return lieact::host::kExitError;
  }
  Logger log;
  log.peer = &peer;
  log.opt = &o;
  log.axes = cfg.axes;
  if (!o.log.empty()) {
    log.csv = std::fopen(o.log.c_str(), "w");
    if (log.csv == nullptr) {
      std::fprintf(stderr, "lieact_mxt_sim: cannot write %s\n", o.log.c_str());
      return lieact::host::kExitError;
    }
    log.header();
  }
  peer.set_observer(&Logger::seen, &log);
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);
  std::printf("lieact_mxt_sim: %s on %s:%u, period %.3f ms, filter %.0f ms, seed %llu\n", o.robot.c_str(), o.bind.c_str(),
              o.port, static_cast<double>(o.period_ns) * 1e-6, static_cast<double>(o.filter_ms),
              static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);

  bool killed = false;
  bool burst_done = o.burst_n == 0;
  while (g_stop == 0) {
    const TimeNs due = peer.next_due();
    const TimeNs now = now_ns();
    int timeout_ms = 100;
    if (due != lieact::kTimeMax) timeout_ms = due <= now ? 0 : static_cast<int>(std::min<TimeNs>((due - now) / 1'000'000 + 1, 100));
    pollfd pf{sock.fd(), POLLIN, 0};
    static_cast<void>(::poll(&pf, 1, timeout_ms));
    if (!burst_done && peer.counters().received + 1 >= o.burst_at) {
      peer.faults.burst_drop = static_cast<std::uint32_t>(o.burst_n);
      burst_done = true;
    }
    peer.pump(now_ns());
    if (o.exit_after != 0 && peer.counters().received >= o.exit_after) {
      killed = true;
      break;
    }
    if (o.sessions != 0 && log.ends >= o.sessions) break;
  }
  if (log.csv != nullptr) std::fclose(log.csv);
  const auto& pc = peer.counters();
  const auto& mc = peer.model().counters();
  std::printf("lieact_mxt_sim: %s\n", killed ? "exiting as if killed (--exit-after)" : "session over");
  std::printf("datagrams: %llu (null %llu, move %llu, end %llu, undecodable %llu)\n", static_cast<unsigned long long>(pc.received),
              static_cast<unsigned long long>(mc.nulls), static_cast<unsigned long long>(mc.moves),
              static_cast<unsigned long long>(mc.ends), static_cast<unsigned long long>(mc.bad));
  std::printf("replies: sent %llu, dropped %llu, duplicated %llu, reordered %llu, corrupted %llu, delayed %llu\n",
              static_cast<unsigned long long>(pc.sent), static_cast<unsigned long long>(pc.dropped),
              static_cast<unsigned long long>(pc.duplicated), static_cast<unsigned long long>(pc.reordered),
              static_cast<unsigned long long>(pc.corrupted), static_cast<unsigned long long>(pc.delayed));
  std::printf("refused: %llu (error %s)\n", static_cast<unsigned long long>(mc.refused), mxt::to_string(peer.model().error()));
  std::printf("tcount: %u\n", peer.model().tcount());
  std::printf("xyz_moves: %llu\n", static_cast<unsigned long long>(log.xyz_moves));
  std::printf("max_step_ratio: %.4f\n", log.max_step_ratio);
  std::printf("min_margin_rad: %.4f\n", log.have_prev || log.min_margin < 1e9 ? log.min_margin : 0.0);
  std::printf("max_follow_rad: %.5f\n", log.max_follow);
  std::printf("period_abs_error_us: n %zu p50 %.1f p99 %.1f max %.1f\n", log.interval_err_us.v.size(), log.interval_err_us.q(0.5),
              log.interval_err_us.q(0.99), log.interval_err_us.q(1.0));
  return killed ? 4 : (mc.refused != 0 ? 1 : 0);
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_mxt_sim", [&] { return tool_main(argc, argv); });
}
