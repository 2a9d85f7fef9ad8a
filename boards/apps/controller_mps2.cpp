// The controller on the MPS2 AN386 board (Cortex-M4F; the float control task needs the FPU): SysTick clock, UART0 for
// the wire stream (attach it with LIEACT_QEMU_UART, boards/cortex-m/qemu-run.sh), the simulated
// arm and gripper inside the firmware. Arguments: cycles=<n> (default 1400, about 10 s at the
// MXT period), period_us=<p> (default 7110), selffeed=1 (no host: the node moves its own
// target on a circle, for instruction counts under -icount), deadman_ms=<t> (command-link deadman,
// default 500; 0 = off), overrun_stop=<n> (consecutive overruns before the late-cycle stop,
// default 3), idle_spin=<n> (idle in a delay loop of n iterations between clock
// reads instead of WFI: the HIL under -icount sleep=off); the words, their ranges and
// defaults: controller_options.hpp (an unknown word, a bad number: one line, exit 64). The link: wire v2 with key=<file> boot=<file> (or a build-time key),
// or the unauthenticated v1 with insecure-v1 (wire_v2_mps2.hpp; neither: exit 64). Prints
// "controller: ready" once the stream may start, and the report at the end; exit 0 when the
// limits were respected.
// link=udp carries the wire stream over UDP instead (LAN9118 + lwIP, datagram_serial.hpp): the
// board at 10.0.2.15/24 (gateway 10.0.2.2: QEMU's user-mode network, LIEACT_QEMU_NIC with a
// UDP host forward to udp_port=<p>, default 5700), status frames to the sender of the newest
// datagram; one datagram per QEMU main-loop iteration instead of one UART byte (docs/hil.md,
// "The UDP link"). Default link=uart.
// With LIEACT_CONTROLLER_FIXED (the MPS2 AN385 image, Cortex-M3 without FPU) the node is the
// fixed-point one (controller_node_fixed.hpp): the same options, link, stream and report.
#ifdef LIEACT_CONTROLLER_FIXED
#include "controller_node_fixed.hpp"
using Node = lieact::app::FixedControllerNode;
#else
#include "controller_node.hpp"
using Node = lieact::app::ControllerNode;
#endif
#include "controller_options.hpp"
#include "datagram_serial.hpp"
#include "lan9118_device.hpp"
#include "node_report.hpp"
#include "wire_v2_mps2.hpp"

#include <lieact/board/apb_timer_clock.hpp>
#include <lieact/board/cmsdk_uart.hpp>
#include <lieact/board/lan9118.hpp>
#include <lieact/board/mps2.hpp>
#include <lieact/board/stack_paint.hpp>
#include <lieact/board/systick_clock.hpp>

#include <cstring>
#include <lieact/hal/lwip/lwip_stack.hpp>
#include <iterator>
#include <new>

namespace {

namespace board = lieact::board;

// Time from the free-running APB timer (no time lost when the emulator's host is busy);
// SysTick at 1 kHz only wakes the WFI of wait_until.
board::SpinningApbTimerClock g_clock(board::mps2::kTimer0Base, board::mps2::kSysClkHz);
board::SysTickClock g_wakeup(LIEACT_BOARD_CPU_HZ, 1000u);
board::CmsdkUart<2048, 4096> g_uart({board::mps2::kUart[0].base, board::mps2::kUart[0].rx_irq,
                                     board::mps2::kUart[0].tx_irq, 0, board::mps2::kSysClkHz});
alignas(Node) unsigned char g_node_storage[sizeof(Node)];
lieact::app::WireV2Mps2 g_v2;

// link=udp: 128 received frames of up to 600 bytes (a datagram of 512 bytes with its headers;
// the host sends one wire frame per datagram, at most 150 bytes, and its noise in 512-byte
// pieces). The HIL's bursts arrive within a cycle: its command flood is 80 frames with its
// stop (16 slots dropped 101 frames of the floods, 64 slots the command flood's last 16, the
// stop among them). 16 datagrams wait in the socket, one datagram of 512 bytes read at a time.
using Nic = board::BasicLan9118<128, 600>;
Nic g_nic;
lieact::app::Lan9118Device<Nic> g_dev(g_nic);
lieact::hal::lwip::BasicStack<600> g_stack;
lieact::hal::lwip::BasicUdpSocket<16, 512> g_sock(g_stack);
using UdpSerial = lieact::app::DatagramSerial<512, 512>;
alignas(UdpSerial) unsigned char g_udp_storage[sizeof(UdpSerial)];
UdpSerial* g_udp = nullptr;

/// Starts the Ethernet link: 0, or 2 after a line saying what did not start.
int start_udp(std::uint16_t port, lieact::hal::SerialPort*& out) noexcept {
  lieact::hal::lwip::NetConfig net;
  net.address = 0x0A00020Fu;  // 10.0.2.15: QEMU user-mode networking's guest address
  net.netmask = 0xFFFFFF00u;
  net.gateway = 0x0A000202u;  // 10.0.2.2: its host
  net.mac = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x0F};
  if (g_nic.start(net.mac) != lieact::hal::HalStatus::Ok || g_stack.start(net, g_dev, g_clock) != lieact::hal::HalStatus::Ok) {
    board::write("controller: Ethernet (LAN9118) did not start\n");
    return 2;
  }
  g_udp = new (g_udp_storage) UdpSerial(g_sock, port);
  if (g_udp->start(921600) != lieact::hal::HalStatus::Ok) {
    board::write("controller: the UDP socket did not open\n");
    return 2;
  }
  out = g_udp;
  return 0;
}

}  // namespace

