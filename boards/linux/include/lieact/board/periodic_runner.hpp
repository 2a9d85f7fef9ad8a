#pragma once
/// Periodic real-time runner of the Linux board: one thread that calls a user callable once
/// per period at absolute deadlines of CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME), and
/// records for every cycle the period error (actual start - deadline) and the execution time.
/// It knows nothing of the control task: it takes any callable.
///
/// Real time where permitted: the thread is created with SCHED_FIFO at RunnerConfig::priority;
/// when the system refuses (EPERM: no CAP_SYS_NICE / RLIMIT_RTPRIO), it runs under the default
/// policy and prints one note. mlockall(MCL_CURRENT | MCL_FUTURE) likewise where permitted, and
/// the thread touches its stack before the first cycle. stats() tells what was obtained.
///
/// Cycle k has the deadline d_k = d_0 + k P (d_0 = start time + P, rounded to nothing: the
/// grid is fixed at start). An overrun is a cycle whose callable ends after the next deadline;
/// the runner then skips to the first deadline on the grid that is still ahead, and counts the
/// skipped deadlines (missed_periods). Deadlines therefore stay on the grid, never drift.
///
/// No allocation after start(): per-cycle samples go into caller-provided storage, used as a
/// ring (the last samples.size() cycles), and the statistics are fixed-size atomics.
///
/// Threads: start/stop/join from one controlling thread. request_stop() from anywhere,
/// including the callable (the cycle in progress is the last). stats() at any time (each field
/// is individually consistent); samples() after join/stop only.

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include <lieact/activation/time.hpp>
#include <lieact/hal/status.hpp>

namespace lieact::board {

struct RunnerConfig {
  TimeNs period_ns = 1'000'000;  ///< > 0
  int priority = 80;              ///< SCHED_FIFO priority 1..99; 0 = do not ask for real time
  bool lock_memory = true;        ///< mlockall where permitted
  std::uint64_t max_cycles = 0;   ///< stop by itself after this many cycles; 0 = until stopped
  int cpu = -1;                   ///< pin the thread to this CPU; -1 = no affinity
  bool quiet = false;             ///< no notes on stderr (the fallbacks are still in stats)
};

/// What the callable receives each cycle.
struct CycleInfo {
  std::uint64_t index = 0;  ///< 0, 1, 2, ... (cycles actually run)
  TimeNs deadline = 0;      ///< this cycle's deadline, CLOCK_MONOTONIC ns
  TimeNs start = 0;         ///< when the callable was entered
  TimeNs period = 0;
};

/// One recorded cycle.
struct CycleSample {
  std::uint64_t index = 0;
  TimeNs deadline = 0;
  TimeNs start = 0;
  TimeNs end = 0;
  bool overrun = false;  ///< end later than the next deadline
  TimeNs period_error() const noexcept { return start - deadline; }
  TimeNs exec_time() const noexcept { return end - start; }
};

struct RunnerStats {
  std::uint64_t cycles = 0;          ///< cycles whose callable returned
  std::uint64_t overruns = 0;        ///< cycles that ended after the next deadline
  std::uint64_t missed_periods = 0;  ///< deadlines skipped after overruns
  std::uint64_t recorded = 0;        ///< samples written (<= cycles; the ring keeps the last)
  TimeNs max_period_error = 0;
  TimeNs max_exec_time = 0;
  bool realtime = false;       ///< SCHED_FIFO obtained
  bool memory_locked = false;  ///< mlockall succeeded
  bool running = false;
};

/// CLOCK_MONOTONIC in ns.
TimeNs monotonic_now() noexcept;

class PeriodicRunner {
 public:
  PeriodicRunner() = default;
  ~PeriodicRunner();
  PeriodicRunner(const PeriodicRunner&) = delete;
  PeriodicRunner& operator=(const PeriodicRunner&) = delete;

  /// Starts the thread calling fn(const CycleInfo&) each period. fn and samples must outlive
  /// the run. Ok; AlreadyStarted; BadArgument (period <= 0, priority outside 0..99); IoError
  /// (the thread could not be created even without real-time attributes).
  template <typename F>
  hal::HalStatus start(const RunnerConfig& cfg, F& fn, std::span<CycleSample> samples = {}) noexcept {
    return start_erased(cfg, &fn, [](void* p, const CycleInfo& c) { (*static_cast<F*>(p))(c); }, samples);
  }

  /// Asks the thread to end after its current cycle (or sleep). Any thread, any time.
  void request_stop() noexcept { stop_.store(true, std::memory_order_release); }
  /// Waits for the thread to end (after max_cycles or request_stop()).
  void join() noexcept;
  /// request_stop() + join(). After it returns the callable is not called again.
  void stop() noexcept {
    request_stop();
    join();
  }

  RunnerStats stats() const noexcept;
  /// The recorded samples in cycle order (the last min(recorded, capacity) cycles). Only when
  /// the thread is not running; empty otherwise.
  std::size_t samples(CycleSample* out, std::size_t cap) const noexcept;

 private:
  using Trampoline = void (*)(void*, const CycleInfo&);
  hal::HalStatus start_erased(const RunnerConfig& cfg, void* fn, Trampoline tr, std::span<CycleSample> samples) noexcept;
  static void* thread_main(void* self) noexcept;
  void run() noexcept;
  void note(const char* text) const noexcept;

  RunnerConfig cfg_{};
  void* fn_ = nullptr;
  Trampoline tr_ = nullptr;
  std::span<CycleSample> samples_{};
  pthread_t thread_{};
  bool joinable_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> realtime_{false};
  std::atomic<bool> memory_locked_{false};
  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> missed_{0};
  std::atomic<std::uint64_t> recorded_{0};
  std::atomic<TimeNs> max_period_error_{0};
  std::atomic<TimeNs> max_exec_{0};
};

}  // namespace lieact::board
