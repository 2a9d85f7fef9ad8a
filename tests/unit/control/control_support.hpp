#pragma once
/// Shared helpers of the control suites: a task in static storage (it is large and neither
/// copyable nor movable), an ideal position-controlled arm that reports last cycle's set-point,
/// an event log across cycles, and command / feature builders.

#include <lieact/control/control.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact_test/test.hpp>

#include <new>

namespace lieact::control_test {

using namespace lieact::control;

template <typename S>
using Task = ControlTask<S, 6>;

/// One task per scalar in static storage, rebuilt on demand with placement new (no heap).
template <typename S>
Task<S>& fresh_task(const ControlConfig<S, 6>& cfg) noexcept {
  alignas(Task<S>) static unsigned char storage[sizeof(Task<S>)];
  static bool built = false;
  if (built) reinterpret_cast<Task<S>*>(storage)->~Task<S>();
  built = true;
  return *::new (static_cast<void*>(storage)) Task<S>(cfg);
}

template <typename S>
ControlConfig<S, 6> ur5_config() noexcept {
  return default_config<S, 6>(models::ur5<S>(), 4000000);
}

/// Ideal arm: feedback at cycle k is the set-point of cycle k-1 (one period of delay), its
/// velocity the finite difference; `feedback` false stops the samples (link lost).
template <typename S>
struct Bench {
  using Vec = JointVector<S, 6>;
  Task<S>& task;
  TimeNs now = 1000000000;  // 1 s after boot
  TimeNs period = 4000000;
  Vec q_arm;
  Vec qd_arm = Vec::Zero();
  std::uint32_t seq = 0;
  bool feedback = true;
  std::uint32_t fault_code = 0;
  TimeNs last_cycle_ns = -1;
  GripperFeedback gripper{};
  const CycleOutput<S, 6>* out = nullptr;

  static constexpr std::size_t kLog = 128;  ///< transitions kept (other events are counted)
  Event log[kLog];
  std::size_t logged = 0;
  std::uint32_t kinds[8] = {};

  explicit Bench(Task<S>& t) noexcept : task(t), q_arm(t.config().model.ready) {
    period = t.config().period_ns;
  }

  const CycleOutput<S, 6>& cycle() noexcept {
    CycleInput<S, 6> in;
    in.now = now;
    in.last_cycle_ns = last_cycle_ns;
    in.arm.time = now;
    in.arm.sequence = ++seq;
    in.arm.q = q_arm;
    in.arm.qd = qd_arm;
    in.arm.fault_code = fault_code;
    in.arm.fresh = feedback;
    in.arm.valid = true;
    in.gripper = gripper;
    out = &task.cycle(in);
    for (std::uint32_t i = 0; i < out->event_count; ++i) {
      const Event& e = out->events[i];
      ++kinds[static_cast<std::size_t>(e.kind) & 7u];
      if (e.kind == EventKind::Transition && logged < kLog) log[logged++] = e;
    }
    if (out->send_command) {
      qd_arm = (out->q_command - q_arm) / task.period_s();
      q_arm = out->q_command;
    }
    now += period;
    return *out;
  }
  void run(int n) noexcept {
    for (int i = 0; i < n; ++i) cycle();
  }
  /// True when the log holds a transition to `to` with reason `r`.
  bool saw(State to, Reason r) const noexcept {
    for (std::size_t i = 0; i < logged; ++i)
      if (log[i].kind == EventKind::Transition && log[i].to == to && log[i].reason == r) return true;
    return false;
  }
  bool saw_kind(EventKind k) const noexcept { return kinds[static_cast<std::size_t>(k) & 7u] != 0u; }
  void clear_log() noexcept {
    logged = 0;
    for (std::uint32_t& k : kinds) k = 0;
  }
  /// Prints the transitions seen (for failing tests).
  void dump() const noexcept {
    for (std::size_t i = 0; i < logged; ++i) {
      lieact::test::print(to_string(log[i].to));
      lieact::test::print(to_string(log[i].reason));
    }
  }
  SE3<S> tool() const noexcept { return task.config().model.chain.forward_tool(q_arm); }
};

template <typename S>
wire::Command<S> absolute(const SE3<S>& t, TimeNs stamp) noexcept {
  wire::Command<S> c;
  c.kind = wire::CommandKind::AbsoluteTarget;
  c.stamp = stamp;
  c.target = t;
  return c;
}

template <typename S>
wire::Command<S> simple(wire::CommandKind k, TimeNs stamp) noexcept {
  wire::Command<S> c;
  c.kind = k;
  c.stamp = stamp;
  return c;
}

template <typename S>
wire::FeatureMessage<S> feature(const Twist<S>& s, const SE3<S>& p, TimeNs begin, TimeNs end) noexcept {
  wire::FeatureMessage<S> m;
  m.source = 7;
  m.feature.s = s;
  m.feature.p = p;
  m.feature.t = TimeSpan{begin, end};
  return m;
}

/// A pose translated by (x, y, z) in the base frame.
template <typename S>
SE3<S> shifted(const SE3<S>& p, S x, S y, S z) noexcept {
  return SE3<S>(p.rotation(), Vec3<S>(p.translation() + Vec3<S>(x, y, z)));
}

}  // namespace lieact::control_test