int main() {
  board::paint_stack();  // the high-water mark in the report; the guard checked every cycle
  char cmd[512];
  if (const int rc = lieact::app::words::read_cmdline(cmd, sizeof cmd); rc != 0) lieact_board_exit(rc);
  // Every word is one of the table's (controller_options.hpp), else the image ends (exit 64).
  board::options::Words<std::size(lieact::app::words::kMps2)> w(lieact::app::words::kMps2);
  if (const int rc = lieact::app::words::refuse_bad_words(w, cmd); rc != 0) lieact_board_exit(rc);
  lieact::app::NodeOptions opt;
  opt.period_ns = static_cast<lieact::TimeNs>(w.number("period_us")) * 1000;
  const std::uint32_t cycles = w.number("cycles");
  opt.self_feed = w.number("selffeed") != 0;
  opt.link_bytes_per_cycle = 2 * decltype(g_uart)::rx_capacity();  // the whole ring
  opt.status_every = w.number("status_every");  // the emulated UART's throughput (controller_node.hpp)
  opt.command_timeout_ns = static_cast<lieact::TimeNs>(w.number("deadman_ms")) * 1'000'000;
  opt.overrun_stop_count = w.number("overrun_stop");
  g_clock.set_spin(w.number("idle_spin"));  // idle without WFI (the HIL under -icount sleep=off)
  if (g_wakeup.start() != lieact::hal::HalStatus::Ok || g_clock.start() != lieact::hal::HalStatus::Ok ||
      g_uart.start(921600) != lieact::hal::HalStatus::Ok) {
    board::write("controller: clock or UART did not start\n");
    lieact_board_exit(2);
  }
  lieact::hal::SerialPort* port = &g_uart;
  char link[8] = "uart";
  if (w.given("link") && !w.text("link", link, sizeof link)) link[0] = '\0';
  if (std::strcmp(link, "udp") == 0) {
    if (const int rc = start_udp(static_cast<std::uint16_t>(w.number("udp_port")), port); rc != 0) lieact_board_exit(rc);
  } else if (std::strcmp(link, "uart") != 0) {
    board::write("controller: link= is uart or udp\n");
    lieact_board_exit(64);
  }
  // A v2 read consumes the whole ring's worth of raw bytes per poll, as the v1 link does.
  const int v2_rc = g_v2.setup(cmd, port, opt.link_bytes_per_cycle, opt.self_feed);
  if (v2_rc != 0) lieact_board_exit(v2_rc);
  auto* node = new (g_node_storage) Node(g_clock, *port, opt);
  g_v2.on_new_session([](void* n) { static_cast<Node*>(n)->restart_sequence(); }, node);
  if (!node->start()) {
    static_cast<void>(node->report());
    lieact_board_exit(3);
  }
  board::write("controller: ready\n");
  for (std::uint32_t i = 0; i < cycles; ++i) {
    node->cycle();
    if (!board::stack_guard_intact()) {  // a stack about to run into .bss: stop loudly, not corrupt it
      board::write("\n*** FAULT: stack overflow (the lowest 256 bytes of the stack were used)\n");
      lieact_board_exit(lieact::board::kFatalExitCode);
    }
    static_cast<void>(node->wait_next());
  }
  const int bad = node->report();
  g_v2.report();
  if (g_udp != nullptr) {
    const auto& d = g_udp->datagram_counters();
    lieact::app::report::kv("udp_datagrams_in", d.datagrams_in);
    lieact::app::report::kv("udp_datagrams_out", d.datagrams_out);
    lieact::app::report::kv("udp_tx_no_peer_bytes", d.tx_no_peer);
    lieact::app::report::kv("udp_tx_errors", d.tx_errors + g_sock.tx_errors());
    lieact::app::report::kv("udp_rx_dropped", d.rx_oversize + g_sock.rx_dropped());
    lieact::app::report::kv("lan9118_rx_dropped", g_nic.counters().rx_dropped);
    lieact::app::report::kv("net_in_no_pbuf", g_stack.counters().in_no_pbuf);
  } else {
    // The line held while the task had not read the ring (cmsdk_uart.hpp, RxFull::Hold), and
    // bytes the holding register lost (silicon: a sender that did not wait).
    const auto d = g_uart.diagnostics();
    lieact::app::report::kv("uart_rx_holds", d.rx_holds);
    lieact::app::report::kv("uart_hw_overruns", d.hw_overruns);
  }
  lieact::app::report::kv("stack_high_water_bytes", board::stack_used_bytes());
  lieact::app::report::kv("stack_size_bytes", board::stack_size_bytes());
  lieact_board_exit(bad == 0 ? 0 : 1);
}
