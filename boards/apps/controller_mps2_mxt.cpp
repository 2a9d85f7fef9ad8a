// The production controller of the MPS2 AN386 board (Cortex-M4F): the control task driving a
// robot controller over Ethernet (LAN9118 + the image's own IPv4 stack, hal/ipv4, + the MXT backend), fed with features and
// commands by wire v2 frames on UART0 (authenticated, replay-proof: a host's lieact_stream or
// lieact_bridge with the same key), publishing its status there every second cycle. No simulator and no test scenario inside: the build checks
// that no hal::Sim* symbol is linked, and links it into the memory budget of
// linker/memory/mps2-an386-mxt.ld (64 KiB flash, 16 KiB RAM with the stack; docs/mxt.md,
// "Production image"). Arguments on the semihosting command line: ip=, mask=,
// robot=<ip>[:<port>][:joint|:xyz] (mxt_board.hpp; xyz: moves as XYZ poses; a bad value: one
// line, exit 64), cycles=<n> (0 = run until reset, the default), period_us=<p> (7110),
// deadman_ms=<t> (command-link deadman, default 500), overrun_stop=<n> (consecutive overruns
// before the late-cycle stop, default 3; the HIL under QEMU raises it, docs/hil.md); the wire
// v2 words of the M4F controller image (wire_v2_mps2.hpp): key=<file> boot=<file> (or a
// build-time key, -DLIEACT_WIRE_KEY_FILE), insecure-v1 for the unauthenticated v1 link asked for
// by name; neither: exit 64. The words, ranges and defaults: controller_options.hpp (an
// unknown word, a bad number: one line, exit 64). Prints the task's state and the MXT, network, wire and stack
// counters at the end; exit 0 unless the task ended in a fault.
// With LIEACT_CONTROLLER_FIXED the same image for the MPS2 AN385 board (Cortex-M3, no FPU): the
// fixed-point task (Q28 joints, Q40 plan, controller_node_fixed.hpp's configuration), the MXT
// backend on fixed point (its binary32 words in integers, hal/mxt/wire_scalar.hpp; xyz: the
// poses from the fixed-point chain, ChainPose::pose_words); no floating-point code
// (no_float_in_app_images).
#ifdef LIEACT_CONTROLLER_FIXED
#include "controller_node_fixed.hpp"  // fixed_controller_config(): the M3 controller image's task
#else
#include "controller_node.hpp"  // controller_config(): the same task configuration as the HIL images
#endif
#include "controller_options.hpp"
#include "mxt_board.hpp"
#include "wire_v2_mps2.hpp"

#include <lieact/board/apb_timer_clock.hpp>
#include <lieact/board/cmsdk_uart.hpp>
#include <lieact/board/mps2.hpp>
#include <lieact/board/systick_clock.hpp>
#include <lieact/hal/control_loop.hpp>
#include <lieact/hal/ipv4/stack.hpp>
#include <lieact/hal/wire_link.hpp>

#include <iterator>
#include <new>

