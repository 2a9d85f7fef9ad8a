// lieact_timing: the timing and jitter report (docs/timing.md).
//
// 1. Linux: the control cycle of the controller application (boards/apps/controller_node.hpp:
//    control task + simulated RV-6S arm and gripper + WireLink) on the Linux board runtime
//    (PeriodicRunner: SCHED_FIFO and mlockall where permitted, absolute deadlines), fed
//    in-process through a SimSerialLink with COBS-framed feature frames of a target moving on a
//    circle around the start tool pose. Per cycle: period error (start - deadline) and the
//    execution time of node.cycle(). Allocations inside the timed cycle are counted.
// 2. cyclictest (rt-tests) for the same duration and interval: the machine's own latency
//    baseline, and the ratio of the control task's period error to it (p99, max).
// 3. QEMU (optional): instructions per control cycle of the Cortex-M4F controller image under
//    -icount shift=0 (1 instruction = 1 ns of guest time), its UART on a unix socket, fed with
//    a moving target; read from the image's "exec_ns:" report line.
// 4. The MXT cycle (optional, --mxt-sim and --mxt-controller): the Linux controller
//    (lieact_controller --link none --robot mxt:127.0.0.1:<port>, self-fed) drives
//    lieact_mxt_sim over loopback for --mxt-cycles cycles; the period error of the datagrams as
//    the simulator received them (its CSV log's interval_us column minus the period) and the
//    round-trip time as the controller measured it (datagram sent -> its reply received, the
//    controller's mxt_rtt_us line).
// 5. The M4F MXT cycle (optional, --mxt-m4f-image with --mxt-m4f-script, --qemu-run and
//    --mxt-sim): the M4F HIL image lieact_controller_mxt_test (self-fed) against lieact_mxt_sim
//    over its emulated LAN9118 in a network namespace (tests/hil/run-mxt-m4f.sh creates it; the
//    report says so when it cannot); the same two figures, the round trip from the image's
//    mxt_rtt_ns line (datagram handed to lwIP -> the reply taken in while the loop waits).
// Writes timing.md and SVG histograms with --out. Reports numbers only: no pass/fail on wall
// clock; the exit status is non-zero only on usage errors (2) and tool errors (3, one line);
// lieact_timing --help lists the options with units and defaults.
//
//   lieact_timing [--period-us <us>]... [--cycles <n>] [--out <dir>] [--priority <1..99>]
//                 [--cpu <n>] [--no-cyclictest] [--cyclictest <path>]
//                 [--m4f-image <elf> --qemu-run <qemu-run.sh> [--m4f-cycles <n>]]
//                 [--mxt-sim <lieact_mxt_sim> --mxt-controller <lieact_controller> [--mxt-cycles <n>]]
//                 [--mxt-m4f-image <elf> --mxt-m4f-script <run-mxt-m4f.sh> [--mxt-m4f-cycles <n>]]
#include <lieact/host/cli.hpp>
#include "../../boards/apps/controller_node.hpp"

#include <lieact/board/periodic_runner.hpp>
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/sim/sim_serial.hpp>
#include <lieact/host/child_process.hpp>
#include <lieact/host/report.hpp>
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/codec.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/utsname.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;
extern "C" void lieact_board_set_args(int argc, char** argv);

