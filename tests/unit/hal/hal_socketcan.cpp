/// SocketCanBus: the contract's error paths on any kernel, and the whole CanBus contract on
/// vcan0 and on two SJA1000 controllers where the kernel has CAN (this build machine has none:
/// the CAN VM, tests/hil/can_vm, runs it there).
#include <lieact/hal/socketcan/socketcan.hpp>

#include <errno.h>
#include <cstdlib>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/ioctl.h>
#include <cstring>
#include <time.h>

#include "hal_contract/can.hpp"

using namespace lieact::hal;

namespace {

bool kernel_has_can() {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  close(fd);
  return true;
}

/// The two interfaces: LIEACT_SOCKETCAN_IF / LIEACT_SOCKETCAN_PEER (default vcan0 / vcan0; the
/// CAN VM also runs it on the emulated SJA1000 pair can0 / can1).
const char* interface_name(const char* var) {
  const char* v = std::getenv(var);
  return v != nullptr && v[0] != '\0' ? v : "vcan0";
}


/// Polls s (frames dropped) until its state is want, at most 2 s.
bool poll_until_state(SocketCanBus& s, BusState want) {
  for (int t = 0; t < 2000 && s.state() != want; ++t) {
    CanFrame f{};
    while (s.poll(f) == HalStatus::Ok) {
    }
    if (s.state() == want) break;
    timespec ts{0, 1'000'000};
    nanosleep(&ts, nullptr);
  }
  return s.state() == want;
}

struct SocketCanFixture {
  static constexpr const char* kName = "SocketCanBus";
  static constexpr std::uint32_t kBitrate = 500'000;
  SocketCanBus a{interface_name("LIEACT_SOCKETCAN_IF")};
  SocketCanBus b{interface_name("LIEACT_SOCKETCAN_PEER")};
  CanBus& bus() { return a; }
  CanBus& peer() { return b; }
  void settle() {
    timespec ts{0, 1'000'000};
    nanosleep(&ts, nullptr);
  }
  /// An error frame CAN_ERR_BUSOFF on a's interface (vcan has no controller to go bus-off).
  bool inject_bus_off() {
    const char* ifname = interface_name("LIEACT_SOCKETCAN_IF");
    return std::strncmp(ifname, "vcan", 4) == 0 && lieact::hal::write_error_frame(ifname, CAN_ERR_BUSOFF, 0) &&
           poll_until_state(a, BusState::BusOff);
  }
};

}  // namespace

