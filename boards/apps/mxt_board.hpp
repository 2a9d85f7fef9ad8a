#pragma once
// What the MPS2 AN386 images driving a robot controller over Ethernet share (the production
// image controller_mps2_mxt.cpp and the HIL image controller_mps2_mxt_test.cpp): the network
// and robot settings of the semihosting command line, the LAN9118 as lwIP's frame device, the
// MXT backend's configuration from the robot model, the stack high-water mark and the end-of-run
// counters. Allocation-free.
#include <cstdint>
#include <iterator>
#include <lieact/board/board.hpp>
#include <lieact/board/lan9118.hpp>
#include <lieact/board/stack_paint.hpp>
#include <lieact/hal/frame_device.hpp>
#include <lieact/hal/ipv4/stack.hpp>
#include <lieact/hal/mxt/chain_pose.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/util/format.hpp>

#include "controller_options.hpp"
#include "lan9118_device.hpp"
#include "node_report.hpp"

namespace lieact::app::mxt_board {

namespace board = lieact::board;
namespace words = lieact::app::words;

/// The board's address and the robot controller's: ip=<a.b.c.d> (default 10.0.0.2),
/// mask=<a.b.c.d> (255.255.255.0), robot=<a.b.c.d>[:<port>][:joint|:xyz] (10.0.0.1:10000,
/// joint moves; xyz: moves as XYZ poses).
struct NetSettings {
  hal::NetConfig net{};
  hal::Endpoint robot{};
  bool xyz = false;
};

static_assert(words::RobotWord{}.port == hal::mxt::kDefaultPort);

/// ip=, mask= and robot= of the words `w` (controller_options.hpp's table, already parsed)
/// into `s`; false after one line naming a value that is not of its form as a whole (the image
/// then exits 64, as on a bad word).
template <std::size_t N>
bool net_settings(const board::options::Words<N>& w, NetSettings& s) noexcept {
  constexpr const char* kNames[3] = {"ip", "mask", "robot"};
  words::RobotWord a[3];
  a[0].ip = 0x0A000002u;
  a[1].ip = 0xFFFFFF00u;
  for (int i = 0; i < 3; ++i) {
    const char* v = nullptr;
    std::size_t n = 0;
    if (!w.text_view(kNames[i], v, n) || words::parse_address(v, n, a[i], i == 2)) continue;
    report::tell("");
    board::write(kNames[i]);
    board::write("=");
    lieact_board_write(v, n);
    board::write(": not <a.b.c.d>");
    if (i == 2) board::write("[:<port>][:joint|:xyz]");
    board::write("\n");
    return false;
  }
  s.net.address = a[0].ip;
  s.net.netmask = a[1].ip;
  s.net.mac = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x02};
  s.robot = hal::Endpoint{a[2].ip, a[2].port};
  s.xyz = a[2].xyz;
  return true;
}

using app::Lan9118Device;  // lan9118_device.hpp

/// The MXT backend on the RV-6S model's joint range and velocities: nothing outside the range
/// is sent, no step longer than the velocity limit allows (docs/mxt.md). `xyz_chain` non-null:
/// moves go as the XYZ poses of the set-points on that chain (the task's model: it outlives
/// the backend), else as joints.
template <typename S, int N>
hal::mxt::MxtArmConfig<S, N> arm_config(const hal::Endpoint& robot, TimeNs period_ns, const Chain<S, N>* xyz_chain = nullptr) noexcept {
  // The model's table in S (compile time; models::rv6s<S>() has the same limits, bit for bit):
  // no second model built, no chain.
  static_assert(N == 6, "the RV-6S model");
  const auto& model = scalar_table_of<S, 6, models::rv6s_table>;
  hal::mxt::MxtArmConfig<S, N> c;
  c.robot = robot;
  c.local = hal::Endpoint{0, 0};
  c.period_ns = period_ns;
  c.check_limits = true;
  for (int i = 0; i < N; ++i) {
    c.q_min(i) = model.lower[i];
    c.q_max(i) = model.upper[i];
    c.qd_max(i) = model.velocity[i];
  }
  c.limit_step = true;
  if (xyz_chain != nullptr) {
    c.command_mode = hal::mxt::CommandMode::Pose;
    // Floats on the M4F; binary32 words from the fixed-point chain on the M3 (no float).
    if constexpr (hal::mxt::WireScalar<S>::kFloat) c.pose = hal::mxt::ChainPose<S, N>::pose;
    else c.pose = hal::mxt::ChainPose<S, N>::pose_words;
    c.pose_ctx = xyz_chain;
  }
  return c;
}

// Stack high-water mark (lieact/board/stack_paint.hpp): painted at the start, measured at the end.
using board::paint_stack;
using board::stack_size_bytes;
using board::stack_used_bytes;

using report::kv;  // "key: value" lines, as the controller nodes print them

/// The backend's, the network stack's and the NIC's counters and the stack high-water mark, one
/// "key: value" line each (tests/hil/run-mxt-m4f.sh reads them).
template <class Arm, class Nic>
void print_counters(const Arm& arm, const hal::ipv4::StackBase& stack, const Nic& nic) noexcept {
  const auto& m = arm.counters();
  const auto& s = stack.counters();
  const auto nc = nic.counters();
  // One table, the keys in the same order (report::kv_list). The stack's in_too_big is not
  // printed: the NIC's slots are the stack's frame size, so lan9118_rx_oversize counts them.
  const std::uint64_t v[] = {m.sent, m.replies, m.misses, m.late, m.duplicates, m.reordered, m.implausible,
                             m.lost_events, m.tcount_changes, arm.fault_code(), nc.rx_irqs, nc.rx_dropped,
                             nc.rx_oversize, stack_used_bytes(), stack_size_bytes(), s.frames_in, s.frames_out,
                             s.out_busy, s.in_dropped, s.in_malformed, s.arp_replies,
                             s.arp_requests, s.echo_replies, s.udp_no_socket, s.tx_unresolved};
  report::kv_list("mxt_sent\0mxt_replies\0mxt_misses\0mxt_late\0mxt_duplicates\0mxt_reordered\0"
                  "mxt_implausible\0mxt_lost_events\0mxt_tcount_changes\0mxt_fault_code\0lan9118_rx_irqs\0"
                  "lan9118_rx_dropped\0lan9118_rx_oversize\0stack_high_water_bytes\0stack_size_bytes\0"
                  "net_frames_in\0net_frames_out\0net_out_busy\0net_in_dropped\0net_in_malformed\0"
                  "net_arp_replies\0net_arp_requests\0net_echo_replies\0"
                  "net_udp_no_socket\0net_tx_unresolved",
                  v, std::size(v));
}

}  // namespace lieact::app::mxt_board
