#pragma once
// PosixClock: CLOCK_MONOTONIC behind the Clock interface (host and the Linux board).
#include <lieact/activation/time.hpp>
#include <lieact/hal/clock.hpp>

namespace lieact::hal {

/// now() = CLOCK_MONOTONIC minus its value at construction (so it starts near 0).
/// wait_until(deadline) sleeps with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) and
/// resumes after signals (EINTR), so it never returns early; IoError if the OS refuses.
class PosixClock final : public Clock {
 public:
  PosixClock() noexcept;
  TimeNs now() const noexcept override;
  HalStatus wait_until(TimeNs deadline) noexcept override;
  /// The CLOCK_MONOTONIC reading (ns) that is now() == 0.
  TimeNs epoch() const noexcept { return epoch_; }

 private:
  TimeNs epoch_;
};

/// Relative sleep of about `ns` nanoseconds (EINTR-safe); for polling loops in tests and
/// tools, never for control timing.
void posix_pause(TimeNs ns) noexcept;

}  // namespace lieact::hal
