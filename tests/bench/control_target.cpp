// Board cost of one control cycle (issue 16): ControlTask::cycle() of the float, double and
// fixed-point task (FixedControlTask: Q28 poses and joints, Q40 plan) on the RV-6S model, the
// controller images' robot, at a 1 ms period, closing the loop over an ideal arm (feedback =
// the previous set-point), with a feature every cycle whose target moves on a 3 cm circle (4 s
// per revolution) around the synced pose: the target changes every cycle, so every cycle
// drains and admits one feature, re-plans, steps the generator, solves the increment, rescales
// to the joint limits and fills the status (with its FK). Instructions per cycle from SysTick
// under QEMU -icount (board_ticks.hpp), the cost of reading the counter subtracted; p50, p99
// and max over `cycles=` measured cycles after `warm=` cycles of warm-up.
//   LIEACT_QEMU_ICOUNT=0 boards/cortex-m/qemu-run.sh mps2-an385 bench_control_target.elf [cycles=N]
// profile=<1|2|3> (float, double, fixed; filter=2: float without the joint filter) runs that task only, `warm=` cycles, then one cycle
// between calls of lieact_profile_begin / lieact_profile_end, for the per-function profile of
// tests/bench/profile_cycle.py (QEMU -d exec trace); SysTick stays off in that mode.
// The "commands" column hashes every joint command of the run, so a change meant to keep a
// task's results can be checked bit for bit.
#include <lieact/board/board.hpp>
#include <lieact/control/control.hpp>
#include <lieact/control/fixed_config.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/util/format.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

#include "board_ticks.hpp"

extern "C" __attribute__((noinline, used)) void lieact_profile_begin() { asm volatile("" ::: "memory"); }
extern "C" __attribute__((noinline, used)) void lieact_profile_end() { asm volatile("" ::: "memory"); }

namespace {

namespace board_ticks = lieact::bench::board_ticks;
namespace control = lieact::control;
using lieact::TimeNs;

constexpr TimeNs kPeriod = 1'000'000;
constexpr int kMaxSamples = 2000;

void put(const char* s) { lieact::board::write(s); }
void put_u(std::uint64_t v) {
  char buf[24];
  lieact::fmt::put_u64(buf, sizeof buf, v);
  put(buf);
}

using TaskF = control::ControlTask<float, 6>;
using TaskD = control::ControlTask<double, 6>;
using TaskQ = control::FixedControlTask;

bool g_float_joint_filter = true;
bool g_fixed_joint_filter = false;  ///< fixed_config's default: off

template <class T>
typename T::Config config_of();
template <>
TaskF::Config config_of<TaskF>() {
  TaskF::Config c = control::default_config(lieact::models::rv6s<float>(), kPeriod);
  c.joint_filter = g_float_joint_filter;
  return c;
}
/// Double and float with default_config's joint filter; the fixed task without it
/// (fixed_config's default: its increment rescaled with per-cycle limits only) and with it
/// (as the M3 controller image, apply_node_options).
template <>
TaskD::Config config_of<TaskD>() {
  return control::default_config(lieact::models::rv6s<double>(), kPeriod);
}
template <>
TaskQ::Config config_of<TaskQ>() {
  TaskQ::Config c = control::fixed_config<6>(lieact::models::rv6s_table, kPeriod);
  c.joint_filter = g_fixed_joint_filter;
  return c;
}

constexpr std::size_t kStorage = std::max({sizeof(TaskF), sizeof(TaskD), sizeof(TaskQ)});
alignas(16) unsigned char g_storage[kStorage];
std::array<std::uint32_t, kMaxSamples> g_samples;

struct Figures {
  std::uint32_t p50 = 0, p99 = 0, max = 0;
  std::uint64_t accepted = 0, rejected = 0;
  std::uint32_t hash = 2166136261u;  ///< FNV-1a of the bytes of every joint command (bit-exact A/B checks)
  bool ok = false;
};

/// Runs warm + n cycles of task T; `measure` records the instructions of each of the last n.
template <class T>
struct ScalarOf;
template <typename S, int N, std::size_t C, typename P>
struct ScalarOf<control::ControlTask<S, N, C, P>> {
  using type = S;
};

template <class T>
Figures run(int warm, int n, bool measure, double tpi, double overhead) {
  using S = typename ScalarOf<T>::type;
  T& task = *::new (static_cast<void*>(g_storage)) T(config_of<T>());
  Figures f;
  if (task.config_error() != control::ConfigError::None) {
    put("config refused: ");
    put(control::to_string(task.config_error()));
    put("\n");
    task.~T();
    return f;
  }
  control::CycleInput<S, 6> in;
  in.arm.q = task.config().model.ready;
  in.arm.qd.setZero();
  in.arm.valid = true;
  in.arm.fresh = true;
  TimeNs now = 1'000'000'000;
  lieact::SE3<S> center;
  bool have_center = false;
  for (int k = 0; k < warm + n; ++k) {
    if (task.synced()) {
      if (!have_center) {
        center = task.target();
        have_center = true;
      }
      const double ph = 6.283185307179586 * static_cast<double>(k) * 1e-3 / 4.0;
      const lieact::Vec3<S> d(S(0.03 * (std::cos(ph) - 1.0)), S(0.03 * std::sin(ph)), S(0));
      lieact::wire::FeatureMessage<S> m;
      m.source = 1;
      m.feature.p = lieact::SE3<S>(center.rotation(), lieact::Vec3<S>(center.translation() + d));
      m.feature.t = lieact::TimeSpan::at(now);
      static_cast<void>(task.push_feature(m));
    }
    in.now = now;
    in.arm.time = now;
    in.arm.sequence = static_cast<std::uint32_t>(k + 1);
    const bool last = k == warm + n - 1;
    if (!measure && last) lieact_profile_begin();
    const std::uint64_t t0 = measure ? board_ticks::ticks() : 0;
    const control::CycleOutput<S, 6>& out = task.cycle(in);
    const std::uint64_t t1 = measure ? board_ticks::ticks() : 0;
    if (!measure && last) lieact_profile_end();
    if (measure && k >= warm) {
      const double c = static_cast<double>(t1 - t0) / tpi - overhead;
      g_samples[static_cast<std::size_t>(k - warm)] = c > 0 ? static_cast<std::uint32_t>(c) : 0u;
    }
    if (out.send_command) {
      unsigned char bytes[sizeof(S) * 6];
      std::memcpy(bytes, out.q_command.data(), sizeof bytes);
      for (unsigned char b : bytes) f.hash = (f.hash ^ b) * 16777619u;
      in.arm.qd = (out.q_command - in.arm.q) / S(1e-3);
      in.arm.q = out.q_command;
    }
    now += kPeriod;
  }
  f.accepted = task.counters().features_accepted;
  f.rejected = task.counters().rejected_total();
  f.ok = task.state() == control::State::Following || task.state() == control::State::Holding;
  task.~T();
  if (measure) {
    std::sort(g_samples.begin(), g_samples.begin() + n);
    f.p50 = g_samples[static_cast<std::size_t>(n / 2)];
    f.p99 = g_samples[static_cast<std::size_t>((n * 99) / 100 < n ? (n * 99) / 100 : n - 1)];
    f.max = g_samples[static_cast<std::size_t>(n - 1)];
  }
  return f;
}

template <class T>
void row(const char* name, int warm, int n, double tpi, double overhead) {
  const Figures f = run<T>(warm, n, true, tpi, overhead);
  put("| ");
  put(name);
  put(" | ");
  put_u(f.p50);
  put(" | ");
  put_u(f.p99);
  put(" | ");
  put_u(f.max);
  put(" | ");
  put_u(f.accepted);
  put(" | ");
  put_u(f.rejected);
  put(" | ");
  char hex[9];
  for (int k = 0; k < 8; ++k) hex[k] = "0123456789abcdef"[(f.hash >> (28 - 4 * k)) & 0xFu];
  hex[8] = '\0';
  put(hex);
  put(f.ok ? " | following |\n" : " | NOT FOLLOWING |\n");
}

}  // namespace

