// lieact_gripper_hil: the CANopen master side of the gripper HIL (tests/hil/can_vm): drives
// lieact_gripper_sim over a SocketCAN interface through a scenario and its faults, and checks a
// candump log against the CiA 301 layout.
//
//   lieact_gripper_hil --if <interface> [--node <n>]   scenario; the node must hold a 30 mm object
//                                                        (lieact_gripper_sim --object 30000@0)
//   lieact_gripper_hil --if <interface> --control       the same through the control task
//   lieact_gripper_hil --check <candump -L log> [--node <n>]
//
// --control: ControlLoop + ControlTask (UR5 model, simulated arm) with CanOpenGripper as its
// gripper; gripper commands go into the task's inbox as wire commands; checks the task's
// gripper phase (open, move to 40 mm, grasp -> Holding at 30 mm, release) and then the faults,
// each reaching the task as a GripperTransition into Fault with its kind while the arm keeps
// its state, and a Reset command bringing the gripper back to Idle: heartbeat stop ->
// HeartbeatLost (consumer timeout + 0.5 s), SDO abort at the restart -> SdoAbort 2 s, drive
// fault -> Emcy 1 s, following error during a move to 20 mm -> FollowingError 1 s, refused
// set-point -> CommandRefused 1.5 s, bus-off (an error frame CAN_ERR_BUSOFF written on the
// interface) -> BusOff 0.5 s; reset -> Idle 10 s (3 s after the device faults).
//
// Scenario (4 ms cycles; each step has a stated limit, printed with the time it took): ready
// (start-up + homing) 10 s; open 3 s; move to 40 mm at 100 mm/s 3 s; grasp at 10 mm with 50 N
// -> Holding at 30 mm 3 s; release (open) 3 s; then faults injected through the node's test
// object 0x2100 by SDO: heartbeat stop -> HeartbeatLost (consumer timeout + 0.5 s), SDO abort
// at the restart -> SdoAbort 2 s, drive fault -> Emcy 1 s, following error -> FollowingError
// 1 s, refused set-point -> CommandRefused 1.5 s; each reset() back to ready 10 s. Exit 0 when
// every step passed, 1 otherwise, 2 on bad usage (lieact_gripper_hil --help).
#include <lieact/host/cli.hpp>
#include <lieact/control/control.hpp>
#include <lieact/hal/canopen/gripper.hpp>
#include <lieact/hal/control_loop.hpp>
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/sim/sim_arm.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact/hal/canopen/node_sim.hpp>
#include <lieact/hal/canopen/sdo_client.hpp>
#include <lieact/hal/socketcan/socketcan.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

using namespace lieact;
using namespace lieact::hal;
using namespace lieact::hal::canopen;

