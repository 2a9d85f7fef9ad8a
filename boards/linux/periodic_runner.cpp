// PeriodicRunner of the Linux board (include/lieact/board/periodic_runner.hpp).
#include <lieact/board/periodic_runner.hpp>

#include <sched.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace lieact::board {
namespace {

constexpr TimeNs kNsPerS = 1'000'000'000;

timespec to_timespec(TimeNs t) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / kNsPerS);
  ts.tv_nsec = static_cast<long>(t % kNsPerS);
  return ts;
}

void sleep_until(TimeNs t) noexcept {
  const timespec ts = to_timespec(t);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// Touches a stack region so the cycles do not take page faults on it (with mlockall it stays).
__attribute__((noinline)) void prefault_stack() noexcept {
  volatile unsigned char buf[64 * 1024];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
}

void store_max(std::atomic<TimeNs>& m, TimeNs v) noexcept {
  TimeNs cur = m.load(std::memory_order_relaxed);
  while (v > cur && !m.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

}  // namespace

TimeNs monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}

PeriodicRunner::~PeriodicRunner() { stop(); }

void PeriodicRunner::note(const char* text) const noexcept {
  if (!cfg_.quiet) std::fprintf(stderr, "lieact periodic runner: %s\n", text);
}

hal::HalStatus PeriodicRunner::start_erased(const RunnerConfig& cfg, void* fn, Trampoline tr,
                                            std::span<CycleSample> samples) noexcept {
  if (joinable_) return hal::HalStatus::AlreadyStarted;
  if (cfg.period_ns <= 0 || cfg.priority < 0 || cfg.priority > 99) return hal::HalStatus::BadArgument;
  cfg_ = cfg;
  fn_ = fn;
  tr_ = tr;
  samples_ = samples;
  stop_.store(false);
  cycles_.store(0);
  overruns_.store(0);
  missed_.store(0);
  recorded_.store(0);
  max_period_error_.store(0);
  max_exec_.store(0);
  realtime_.store(false);
  memory_locked_.store(false);

  if (cfg.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      memory_locked_.store(true);
    } else {
      char msg[96];
      std::snprintf(msg, sizeof msg, "mlockall refused (%s), memory not locked", std::strerror(errno));
      note(msg);
    }
  }

  running_.store(true, std::memory_order_release);
  int rc = -1;
  if (cfg.priority > 0) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    sched_param sp{};
    sp.sched_priority = cfg.priority;
    pthread_attr_setschedparam(&attr, &sp);
    rc = pthread_create(&thread_, &attr, &PeriodicRunner::thread_main, this);
    pthread_attr_destroy(&attr);
    if (rc == 0) {
      realtime_.store(true);
    } else {
      char msg[128];
      std::snprintf(msg, sizeof msg, "SCHED_FIFO priority %d refused (%s), running under SCHED_OTHER",
                    cfg.priority, std::strerror(rc));
      note(msg);
    }
  }
  if (rc != 0) rc = pthread_create(&thread_, nullptr, &PeriodicRunner::thread_main, this);
  if (rc != 0) {
    running_.store(false);
    return hal::HalStatus::IoError;
  }
  joinable_ = true;
  return hal::HalStatus::Ok;
}

void PeriodicRunner::join() noexcept {
  if (!joinable_) return;
  pthread_join(thread_, nullptr);
  joinable_ = false;
}

void* PeriodicRunner::thread_main(void* self) noexcept {
  static_cast<PeriodicRunner*>(self)->run();
  return nullptr;
}

void PeriodicRunner::run() noexcept {
  if (cfg_.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(cfg_.cpu), &set);
    if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0) note("CPU affinity refused");
  }
  prefault_stack();
  const TimeNs period = cfg_.period_ns;
  const TimeNs origin = monotonic_now() + period;
  std::uint64_t slot = 0;  // deadline = origin + slot * period
  std::uint64_t index = 0;
  while (!stop_.load(std::memory_order_acquire)) {
    if (cfg_.max_cycles != 0 && index >= cfg_.max_cycles) break;
    const TimeNs deadline = origin + static_cast<TimeNs>(slot) * period;
    sleep_until(deadline);
    if (stop_.load(std::memory_order_acquire)) break;
    CycleInfo info;
    info.index = index;
    info.deadline = deadline;
    info.period = period;
    info.start = monotonic_now();
    tr_(fn_, info);
    const TimeNs end = monotonic_now();

    CycleSample s;
    s.index = index;
    s.deadline = deadline;
    s.start = info.start;
    s.end = end;
    s.overrun = end > deadline + period;
    ++slot;
    if (s.overrun) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      // First grid deadline still ahead of now.
      const auto behind = static_cast<std::uint64_t>((end - deadline) / period);
      missed_.fetch_add(behind, std::memory_order_relaxed);
      slot += behind;
    }
    store_max(max_period_error_, s.period_error());
    store_max(max_exec_, s.exec_time());
    if (!samples_.empty()) {
      samples_[static_cast<std::size_t>(index % samples_.size())] = s;
      recorded_.fetch_add(1, std::memory_order_relaxed);
    }
    ++index;
    cycles_.store(index, std::memory_order_release);
  }
  running_.store(false, std::memory_order_release);
}

RunnerStats PeriodicRunner::stats() const noexcept {
  RunnerStats st;
  st.cycles = cycles_.load(std::memory_order_acquire);
  st.overruns = overruns_.load(std::memory_order_relaxed);
  st.missed_periods = missed_.load(std::memory_order_relaxed);
  st.recorded = recorded_.load(std::memory_order_relaxed);
  st.max_period_error = max_period_error_.load(std::memory_order_relaxed);
  st.max_exec_time = max_exec_.load(std::memory_order_relaxed);
  st.realtime = realtime_.load(std::memory_order_relaxed);
  st.memory_locked = memory_locked_.load(std::memory_order_relaxed);
  st.running = running_.load(std::memory_order_acquire);
  return st;
}

std::size_t PeriodicRunner::samples(CycleSample* out, std::size_t cap) const noexcept {
  if (running_.load(std::memory_order_acquire) || samples_.empty()) return 0;
  const std::uint64_t rec = recorded_.load(std::memory_order_acquire);
  const std::size_t ring = samples_.size();
  const std::size_t n = static_cast<std::size_t>(rec < ring ? rec : ring);
  const std::uint64_t first = rec - n;
  std::size_t k = 0;
  for (; k < n && k < cap; ++k) out[k] = samples_[static_cast<std::size_t>((first + k) % ring)];
  return k;
}

}  // namespace lieact::board
