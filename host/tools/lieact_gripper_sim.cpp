// lieact_gripper_sim: the CiA 402 CANopen gripper node simulator (hal/canopen/node_sim.hpp) on a
// SocketCAN interface, as a separate process (the HIL peer of the CANopen master).
//
//   lieact_gripper_sim --if <interface> [--node <1..127>] [--bitrate <b>] [--heartbeat-ms <ms>]
//                      [--seconds <s>] [--seed <n>] [--object <um>@<ms>]
//                      [--inject <fault>@<ms>]...
//
// <fault>: heartbeat-stop | emcy | sdo-abort | fault | following-error | refuse | babble
// (times in ms after start). The node steps every millisecond; it runs until --seconds
// elapsed (0: until SIGINT/SIGTERM), then prints one summary line. A bus-off of its socket
// (an error frame with CAN_ERR_BUSOFF) is recovered at once by reopening it, the node's state
// kept (counted in the summary). Exit status: 0 after a
// normal run, 1 when the interface cannot be opened (e.g. a kernel without CAN: EAFNOSUPPORT),
// 2 on bad usage.
#include <lieact/host/tool_main.hpp>
#include <lieact/hal/canopen/node_sim.hpp>
#include <lieact/hal/socketcan/socketcan.hpp>

#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int usage(const std::string& msg) {
  if (!msg.empty()) std::cerr << "lieact_gripper_sim: " << msg << "\n";
  std::cerr << "usage: lieact_gripper_sim --if <interface> [--node <1..127>] [--bitrate <b>] [--heartbeat-ms <ms>]\n"
               "                          [--seconds <s>] [--seed <n>] [--object <um>@<ms>] [--inject <fault>@<ms>]...\n"
               "  <fault>: heartbeat-stop | emcy | sdo-abort | fault | following-error | refuse | babble\n";
  return 2;
}

bool whole_number(const std::string& s, long long lo, long long hi, long long& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || end == nullptr || *end != '\0' || v < lo || v > hi) return false;
  out = v;
  return true;
}

struct Event {
  std::string what;
  long long at_ms = 0;
  long long value = 0;
  bool done = false;
};

bool split_at(const std::string& arg, std::string& what, long long& at) {
  const std::size_t p = arg.rfind('@');
  if (p == std::string::npos) return false;
  what = arg.substr(0, p);
  return whole_number(arg.substr(p + 1), 0, 86'400'000, at);
}

lieact::TimeNs now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<lieact::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  using namespace lieact::hal;
  using namespace lieact::hal::canopen;
  std::string ifname;
  GripperNodeConfig cfg;
  long long seconds = 0, seed = 1;
  std::vector<Event> events;
  static const char* kFaults[] = {"heartbeat-stop", "emcy", "sdo-abort", "fault", "following-error", "refuse", "babble"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage("missing value after " + a);
    const std::string v = argv[++i];
    long long n = 0;
    if (a == "--if") {
      if (v.empty() || v.size() > 15) return usage("bad interface name");
      ifname = v;
    } else if (a == "--node") {
      if (!whole_number(v, 1, 127, n)) return usage("--node: 1..127");
      cfg.node = static_cast<std::uint8_t>(n);
    } else if (a == "--bitrate") {
      if (!whole_number(v, 1, 1'000'000, n)) return usage("--bitrate: 1..1000000");
      cfg.bitrate = static_cast<std::uint32_t>(n);
    } else if (a == "--heartbeat-ms") {
      if (!whole_number(v, 0, 65'535, n)) return usage("--heartbeat-ms: 0..65535");
      cfg.heartbeat_ms = static_cast<std::uint16_t>(n);
    } else if (a == "--seconds") {
      if (!whole_number(v, 0, 86'400, seconds)) return usage("--seconds: 0..86400");
    } else if (a == "--seed") {
      if (!whole_number(v, 0, (1ll << 62), seed)) return usage("--seed: a whole number");
    } else if (a == "--object") {
      Event e;
      std::string w;
      if (!split_at(v, w, e.at_ms) || !whole_number(w, 1, 85'000, e.value)) return usage("--object <um>@<ms>");
      e.what = "object";
      events.push_back(e);
    } else if (a == "--inject") {
      Event e;
      if (!split_at(v, e.what, e.at_ms)) return usage("--inject <fault>@<ms>");
      bool known = false;
      for (const char* f : kFaults) known = known || e.what == f;
      if (!known) return usage("unknown fault '" + e.what + "'");
      events.push_back(e);
    } else {
      return usage("unknown option " + a);
    }
  }
  if (ifname.empty()) return usage("--if is required");

  SocketCanBus bus(ifname.c_str());
  GripperNodeSim node(bus, cfg);
  const lieact::TimeNs t0 = now_ns();
  if (node.power_on(0) != HalStatus::Ok) {
    std::cerr << "lieact_gripper_sim: cannot open " << ifname << ": " << std::strerror(bus.last_errno())
              << (bus.last_errno() == EAFNOSUPPORT ? " (this kernel has no CAN)" : "") << "\n";
    return 1;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  long bus_off_recoveries = 0;
  while (g_stop == 0) {
    const lieact::TimeNs t = now_ns() - t0;
    if (seconds > 0 && t >= seconds * 1'000'000'000) break;
    for (Event& e : events) {
      if (e.done || t < e.at_ms * 1'000'000) continue;
      e.done = true;
      if (e.what == "object") node.place_object(static_cast<Micrometres>(e.value));
      else if (e.what == "heartbeat-stop") node.set_heartbeat(false);
      else if (e.what == "emcy") node.send_emcy(0xFF10, 0x81);
      else if (e.what == "sdo-abort") node.abort_next_sdo(sdo::kAbortDeviceState);
      else if (e.what == "fault") node.inject_fault(0x2310);
      else if (e.what == "following-error") node.inject_following_error();
      else if (e.what == "refuse") node.refuse_commands(true);
      else if (e.what == "babble") node.babble(2, static_cast<std::uint64_t>(seed));
      std::cerr << "lieact_gripper_sim: " << e.what << " at " << t / 1'000'000 << " ms\n";
    }
    node.step(t);
    if (bus.state() == BusState::BusOff) {  // automatic recovery (like restart-ms): reopen the socket
      bus.stop();
      if (bus.start(cfg.bitrate) == HalStatus::Ok) ++bus_off_recoveries;
    }
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
  const CanCounters c = bus.counters();
  std::cout << "lieact_gripper_sim: node " << int(cfg.node) << " nmt " << to_string(node.nmt_state()) << " drive "
            << cia402::to_string(node.drive_state()) << " width_um " << node.width() << " homed " << node.homed()
            << " sent " << c.sent << " received " << c.received << " rx_overflow " << c.rx_overflow << " sdo_requests "
            << node.sdo_requests() << " refused " << node.refused()
            << " bus_off_recoveries " << bus_off_recoveries << "\n";
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_gripper_sim", [&] { return tool_main(argc, argv); });
}