namespace {

namespace board = lieact::board;
namespace mb = lieact::app::mxt_board;
using lieact::hal::HalStatus;
using lieact::app::kJoints;
#ifdef LIEACT_CONTROLLER_FIXED
using Scalar = lieact::LieFixed;
using Plan = lieact::PlanFixed;
auto task_config(const lieact::app::NodeOptions& o) noexcept { return lieact::app::fixed_controller_config(o); }
// The M3 image keeps 8 inbox items (its HIL runs were measured with them).
constexpr std::size_t kInbox = 8;
#else
using lieact::app::Scalar;
using Plan = Scalar;
auto task_config(const lieact::app::NodeOptions& o) noexcept { return lieact::app::controller_config(o); }
// The inbox holds 4 items of 256 B (the node's 16 are for the UART HIL's floods; the stream
// sends about one feature per cycle, the link hands over what arrived each cycle and the task
// drains the inbox every cycle, so more than 4 pending means the host floods: the fifth is
// dropped, counted and flagged in the status).
constexpr std::size_t kInbox = 4;
#endif
// No gripper on this image (the arm's hand on the controller's general outputs is an option of
// the MXT backend): the task and the loop without one (Gripper = false: a Gripper command is
// refused as UnknownKind, nothing of the gripper machine is linked).
using Task = lieact::control::ControlTask<Scalar, kJoints, kInbox, Plan, false>;
// The loop's execution-time histogram resolves 12.5 % from 8.2 us up to 16.8 ms (2.4 periods;
// beyond that the exact maximum is kept; below 8.2 us, which a cycle never takes, 1.024 us
// bins): 388 B instead of 708 B with bins for every nanosecond the cycle never takes. The
// start jitter's, of which the report gives the maximum only (kept exact), 50 % from 2 us,
// 1.024 us bins below (116 B).
using Stats = lieact::control::TimingStats<3, 24, 10>;
using JitterStats = lieact::control::TimingStats<1, 24, 10>;
using MxtArm = lieact::hal::mxt::MxtArm<Scalar, kJoints>;

/// The production composition: task, HAL loop, wire link, MXT backend. The task's
/// configuration is compiled in but for its timing fields (period_us=, deadman_ms=,
/// overrun_stop=): its constant part passes validate() (test_board_mxt_config, on the host, for
/// both images' configurations), so the task checks only the timing fields at boot
/// (FixedPartChecked: validate_timing, the same result; docs/mxt.md).
struct Controller {
  Controller(lieact::hal::Clock& clock, lieact::hal::DatagramSocket& sock, lieact::hal::SerialPort& port,
             const lieact::app::NodeOptions& o, const lieact::hal::Endpoint& robot, bool xyz) noexcept
      : task(lieact::control::ConfigMaker{[&o]() noexcept { return task_config(o); }}, lieact::control::FixedPartChecked{}),
        arm(sock, clock, mb::arm_config<Scalar, kJoints>(robot, o.period_ns, xyz ? &task.config().model.chain : nullptr)),
        loop(clock, arm, task),
        link(port, clock, task, o.link_bytes_per_cycle) {}
  /// The configuration built in place in the task's servo (ConfigMaker); refused: an inert task
  /// (config_error(), what Task::create would report).
  Task task;
  MxtArm arm;
  lieact::hal::ControlLoop<Scalar, kJoints, kInbox, Plan, Stats, JitterStats, false> loop;
  lieact::hal::WireLink<Scalar, Task> link;
};

// Buffers sized for this image's traffic (docs/mxt.md, "Production image"): the UART's receive
// ring of 512 bytes (a feature frame is at most 144 bytes + the session's 28 + COBS, the stream
// sends about one per cycle), its transmit ring of 256 (a sealed status frame, at most 177
// bytes on the wire, goes out every second cycle and the ring drains at the line's rate,
// 921 600 baud: 2 ms of the 14.2 ms); 3 received frames of up to 256 bytes (an MXT reply
// is a 238-byte frame, one per cycle; ARP and ping are smaller; the ring is emptied into lwIP
// between every two cycles, so 3 hold the reply, an ARP and a ping of one cycle), the stack's
// frames of the same size (received into lwIP's pool buffers directly, DirectStack); 2 MXT
// datagrams in the socket (the backend drains it every
// cycle: the reply of the cycle and a late one of the cycle before).
using Uart = board::CmsdkUart<512, 256>;
using Nic = board::BasicLan9118<3, 256>;
using Socket = lieact::hal::ipv4::BasicUdpSocket<2, lieact::hal::mxt::kDatagramSize>;

board::ApbTimerClock g_clock(board::mps2::kTimer0Base, board::mps2::kSysClkHz);
board::SysTickClock g_wakeup(LIEACT_BOARD_CPU_HZ, 1000u);
Uart g_uart({board::mps2::kUart[0].base, board::mps2::kUart[0].rx_irq, board::mps2::kUart[0].tx_irq, 0,
             board::mps2::kSysClkHz});
Nic g_nic;
mb::Lan9118Device<Nic> g_dev(g_nic);
// The image's own IPv4 stack (hal/ipv4: ARP, ICMP echo, UDP; not lwIP, docs/mxt.md): frames of
// up to 256 bytes, as the LAN9118's ring.
lieact::hal::ipv4::BasicStack<256> g_stack;
Socket g_sock(g_stack);
// The session port holds 2 decoded frames for the link (not 4): the link reads it empty every
// cycle, frame by frame.
lieact::app::BasicWireV2Mps2<2> g_v2;
alignas(Controller) unsigned char g_storage[sizeof(Controller)];

/// Builds the controller in its storage. Out of line: the construction's temporaries (the task's
/// configuration is built in place in the task's servo, ConfigMaker; what building its model
/// and the backend's configuration needs) live in this frame only, not in main's for the whole
/// run under the deepest cycle.
[[gnu::noinline]] Controller* make_controller(const lieact::app::NodeOptions& opt, const lieact::hal::Endpoint& robot, bool xyz,
                                              lieact::hal::SerialPort& port) noexcept {
  return new (g_storage) Controller(g_clock, g_sock, port, opt, robot, xyz);
}

[[gnu::noinline]] void report(const Controller& c) noexcept {
  const Task& t = c.task;
  lieact::app::report::tell("state ");
  board::write(lieact::control::to_string(t.state()));
  board::write(" (");
  board::write(lieact::control::to_string(t.reason()));
  board::write(")\n");
  const lieact::control::Counters& n = t.counters();
  std::uint64_t rejected = 0;
  for (std::size_t r = 0; r < lieact::control::kRejectCount; ++r) rejected += n.rejected[r];
  const auto& l = c.link.counters();
  // One table, the keys in the same order (report::kv_list); status_tx_short: frames cut short
  // by a full UART transmit ring.
  const std::uint64_t v[] = {n.cycles, n.features_accepted, n.commands_accepted, n.stop_requests, n.reset_requests,
                             rejected, n.overruns, n.missed_feedback, l.status_sent, l.tx_short, l.clock_requests,
                             static_cast<std::uint64_t>(c.loop.execution().p50()),
                             static_cast<std::uint64_t>(c.loop.execution().p99()),
                             static_cast<std::uint64_t>(c.loop.execution().max()),
                             static_cast<std::uint64_t>(c.loop.jitter().max())};
  lieact::app::report::kv_list("cycles\0features_accepted\0commands_accepted\0stop_requests\0reset_requests\0"
                               "rejected_task\0overruns\0missed_feedback\0status_sent\0status_tx_short\0"
                               "clock_requests\0exec_ns_p50\0exec_ns_p99\0exec_ns_max\0jitter_ns_max",
                               v, std::size(v));
  mb::print_counters(c.arm, g_stack, g_nic);
  g_v2.report();
}

/// What main needs after the start: the options, the robot's address and move mode, the link's
/// port (the UART or the wire v2 session over it), the cycle count.
struct Booted {
  lieact::app::NodeOptions opt;
  lieact::hal::Endpoint robot;
  bool xyz;
  lieact::hal::SerialPort* port;
  std::uint32_t cycles;
};

/// Reads the command line, starts the clock, UART, Ethernet and the wire link. Out of line, as
/// make_controller and run: the command line and the key's text live in this frame (and the
/// link setup's) only, the construction's temporaries in make_controller's, so the stack's
/// deepest use is the deepest of the three paths, not their sum (LTO would inline them into
/// main's frame).
[[gnu::noinline]] Booted boot() noexcept {
  char cmd[512];  // the words below and two key / boot counter paths (as the M4F controller image)
  if (const int rc = lieact::app::words::read_cmdline(cmd, sizeof cmd); rc != 0) lieact_board_exit(rc);
  // Every word is one of the table's (controller_options.hpp), else the image ends (exit 64).
  board::options::Words<std::size(lieact::app::words::kMps2Mxt)> w(lieact::app::words::kMps2Mxt);
  if (const int rc = lieact::app::words::refuse_bad_words(w, cmd); rc != 0) lieact_board_exit(rc);
  Booted b{};
  b.opt.period_ns = static_cast<lieact::TimeNs>(w.number("period_us")) * 1000;
  b.cycles = w.number("cycles");
  b.opt.link_bytes_per_cycle = 2 * Uart::rx_capacity();  // the whole ring
  b.opt.command_timeout_ns = static_cast<lieact::TimeNs>(w.number("deadman_ms")) * 1'000'000;
  b.opt.overrun_stop_count = w.number("overrun_stop");
  mb::NetSettings net;
  if (!mb::net_settings(w, net)) lieact_board_exit(64);
  b.robot = net.robot;
  b.xyz = net.xyz;
  if (g_wakeup.start() != HalStatus::Ok || g_clock.start() != HalStatus::Ok || g_uart.start(921600) != HalStatus::Ok) {
    lieact::app::report::tell("clock or UART did not start\n");
    lieact_board_exit(2);
  }
  if (g_nic.start(net.net.mac) != HalStatus::Ok || g_stack.start(net.net, g_dev, g_clock) != HalStatus::Ok) {
    lieact::app::report::tell("Ethernet (LAN9118) did not start\n");
    lieact_board_exit(2);
  }
  b.port = &g_uart;
  // A v2 read consumes the whole ring's worth of raw bytes per poll, as the v1 link does.
  const int v2_rc = g_v2.setup(cmd, b.port, b.opt.link_bytes_per_cycle);
  if (v2_rc != 0) lieact_board_exit(v2_rc);
  return b;
}

/// The run: ARP and ping for a moment, the robot session, the cycles, the end and the report.
[[gnu::noinline, noreturn]] void run(Controller& c, std::uint32_t cycles) noexcept {
  // Answer ARP and ping for a moment before the robot session starts.
  const lieact::TimeNs warm = g_clock.now() + 300'000'000;
  while (g_clock.now() < warm) {
    g_stack.poll();
    static_cast<void>(g_wakeup.wait_until(g_clock.now() + 1'000'000));
  }
  if (c.task.config_error() != lieact::control::ConfigError::None || c.loop.start() != HalStatus::Ok) {
    lieact::app::report::tell("configuration refused or robot controller not reachable\n");
    lieact_board_exit(3);
  }
  lieact::app::report::tell("ready (MXT over Ethernet)\n");
  std::uint32_t phase = 0;
  for (std::uint32_t i = 0; cycles == 0 || i < cycles; ++i) {
    c.link.poll();
    const lieact::control::CycleOutput<Scalar, kJoints>& out = c.loop.run_cycle();
    if (++phase >= 2) {  // the emulated UART's throughput (controller_node.hpp, status_every)
      phase = 0;
      static_cast<void>(c.link.publish(out.status));
    }
    g_stack.poll();  // ARP and ping between the cycles too
    static_cast<void>(c.loop.wait_next());
  }
  c.loop.stop();
  for (int k = 0; k < 5; ++k) g_stack.poll();  // the end command goes out
  report(c);
  lieact_board_exit(c.task.state() == lieact::control::State::Fault ? 1 : 0);
}

}  // namespace

int main() {
  mb::paint_stack();
  const Booted b = boot();
  Controller* const c = make_controller(b.opt, b.robot, b.xyz, *b.port);
  // A new v2 session restarts the task's sequence check (the host's counter starts again).
  g_v2.on_new_session([](void* t) { static_cast<Task*>(t)->restart_sequence(); }, &c->task);
  run(*c, b.cycles);
}