// ---- allocation counter: every operator new while a timed cycle runs is counted ----
namespace {
std::atomic<bool> g_in_cycle{false};
std::atomic<std::uint64_t> g_cycle_allocs{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_in_cycle.load(std::memory_order_relaxed)) g_cycle_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace {

using lieact::TimeNs;
namespace rep = lieact::host;
namespace st = lieact::host::stream;
namespace app = lieact::app;

constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kS = 1'000'000'000;

struct Options {
  std::vector<std::uint32_t> periods_us;
  std::uint64_t cycles = 5000;
  std::string out_dir;
  int priority = 80;
  int cpu = -1;
  bool cyclictest = true;
  std::string cyclictest_path = "cyclictest";
  std::string m4f_image, qemu_run;
  std::uint32_t m4f_cycles = 700;
  std::string mxt_sim, mxt_controller;
  std::uint32_t mxt_cycles = 1400;
  std::string mxt_m4f_image, mxt_m4f_script;
  std::uint32_t mxt_m4f_cycles = 700;
  double radius_m = 0.03;   ///< target circle radius
  double rev_s = 4.0;       ///< seconds per revolution
};

/// A tool error (not a usage error): one line and exit status 3 through guarded_main.
[[noreturn]] void die(const std::string& m) { throw std::runtime_error(m); }

/// Reads the command line into `o`. Empty: go on; otherwise the exit status (0 after --help,
/// 2 after a usage error).
std::optional<int> parse(int argc, char** argv, Options& o) {
  namespace cli = lieact::host::cli;
  cli::App app("lieact_timing",
               "The timing and jitter report (docs/timing.md): the control cycle of the controller application on\n"
               "the Linux board runtime, the cyclictest baseline, optionally the M4F image's instructions per cycle\n"
               "under QEMU and the MXT cycle against lieact_mxt_sim. Writes timing.md and the figures with --out.\n"
               "Reports numbers only: no pass/fail on wall clock.",
               {{0, "the runs were done (and the report written with --out)"},
                {1, "not used (the report has no pass/fail on wall clock)"},
                {3, "an error reported in one line (the node or the runner did not start, a file cannot be written, ...)"}});
  app.add_option("--period-us", o.periods_us, "a control period to measure, us (repeatable; default 1000 and 7110)")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false)
      ->transform(cli::whole(50, 1'000'000));
  app.add_option("--cycles", o.cycles, "control cycles per period")->capture_default_str()->transform(cli::whole(10, 10'000'000));
  app.add_option("--out", o.out_dir, "the report's folder (timing.md, figures, CSV); none: print only");
  app.add_option("--priority", o.priority, "SCHED_FIFO priority of the control thread")->capture_default_str()->transform(cli::whole(1, 99));
  app.add_option("--cpu", o.cpu, "pin the control thread to this CPU (-1: no affinity)")->capture_default_str()->transform(cli::whole(-1, 1023));
  bool no_cyclictest = false;
  app.add_flag("--no-cyclictest", no_cyclictest, "do not run the cyclictest baseline");
  app.add_option("--cyclictest", o.cyclictest_path, "the cyclictest program")->capture_default_str();
  CLI::Option* image = app.add_option("--m4f-image", o.m4f_image, "the Cortex-M4F controller image to count instructions of");
  image->needs(app.add_option("--qemu-run", o.qemu_run, "boards/cortex-m/qemu-run.sh (with --m4f-image)"));
  app.add_option("--m4f-cycles", o.m4f_cycles, "control cycles of the M4F image under QEMU")
      ->capture_default_str()
      ->transform(cli::whole(50, 10'000'000));
  CLI::Option* sim = app.add_option("--mxt-sim", o.mxt_sim,
                                    "the lieact_mxt_sim program (with --mxt-controller, --mxt-m4f-image or both)");
  CLI::Option* ctl = app.add_option("--mxt-controller", o.mxt_controller, "the Linux lieact_controller program (with --mxt-sim)");
  ctl->needs(sim);
  app.add_option("--mxt-cycles", o.mxt_cycles, "MXT cycles of the controller against the simulator")
      ->capture_default_str()
      ->transform(cli::whole(20, 10'000'000));
  CLI::Option* m4f_mxt = app.add_option("--mxt-m4f-image", o.mxt_m4f_image,
                                        "the M4F HIL image lieact_controller_mxt_test to time against lieact_mxt_sim "
                                        "(with --mxt-m4f-script, --qemu-run and --mxt-sim; needs network namespaces)");
  m4f_mxt->needs(app.add_option("--mxt-m4f-script", o.mxt_m4f_script, "tests/hil/run-mxt-m4f.sh (with --mxt-m4f-image)"));
  m4f_mxt->needs(sim);
  m4f_mxt->needs(app.get_option("--qemu-run"));
  app.add_option("--mxt-m4f-cycles", o.mxt_m4f_cycles, "MXT cycles of the M4F image against the simulator")
      ->capture_default_str()
      ->transform(cli::whole(20, 10'000'000));
  if (const auto rc = app.parse_args(argc, argv)) return rc;
  if (sim->count() != 0 && ctl->count() == 0 && m4f_mxt->count() == 0)
    return app.usage_error("--mxt-sim is for --mxt-controller or --mxt-m4f-image (the part it times)");
  o.cyclictest = !no_cyclictest;
  if (o.periods_us.empty()) o.periods_us = {1000, 7110};
  return std::nullopt;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string read_first_line(const std::string& path) {
  std::ifstream f(path);
  std::string s;
  std::getline(f, s);
  return s;
}

struct Machine {
  std::string kernel, version, cpu_model, loadavg;
  long cores = 0;
  bool preempt_rt = false;
};

Machine machine_facts() {
  Machine m;
  utsname u{};
  if (::uname(&u) == 0) {
    m.kernel = std::string(u.sysname) + " " + u.release + " " + u.machine;
    m.version = u.version;
  }
  m.cores = ::sysconf(_SC_NPROCESSORS_ONLN);
  m.preempt_rt = read_first_line("/sys/kernel/realtime") == "1" || m.version.find("PREEMPT_RT") != std::string::npos;
  std::ifstream ci("/proc/cpuinfo");
  for (std::string line; std::getline(ci, line);)
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      if (c != std::string::npos) m.cpu_model = line.substr(c + 2);
      break;
    }
  m.loadavg = read_first_line("/proc/loadavg");
  return m;
}

// ------------------------------------------------------------------------------------------
// 1. The control cycle on the Linux board runtime

struct LinuxRun {
  std::uint32_t period_us = 0;
  std::vector<double> period_error_us, exec_us;
  rep::Percentiles pe, ex;
  std::uint64_t overruns_exec = 0;  ///< execution of node.cycle() > period
  lieact::board::RunnerStats stats{};
  std::uint64_t allocs = 0;
  std::uint64_t features_sent = 0, features_accepted = 0, commands_accepted = 0, status_sent = 0;
  std::uint64_t rejected_task = 0, rejected_wire = 0, cobs_errors = 0, serial_overflow = 0;
  std::string state;
  double max_target_dist_mm = 0;
  bool started = false;
};

/// The feeder and the timed cycle: everything fixed before the runner starts, nothing
/// allocated in the callable.
class CycleHarness {
 public:
  using Link = lieact::hal::SimSerialLink<2048, 2048>;
  CycleHarness(app::ControllerNode& node, Link& link, lieact::hal::PosixClock& clock,
               const lieact::SE3<double>& start, const Options& o, std::vector<TimeNs>& exec)
      : node_(node), link_(link), clock_(clock), start_(start), radius_(o.radius_m),
        omega_(2.0 * M_PI / o.rev_s), exec_(exec) {}

  void operator()(const lieact::board::CycleInfo& c) noexcept {
    const TimeNs now = clock_.now();
    if (t0_ < 0) t0_ = now;
    if (now - last_feature_ >= kFeatureEvery) {
      feed(now);
      last_feature_ = now;
    }
    static_cast<void>(link_.transfer());
    g_in_cycle.store(true, std::memory_order_relaxed);
    const TimeNs a = lieact::board::monotonic_now();
    node_.cycle();
    const TimeNs b = lieact::board::monotonic_now();
    g_in_cycle.store(false, std::memory_order_relaxed);
    if (c.index < exec_.size()) exec_[c.index] = b - a;
    static_cast<void>(link_.transfer());
    std::size_t got = 0;
    while (link_.a().read(drain_, sizeof drain_, got) != lieact::hal::HalStatus::WouldBlock && got > 0) {
    }
  }
  std::uint64_t features_sent() const noexcept { return features_sent_; }
  std::uint64_t feed_errors() const noexcept { return feed_errors_; }

