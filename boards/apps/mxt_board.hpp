#pragma once
// What the MPS2 AN386 images driving a robot controller over Ethernet share (the production
// image controller_mps2_mxt.cpp and the HIL image controller_mps2_mxt_test.cpp): the network
// and robot settings of the semihosting command line, the LAN9118 as lwIP's frame device, the
// MXT backend's configuration from the robot model, the stack high-water mark and the end-of-run
// counters. Allocation-free.
#include <cstdint>
#include <cstring>
#include <lieact/board/board.hpp>
#include <lieact/board/lan9118.hpp>
#include <lieact/board/stack_paint.hpp>
#include <lieact/hal/lwip/lwip_stack.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/util/format.hpp>

#include "lan9118_device.hpp"
#include "node_report.hpp"

namespace lieact::app::mxt_board {

namespace board = lieact::board;

/// "a.b.c.d" after `word` (host byte order), optionally ":port"; fallback when absent or bad.
inline std::uint32_t ipv4_arg(const char* cmd, const char* word, std::uint32_t fallback, std::uint16_t* port = nullptr) {
  const char* p = board::find_text(cmd, word);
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

/// The board's address and the robot controller's: ip=<a.b.c.d> (default 10.0.0.2),
/// mask=<a.b.c.d> (255.255.255.0), robot=<a.b.c.d>:<port> (10.0.0.1:10000).
struct NetSettings {
  hal::lwip::NetConfig net{};
  hal::Endpoint robot{};
};

inline NetSettings net_settings(const char* cmd) noexcept {
  NetSettings s;
  s.net.address = ipv4_arg(cmd, "ip=", 0x0A000002u);
  s.net.netmask = ipv4_arg(cmd, "mask=", 0xFFFFFF00u);
  s.net.mac = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x02};
  std::uint16_t port = hal::mxt::kDefaultPort;
  const std::uint32_t ip = ipv4_arg(cmd, "robot=", 0x0A000001u, &port);
  s.robot = hal::Endpoint{ip, port};
  return s;
}

using app::Lan9118Device;  // lan9118_device.hpp

/// The MXT backend on the RV-6S model's joint range and velocities: nothing outside the range
/// is sent, no step longer than the velocity limit allows (docs/mxt.md).
template <typename S, int N>
hal::mxt::MxtArmConfig<S, N> arm_config(const hal::Endpoint& robot, TimeNs period_ns) noexcept {
  const auto model = models::rv6s<S>();
  hal::mxt::MxtArmConfig<S, N> c;
  c.robot = robot;
  c.local = hal::Endpoint{0, 0};
  c.period_ns = period_ns;
  c.check_limits = true;
  c.q_min = model.limits.lower;
  c.q_max = model.limits.upper;
  c.limit_step = true;
  c.qd_max = model.limits.velocity;
  return c;
}

// Stack high-water mark (lieact/board/stack_paint.hpp): painted at the start, measured at the end.
using board::paint_stack;
using board::stack_size_bytes;
using board::stack_used_bytes;

using report::kv;  // "key: value" lines, as the controller nodes print them

/// The backend's, the stack's and the NIC's counters and the stack high-water mark, one
/// "key: value" line each (tests/hil/run-mxt-m4f.sh reads them).
template <class Arm, class Nic>
void print_counters(const Arm& arm, const hal::lwip::StackBase& stack, const Nic& nic) noexcept {
  const auto& m = arm.counters();
  kv("mxt_sent", m.sent);
  kv("mxt_replies", m.replies);
  kv("mxt_misses", m.misses);
  kv("mxt_late", m.late);
  kv("mxt_duplicates", m.duplicates);
  kv("mxt_reordered", m.reordered);
  kv("mxt_implausible", m.implausible);
  kv("mxt_lost_events", m.lost_events);
  kv("mxt_tcount_changes", m.tcount_changes);
  kv("mxt_fault_code", arm.fault_code());
  const auto& s = stack.counters();
  kv("net_frames_in", s.frames_in);
  kv("net_frames_out", s.frames_out);
  kv("net_out_busy", s.out_busy);
  kv("net_in_no_pbuf", s.in_no_pbuf);
  const auto nc = nic.counters();
  kv("lan9118_rx_irqs", nc.rx_irqs);
  kv("lan9118_rx_dropped", nc.rx_dropped);
  kv("lan9118_rx_oversize", nc.rx_oversize);
  kv("stack_high_water_bytes", stack_used_bytes());
  kv("stack_size_bytes", stack_size_bytes());
}

}  // namespace lieact::app::mxt_board
