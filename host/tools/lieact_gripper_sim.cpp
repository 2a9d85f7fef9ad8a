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
// 2 on bad usage (lieact_gripper_sim --help).
#include <lieact/host/cli.hpp>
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

constexpr const char* kFaults[] = {"heartbeat-stop", "emcy", "sdo-abort", "fault", "following-error", "refuse", "babble"};

struct Event {
  std::string what;
  long long at_ms = 0;
  long long value = 0;
  bool done = false;
};

/// `<what>@<ms>`: the event's word (or number) and its time in ms after start (0..86400000).
bool split_at(const std::string& arg, std::string& what, long long& at) {
  const std::size_t p = arg.rfind('@');
  if (p == std::string::npos) return false;
  what = arg.substr(0, p);
  const std::string ms = arg.substr(p + 1);
  return lieact::host::cli::read_whole(ms, 10, at) && at >= 0 && at <= 86'400'000;
}

/// `--object <um>@<ms>`: the object's width, 1..85000 um.
std::string check_object(std::string& arg) {
  std::string w;
  long long at = 0, um = 0;
  if (!split_at(arg, w, at) || !lieact::host::cli::read_whole(w, 10, um) || um < 1 || um > 85'000)
    return "'" + arg + "' is not <um>@<ms> (width 1..85000 um, time 0..86400000 ms)";
  return {};
}

/// `--inject <fault>@<ms>`: one of kFaults.
std::string check_inject(std::string& arg) {
  std::string w;
  long long at = 0;
  if (!split_at(arg, w, at)) return "'" + arg + "' is not <fault>@<ms> (time 0..86400000 ms)";
  for (const char* f : kFaults)
    if (w == f) return {};
  return "unknown fault '" + w + "' in '" + arg + "'";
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
  namespace cli = lieact::host::cli;
  std::string ifname;
  GripperNodeConfig cfg;
  long long seconds = 0, seed = 1;
  int node_id = cfg.node;
  long long bitrate = cfg.bitrate;
  int heartbeat_ms = cfg.heartbeat_ms;
  std::vector<std::string> objects, injects;
  cli::App app("lieact_gripper_sim",
               "The CiA 402 CANopen gripper node simulator on a SocketCAN interface; steps every millisecond\n"
               "and prints one summary line at the end. A bus-off of its socket is recovered by reopening it.\n"
               "<fault>: heartbeat-stop | emcy | sdo-abort | fault | following-error | refuse | babble.",
               {{0, "a normal run"}, {1, "the interface cannot be opened (e.g. a kernel without CAN)"}});
  app.add_option("--if", ifname, "the SocketCAN interface (vcan0, can0, ...)")->required()->check(cli::interface_name());
  app.add_option("--node", node_id, "the node id")->capture_default_str()->transform(cli::can_node());
  app.add_option("--bitrate", bitrate, "the bit rate, bit/s")->capture_default_str()->transform(cli::whole(1, 1'000'000));
  app.add_option("--heartbeat-ms", heartbeat_ms, "the heartbeat producer period, ms (0: none)")
      ->capture_default_str()
      ->transform(cli::whole(0, 65'535));
  app.add_option("--seconds", seconds, "run time, s (0: until SIGINT/SIGTERM)")->capture_default_str()->transform(cli::whole(0, 86'400));
  app.add_option("--seed", seed, "seed of the babble fault's frames")->capture_default_str()->transform(cli::whole(0, 1ll << 62));
  app.add_option("--object", objects, "place an object of <um> micrometres at <ms> ms after start (repeatable)")
      ->type_name("<um>@<ms>")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(check_object, "", "object"));
  app.add_option("--inject", injects, "inject <fault> at <ms> ms after start (repeatable)")
      ->type_name("<fault>@<ms>")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::Validator(check_inject, "", "inject"));
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  cfg.node = static_cast<std::uint8_t>(node_id);
  cfg.bitrate = static_cast<std::uint32_t>(bitrate);
  cfg.heartbeat_ms = static_cast<std::uint16_t>(heartbeat_ms);
  // The events (objects, then faults; each fires at its time, so the order matters only
  // between events of the same millisecond).
  std::vector<Event> events;
  for (const std::string& o : objects) {
    Event e;
    std::string w;
    (void)split_at(o, w, e.at_ms);
    (void)cli::read_whole(w, 10, e.value);
    e.what = "object";
    events.push_back(e);
  }
  for (const std::string& f : injects) {
    Event e;
    (void)split_at(f, e.what, e.at_ms);
    events.push_back(e);
  }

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
