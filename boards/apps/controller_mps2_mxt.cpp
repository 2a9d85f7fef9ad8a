// The controller on the MPS2 AN386 board driving a robot controller over Ethernet: the
// LAN9118 driver, lwIP (NO_SYS, static pools; answers ARP and ICMP echo, so the board can be
// pinged first) and the MXT backend, with the control task feeding itself a circle (no host
// link). Arguments on the semihosting command line: ip=<a.b.c.d> (default 10.0.0.2),
// mask=<a.b.c.d> (255.255.255.0), robot=<a.b.c.d>:<port> (10.0.0.1:10000), cycles=<n>
// (default 1400), period_us=<p> (7110), overrun_stop=<n> (consecutive overruns before the
// late-cycle stop, default 3). Run it with QEMU's -nic tap,...,model=lan9118
// (LIEACT_QEMU_NIC, boards/cortex-m/qemu-run.sh). Prints the controller's report and the MXT
// and network counters; exit 0 when the limits were respected.
#include "controller_node.hpp"

#include <lieact/board/apb_timer_clock.hpp>
#include <lieact/board/lan9118.hpp>
#include <lieact/board/mps2.hpp>
#include <lieact/board/systick_clock.hpp>
#include <lieact/hal/lwip/lwip_stack.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>

#include <cstring>
#include <new>

namespace {

namespace board = lieact::board;
using lieact::hal::HalStatus;

std::uint32_t arg(const char* cmd, const char* word, std::uint32_t fallback) {
  return board::cmdline_u32(cmd, word, fallback);
}

/// "a.b.c.d" after `word` (host byte order), optionally ":port"; fallback when absent or bad.
std::uint32_t ipv4_arg(const char* cmd, const char* word, std::uint32_t fallback, std::uint16_t* port = nullptr) {
  const char* p = std::strstr(cmd, word);
  if (p == nullptr) return fallback;
  p += std::strlen(word);
  std::uint32_t a = 0;
  for (int part = 0; part < 4; ++part) {
    std::uint32_t v = 0;
    int digits = 0;
    for (; *p >= '0' && *p <= '9' && digits < 4; ++p, ++digits) v = v * 10u + static_cast<std::uint32_t>(*p - '0');
    if (digits == 0 || v > 255u) return fallback;
    a = (a << 8) | v;
    if (part < 3) {
      if (*p != '.') return fallback;
      ++p;
    }
  }
  if (port != nullptr && *p == ':') {
    std::uint32_t v = 0;
    for (++p; *p >= '0' && *p <= '9'; ++p) v = v * 10u + static_cast<std::uint32_t>(*p - '0');
    if (v > 0 && v < 65536u) *port = static_cast<std::uint16_t>(v);
  }
  return a;
}

class Lan9118Device final : public lieact::hal::lwip::FrameDevice {
 public:
  explicit Lan9118Device(board::Lan9118& n) noexcept : n_(n) {}
  HalStatus send_frame(const std::uint8_t* f, std::size_t n) noexcept override { return n_.send(f, n); }
  HalStatus receive_frame(std::uint8_t* b, std::size_t cap, std::size_t& n) noexcept override { return n_.receive(b, cap, n); }

 private:
  board::Lan9118& n_;
};


void kv(const char* k, std::uint64_t v) {
  char b[24];
  lieact::fmt::put_u64(b, sizeof b, v);
  board::write(k);
  board::write(": ");
  board::write(b);
  board::write("\n");
}

using MxtArm = lieact::hal::mxt::MxtArm<lieact::app::Scalar, lieact::app::kJoints>;

// Stack high-water mark: the unused stack below main's frame is painted at the start; the
// lowest word no longer holding the paint at the end bounds the deepest use.
extern "C" std::uint32_t __stack_limit[];
extern "C" std::uint32_t __stack_top[];
constexpr std::uint32_t kPaint = 0x57ACC0DEu;
void paint_stack() {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* w = __stack_limit; w < sp - 64; ++w) *w = kPaint;
}
std::uint32_t stack_used_bytes() {
  const volatile std::uint32_t* w = __stack_limit;
  while (w < __stack_top && *w == kPaint) ++w;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - reinterpret_cast<std::uintptr_t>(w));
}

