#pragma once
/// Gripper contract (lieact/hal/gripper.hpp). Fixture:
///   static constexpr const char* kName;
///   Gripper& gripper();
///   TimeNs advance(TimeNs dt);    // let dt pass; returns the time to poll with
///   bool place_object(Micrometres w);  // put an object between the fingers; false = cannot
///   bool inject_fault();               // false = unsupported
#include <lieact/hal/gripper.hpp>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct GripperContract {
  static constexpr TimeNs kCycle = 4'000'000;

  /// Polls once per cycle until the state leaves Moving (bounded by the time a full stroke
  /// takes at `speed`, twice over); returns the final status.
  static GripperStatus run(F& f, MicrometresPerS speed) {
    Gripper& g = f.gripper();
    const GripperLimits l = g.limits();
    const TimeNs stroke = (static_cast<TimeNs>(l.max_width - l.min_width) * 1'000'000'000) / speed;
    const int n = static_cast<int>(2 * stroke / kCycle) + 10;
    GripperStatus st;
    for (int k = 0; k < n; ++k) {
      LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
      if (st.state != GripperState::Moving) break;
    }
    return st;
  }

  static void lifecycle() {
    F f;
    Gripper& g = f.gripper();
    GripperStatus st;
    LIEACT_CHECK(g.run_state() == RunState::Stopped);
    LIEACT_CHECK(g.open() == HalStatus::NotStarted);
    LIEACT_CHECK(g.close() == HalStatus::NotStarted);
    LIEACT_CHECK(g.move_to(1000, 1000) == HalStatus::NotStarted);
    LIEACT_CHECK(g.grip(1000, 1000) == HalStatus::NotStarted);
    LIEACT_CHECK(g.reset() == HalStatus::NotStarted);
    LIEACT_CHECK(g.poll(f.advance(0), st) == HalStatus::NotStarted);
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    LIEACT_CHECK(g.run_state() == RunState::Started);
    LIEACT_CHECK(g.start() == HalStatus::AlreadyStarted);
    const GripperLimits l = g.limits();
    LIEACT_CHECK(l.min_width >= 0 && l.min_width < l.max_width);
    LIEACT_CHECK(l.max_speed > 0 && l.max_force > 0);
    LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
    LIEACT_CHECK(st.state != GripperState::Fault);
    LIEACT_CHECK(st.width >= l.min_width && st.width <= l.max_width);
    g.stop();
    g.stop();
    LIEACT_CHECK(g.run_state() == RunState::Stopped);
  }

  static void bad_arguments() {
    F f;
    Gripper& g = f.gripper();
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    const GripperLimits l = g.limits();
    const Micrometres mid = l.min_width + (l.max_width - l.min_width) / 2;
    LIEACT_CHECK(g.move_to(l.max_width + 1, l.max_speed) == HalStatus::BadArgument);
    LIEACT_CHECK(g.move_to(l.min_width - 1, l.max_speed) == HalStatus::BadArgument);
    LIEACT_CHECK(g.move_to(mid, 0) == HalStatus::BadArgument);
    LIEACT_CHECK(g.move_to(mid, -5) == HalStatus::BadArgument);
    LIEACT_CHECK(g.move_to(mid, l.max_speed + 1) == HalStatus::BadArgument);
    LIEACT_CHECK(g.grip(mid, 0) == HalStatus::BadArgument);
    LIEACT_CHECK(g.grip(mid, l.max_force + 1) == HalStatus::BadArgument);
    LIEACT_CHECK(g.grip(l.max_width + 1, l.max_force) == HalStatus::BadArgument);
    // Nothing was sent: the gripper is not moving.
    GripperStatus st;
    LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
    LIEACT_CHECK(st.state != GripperState::Moving);
    g.stop();
  }

  /// move_to, open and close end Idle at the commanded width.
  static void moves_reach_targets() {
    F f;
    Gripper& g = f.gripper();
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    const GripperLimits l = g.limits();
    const Micrometres w = l.min_width + (l.max_width - l.min_width) / 3;
    LIEACT_CHECK(g.move_to(w, l.max_speed / 2) == HalStatus::Ok);
    GripperStatus st = run(f, l.max_speed / 2);
    LIEACT_CHECK(st.state == GripperState::Idle);
    LIEACT_CHECK(st.width == w);
    LIEACT_CHECK(st.force == 0);
    LIEACT_CHECK(g.open() == HalStatus::Ok);
    st = run(f, l.max_speed);
    LIEACT_CHECK(st.state == GripperState::Idle && st.width == l.max_width);
    LIEACT_CHECK(g.close() == HalStatus::Ok);
    st = run(f, l.max_speed);
    LIEACT_CHECK(st.state == GripperState::Idle && st.width == l.min_width);
    g.stop();
  }

  /// grip() on an object ends Holding with force; grip() on nothing ends Lost.
  static void grip_holding_and_lost() {
    F f;
    Gripper& g = f.gripper();
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    const GripperLimits l = g.limits();
    LIEACT_CHECK(g.open() == HalStatus::Ok);
    (void)run(f, l.max_speed);
    const Micrometres expected = l.min_width + (l.max_width - l.min_width) / 4;
    LIEACT_CHECK(g.grip(expected, l.max_force / 2) == HalStatus::Ok);
    GripperStatus st = run(f, l.max_speed / 4 > 0 ? l.max_speed / 4 : 1);
    LIEACT_CHECK(st.state == GripperState::Lost);
    LIEACT_CHECK(st.force == 0);
    if (!f.place_object(expected + (l.max_width - l.min_width) / 4)) return skip(F::kName, "object placement");
    LIEACT_CHECK(g.open() == HalStatus::Ok);
    (void)run(f, l.max_speed);
    LIEACT_CHECK(g.grip(expected, l.max_force / 2) == HalStatus::Ok);
    st = run(f, l.max_speed / 4 > 0 ? l.max_speed / 4 : 1);
    LIEACT_CHECK(st.state == GripperState::Holding);
    LIEACT_CHECK(st.force > 0);
    LIEACT_CHECK(st.width > expected);
    g.stop();
  }

  /// A device fault refuses commands with Fault until reset().
  static void fault_and_reset() {
    F f;
    Gripper& g = f.gripper();
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    if (!f.inject_fault()) return skip(F::kName, "fault injection");
    GripperStatus st;
    LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
    LIEACT_CHECK(st.state == GripperState::Fault);
    LIEACT_CHECK(st.fault_code != 0u);
    LIEACT_CHECK(g.open() == HalStatus::Fault);
    LIEACT_CHECK(g.move_to(g.limits().min_width, g.limits().max_speed) == HalStatus::Fault);
    LIEACT_CHECK(g.reset() == HalStatus::Ok);
    LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
    LIEACT_CHECK(st.state != GripperState::Fault);
    LIEACT_CHECK(st.fault_code == 0u);
    LIEACT_CHECK(g.open() == HalStatus::Ok);
    g.stop();
  }

  /// Status time follows the polls and never decreases.
  static void status_time() {
    F f;
    Gripper& g = f.gripper();
    LIEACT_CHECK(g.start() == HalStatus::Ok);
    GripperStatus st;
    TimeNs prev = -1;
    for (int k = 0; k < 10; ++k) {
      LIEACT_CHECK(g.poll(f.advance(kCycle), st) == HalStatus::Ok);
      LIEACT_CHECK(time_valid(st.time));
      LIEACT_CHECK(st.time >= prev);
      prev = st.time;
    }
    g.stop();
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_GRIPPER_CONTRACT(prefix, Fixture)                                                        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, lifecycle)        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, bad_arguments)    \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, moves_reach_targets) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, grip_holding_and_lost) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, fault_and_reset)  \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::GripperContract, Fixture, status_time)