namespace {

constexpr TimeNs kCycle = 4'000'000;

TimeNs now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Hil {
  SocketCanBus& bus;
  CanOpenGripper gripper;
  SocketCanBus tap;  ///< a second socket, filtered to the node's SDO answers, for inject()
  SdoClient sdo;
  GripperStatus st{};
  int failures = 0;
  timespec next{};

  Hil(SocketCanBus& b, const CanOpenGripperConfig& c, const char* ifname) : bus(b), gripper(b, c), tap(ifname) {
    (void)tap.set_filter(cob_sdo_tx(c.master.node), 0x7FF, false);
    (void)tap.start(c.master.bitrate);
    sdo.attach(&tap, c.master.node, 200'000'000);
    clock_gettime(CLOCK_MONOTONIC, &next);
  }
  void cycle() {
    next.tv_nsec += kCycle;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
    (void)gripper.poll(now_ns(), st);
  }
  /// Cycles until done() or limit_ms; prints the step and the time it took.
  bool step(const char* name, int limit_ms, const std::function<bool()>& done) {
    const TimeNs t0 = now_ns();
    bool ok = false;
    while (now_ns() - t0 < static_cast<TimeNs>(limit_ms) * 1'000'000) {
      cycle();
      if (done()) {
        ok = true;
        break;
      }
    }
    const long ms = static_cast<long>((now_ns() - t0) / 1'000'000);
    std::printf("%-40s %s in %5ld ms (limit %d) state %d width %d force %d fault 0x%08x\n", name, ok ? "ok  " : "FAIL", ms,
                limit_ms, static_cast<int>(st.state), st.width, st.force, st.fault_code);
    if (!ok) ++failures;
    return ok;
  }
  /// Writes the node's test object 0x2100 (fault injection) with a second SDO client.
  bool inject(std::uint32_t what) {
    sdo.clear();
    CanFrame old{};
    while (tap.poll(old) != HalStatus::WouldBlock) {
    }
    if (sdo.download_value(0x2100, 0, what, 4, now_ns()) != HalStatus::Ok) return false;
    for (int k = 0; k < 200 && sdo.busy(); ++k) {
      cycle();
      CanFrame f{};
      while (tap.poll(f) != HalStatus::WouldBlock) (void)sdo.on_frame(f, now_ns());
      sdo.tick(now_ns());
    }
    return sdo.state() == SdoState::Done;
  }
  bool ready() const { return gripper.phase() == CanOpenGripper::Phase::Ready && st.state != GripperState::Fault; }
  bool fault(FaultKind k) const { return st.state == GripperState::Fault && static_cast<FaultKind>(st.fault_code >> 24) == k; }
};

/// Checks a `candump -L` log: every frame of the master or node `node` has the DLC its CiA 301
/// object fixes. Prints the counts.
int check_log(const std::string& path, std::uint8_t node) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "lieact_gripper_hil: cannot read " << path << "\n";
    return 1;
  }
  std::string line;
  long total = 0, bad = 0, nmt = 0, sync = 0, rpdo = 0, tpdo = 0, sdo_rx = 0, sdo_tx = 0, hb = 0, emcy = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string ts, iface, frame;
    if (!(ls >> ts >> iface >> frame)) continue;
    const std::size_t hash = frame.find('#');
    if (hash == std::string::npos) continue;
    const std::string id_s = frame.substr(0, hash), data = frame.substr(hash + 1);
    if (id_s.size() != 3) continue;  // extended: not CANopen
    const auto id = static_cast<std::uint32_t>(std::strtoul(id_s.c_str(), nullptr, 16));
    const bool remote = !data.empty() && data[0] == 'R';
    const std::size_t dlc = remote ? 0 : data.size() / 2;
    ++total;
    const CobId c = classify(id);
    bool ok = true;
    if (id == kCobNmt) {
      ++nmt;
      ok = dlc == 2;
    } else if (id == kCobSync) {
      ++sync;
      ok = dlc == 0;
    } else if (c.node == node) {
      switch (c.function) {
        case Function::Rpdo1:
        case Function::Rpdo2: ++rpdo; ok = dlc == 6; break;
        case Function::Tpdo1: ++tpdo; ok = dlc == 8; break;
        case Function::SdoRx: ++sdo_rx; ok = dlc == 8; break;
        case Function::SdoTx: ++sdo_tx; ok = dlc == 8; break;
        case Function::Heartbeat: ++hb; ok = dlc == 1; break;
        case Function::Emcy: ++emcy; ok = dlc == 8; break;
        default: break;
      }
    }
    if (!ok) {
      ++bad;
      std::printf("layout violation: %s\n", line.c_str());
    }
  }
  std::printf("candump %s: %ld frames, NMT %ld SYNC %ld RPDO %ld TPDO %ld SDO %ld/%ld heartbeat %ld EMCY %ld, %ld bad\n",
              path.c_str(), total, nmt, sync, rpdo, tpdo, sdo_rx, sdo_tx, hb, emcy, bad);
  return bad == 0 && nmt > 0 && sync > 0 && rpdo > 0 && tpdo > 0 && sdo_rx > 0 && sdo_tx > 0 && hb > 0 && emcy > 0 ? 0 : 1;
}