 private:
  static constexpr TimeNs kFeatureEvery = 10 * kMs;  // 100 Hz, as the host streams them
  void feed(TimeNs now) noexcept {
    const double ang = omega_ * static_cast<double>(now - t0_) * 1e-9;
    // A circle through the start pose (no jump at the start), in the base x-y plane.
    const Eigen::Vector3d p = start_.translation() + radius_ * Eigen::Vector3d(std::cos(ang) - 1.0, std::sin(ang), 0.0);
    lieact::wire::FeatureMessage<double> m;
    m.source = 7;
    m.feature.s.setZero();
    m.feature.p = lieact::SE3<double>(start_.rotation(), p);
    m.feature.t = lieact::TimeSpan{now, now};
    const auto e = lieact::wire::encode_feature(m, seq_++, frame_, sizeof frame_);
    if (!e.ok()) {
      ++feed_errors_;
      return;
    }
    const auto r = lieact::wire::cobs_encode(frame_, e.size, enc_, sizeof enc_ - 1);
    if (!r.ok()) {
      ++feed_errors_;
      return;
    }
    enc_[r.size] = 0;
    std::size_t written = 0;
    if (link_.a().write(enc_, r.size + 1, written) != lieact::hal::HalStatus::Ok) ++feed_errors_;
    ++features_sent_;
  }

  app::ControllerNode& node_;
  Link& link_;
  lieact::hal::PosixClock& clock_;
  lieact::SE3<double> start_;
  double radius_, omega_;
  std::vector<TimeNs>& exec_;
  TimeNs t0_ = -1, last_feature_ = -kS;
  std::uint32_t seq_ = 1;
  std::uint64_t features_sent_ = 0, feed_errors_ = 0;
  std::uint8_t frame_[lieact::wire::kMaxFrameSize] = {};
  std::uint8_t enc_[lieact::wire::cobs_max_encoded_size(lieact::wire::kMaxFrameSize) + 1] = {};
  std::uint8_t drain_[512] = {};
};

LinuxRun run_linux(const Options& o, std::uint32_t period_us) {
  LinuxRun r;
  r.period_us = period_us;
  const TimeNs period = static_cast<TimeNs>(period_us) * 1000;
  // Constructed before the loop: the timed cycle never allocates (counted below).
  auto clock = std::make_unique<lieact::hal::PosixClock>();
  auto link = std::make_unique<CycleHarness::Link>();
  if (link->a().start(115200) != lieact::hal::HalStatus::Ok || link->b().start(115200) != lieact::hal::HalStatus::Ok)
    die("sim serial link did not start");
  app::NodeOptions no;
  no.period_ns = period;
  auto node = std::make_unique<app::ControllerNode>(*clock, link->b(), no);
  if (!node->start()) {
    static_cast<void>(node->report());
    die("the controller node did not start (configuration refused or arm not reachable)");
  }
  r.started = true;
  const auto model = lieact::models::rv6s<double>();
  Eigen::Matrix<double, 6, 1> q0;
  for (int i = 0; i < 6; ++i) q0(i) = static_cast<double>(node->arm().position()(i));
  const lieact::SE3<double> start = model.chain.forward_tool(q0);

  std::vector<TimeNs> exec(o.cycles, -1);
  std::vector<lieact::board::CycleSample> samples(o.cycles);
  CycleHarness h(*node, *link, *clock, start, o, exec);
  lieact::board::RunnerConfig rc;
  rc.period_ns = period;
  rc.priority = o.priority;
  rc.lock_memory = true;
  rc.max_cycles = o.cycles;
  rc.cpu = o.cpu;
  rc.quiet = true;
  lieact::board::PeriodicRunner runner;
  g_cycle_allocs.store(0);
  if (runner.start(rc, h, std::span<lieact::board::CycleSample>(samples)) != lieact::hal::HalStatus::Ok)
    die("the periodic runner did not start");
  runner.join();
  r.allocs = g_cycle_allocs.load();
  r.stats = runner.stats();
  const std::size_t n = runner.samples(samples.data(), samples.size());
  for (std::size_t i = 0; i < n; ++i) r.period_error_us.push_back(static_cast<double>(samples[i].period_error()) * 1e-3);
  for (TimeNs e : exec) {
    if (e < 0) continue;
    r.exec_us.push_back(static_cast<double>(e) * 1e-3);
    if (e > period) ++r.overruns_exec;
  }
  r.pe = rep::percentiles(r.period_error_us);
  r.ex = rep::percentiles(r.exec_us);
  r.features_sent = h.features_sent();
  const auto& c = node->task().counters();
  r.features_accepted = c.features_accepted;
  r.commands_accepted = c.commands_accepted;
  for (std::size_t k = 0; k < lieact::control::kRejectCount; ++k) r.rejected_task += c.rejected[k];
  const auto& l = node->link();
  for (std::size_t k = 0; k < lieact::hal::kWireErrorCount; ++k) r.rejected_wire += l.rejected[k];
  r.cobs_errors = l.cobs_errors;
  r.serial_overflow = l.serial_overflow;
  r.status_sent = l.status_sent;
  r.state = lieact::control::to_string(node->task().state());
  if (h.feed_errors() != 0) die("feature encoding failed " + std::to_string(h.feed_errors()) + " times");
  return r;
}

// ------------------------------------------------------------------------------------------
// 2. cyclictest baseline

struct CyclicRun {
  bool ran = false;
  std::string note;  ///< why it did not run, or how it ran
  std::string cmdline;
  rep::CyclictestResult res;
  rep::Percentiles p;  ///< from the histogram; max from cyclictest's own max
};

bool have_program(const std::string& prog) {
  return std::system(("command -v '" + prog + "' >/dev/null 2>&1").c_str()) == 0;
}

CyclicRun run_cyclictest(const Options& o, std::uint32_t period_us, std::uint64_t cycles, bool rt, const std::string& dir) {
  CyclicRun c;
  if (!o.cyclictest) {
    c.note = "not run (--no-cyclictest)";
    return c;
  }
  if (!have_program(o.cyclictest_path)) {
    c.note = "cyclictest not found (" + o.cyclictest_path + "; Debian rt-tests, host/tools/install-deps.sh): no baseline";
    return c;
  }
  const auto secs = static_cast<std::uint64_t>(std::ceil(static_cast<double>(cycles) * period_us * 1e-6));
  const std::string json = dir + "/cyclictest_" + std::to_string(period_us) + "us.json";
  const std::string log = dir + "/cyclictest_" + std::to_string(period_us) + "us.log";
  const std::uint32_t hist_us = 20000;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool with_rt = rt && attempt == 0;
    std::string cmd = o.cyclictest_path + " -q";
    if (with_rt) cmd += " -m -p " + std::to_string(o.priority);
    cmd += " -i " + std::to_string(period_us) + " -D " + std::to_string(secs < 1 ? 1 : secs) + " -h " +
           std::to_string(hist_us) + " --json=" + json;
    std::filesystem::remove(json);
    const int rc = std::system((cmd + " >'" + log + "' 2>&1").c_str());
    std::ifstream f(json);
    std::stringstream ss;
    ss << f.rdbuf();
    std::string err;
    auto res = f ? rep::parse_cyclictest_json(ss.str(), err) : std::nullopt;
    if (rc == 0 && res) {
      c.ran = true;
      c.cmdline = cmd;
      c.res = *res;
      c.p = rep::percentiles(res->histogram_us);
      c.p.max = res->max_us;  // includes samples beyond the histogram range
      c.note = with_rt ? "SCHED_FIFO priority " + std::to_string(o.priority) + ", memory locked"
                       : "normal priority (SCHED_FIFO / mlockall not permitted or not granted)";
      return c;
    }
    c.note = "cyclictest failed (exit " + std::to_string(rc) + (err.empty() ? "" : ", " + err) + "; log " + log + ")";
    if (!with_rt) break;
  }
  return c;
}