int main() {
  const int profile = board_ticks::cmdline_count("profile=", 0);
  const int warm = board_ticks::cmdline_count("warm=", 50);
  int cycles = board_ticks::cmdline_count("cycles=", 1000);
  if (cycles > kMaxSamples) cycles = kMaxSamples;
  if (profile != 0) {
    g_float_joint_filter = board_ticks::cmdline_count("filter=", 1) != 2;  // filter=2: off
    g_fixed_joint_filter = board_ticks::cmdline_count("filter=", 1) == 3;  // filter=3: fixed with it
    if (profile == 1) static_cast<void>(run<TaskF>(warm, 1, false, 1.0, 0.0));
    else if (profile == 2) static_cast<void>(run<TaskD>(warm, 1, false, 1.0, 0.0));
    else static_cast<void>(run<TaskQ>(warm, 1, false, 1.0, 0.0));
    put("profile done\n");
    return 0;
  }
  const std::uint64_t calibration = board_ticks::calibrate();
  const double tpi = static_cast<double>(calibration) / (2.0 * board_ticks::kCalibrationLoop);
  // The counter read pair itself, in instructions.
  std::uint64_t least = ~std::uint64_t{0};
  for (int k = 0; k < 64; ++k) {
    const std::uint64_t a = board_ticks::ticks();
    const std::uint64_t b = board_ticks::ticks();
    least = std::min(least, b - a);
  }
  const double overhead = static_cast<double>(least) / tpi;
  put("lieact control cycle cost on ");
  put(lieact_board_name());
  put(" (instructions per ControlTask::cycle, QEMU -icount; RV-6S, 1 ms, target changes every cycle; ");
  put_u(static_cast<std::uint64_t>(cycles));
  put(" cycles after ");
  put_u(static_cast<std::uint64_t>(warm));
  put(")\n\n| task | p50 | p99 | max | features accepted | rejected | commands (FNV-1a) | state |\n|---|---:|---:|---:|---:|---:|---|---|\n");
  row<TaskF>("float", warm, cycles, tpi, overhead);
  g_float_joint_filter = false;
  row<TaskF>("float, no joint filter (as fixed)", warm, cycles, tpi, overhead);
  g_float_joint_filter = true;
  row<TaskD>("double", warm, cycles, tpi, overhead);
  row<TaskQ>("fixed (Q28, Q40 plan)", warm, cycles, tpi, overhead);
  g_fixed_joint_filter = true;
  row<TaskQ>("fixed, joint filter (Q40, as the M3 image)", warm, cycles, tpi, overhead);
  g_fixed_joint_filter = false;
  put("\ncontrol cycle cost: done\n");
  return 0;
}