LIEACT_TEST(hal_socketcan_error_paths) {
  SocketCanBus s("vcan0");
  CanFrame f{};
  f.id = 0x123;
  f.dlc = 1;
  LIEACT_CHECK(s.state() == BusState::Stopped);
  LIEACT_CHECK(s.send(f) == HalStatus::NotStarted && s.poll(f) == HalStatus::NotStarted);
  LIEACT_CHECK(s.start(0) == HalStatus::BadArgument);
  for (std::size_t k = 0; k < SocketCanBus::kMaxFilters; ++k) LIEACT_CHECK(s.set_filter(0x580, 0x780, false) == HalStatus::Ok);
  LIEACT_CHECK(s.set_filter(0x700, 0x780, false) == HalStatus::BadArgument);
  SocketCanBus missing("nosuchcan9");
  LIEACT_CHECK(missing.start(500'000) == HalStatus::IoError);
  LIEACT_CHECK(missing.last_errno() != 0);
  if (!kernel_has_can()) {
    LIEACT_CHECK(missing.last_errno() == EAFNOSUPPORT);
    lieact::test::print("  kernel without CAN (EAFNOSUPPORT): start() reports IoError\n");
  }
  LIEACT_CHECK(missing.restart() == HalStatus::IoError && missing.set_restart_ms(100) == HalStatus::IoError);
  s.stop();
  s.stop();
}

LIEACT_TEST(hal_can_socketcan_contract) {
  if (!kernel_has_can() || if_nametoindex(interface_name("LIEACT_SOCKETCAN_IF")) == 0 ||
      if_nametoindex(interface_name("LIEACT_SOCKETCAN_PEER")) == 0) {
    return lieact::hal::contract::skip("SocketCanBus", "no CAN interface on this kernel (runs in the CAN VM)");
  }
  lieact::test::print("  interfaces: ");
  lieact::test::print(interface_name("LIEACT_SOCKETCAN_IF"));
  lieact::test::print(" / ");
  lieact::test::print(interface_name("LIEACT_SOCKETCAN_PEER"));
  lieact::test::print("\n");
  {  // each kind of frame once, printed when it does not come back the same
    SocketCanFixture f;
    LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok && f.b.start(500'000) == HalStatus::Ok);
    for (int kind = 0; kind < 4; ++kind) {
      CanFrame out{};
      out.id = kind >= 2 ? 0x1234567u : 0x123u;
      out.extended = kind >= 2;
      out.remote = (kind % 2) == 1;
      out.dlc = static_cast<std::uint8_t>(3 + kind);
      for (std::uint8_t k = 0; k < out.dlc; ++k) out.data[k] = static_cast<std::uint8_t>(0x10 * kind + k);
      LIEACT_CHECK(f.a.send(out) == HalStatus::Ok);
      CanFrame in{};
      HalStatus st = HalStatus::WouldBlock;
      for (int t = 0; t < 2000 && st == HalStatus::WouldBlock; ++t) {
        f.settle();
        st = f.b.poll(in);
      }
      const bool ok = st == HalStatus::Ok && in.id == out.id && in.extended == out.extended && in.remote == out.remote &&
                      in.dlc == out.dlc && (out.remote || in.data == out.data);
      if (!ok) {
        lieact::test::print_u64("  kind", static_cast<std::uint64_t>(kind));
        lieact::test::print_u64("  poll status", static_cast<std::uint64_t>(st));
        lieact::test::print_u64("  id in", in.id);
        lieact::test::print_u64("  ext/rtr in", static_cast<std::uint64_t>(in.extended) * 10 + in.remote);
        lieact::test::print_u64("  dlc in", in.dlc);
        lieact::test::print_u64("  data0 in", in.data[0]);
      }
      LIEACT_CHECK(ok);
    }
  }
  using C = lieact::hal::contract::CanContract<SocketCanFixture>;
  C::lifecycle();
  C::bad_frames();
  C::round_trip();
  C::transmit_full();
  C::receive_overflow();
  C::bus_off();
  C::stop_discards();
}

/// Error frames from the kernel move the bus state: controller error-passive -> Passive, back
/// to error-active -> Active, bus-off -> BusOff (send LinkDown, nothing queued), "restarted"
/// (the kernel's restart-ms or `ip link set <if> type can restart`) -> Active and send works.
/// Error frames never come out of poll() as data frames. vcan only (error frames written on it).
LIEACT_TEST(hal_socketcan_error_frames) {
  const char* ifname = interface_name("LIEACT_SOCKETCAN_IF");
  if (!kernel_has_can() || if_nametoindex(ifname) == 0 || std::strncmp(ifname, "vcan", 4) != 0) {
    return lieact::hal::contract::skip("SocketCanBus", "error frames (needs vcan; runs in the CAN VM)");
  }
  SocketCanBus s(ifname);
  LIEACT_CHECK(s.start(500'000) == HalStatus::Ok);
  LIEACT_CHECK(s.state() == BusState::Active);
  LIEACT_CHECK(lieact::hal::write_error_frame(ifname, CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  LIEACT_CHECK(poll_until_state(s, BusState::Passive));
  LIEACT_CHECK(lieact::hal::write_error_frame(ifname, CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_RX_WARNING));
  LIEACT_CHECK(poll_until_state(s, BusState::Passive));
#ifdef CAN_ERR_CRTL_ACTIVE
  LIEACT_CHECK(lieact::hal::write_error_frame(ifname, CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE));
  LIEACT_CHECK(poll_until_state(s, BusState::Active));
#endif
  CanFrame f{};
  f.id = 0x321;
  f.dlc = 2;
  LIEACT_CHECK(lieact::hal::write_error_frame(ifname, CAN_ERR_BUSOFF, 0));
  LIEACT_CHECK(poll_until_state(s, BusState::BusOff));
  LIEACT_CHECK(s.send(f) == HalStatus::LinkDown);
  LIEACT_CHECK(s.tx_queued() == 0);
  LIEACT_CHECK(lieact::hal::write_error_frame(ifname, CAN_ERR_RESTARTED, 0));
  LIEACT_CHECK(poll_until_state(s, BusState::Active));
  LIEACT_CHECK(s.send(f) == HalStatus::Ok);
  CanFrame in{};
  LIEACT_CHECK(s.poll(in) == HalStatus::WouldBlock);  // own frames are not looped back; error frames not returned
  LIEACT_CHECK(s.counters().received == 0);
  s.stop();
}

namespace {
bool set_up(const char* ifname, bool up) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  bool ok = ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (up) ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
  else ifr.ifr_flags = static_cast<short>(ifr.ifr_flags & ~IFF_UP);
  ok = ok && ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  close(fd);
  return ok;
}
bool refused_with(SocketCanBus& s, HalStatus st, int err) {
  if (st == HalStatus::IoError && s.last_errno() == err) return true;
  lieact::test::print_u64("  status", static_cast<std::uint64_t>(st));
  lieact::test::print_u64("  errno", static_cast<std::uint64_t>(s.last_errno()));
  return false;
}
}  // namespace

/// restart() / set_restart_ms() over rtnetlink, against the kernel's can-dev rules (the same
/// the `ip` tool meets): restart-ms only while the interface is down (EBUSY when up); a manual
/// restart is EINVAL while restart-ms is set and EBUSY when the controller is not bus-off; vcan
/// is not a can-dev controller (EOPNOTSUPP). The EINVAL / EBUSY pair shows restart-ms 100 and
/// then 0 really reached the controller. LIEACT_SOCKETCAN_CONTROLLER names a controller that
/// is up with a bitrate set (the CAN VM: can0); it is left up with restart-ms 0.
LIEACT_TEST(hal_socketcan_restart_netlink) {
  const char* vcan = interface_name("LIEACT_SOCKETCAN_IF");
  if (kernel_has_can() && if_nametoindex(vcan) != 0 && std::strncmp(vcan, "vcan", 4) == 0) {
    SocketCanBus v(vcan);
    LIEACT_CHECK(refused_with(v, v.restart(), EOPNOTSUPP));
  }
  const char* ctl = std::getenv("LIEACT_SOCKETCAN_CONTROLLER");
  if (ctl == nullptr || !kernel_has_can() || if_nametoindex(ctl) == 0) {
    return lieact::hal::contract::skip("SocketCanBus", "netlink restart (LIEACT_SOCKETCAN_CONTROLLER; runs in the CAN VM)");
  }
  SocketCanBus c(ctl);
  LIEACT_CHECK(set_up(ctl, false));
  LIEACT_CHECK(c.set_restart_ms(100) == HalStatus::Ok);
  LIEACT_CHECK(set_up(ctl, true));
  LIEACT_CHECK(refused_with(c, c.set_restart_ms(50), EBUSY));
  LIEACT_CHECK(refused_with(c, c.restart(), EINVAL));  // automatic restart is on
  LIEACT_CHECK(set_up(ctl, false));
  LIEACT_CHECK(c.set_restart_ms(0) == HalStatus::Ok);
  LIEACT_CHECK(set_up(ctl, true));
  LIEACT_CHECK(refused_with(c, c.restart(), EBUSY));  // not bus-off
  LIEACT_CHECK(c.start(500'000) == HalStatus::Ok && c.state() == BusState::Active);
  c.stop();
}

/// CAN FD on vcan (MTU 72): every FD length (0-8, 12, 16, 20, 24, 32, 48, 64), standard and
/// extended identifiers, with and without bit-rate switch, crosses byte for byte; a classic
/// frame sent through send_fd arrives as classic on both poll_fd and poll; poll() skips FD
/// frames; a socket without FD gets only the classic frames and send_fd is Unsupported there;
/// invalid FD frames are refused. On an interface with MTU 16 (vcan1 in the CAN VM) FD stays
/// off. Data from a fixed seed (printed).
LIEACT_TEST(hal_socketcan_fd_vcan) {
  const char* ifname = interface_name("LIEACT_SOCKETCAN_IF");
  if (!kernel_has_can() || if_nametoindex(ifname) == 0 || std::strncmp(ifname, "vcan", 4) != 0) {
    return lieact::hal::contract::skip("SocketCanBus", "CAN FD (needs vcan; runs in the CAN VM)");
  }
  SocketCanBus a(ifname), b(ifname), classic(ifname);
  a.request_fd();
  b.request_fd();
  LIEACT_CHECK(a.start(500'000) == HalStatus::Ok && b.start(500'000) == HalStatus::Ok && classic.start(500'000) == HalStatus::Ok);
  LIEACT_CHECK(a.fd_active() && b.fd_active() && !classic.fd_active());
  if (!a.fd_active() || !b.fd_active()) return;
  std::uint32_t seed = 0x5eed18u;
  lieact::test::print_u64("  seed", seed);
  auto next = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return static_cast<std::uint8_t>(seed >> 24);
  };
  auto receive = [](SocketCanBus& s, CanFdFrame& in) {
    HalStatus st = HalStatus::WouldBlock;
    for (int t = 0; t < 2000 && st == HalStatus::WouldBlock; ++t) {
      st = s.poll_fd(in);
      if (st == HalStatus::WouldBlock) {
        timespec ts{0, 1'000'000};
        nanosleep(&ts, nullptr);
      }
    }
    return st;
  };
  const std::uint8_t lens[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  int crossed = 0;
  for (int k = 0; k < 32; ++k) {
    CanFdFrame out{};
    out.extended = (k & 1) != 0;
    out.brs = (k & 2) != 0;
    out.id = out.extended ? 0x1ABCDE00u + static_cast<std::uint32_t>(k) : 0x600u + static_cast<std::uint32_t>(k);
    out.len = lens[k % 16];
    for (std::uint8_t i = 0; i < out.len; ++i) out.data[i] = next();
    LIEACT_CHECK(a.send_fd(out) == HalStatus::Ok);
    CanFdFrame in{};
    const bool ok = receive(b, in) == HalStatus::Ok && in.fd && in.id == out.id && in.extended == out.extended &&
                    in.brs == out.brs && in.len == out.len && in.data == out.data;
    if (!ok) lieact::test::print_u64("  FD frame differs, len", out.len);
    crossed += ok ? 1 : 0;
  }
  LIEACT_CHECK(crossed == 32);
  // classic through send_fd; poll() skips the FD frame before it; the classic socket sees only it
  CanFdFrame fdf{};
  fdf.id = 0x181;
  fdf.len = 12;
  CanFdFrame cl{};
  cl.fd = false;
  cl.id = 0x182;
  cl.len = 3;
  cl.data[0] = 0xA1;
  cl.data[2] = 0xA3;
  LIEACT_CHECK(a.send_fd(fdf) == HalStatus::Ok && a.send_fd(cl) == HalStatus::Ok);
  CanFrame c{};
  HalStatus st = HalStatus::WouldBlock;
  for (int t = 0; t < 2000 && st == HalStatus::WouldBlock; ++t) {
    st = b.poll(c);
    if (st == HalStatus::WouldBlock) {
      timespec ts{0, 1'000'000};
      nanosleep(&ts, nullptr);
    }
  }
  LIEACT_CHECK(st == HalStatus::Ok && c.id == 0x182 && c.dlc == 3 && c.data[0] == 0xA1 && c.data[2] == 0xA3);
  CanFdFrame in{};
  LIEACT_CHECK(receive(classic, in) == HalStatus::Ok && !in.fd && in.id == 0x182 && in.len == 3);
  // the 32 FD frames and fdf never reached the classic socket
  LIEACT_CHECK(classic.poll_fd(in) == HalStatus::WouldBlock);
  LIEACT_CHECK(classic.send_fd(fdf) == HalStatus::Unsupported);
  CanFdFrame bad = fdf;
  bad.len = 13;
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  bad = fdf;
  bad.remote = true;  // FD has no remote frames
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  // A classic remote request (e.g. a CANopen node guard, id 0x700 + node) keeps its flag and
  // requested length both ways: send() -> poll_fd(), send_fd() -> poll().
  CanFrame rtr{};
  rtr.id = 0x705;
  rtr.remote = true;
  rtr.dlc = 1;
  LIEACT_CHECK(a.send(rtr) == HalStatus::Ok);
  LIEACT_CHECK(receive(b, in) == HalStatus::Ok && !in.fd && in.remote && in.id == 0x705 && in.len == 1);
  CanFdFrame rtr_fd{};
  rtr_fd.fd = false;
  rtr_fd.remote = true;
  rtr_fd.id = 0x706;
  rtr_fd.len = 2;
  LIEACT_CHECK(a.send_fd(rtr_fd) == HalStatus::Ok);
  LIEACT_CHECK(receive(b, in) == HalStatus::Ok && in.remote && in.id == 0x706 && in.len == 2);
  // the classic socket: both requests, in order, through poll()
  int seen = 0;
  for (int t = 0; t < 2000 && seen < 2; ++t) {
    c = CanFrame{};
    if (classic.poll(c) == HalStatus::Ok) {
      LIEACT_CHECK(c.remote && c.id == (seen == 0 ? 0x705u : 0x706u) && c.dlc == (seen == 0 ? 1 : 2));
      ++seen;
    } else {
      timespec ts{0, 1'000'000};
      nanosleep(&ts, nullptr);
    }
  }
  LIEACT_CHECK(seen == 2);
  bad = fdf;
  bad.len = 65;
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  bad = cl;
  bad.len = 12;  // classic: at most 8
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  bad = cl;
  bad.brs = true;  // bit-rate switch needs FD
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  bad = fdf;
  bad.id = 0x800;
  LIEACT_CHECK(a.send_fd(bad) == HalStatus::BadArgument);
  if (if_nametoindex("vcan1") != 0) {  // MTU 16: an interface without FD
    SocketCanBus n("vcan1");
    n.request_fd();
    LIEACT_CHECK(n.start(500'000) == HalStatus::Ok && !n.fd_active());
    LIEACT_CHECK(n.send_fd(fdf) == HalStatus::Unsupported);
    lieact::test::print("  vcan1 (MTU 16): FD off\n");
  }
}
