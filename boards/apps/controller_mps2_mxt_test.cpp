// The HIL image of the MPS2 AN386 board driving a robot controller over Ethernet: the LAN9118
// driver, the production images' own IPv4 stack (hal/ipv4: answers ARP and ICMP echo, so the
// board can be pinged first; full-size frames here) and the MXT backend, with the control task feeding itself a circle (no host link) and
// watching its own set-points against the model's limits (ControllerNode of controller_node.hpp:
// test code, hence a separate image; the production image is controller_mps2_mxt.cpp).
// Arguments on the semihosting command line: ip=, mask=, robot=<ip>[:<port>][:joint|:xyz]
// (mxt_board.hpp; xyz: moves as XYZ poses of the set-points), cycles=<n>
// (default 1400), period_us=<p> (7110), overrun_stop=<n> (consecutive overruns before the
// late-cycle stop, default 3); ranges: controller_options.hpp (a bad word: one line, exit 64). Run it with QEMU's -nic tap,...,model=lan9118
// (LIEACT_QEMU_NIC, boards/cortex-m/qemu-run.sh). Prints the controller's report and the MXT
// and network counters and the MXT round-trip time (mxt_rtt_ns: from handing a datagram to
// the stack to the reply's arrival, collected while the loop waits); exit 0 when the limits were
// respected.
#include "controller_node.hpp"
#include "controller_options.hpp"
#include "mxt_board.hpp"
#include "mxt_stamped_socket.hpp"

#include <lieact/board/apb_timer_clock.hpp>
#include <lieact/board/mps2.hpp>
#include <lieact/board/systick_clock.hpp>
#include <lieact/hal/ipv4/stack.hpp>

#include <new>

namespace {

namespace board = lieact::board;
namespace mb = lieact::app::mxt_board;
using lieact::hal::HalStatus;
using MxtArm = lieact::hal::mxt::MxtArm<lieact::app::Scalar, lieact::app::kJoints>;

board::ApbTimerClock g_clock(board::mps2::kTimer0Base, board::mps2::kSysClkHz);
board::SysTickClock g_wakeup(LIEACT_BOARD_CPU_HZ, 1000u);
board::Lan9118 g_nic;
mb::Lan9118Device<board::Lan9118> g_dev(g_nic);
// The production images' stack (hal/ipv4), so that every MXT fault run goes through it too.
lieact::hal::ipv4::BasicStack<1514> g_stack;
using Udp = lieact::hal::ipv4::BasicUdpSocket<4, lieact::hal::DatagramSocket::kMaxDatagram>;
Udp g_udp(g_stack);
using StampedSocket = lieact::app::MxtStampedSocket<Udp>;

/// The APB timer clock whose wait takes the replies in as they arrive (the LAN9118's receive
/// interrupt and the 1 kHz SysTick end each WFI), so the round trip is timed to the arrival.
class CollectingClock final : public lieact::hal::Clock {
 public:
  CollectingClock(board::ApbTimerClock& c, StampedSocket& s) noexcept : c_(c), s_(s) {}
  lieact::TimeNs now() const noexcept override { return c_.now(); }
  HalStatus wait_until(lieact::TimeNs deadline) noexcept override {
    if (deadline < 0) return HalStatus::BadArgument;
    for (;;) {
      s_.collect();
      if (c_.now() >= deadline) return HalStatus::Ok;
      lieact::board::cortex_m::wait_for_interrupt();
    }
  }

 private:
  board::ApbTimerClock& c_;
  StampedSocket& s_;
};

StampedSocket g_sock(g_udp, g_clock);
CollectingClock g_loop_clock(g_clock, g_sock);
lieact::app::NullPort g_port;
// The chain of the XYZ poses: the arm is built before the node whose task holds the same model.
const auto g_model = lieact::models::rv6s<lieact::app::Scalar>();
alignas(MxtArm) unsigned char g_arm_storage[sizeof(MxtArm)];
alignas(lieact::app::ControllerNode) unsigned char g_node_storage[sizeof(lieact::app::ControllerNode)];

}  // namespace

int main() {
  mb::paint_stack();
  char cmd[160];
  if (const int rc = lieact::app::words::read_cmdline(cmd, sizeof cmd); rc != 0) lieact_board_exit(rc);
  // Every word is one of the table's (controller_options.hpp), else the image ends (exit 64).
  board::options::Words<std::size(lieact::app::words::kMps2MxtTest)> w(lieact::app::words::kMps2MxtTest);
  if (const int rc = lieact::app::words::refuse_bad_words(w, cmd); rc != 0) lieact_board_exit(rc);
  lieact::app::NodeOptions opt;
  opt.period_ns = static_cast<lieact::TimeNs>(w.number("period_us")) * 1000;
  const std::uint32_t cycles = w.number("cycles");
  opt.self_feed = true;
  opt.overrun_stop_count = w.number("overrun_stop");
  mb::NetSettings net;
  if (!mb::net_settings(w, net)) lieact_board_exit(64);
  if (g_wakeup.start() != HalStatus::Ok || g_clock.start() != HalStatus::Ok) {
    lieact::app::report::tell("clock did not start\n");
    lieact_board_exit(2);
  }
  if (g_nic.start(net.net.mac) != HalStatus::Ok || g_stack.start(net.net, g_dev, g_clock) != HalStatus::Ok) {
    lieact::app::report::tell("Ethernet (LAN9118) did not start\n");
    lieact_board_exit(2);
  }
  auto* arm = new (g_arm_storage)
      MxtArm(g_sock, g_loop_clock,
             mb::arm_config<lieact::app::Scalar, lieact::app::kJoints>(net.robot, opt.period_ns, net.xyz ? &g_model.chain : nullptr));
  auto* node = new (g_node_storage) lieact::app::ControllerNode(g_loop_clock, g_port, opt, arm);
  // Answer ARP and ping for a moment before the robot session starts.
  const lieact::TimeNs warm = g_clock.now() + 300'000'000;
  while (g_clock.now() < warm) {
    g_stack.poll();
    static_cast<void>(g_wakeup.wait_until(g_clock.now() + 1'000'000));
  }
  if (!node->start()) {
    static_cast<void>(node->report());
    lieact_board_exit(3);
  }
  lieact::app::report::tell(net.xyz ? "ready (MXT over Ethernet, XYZ moves)\n" : "ready (MXT over Ethernet)\n");
  for (std::uint32_t i = 0; i < cycles; ++i) {
    node->cycle();
    g_stack.poll();  // ARP and ping between the cycles too
    static_cast<void>(node->wait_next());
  }
  node->stop();
  for (int k = 0; k < 5; ++k) g_stack.poll();  // the end command goes out
  const int bad = node->report();
  mb::print_counters(*arm, g_stack, g_nic);
  lieact::app::report::timing("mxt_rtt_ns", g_sock.rtt());
  lieact_board_exit(bad == 0 ? 0 : 1);
}