board::ApbTimerClock g_clock(board::mps2::kTimer0Base, board::mps2::kSysClkHz);
board::SysTickClock g_wakeup(LIEACT_BOARD_CPU_HZ, 1000u);
board::Lan9118 g_nic;
Lan9118Device g_dev(g_nic);
lieact::hal::lwip::Stack g_stack;
lieact::hal::lwip::UdpSocket g_sock(g_stack);
lieact::app::NullPort g_port;
alignas(MxtArm) unsigned char g_arm_storage[sizeof(MxtArm)];
alignas(lieact::app::ControllerNode) unsigned char g_node_storage[sizeof(lieact::app::ControllerNode)];

}  // namespace

int main() {
  paint_stack();
  char cmd[160];
  if (lieact_board_cmdline(cmd, sizeof cmd) < 0) cmd[0] = '\0';
  lieact::app::NodeOptions opt;
  opt.period_ns = static_cast<lieact::TimeNs>(arg(cmd, "period_us=", 7110u)) * 1000;
  const std::uint32_t cycles = arg(cmd, "cycles=", 1400u);
  opt.self_feed = true;
  opt.overrun_stop_count = arg(cmd, "overrun_stop=", 3u);
  lieact::hal::lwip::NetConfig net;
  net.address = ipv4_arg(cmd, "ip=", 0x0A000002u);
  net.netmask = ipv4_arg(cmd, "mask=", 0xFFFFFF00u);
  net.mac = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x02};
  std::uint16_t robot_port = lieact::hal::mxt::kDefaultPort;
  const std::uint32_t robot_ip = ipv4_arg(cmd, "robot=", 0x0A000001u, &robot_port);
  if (g_wakeup.start() != HalStatus::Ok || g_clock.start() != HalStatus::Ok) {
    board::write("controller: clock did not start\n");
    lieact_board_exit(2);
  }
  if (g_nic.start(net.mac) != HalStatus::Ok || g_stack.start(net, g_dev, g_clock) != HalStatus::Ok) {
    board::write("controller: Ethernet (LAN9118) did not start\n");
    lieact_board_exit(2);
  }
  const auto model = lieact::models::rv6s<lieact::app::Scalar>();
  MxtArm::Config c;
  c.robot = lieact::hal::Endpoint{robot_ip, robot_port};
  c.local = lieact::hal::Endpoint{0, 0};
  c.period_ns = opt.period_ns;
  c.check_limits = true;
  c.q_min = model.limits.lower;
  c.q_max = model.limits.upper;
  c.limit_step = true;
  c.qd_max = model.limits.velocity;
  auto* arm = new (g_arm_storage) MxtArm(g_sock, g_clock, c);
  auto* node = new (g_node_storage) lieact::app::ControllerNode(g_clock, g_port, opt, arm);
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
  board::write("controller: ready (MXT over Ethernet)\n");
  for (std::uint32_t i = 0; i < cycles; ++i) {
    node->cycle();
    g_stack.poll();  // ARP and ping between the cycles too
    static_cast<void>(node->wait_next());
  }
  node->stop();
  for (int k = 0; k < 5; ++k) g_stack.poll();  // the end command goes out
  const int bad = node->report();
  const auto& m = arm->counters();
  kv("mxt_sent", m.sent);
  kv("mxt_replies", m.replies);
  kv("mxt_misses", m.misses);
  kv("mxt_late", m.late);
  kv("mxt_lost_events", m.lost_events);
  kv("mxt_tcount_changes", m.tcount_changes);
  kv("mxt_fault_code", arm->fault_code());
  const auto& s = g_stack.counters();
  kv("net_frames_in", s.frames_in);
  kv("net_frames_out", s.frames_out);
  kv("net_out_busy", s.out_busy);
  const auto nc = g_nic.counters();
  kv("lan9118_rx_irqs", nc.rx_irqs);
  kv("lan9118_rx_dropped", nc.rx_dropped);
  kv("stack_high_water_bytes", stack_used_bytes());
  kv("stack_size_bytes", static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                                    reinterpret_cast<std::uintptr_t>(__stack_limit)));
  lieact_board_exit(bad == 0 ? 0 : 1);
}