/// The scenario through the control task (see the header).
int run_control(const std::string& ifname, std::uint8_t node) {
  using Task = control::ControlTask<double, 6>;
  control::ControlConfig<double, 6> tc = control::default_config<double, 6>(models::ur5<double>(), kCycle);
  tc.gripper.max_force_mN = 140'000;
  tc.gripper.timeout_ns = 2'000'000'000;
  // The VM runs under TCG on a shared machine: a cycle may start tens of ms late there. This
  // run is about the gripper path, so the arm's overrun stop gets a wide tolerance.
  tc.late_tolerance_ns = 50'000'000;
  tc.cycle_budget_ns = 50'000'000;
  alignas(Task) static unsigned char storage[sizeof(Task)];
  Task& task = *::new (static_cast<void*>(storage)) Task(tc);
  SimArmConfig<double, 6> ac = SimArmConfig<double, 6>::from_model(models::ur5<double>(), kCycle);
  ac.feedback_timeout_ns = 4 * kCycle;
  PosixClock clock;
  ac.start_time = clock.now();
  SimArm<double, 6> arm(ac);
  SocketCanBus bus(ifname.c_str());
  CanOpenGripperConfig gc;
  gc.master.node = node;
  CanOpenGripper gripper(bus, gc);
  ControlLoop<double, 6> loop(clock, arm, gripper, task);
  if (loop.start() != HalStatus::Ok || gripper.run_state() != RunState::Started) {
    std::cerr << "lieact_gripper_hil: cannot start on " << ifname << "\n";
    return 1;
  }
  // The tap and SDO client for fault injection.
  SocketCanBus tap(ifname.c_str());
  (void)tap.set_filter(cob_sdo_tx(node), 0x7FF, false);
  (void)tap.start(gc.master.bitrate);
  SdoClient sdo;
  sdo.attach(&tap, node, 200'000'000);
  int failures = 0;
  std::uint32_t fault_event = 0;
  double width_m = 0;  ///< the gripper width in the task's published status
  control::Reason reason = control::Reason::None;
  auto cycle = [&] {
    (void)arm.run_until(clock.now());  // the simulated arm steps in real time
    const control::CycleOutput<double, 6>& out = loop.run_cycle();
    width_m = out.status.gripper_width;
    reason = out.reason;
    for (std::uint32_t k = 0; k < out.event_count; ++k)
      if (out.events[k].kind == control::EventKind::GripperTransition && out.events[k].gripper_to == control::GripperPhase::Fault)
        fault_event = out.events[k].gripper_fault;
    CanFrame f{};
    while (tap.poll(f) != HalStatus::WouldBlock) (void)sdo.on_frame(f, clock.now());
    sdo.tick(clock.now());
    (void)loop.wait_next();
  };
  auto step = [&](const char* name, int limit_ms, const std::function<bool()>& done) {
    const TimeNs t0 = clock.now();
    bool ok = false;
    while (clock.now() - t0 < static_cast<TimeNs>(limit_ms) * 1'000'000) {
      cycle();
      if (done()) {
        ok = true;
        break;
      }
    }
    std::printf("control: %-36s %s in %5ld ms (limit %d) gripper phase %d width %.6f m, task %s (%s)\n", name,
                ok ? "ok  " : "FAIL", static_cast<long>((clock.now() - t0) / 1'000'000), limit_ms,
                static_cast<int>(task.gripper_phase()), width_m, control::to_string(task.state()), control::to_string(reason));
    if (!ok) ++failures;
  };
  auto command = [&](double w_m, double speed_m_s, double force_n) {
    wire::Command<double> c;
    c.kind = wire::CommandKind::Gripper;
    c.stamp = clock.now();
    c.gripper_width = w_m;
    c.gripper_speed = speed_m_s;
    c.gripper_force = force_n;
    if (!task.push_command(c)) ++failures;
  };
  using control::GripperPhase;
  auto phase_is = [&](GripperPhase p) { return [&task, p] { return task.gripper_phase() == p; }; };
  step("gripper ready (start-up, homing)", 10'000, [&] {
    return gripper.phase() == CanOpenGripper::Phase::Ready && task.gripper_phase() == GripperPhase::Idle;
  });
  command(0.085, 0, 0);
  for (int k = 0; k < 3; ++k) cycle();
  step("open", 3'000, [&] { return task.gripper_phase() == GripperPhase::Idle && std::abs(width_m - 0.085) < 1e-6; });
  command(0.040, 0.1, 0);
  for (int k = 0; k < 3; ++k) cycle();
  step("move to 40 mm", 3'000, [&] { return task.gripper_phase() == GripperPhase::Idle && std::abs(width_m - 0.040) < 1e-6; });
  command(0.010, 0, 50.0);
  step("grasp -> holding at 30 mm", 3'000,
       [&] { return task.gripper_phase() == GripperPhase::Holding && std::abs(width_m - 0.030) < 1e-6; });
  command(0.085, 0, 0);
  for (int k = 0; k < 3; ++k) cycle();
  step("release", 3'000, phase_is(GripperPhase::Idle));
  // Faults, each through the task: the gripper phase goes to Fault with the kind in the
  // GripperTransition event, the arm's state is unchanged, a Reset command brings it back.
  const control::State before = task.state();
  auto inject = [&](std::uint32_t what) {  // the node's test object 0x2100 by SDO, synchronously
    sdo.clear();
    if (sdo.download_value(0x2100, 0, what, 4, clock.now()) != HalStatus::Ok) return false;
    for (int k = 0; k < 200 && sdo.busy(); ++k) cycle();
    return sdo.state() == SdoState::Done;
  };
  auto faulted = [&](FaultKind k) {
    return [&, k] { return task.gripper_phase() == GripperPhase::Fault && static_cast<FaultKind>(fault_event >> 24) == k; };
  };
  auto arm_kept = [&](const char* name) {
    if (task.state() == before) return;
    std::printf("control: %s: the arm changed state on a gripper fault (%s): FAIL\n", name, control::to_string(task.state()));
    ++failures;
  };
  auto reset = [&] {
    fault_event = 0;
    wire::Command<double> r;
    r.kind = wire::CommandKind::Reset;
    r.stamp = clock.now();
    if (!task.push_command(r)) ++failures;
  };
  auto back_to_idle = [&](int limit_ms) {
    reset();
    step("reset -> gripper idle", limit_ms, [&] {
      return gripper.phase() == CanOpenGripper::Phase::Ready && task.gripper_phase() == GripperPhase::Idle;
    });
  };
  const int hb_ms = static_cast<int>(gripper.master().heartbeat_timeout() / 1'000'000);
  if (!inject(GripperNodeSim::kInjectHeartbeatStop)) ++failures;
  step("heartbeat lost reaches the task", hb_ms + 500, faulted(FaultKind::HeartbeatLost));
  arm_kept("heartbeat lost");
  // The restart after the link fault begins with SDO: the node aborts its first request.
  if (!inject(GripperNodeSim::kInjectClear) || !inject(GripperNodeSim::kInjectSdoAbort)) ++failures;
  reset();
  step("SDO abort at the restart reaches the task", 2'000, faulted(FaultKind::SdoAbort));
  arm_kept("SDO abort");
  if (!inject(GripperNodeSim::kInjectClear)) ++failures;
  back_to_idle(10'000);
  if (!inject(GripperNodeSim::kInjectDriveFault)) ++failures;
  step("EMCY reaches the task", 1'000, faulted(FaultKind::Emcy));
  arm_kept("EMCY");
  if (!inject(GripperNodeSim::kInjectClear)) ++failures;
  back_to_idle(3'000);
  // Device faults during a move: the node reports a following error / refuses the set-point.
  struct MoveFault {
    const char* name;
    std::uint32_t inject;
    FaultKind kind;
    int limit_ms;
  };
  const MoveFault move_faults[] = {
      {"following error reaches the task", GripperNodeSim::kInjectFollowingError, FaultKind::FollowingError, 1'000},
      {"refused set-point reaches the task", GripperNodeSim::kInjectRefuse, FaultKind::CommandRefused, 1'500},
  };
  for (const MoveFault& m : move_faults) {
    if (!inject(m.inject)) ++failures;
    command(0.020, 0.1, 0);
    step(m.name, m.limit_ms, faulted(m.kind));
    arm_kept(m.name);
    if (!inject(GripperNodeSim::kInjectClear)) ++failures;
    back_to_idle(3'000);
  }
  // Bus-off: an error frame (CAN_ERR_BUSOFF) written on the interface reaches the master's
  // socket through the kernel's error-frame path (the only way on vcan: a virtual interface
  // has no error counters; see docs/gripper.md for the SJA1000 pair).
  if (!lieact::hal::write_error_frame(ifname.c_str(), CAN_ERR_BUSOFF)) ++failures;
  step("bus-off reaches the task", 500, faulted(FaultKind::BusOff));
  arm_kept("bus-off");
  back_to_idle(10'000);
  loop.stop();
  std::printf("control: %s\n", failures == 0 ? "PASS" : "FAIL");
  return failures == 0 ? 0 : 1;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace cli = lieact::host::cli;
  std::string ifname, check;
  int node = 1;
  bool control_mode = false;
  cli::App app("lieact_gripper_hil",
               "The CANopen master side of the gripper HIL: drives lieact_gripper_sim (holding a 30 mm object:\n"
               "--object 30000@0) through a scenario and its faults, directly or (--control) through the\n"
               "control task; or checks a candump -L log against the CiA 301 layout (--check).",
               {{0, "every step passed (--check: every frame has its object's DLC, every kind seen)"},
                {1, "a step failed, the interface cannot be opened, or the log breaks the layout"}});
  CLI::Option* if_opt = app.add_option("--if", ifname, "the SocketCAN interface of the master")->check(cli::interface_name());
  app.add_option("--node", node, "the gripper's node id")->capture_default_str()->transform(cli::can_node());
  app.add_flag("--control", control_mode, "run the scenario through ControlLoop + ControlTask (UR5 model, simulated arm)")
      ->needs(if_opt);
  CLI::Option* check_opt = app.add_option("--check", check, "check this candump -L log instead of running the scenario");
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  if (check_opt->count() > 0) return check_log(check, static_cast<std::uint8_t>(node));
  if (ifname.empty()) return app.usage_error("give --if <interface> (the scenario) or --check <candump log>");
  if (control_mode) return run_control(ifname, static_cast<std::uint8_t>(node));

  SocketCanBus bus(ifname.c_str());
  CanOpenGripperConfig cfg;
  cfg.master.node = static_cast<std::uint8_t>(node);
  Hil h(bus, cfg, ifname.c_str());
  if (h.gripper.start() != HalStatus::Ok) {
    std::cerr << "lieact_gripper_hil: cannot open " << ifname << ": " << std::strerror(bus.last_errno()) << "\n";
    return 1;
  }
  auto idle_at = [&](Micrometres w) { return [&h, w] { return h.st.state == GripperState::Idle && h.st.width == w; }; };
  if (!h.step("ready (start-up, homing)", 10'000, [&] { return h.ready(); })) return 1;
  std::printf("device %s, heartbeat consumer timeout %lld ms\n", h.gripper.device_name(),
              static_cast<long long>(h.gripper.master().heartbeat_timeout() / 1'000'000));
  (void)h.gripper.open();
  h.step("open", 3'000, idle_at(85'000));
  (void)h.gripper.move_to(40'000, 100'000);
  h.step("move to 40 mm", 3'000, idle_at(40'000));
  (void)h.gripper.grip(10'000, 50'000);
  h.step("grasp the 30 mm object with 50 N", 3'000, [&] {
    return h.st.state == GripperState::Holding && h.st.width == 30'000 && std::abs(h.st.force - 50'000) <= 140;
  });
  (void)h.gripper.open();
  h.step("release", 3'000, idle_at(85'000));

  const long hb_ms = static_cast<long>(h.gripper.master().heartbeat_timeout() / 1'000'000);
  struct FaultCase {
    const char* name;
    std::uint32_t inject;
    FaultKind kind;
    int limit_ms;
    bool move;
  };
  const FaultCase cases[] = {
      {"fault: heartbeat stop -> heartbeat lost", GripperNodeSim::kInjectHeartbeatStop, FaultKind::HeartbeatLost,
       static_cast<int>(hb_ms) + 500, false},
      {"fault: drive fault -> EMCY", GripperNodeSim::kInjectDriveFault, FaultKind::Emcy, 1'000, false},
      {"fault: following error", GripperNodeSim::kInjectFollowingError, FaultKind::FollowingError, 1'000, true},
      {"fault: refused set-point", GripperNodeSim::kInjectRefuse, FaultKind::CommandRefused, 1'500, true},
  };
  for (const FaultCase& c : cases) {
    if (!h.inject(c.inject)) {
      std::printf("%-40s FAIL (injection by SDO)\n", c.name);
      ++h.failures;
      continue;
    }
    if (c.move) (void)h.gripper.move_to(20'000, 100'000);
    h.step(c.name, c.limit_ms, [&] { return h.fault(c.kind); });
    if (c.kind == FaultKind::HeartbeatLost) {
      // The restart after this link fault begins with SDO: abort its first request.
      (void)h.inject(GripperNodeSim::kInjectClear);
      (void)h.inject(GripperNodeSim::kInjectSdoAbort);
      (void)h.gripper.reset();
      h.step("fault: SDO abort at the restart", 2'000, [&] { return h.fault(FaultKind::SdoAbort); });
    }
    (void)h.inject(GripperNodeSim::kInjectClear);
    (void)h.gripper.reset();
    h.step("reset -> ready", 10'000, [&] { return h.ready(); });
  }
  h.gripper.stop();
  std::printf("refused frames %u, master EMCYs %u: %s\n", h.gripper.master().refused().total, h.gripper.master().emcy_count(),
              h.failures == 0 ? "PASS" : "FAIL");
  return h.failures == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_gripper_hil", [&] { return tool_main(argc, argv); });
}