// ------------------------------------------------------------------------------------------
// 3. QEMU: instructions per cycle on the Cortex-M4F controller image


struct QemuRun {
  bool ran = false;
  std::string note;
  double n = 0, p50 = 0, p99 = 0, p999 = 0, max = 0;  ///< exec_ns = instructions (icount shift=0)
  double jitter_p50 = 0, jitter_max = 0;
  double cycles = 0, features_accepted = 0, features_sent = 0;
  int exit_code = -1;
  std::string exec_line, output;
};

/// "key: n A p50 B p99 C p99.9 D max E ..." -> the values; false when the line is missing.
bool parse_stats_line(const std::string& out, const std::string& key, double v[5], std::string* line = nullptr) {
  const auto at = out.find("\n" + key + ": n ");
  const std::size_t start = at == std::string::npos ? (out.rfind(key + ": n ", 0) == 0 ? 0 : std::string::npos) : at + 1;
  if (start == std::string::npos) return false;
  const std::string l = out.substr(start, out.find('\n', start) - start);
  if (line != nullptr) *line = l;
  const char* names[5] = {" n ", " p50 ", " p99 ", " p99.9 ", " max "};
  for (int i = 0; i < 5; ++i) {
    const auto k = l.find(names[i]);
    if (k == std::string::npos) return false;
    v[i] = std::strtod(l.c_str() + k + std::strlen(names[i]), nullptr);
  }
  return true;
}

double report_value(const std::string& out, const std::string& key, double fallback = -1) {
  const std::string k = "\n" + key + ": ";
  const auto at = out.find(k);
  if (at == std::string::npos) return fallback;
  return std::strtod(out.c_str() + at + k.size(), nullptr);
}

QemuRun run_qemu(const Options& o) {
  QemuRun q;
  if (o.m4f_image.empty()) {
    q.note = "skipped: no --m4f-image given";
    return q;
  }
  if (!std::filesystem::exists(o.m4f_image) || !std::filesystem::exists(o.qemu_run)) {
    q.note = "skipped: " + o.m4f_image + " or " + o.qemu_run + " does not exist";
    return q;
  }
  // The image feeds itself (selffeed=1: a target on a 3 cm circle, one feature per cycle), so
  // the count does not depend on a host stream whose clock the -icount guest cannot follow.
  std::optional<lieact::host::ChildProcess> child;
  try {
    child.emplace(std::vector<std::string>{o.qemu_run, "mps2-an386", o.m4f_image, "cycles=" + std::to_string(o.m4f_cycles), "selffeed=1"},
                  std::vector<std::string>{"LIEACT_QEMU_ICOUNT=0", "LIEACT_QEMU_TIMEOUT=180"});
  } catch (const std::exception& e) {
    die(e.what());
  }
  q.exit_code = child->wait(60 * kS);
  const std::string out = child->output();
  q.output = out;
  double v[5];
  if (!parse_stats_line(out, "exec_ns", v, &q.exec_line)) {
    std::cerr << out;
    q.note += "the image printed no exec_ns line (exit " + std::to_string(q.exit_code) + ")";
    return q;
  }
  q.ran = true;
  q.n = v[0];
  q.p50 = v[1];
  q.p99 = v[2];
  q.p999 = v[3];
  q.max = v[4];
  if (parse_stats_line(out, "jitter_ns", v)) {
    q.jitter_p50 = v[1];
    q.jitter_max = v[4];
  }
  q.cycles = report_value(out, "cycles");
  q.features_accepted = report_value(out, "features_accepted");
  return q;
}

// ------------------------------------------------------------------------------------------
// 4. The MXT cycle: the Linux controller against lieact_mxt_sim over loopback

