#pragma once
// SimClock: a manual Clock for simulations and tests. Time moves only when told to.
#include <lieact/activation/time.hpp>
#include <lieact/hal/clock.hpp>

namespace lieact::hal {

/// A manual clock. now() starts at `start` and changes only through advance(), set() and
/// wait_until(), which advances time to the deadline instead of waiting (the "manual clock"
/// case of the Clock contract), so a simulated control loop runs as fast as the host can.
///
/// Not safe against a concurrent writer: on 32-bit cores the 64-bit read is not atomic, so an
/// ISR may read now() only when the control task is the single writer and does not race it
/// (true in the simulated loops this clock is meant for).
class SimClock final : public Clock {
 public:
  /// Precondition: time_valid(start) (an invalid start is replaced by 0).
  explicit constexpr SimClock(TimeNs start = 0) noexcept : now_(time_valid(start) ? start : 0) {}

  TimeNs now() const noexcept override { return now_; }

  /// Ok after setting now() = max(now(), deadline); BadArgument (time unchanged) for an
  /// invalid deadline.
  HalStatus wait_until(TimeNs deadline) noexcept override {
    if (!time_valid(deadline)) return HalStatus::BadArgument;
    if (deadline > now_) now_ = deadline;
    ++waits_;
    return HalStatus::Ok;
  }

  /// Moves time forward by dt >= 0, saturating at kTimeMax. BadArgument for dt < 0.
  HalStatus advance(TimeNs dt) noexcept {
    if (dt < 0) return HalStatus::BadArgument;
    now_ = dt > kTimeMax - now_ ? kTimeMax : now_ + dt;
    return HalStatus::Ok;
  }

  /// Jumps to t; BadArgument (time unchanged) when t is invalid or earlier than now(), which
  /// would break monotonicity.
  HalStatus set(TimeNs t) noexcept {
    if (!time_valid(t) || t < now_) return HalStatus::BadArgument;
    now_ = t;
    return HalStatus::Ok;
  }

  /// Number of wait_until() calls that returned Ok (a loop can check it ran its cycles).
  std::uint64_t waits() const noexcept { return waits_; }

 private:
  TimeNs now_;
  std::uint64_t waits_ = 0;
};

}  // namespace lieact::hal
