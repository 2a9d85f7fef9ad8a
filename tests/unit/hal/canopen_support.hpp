#pragma once
/// A CANopen bench on the in-memory bus: the master (CanOpenGripper, endpoint 0), the gripper
/// node simulator (endpoint 1) and a listening observer (endpoint 2, the role candump plays in
/// the HIL) that checks every frame on the bus against the CiA 301 layout of its COB-ID.
#include <lieact/hal/canopen/frames.hpp>
#include <lieact/hal/canopen/gripper.hpp>
#include <lieact/hal/canopen/node_sim.hpp>
#include <lieact/hal/sim/sim_can.hpp>

#include <cstdint>

namespace lieact::test_canopen {

using namespace lieact::hal;
using namespace lieact::hal::canopen;

/// Counts of frames seen by the observer, and layout violations by the two legitimate talkers.
struct FrameLog {
  std::uint32_t nmt = 0, sync = 0, rpdo1 = 0, rpdo2 = 0, tpdo1 = 0, sdo_rx = 0, sdo_tx = 0, heartbeat = 0,
                emcy = 0, other = 0, bad = 0;
  std::uint16_t last_emcy = 0;
  CanFrame last_sdo_rx{}, last_sdo_tx{}, last_nmt{};
  /// Checks one frame from the master or the node (not the babbler): the DLC its object fixes.
  void see(const CanFrame& f, std::uint8_t node, bool babbling) {
    const CobId c = classify(f.id);
    if (f.extended || c.node != node) {
      if (f.id == kCobNmt && !f.extended) {
        ++nmt;
        last_nmt = f;
        if (f.dlc != 2 || f.data[1] != node) ++bad;
      } else if (f.id == kCobSync && !f.extended) {
        ++sync;
        if (f.dlc != 0) ++bad;
      } else {
        ++other;
      }
      return;
    }
    switch (c.function) {
      case Function::Rpdo1: ++rpdo1; if (f.dlc != 6) ++bad; break;
      case Function::Rpdo2: ++rpdo2; if (f.dlc != 6) ++bad; break;
      case Function::SdoRx: ++sdo_rx; last_sdo_rx = f; if (f.dlc != 8) ++bad; break;
      case Function::SdoTx: ++sdo_tx; if (f.dlc == 8) last_sdo_tx = f; else if (!babbling) ++bad; break;
      case Function::Tpdo1: ++tpdo1; if (f.dlc != 8 && !babbling) ++bad; break;
      case Function::Heartbeat: {
        ++heartbeat;
        NmtState s{};
        if (decode_heartbeat(f, node, s) != FrameError::None && !babbling) ++bad;
        break;
      }
      case Function::Emcy: {
        ++emcy;
        Emcy e{};
        if (decode_emcy(f, node, e) == FrameError::None) last_emcy = e.code;
        else if (!babbling) ++bad;
        break;
      }
      default: ++other; break;
    }
  }
};

struct Bench {
  static constexpr TimeNs kMs = 1'000'000;
  static constexpr TimeNs kCycle = 4 * kMs;
  using Net = SimCanNetwork<3, 48>;
  Net net;
  GripperNodeSim node;
  CanOpenGripper gripper;
  FrameLog log;
  TimeNs now = 0;
  bool babbling = false;
  std::uint8_t node_id;

  explicit Bench(const GripperNodeConfig& nc = GripperNodeConfig{}, const CanOpenGripperConfig& gc = CanOpenGripperConfig{})
      : node(net.endpoint(1), nc), gripper(net.endpoint(0), gc), node_id(nc.node) {
    (void)net.endpoint(2).start(nc.bitrate);
    (void)node.power_on(0);
  }
  /// Lets dt pass in 1 ms steps: the bus carries frames, the node runs, the observer listens.
  TimeNs advance(TimeNs dt) {
    const TimeNs end = now + dt;
    while (now < end) {
      now = now + kMs < end ? now + kMs : end;
      (void)net.deliver(now);
      node.step(now);
      (void)net.deliver(now);
      CanFrame f{};
      for (;;) {
        const HalStatus s = net.endpoint(2).poll(f);
        if (s == HalStatus::Overflow) continue;
        if (s != HalStatus::Ok) break;
        log.see(f, node_id, babbling);
      }
    }
    return now;
  }
  GripperStatus cycle() {
    GripperStatus st;
    (void)gripper.poll(advance(kCycle), st);
    return st;
  }
  /// Cycles until pred(status) or n cycles; returns the last status.
  template <typename Pred>
  GripperStatus until(Pred pred, int n, int* used = nullptr) {
    GripperStatus st{};
    int k = 0;
    for (; k < n; ++k) {
      st = cycle();
      if (pred(st)) break;
    }
    if (used != nullptr) *used = k;
    return st;
  }
  bool ready_within(int n) {
    (void)until([this](const GripperStatus&) { return gripper.phase() == CanOpenGripper::Phase::Ready; }, n);
    return gripper.phase() == CanOpenGripper::Phase::Ready;
  }
};

}  // namespace lieact::test_canopen