struct MxtRun {
  bool ran = false;
  std::string note;
  rep::Percentiles period_err;  ///< |interval - period| of the datagrams at the simulator, us
  double signed_mean_us = 0;    ///< mean of interval - period (a drift shows here)
  double rtt_n = 0, rtt_p50 = 0, rtt_p99 = 0, rtt_max = 0;  ///< us, the controller's mxt_rtt_us
  std::string rtt_line, sim_line, state_line;
  std::uint64_t datagrams = 0;
};

/// The values after " n ", " p50 ", " p99 ", " max " of a "key: ..." line; false when missing.
bool parse_rtt_line(const std::string& out, const std::string& key, double v[4], std::string& line) {
  const auto at = out.find(key + ": n ");
  if (at == std::string::npos) return false;
  line = out.substr(at, out.find('\n', at) - at);
  const char* names[4] = {" n ", " p50 ", " p99 ", " max "};
  for (int i = 0; i < 4; ++i) {
    const auto k = line.find(names[i]);
    if (k == std::string::npos) return false;
    v[i] = std::strtod(line.c_str() + k + std::strlen(names[i]), nullptr);
  }
  return true;
}

/// interval_us between consecutive move datagrams (command 1), from the simulator's CSV log:
/// the null handshake and the end command are not on the period.
std::vector<double> mxt_intervals_us(const std::string& csv) {
  std::ifstream f(csv);
  std::string line;
  std::vector<double> v;
  if (!std::getline(f, line)) return v;
  int col = -1, cmd = -1, k = 0;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ','); ++k) {
    if (h == "interval_us") col = k;
    if (h == "command") cmd = k;
  }
  if (col < 0 || cmd < 0) return v;
  bool prev_move = false;
  while (std::getline(f, line)) {
    std::stringstream ls(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (static_cast<int>(cells.size()) <= std::max(col, cmd)) continue;
    const bool move = cells[static_cast<std::size_t>(cmd)] == "1";
    if (move && prev_move) v.push_back(std::strtod(cells[static_cast<std::size_t>(col)].c_str(), nullptr));
    prev_move = move;
  }
  return v;
}

/// n, p50, p99, max of a round-trip line into r, the times scaled to us.
void set_rtt(MxtRun& r, const double v[4], double to_us) {
  r.rtt_n = v[0];
  r.rtt_p50 = v[1] * to_us;
  r.rtt_p99 = v[2] * to_us;
  r.rtt_max = v[3] * to_us;
}

/// The period error and round-trip table of an MXT run.
std::string mxt_table(const MxtRun& m) {
  return "| quantity | n | p50 | p99 | max |\n|---|---:|---:|---:|---:|\n| datagram period error, us | " +
         std::to_string(m.period_err.n) + " | " + fmt("%.1f", m.period_err.p50) + " | " + fmt("%.1f", m.period_err.p99) +
         " | " + fmt("%.1f", m.period_err.max) + " |\n| round-trip time, us | " + fmt("%.0f", m.rtt_n) + " | " +
         fmt("%.1f", m.rtt_p50) + " | " + fmt("%.1f", m.rtt_p99) + " | " + fmt("%.1f", m.rtt_max) + " |\n\n";
}

/// The period error of the move datagrams in the simulator's log `csv` into r; false (with
/// r.note) when the log has no intervals.
bool period_error_of(const std::string& csv, double period_us, MxtRun& r) {
  const std::vector<double> iv = mxt_intervals_us(csv);
  r.datagrams = iv.size();
  std::vector<double> err;
  double sum = 0;
  for (double x : iv) {
    err.push_back(std::fabs(x - period_us));
    sum += x - period_us;
  }
  if (err.empty()) {
    r.note = "the simulator's log " + csv + " has no intervals";
    return false;
  }
  r.period_err = rep::percentiles(err);
  r.signed_mean_us = sum / static_cast<double>(err.size());
  return true;
}

/// What one MXT run leaves: the controller's report (its round-trip line `rtt_key`, times in
/// units of 1/`to_us` us), the simulator's summary and the simulator's datagram log.
struct MxtReport {
  std::string controller;
  const char* rtt_key;
  double to_us;
  std::string simulator;
  std::string csv;
};

/// The figures of an MXT run into r (round trip, the simulator's period line, the controller's
/// state line, the period error of the 7110 us datagrams). false with r.note when the report
/// has no round-trip line (`who` printed none; `status` says how the run ended, and `output`
/// goes to stderr) or the log has no intervals.
bool read_mxt_run(const MxtReport& m, const std::string& who, const std::string& status, const std::string& output, MxtRun& r) {
  double v[4];
  if (!parse_rtt_line(m.controller, m.rtt_key, v, r.rtt_line)) {
    r.note = who + " printed no " + m.rtt_key + " line (" + status + ")";
    std::cerr << output;
    return false;
  }
  set_rtt(r, v, m.to_us);
  parse_rtt_line(m.simulator, "period_abs_error_us", v, r.sim_line);
  const auto st = m.controller.find("\nstate: ");
  if (st != std::string::npos) r.state_line = m.controller.substr(st + 1, m.controller.find('\n', st + 1) - st - 1);
  return period_error_of(m.csv, 7110.0, r);
}

