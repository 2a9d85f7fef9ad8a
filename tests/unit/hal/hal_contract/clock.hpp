#pragma once
/// Clock contract (lieact/hal/clock.hpp). Fixture:
///   static constexpr const char* kName;
///   Clock& clock();
///   void let_time_pass();   // sim: advance a little; OS: nothing (time passes by itself)
#include <lieact/activation/time.hpp>
#include <lieact/hal/clock.hpp>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct ClockContract {
  /// now() is a valid instant and never decreases.
  static void monotonic() {
    F f;
    Clock& c = f.clock();
    TimeNs prev = c.now();
    LIEACT_CHECK(time_valid(prev));
    for (int k = 0; k < 1000; ++k) {
      if (k % 10 == 0) f.let_time_pass();
      const TimeNs t = c.now();
      LIEACT_CHECK(time_valid(t));
      LIEACT_CHECK(t >= prev);
      prev = t;
    }
  }

  /// A deadline in the past (or now) returns Ok at once; afterwards now() >= deadline.
  static void past_deadline() {
    F f;
    Clock& c = f.clock();
    f.let_time_pass();
    const TimeNs t0 = c.now();
    HalStatus s = c.wait_until(t0);
    if (s == HalStatus::Unsupported) return skip(F::kName, "wait_until");
    LIEACT_CHECK(s == HalStatus::Ok);
    LIEACT_CHECK(c.now() >= t0);
    LIEACT_CHECK(c.wait_until(0) == HalStatus::Ok);
    if (t0 > 1000) LIEACT_CHECK(c.wait_until(t0 - 1000) == HalStatus::Ok);
    LIEACT_CHECK(c.now() >= t0);
  }

  /// A future deadline: wait_until returns Ok and now() has reached the deadline (ordering
  /// only, no bound on how long it took).
  static void future_deadline() {
    F f;
    Clock& c = f.clock();
    const TimeNs steps[] = {1, 1000, 200'000, 1'000'000};
    for (TimeNs d : steps) {
      const TimeNs deadline = c.now() + d;
      const HalStatus s = c.wait_until(deadline);
      if (s == HalStatus::Unsupported) return skip(F::kName, "wait_until");
      LIEACT_CHECK(s == HalStatus::Ok);
      LIEACT_CHECK(c.now() >= deadline);
    }
  }

  /// An invalid deadline is BadArgument and does not move time backwards.
  static void invalid_deadline() {
    F f;
    Clock& c = f.clock();
    const TimeNs t0 = c.now();
    LIEACT_CHECK(c.wait_until(-1) == HalStatus::BadArgument);
    LIEACT_CHECK(c.wait_until(kTimeMax + 1) == HalStatus::BadArgument);
    LIEACT_CHECK(c.wait_until(INT64_MIN) == HalStatus::BadArgument);
    LIEACT_CHECK(c.now() >= t0);
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_CLOCK_CONTRACT(prefix, Fixture)                                                   \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ClockContract, Fixture, monotonic)     \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ClockContract, Fixture, past_deadline) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ClockContract, Fixture, future_deadline) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::ClockContract, Fixture, invalid_deadline)
