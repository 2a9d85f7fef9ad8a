#pragma once
// Clock: monotonic controller time in nanoseconds and an absolute-deadline wait.
#include <lieact/activation/time.hpp>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

/// Contract
/// - now(): monotonic (never decreases), >= 0, nanoseconds since an arbitrary epoch fixed at
///   construction. Callable from any context, including ISRs. Never fails.
/// - wait_until(deadline): returns once now() >= deadline (returns Ok at once for a past
///   deadline). Control-task context only (never from an ISR). Returns Ok, or BadArgument for a
///   deadline that is not a valid time (time_valid() false), or Unsupported where the backend
///   cannot wait (a manual clock advances itself to the deadline instead: see its docs).
class Clock {
 public:
  virtual TimeNs now() const noexcept = 0;
  virtual HalStatus wait_until(TimeNs deadline) noexcept = 0;

 protected:
  Clock() = default;
  Clock(const Clock&) = default;
  Clock& operator=(const Clock&) = default;
  ~Clock() = default;
};

}  // namespace lieact::hal