std::string read_file(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// 5. The M4F image against the simulator in the network namespace run-mxt-m4f.sh creates
/// (the script retries a run the shared host stalled, at most 3 times).
MxtRun run_mxt_m4f(const Options& o, const std::string& work) {
  MxtRun r;
  if (o.mxt_m4f_image.empty()) {
    r.note = "skipped: no --mxt-m4f-image given";
    return r;
  }
  const std::string dir = work + "/mxt-m4f";
  std::optional<lieact::host::ChildProcess> run;
  try {
    run.emplace(std::vector<std::string>{o.mxt_m4f_script, o.mxt_sim, o.qemu_run, o.mxt_m4f_image, dir,
                                         std::to_string(o.mxt_m4f_cycles)},
                std::vector<std::string>{"LIEACT_MXT_M4F_ARGS=overrun_stop=1000000"});
  } catch (const std::exception& e) {
    die(e.what());
  }
  const int rc = run->wait(3 * (static_cast<TimeNs>(o.mxt_m4f_cycles) * 7'110'000 * 4 + 60 * kS));
  const std::string out = run->output();
  if (rc == 77) {
    const auto at = out.find("SKIP: ");
    r.note = "skipped: " + (at == std::string::npos ? std::string("run-mxt-m4f.sh exit 77")
                                                   : out.substr(at + 6, out.find('\n', at) - at - 6));
    return r;
  }
  const MxtReport rep{read_file(dir + "/m4f-controller.txt"), "mxt_rtt_ns", 1e-3, read_file(dir + "/m4f-sim.txt"),
                      dir + "/m4f-sim.csv"};
  if (!read_mxt_run(rep, "the M4F image", "run-mxt-m4f.sh exit " + std::to_string(rc), out, r)) return r;
  if (rc != 0) r.note = "run-mxt-m4f.sh exit " + std::to_string(rc) + " (figures of its last attempt)";
  r.ran = true;
  return r;
}

MxtRun run_mxt(const Options& o, const std::string& work) {
  MxtRun r;
  if (o.mxt_sim.empty() || o.mxt_controller.empty()) {
    r.note = "skipped: no --mxt-sim / --mxt-controller given";
    return r;
  }
  const std::string csv = work + "/mxt-sim.csv";
  for (int attempt = 0; attempt < 5 && !r.ran; ++attempt) {
    const int port = 20000 + static_cast<int>((::getpid() * 7 + attempt * 131) % 30000);
    std::optional<lieact::host::ChildProcess> sim, ctl;
    try {
      sim.emplace(std::vector<std::string>{o.mxt_sim, "--port", std::to_string(port), "--log", csv, "--seed", "20261223"},
                  std::vector<std::string>{});
      ::usleep(200000);
      if (sim->exited()) continue;  // the port was taken: another one
      ctl.emplace(std::vector<std::string>{o.mxt_controller, "--link", "none", "--robot",
                                           "mxt:127.0.0.1:" + std::to_string(port), "cycles=" + std::to_string(o.mxt_cycles)},
                  std::vector<std::string>{});
    } catch (const std::exception& e) {
      die(e.what());
    }
    const int crc = ctl->wait(static_cast<TimeNs>(o.mxt_cycles) * 7'110'000 * 4 + 20 * kS);
    const int src = sim->wait(5 * kS);  // the session ends with the controller's end command
    const MxtReport rep{ctl->output(), "mxt_rtt_us", 1.0, sim->output(), csv};
    if (!read_mxt_run(rep, "the controller", "exit " + std::to_string(crc) + ", simulator " + std::to_string(src),
                      rep.controller + rep.simulator, r))
      return r;
    r.ran = true;
  }
  if (!r.ran && r.note.empty()) r.note = "the simulator did not start on any of 5 ports";
  return r;
}

// ------------------------------------------------------------------------------------------
// Report

rep::HistogramPlot histogram_of(const std::string& title, const std::vector<double>& v, const rep::Percentiles& p) {
  rep::HistogramPlot h;
  h.title = title;
  h.x_label = "microseconds";
  h.samples = v;
  h.p = p;
  return h;
}

std::string ratio(double a, double b) { return b > 0 ? fmt("%.2f", a / b) : std::string("n/a"); }

}  // namespace

