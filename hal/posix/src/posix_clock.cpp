#include <lieact/hal/posix/posix_clock.hpp>

#include <cerrno>
#include <ctime>

namespace lieact::hal {

namespace {
TimeNs monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + static_cast<TimeNs>(ts.tv_nsec);
}
timespec to_timespec(TimeNs t) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
  return ts;
}
}  // namespace

PosixClock::PosixClock() noexcept : epoch_(monotonic_ns()) {}

TimeNs PosixClock::now() const noexcept {
  const TimeNs t = monotonic_ns() - epoch_;
  return t < 0 ? 0 : t;
}

HalStatus PosixClock::wait_until(TimeNs deadline) noexcept {
  if (!time_valid(deadline)) return HalStatus::BadArgument;
  const timespec ts = to_timespec(epoch_ + deadline);
  for (;;) {
    const int r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (r == 0) break;
    if (r != EINTR) return HalStatus::IoError;
  }
  // clock_nanosleep returned: the absolute deadline has passed on CLOCK_MONOTONIC.
  return HalStatus::Ok;
}

void posix_pause(TimeNs ns) noexcept {
  if (ns <= 0) return;
  timespec req = to_timespec(ns);
  timespec rem{};
  while (nanosleep(&req, &rem) != 0 && errno == EINTR) req = rem;
}

}  // namespace lieact::hal