static int tool_main(int argc, char** argv) {
  lieact_board_set_args(argc, argv);
  ::signal(SIGPIPE, SIG_IGN);
  Options o;
  if (const auto rc = parse(argc, argv, o)) return *rc;
  const std::string dir = o.out_dir.empty() ? std::string() : o.out_dir;
  std::string work = dir;
  if (!dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) die("cannot create " + dir + ": " + ec.message());
  } else {
    work = std::filesystem::temp_directory_path().string();
  }
  const Machine m = machine_facts();
  std::printf("lieact_timing: %s, %ld cores, load %s\n", m.kernel.c_str(), m.cores, m.loadavg.c_str());

  std::vector<LinuxRun> runs;
  std::vector<CyclicRun> cts;
  for (std::uint32_t p : o.periods_us) {
    std::printf("lieact_timing: control cycle at %u us for %llu cycles ...\n", p, static_cast<unsigned long long>(o.cycles));
    std::fflush(stdout);
    runs.push_back(run_linux(o, p));
    const LinuxRun& r = runs.back();
    std::printf("  period error us: p50 %.1f p99 %.1f p99.9 %.1f max %.1f | exec us: p50 %.1f p99 %.1f p99.9 %.1f max %.1f"
                " | overruns %llu, missed %llu, allocs %llu, SCHED_FIFO %s\n",
                r.pe.p50, r.pe.p99, r.pe.p999, r.pe.max, r.ex.p50, r.ex.p99, r.ex.p999, r.ex.max,
                static_cast<unsigned long long>(r.overruns_exec), static_cast<unsigned long long>(r.stats.missed_periods),
                static_cast<unsigned long long>(r.allocs), r.stats.realtime ? "yes" : "no");
    std::printf("  cyclictest -i %u ...\n", p);
    std::fflush(stdout);
    cts.push_back(run_cyclictest(o, p, o.cycles, r.stats.realtime, work));
    const CyclicRun& c = cts.back();
    if (c.ran)
      std::printf("  cyclictest us: p50 %.0f p99 %.0f max %.0f (%s) | ratio control/cyclictest p99 %s max %s\n", c.p.p50,
                  c.p.p99, c.p.max, c.note.c_str(), ratio(r.pe.p99, c.p.p99).c_str(), ratio(r.pe.max, c.p.max).c_str());
    else
      std::printf("  cyclictest: %s\n", c.note.c_str());
  }
  if (!o.m4f_image.empty()) std::printf("lieact_timing: QEMU -icount shift=0, %u cycles of the M4F image ...\n", o.m4f_cycles);
  std::fflush(stdout);
  const QemuRun q = run_qemu(o);
  if (q.ran)
    std::printf("  M4F instructions per cycle: p50 %.0f p99 %.0f p99.9 %.0f max %.0f (n %.0f, features accepted %.0f)\n",
                q.p50, q.p99, q.p999, q.max, q.n, q.features_accepted);
  else
    std::printf("  QEMU: %s\n", q.note.c_str());

  if (!o.mxt_sim.empty() && !o.mxt_controller.empty()) std::printf("lieact_timing: the MXT cycle, %u cycles against lieact_mxt_sim ...\n", o.mxt_cycles);
  std::fflush(stdout);
  const MxtRun mx = run_mxt(o, work);
  if (mx.ran)
    std::printf("  mxt: period error n %zu p50 %.1f p99 %.1f max %.1f us (simulator's log) | round trip n %.0f p50 %.1f "
                "p99 %.1f max %.1f us (controller)\n",
                mx.period_err.n, mx.period_err.p50, mx.period_err.p99, mx.period_err.max, mx.rtt_n, mx.rtt_p50, mx.rtt_p99,
                mx.rtt_max);
  else
    std::printf("  mxt: %s\n", mx.note.c_str());
  if (!o.mxt_m4f_image.empty())
    std::printf("lieact_timing: the M4F MXT cycle, %u cycles against lieact_mxt_sim in a network namespace ...\n",
                o.mxt_m4f_cycles);
  std::fflush(stdout);
  const MxtRun m4 = run_mxt_m4f(o, work);
  if (m4.ran)
    std::printf("  mxt m4f: period error n %zu p50 %.1f p99 %.1f max %.1f us (simulator's log) | round trip n %.0f p50 "
                "%.1f p99 %.1f max %.1f us (board)%s%s\n",
                m4.period_err.n, m4.period_err.p50, m4.period_err.p99, m4.period_err.max, m4.rtt_n, m4.rtt_p50, m4.rtt_p99,
                m4.rtt_max, m4.note.empty() ? "" : "; ", m4.note.c_str());
  else
    std::printf("  mxt m4f: %s\n", m4.note.c_str());

  if (dir.empty()) return 0;

  std::ostringstream md;
  md << "# Timing and jitter report\n\n"
     << "The control cycle of the controller application (`boards/apps/controller_node.hpp`: control task, "
        "simulated RV-6S arm and gripper, wire link) on the Linux board runtime (`PeriodicRunner`, absolute "
        "deadlines on CLOCK_MONOTONIC), fed in-process through a simulated serial link with COBS-framed feature "
        "frames at 100 Hz of a target moving on a circle of "
     << fmt("%.0f", o.radius_m * 100) << " cm radius (" << fmt("%.1f", o.rev_s)
     << " s per revolution) around the start tool pose. Wall-clock numbers of a shared machine: reported, "
        "never asserted. See docs/timing.md.\n\n"
     << "## Machine\n\n| | |\n|---|---|\n"
     << "| kernel | " << m.kernel << " |\n| kernel version | " << m.version << " |\n"
     << "| PREEMPT_RT | " << (m.preempt_rt ? "yes" : "no") << " |\n"
     << "| online cores | " << m.cores << " |\n| CPU | " << m.cpu_model << " |\n"
     << "| load average at start | " << m.loadavg << " |\n";
  if (!runs.empty())
    md << "| SCHED_FIFO granted (priority " << o.priority << ") | " << (runs[0].stats.realtime ? "yes" : "no") << " |\n"
       << "| mlockall granted | " << (runs[0].stats.memory_locked ? "yes" : "no") << " |\n"
       << "| CPU affinity | " << (o.cpu < 0 ? std::string("none") : std::to_string(o.cpu)) << " |\n";
  md << "\n## Control cycle on Linux\n\n"
     << "Period error = actual start of the cycle - its deadline; execution time = `node.cycle()` "
        "(arm catch-up, inbox drain, generator, DLS, limits, status encode). Units: microseconds.\n\n"
     << rep::markdown_percentile_header("period / quantity");
  for (const auto& r : runs) {
    md << rep::markdown_percentile_row(std::to_string(r.period_us) + " us: period error", r.pe, 1.0, 1)
       << rep::markdown_percentile_row(std::to_string(r.period_us) + " us: execution time", r.ex, 1.0, 1);
  }
  md << "\n| period us | cycles | overruns (exec > period) | runner overruns (end after next deadline) | missed periods "
        "| allocations in timed cycles | features sent / accepted | commands accepted | rejected (task / wire / COBS) "
        "| status frames | final state |\n|---:|---:|---:|---:|---:|---:|---|---:|---|---:|---|\n";
  for (const auto& r : runs)
    md << "| " << r.period_us << " | " << r.stats.cycles << " | " << r.overruns_exec << " | " << r.stats.overruns << " | "
       << r.stats.missed_periods << " | " << r.allocs << " | " << r.features_sent << " / " << r.features_accepted << " | "
       << r.commands_accepted << " | " << r.rejected_task << " / " << r.rejected_wire << " / " << r.cobs_errors << " | "
       << r.status_sent << " | " << r.state << " |\n";
  md << "\nMeans (for completeness only, never read alone):";
  for (const auto& r : runs)
    md << " " << r.period_us << " us: period error " << fmt("%.1f", r.pe.mean) << ", execution " << fmt("%.1f", r.ex.mean)
       << ";";
  md << "\n\n## cyclictest baseline\n\n"
     << "`cyclictest` (rt-tests) for the same duration and interval, after each control run: the latency of a "
        "bare timer wake-up on this machine. Ratio = control task period error / cyclictest latency (1 = as good "
        "as the machine allows; the control task also runs work before it sleeps).\n\n"
     << "| period us | how | n | p50 | p99 | max | ratio p99 | ratio max |\n|---:|---|---:|---:|---:|---:|---:|---:|\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& c = cts[i];
    const auto& r = runs[i];
    if (c.ran)
      md << "| " << r.period_us << " | " << c.note << " | " << c.res.cycles << " | " << fmt("%.0f", c.p.p50) << " | "
         << fmt("%.0f", c.p.p99) << " | " << fmt("%.0f", c.p.max) << " | " << ratio(r.pe.p99, c.p.p99) << " | "
         << ratio(r.pe.max, c.p.max) << " |\n";
    else
      md << "| " << r.period_us << " | " << c.note << " | | | | | | |\n";
  }
  for (const auto& c : cts)
    if (c.ran) {
      md << "\nCommand: `" << c.cmdline << "` (kernel reported realtime: " << (c.res.realtime_kernel ? "yes" : "no")
         << "). cyclictest reports whole microseconds.\n";
      break;
    }
  md << "\n## Instructions per cycle under QEMU (Cortex-M4F)\n\n";
  if (q.ran) {
    md << "`" << o.m4f_image << "` on mps2-an386 with `-icount shift=0` (1 instruction = 1 ns of guest time), "
       << o.m4f_cycles << " cycles at 7.11 ms; the image feeds itself one feature per cycle (`selffeed=1`: a target "
          "on a 3 cm circle around its start pose, "
       << fmt("%.0f", q.features_accepted)
       << " accepted). The image's execution-time statistics (`exec_ns`, read from its free-running timer) are "
          "therefore instruction counts; the timer's tick bounds their resolution.\n\n"
       << "| quantity | n | p50 | p99 | p99.9 | max |\n|---|---:|---:|---:|---:|---:|\n"
       << "| instructions per control cycle | " << fmt("%.0f", q.n) << " | " << fmt("%.0f", q.p50) << " | "
       << fmt("%.0f", q.p99) << " | " << fmt("%.0f", q.p999) << " | " << fmt("%.0f", q.max) << " |\n\n"
       << (q.features_accepted > 0 ? "" : "**The image accepted no feature: these are cycles of the idle task (no "
                                          "tracking work); see the rejections in the console below.**\n\n")
       << "Image report line: `" << q.exec_line << "`; image exit status " << q.exit_code << "."
       << (q.note.empty() ? std::string() : " Note: " + q.note) << "\n\n<details><summary>image console</summary>\n\n```\n"
       << q.output << "```\n\n</details>\n";
  } else {
    md << q.note << ".\n";
  }
  md << "\n## The MXT cycle (Linux controller and lieact_mxt_sim over loopback)\n\n";
  if (mx.ran) {
    md << "`" << o.mxt_controller << " --link none --robot mxt:127.0.0.1:<port> cycles=" << o.mxt_cycles
       << "` (self-fed circle) against `lieact_mxt_sim` (no faults), " << mx.datagrams
       << " intervals between consecutive moves. Period error: |interval between two move datagrams at the "
          "simulator - 7110 us|, from the "
          "simulator's CSV log (its receive stamps; the mean of the signed error is "
       << fmt("%.2f", mx.signed_mean_us)
       << " us). Round trip: from the controller handing a datagram to its socket to the reply's arrival in its "
          "socket, measured by the controller (`mxt_rtt_us`).\n\n"
       << mxt_table(mx)
       << "Controller: `" << mx.state_line << "`, `" << mx.rtt_line << "`; simulator: `" << mx.sim_line << "`.\n";
  } else {
    md << mx.note << ".\n";
  }
  md << "\n## The MXT cycle on the Cortex-M4F (QEMU mps2-an386, LAN9118 in a network namespace)\n\n";
  if (m4.ran) {
    md << "`" << o.mxt_m4f_image << "` (the HIL image: self-fed circle, " << o.mxt_m4f_cycles
       << " cycles) under QEMU with `-nic tap,model=lan9118` in the namespace `" << o.mxt_m4f_script
       << "` creates, against `lieact_mxt_sim` on the namespace's tap0 (no faults), " << m4.datagrams
       << " intervals between consecutive moves. Period error as above, from the simulator's log (the mean of the "
          "signed error is "
       << fmt("%.2f", m4.signed_mean_us)
       << " us). Round trip: from the image handing a datagram to lwIP to the reply's arrival, taken in while the "
          "loop waits (the LAN9118's receive interrupt ends the wait for interrupt), measured by the board's APB "
          "timer (`mxt_rtt_ns`, a histogram of 6.25 % resolution; the maximum exact). QEMU runs on the host's clock: "
          "a loaded host shows in both figures.\n\n"
       << mxt_table(m4)
       << "Board: `" << m4.state_line << "`, `" << m4.rtt_line << "`; simulator: `" << m4.sim_line << "`."
       << (m4.note.empty() ? std::string() : " Note: " + m4.note + ".") << "\n";
  } else {
    md << m4.note << ".\n";
  }
  md << "\n## Histograms\n\n(log-scaled counts; data: the `.csv` files beside each figure)\n\n";
  for (const auto& r : runs) {
    const std::string pe = "period_error_" + std::to_string(r.period_us) + "us";
    const std::string ex = "exec_" + std::to_string(r.period_us) + "us";
    bool ok = rep::write_plot(dir, pe,
                              histogram_of("Period error at " + std::to_string(r.period_us) + " us (start - deadline)",
                                           r.period_error_us, r.pe));
    ok = rep::write_plot(dir, ex,
                         histogram_of("Execution time of node.cycle() at " + std::to_string(r.period_us) + " us",
                                      r.exec_us, r.ex)) && ok;
    if (!ok) die("cannot write the figures' data in " + dir);
    md << "![period error " << r.period_us << " us](" << pe << ".svg)\n\n![execution time " << r.period_us << " us]("
       << ex << ".svg)\n\n";
  }
  std::string perr;
  if (rep::draw_plots(dir, perr) < 0) std::fprintf(stderr, "lieact_timing: %s\n", perr.c_str());
  if (!rep::write_text_file(dir + "/timing.md", md.str())) die("cannot write " + dir + "/timing.md");
  std::printf("lieact_timing: report %s/timing.md\n", dir.c_str());
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_timing", [&] { return tool_main(argc, argv); });
}
