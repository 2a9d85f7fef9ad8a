// The Linux board's periodic runner: ordering and counting only (no wall-clock thresholds).
// Overruns are provoked by sleeping longer than a period inside the callable, which is a
// lower bound on time and so holds on any machine.
#include <lieact/board/periodic_runner.hpp>
#include <lieact_test/test.hpp>

#include <sys/mman.h>
#include <time.h>

#include <array>
#include <atomic>
#include <thread>

namespace {

using lieact::TimeNs;
using lieact::board::CycleInfo;
using lieact::board::CycleSample;
using lieact::board::PeriodicRunner;
using lieact::board::RunnerConfig;
using lieact::hal::HalStatus;

void sleep_for_ns(TimeNs ns) {
  timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) != 0) {
  }
}

RunnerConfig quiet_config(TimeNs period, std::uint64_t cycles) {
  RunnerConfig c;
  c.period_ns = period;
  c.max_cycles = cycles;
  c.priority = 0;  // tests share the machine: no real-time priority unless a test asks
  c.lock_memory = false;
  c.quiet = true;
  return c;
}

}  // namespace

LIEACT_TEST(periodic_runner_rejects_bad_configuration) {
  PeriodicRunner r;
  auto fn = [](const CycleInfo&) {};
  RunnerConfig c = quiet_config(0, 1);
  LIEACT_CHECK(r.start(c, fn) == HalStatus::BadArgument);
  c = quiet_config(-5, 1);
  LIEACT_CHECK(r.start(c, fn) == HalStatus::BadArgument);
  c = quiet_config(1'000'000, 1);
  c.priority = 100;
  LIEACT_CHECK(r.start(c, fn) == HalStatus::BadArgument);
  c = quiet_config(1'000'000, 0);
  LIEACT_CHECK(r.start(c, fn) == HalStatus::Ok);
  LIEACT_CHECK(r.start(c, fn) == HalStatus::AlreadyStarted);
  r.stop();
  LIEACT_CHECK(!r.stats().running);
}

LIEACT_TEST(periodic_runner_runs_cycles_in_order_on_the_grid) {
  constexpr TimeNs kPeriod = 2'000'000;
  constexpr std::uint64_t kCycles = 40;
  std::array<CycleSample, 64> storage{};
  std::uint64_t calls = 0;
  std::uint64_t out_of_order = 0;
  TimeNs first_deadline = -1;
  std::uint64_t off_grid = 0;
  auto fn = [&](const CycleInfo& c) {
    if (c.index != calls) ++out_of_order;
    if (first_deadline < 0) first_deadline = c.deadline;
    if ((c.deadline - first_deadline) % kPeriod != 0 || c.period != kPeriod) ++off_grid;
    ++calls;
  };
  PeriodicRunner r;
  LIEACT_CHECK(r.start(quiet_config(kPeriod, kCycles), fn, storage) == HalStatus::Ok);
  r.join();
  const auto st = r.stats();
  LIEACT_CHECK(calls == kCycles);
  LIEACT_CHECK(st.cycles == kCycles);
  LIEACT_CHECK(st.recorded == kCycles);
  LIEACT_CHECK(out_of_order == 0);
  LIEACT_CHECK(off_grid == 0);
  LIEACT_CHECK(!st.running);
  std::array<CycleSample, 64> got{};
  const std::size_t n = r.samples(got.data(), got.size());
  LIEACT_CHECK(n == kCycles);
  std::uint64_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const CycleSample& s = got[i];
    if (s.index != i) ++bad;
    if (s.period_error() < 0) ++bad;  // never before the deadline
    if (s.exec_time() < 0) ++bad;
    if (i > 0 && s.deadline <= got[i - 1].deadline) ++bad;
    if (i > 0 && s.start < got[i - 1].end) ++bad;  // cycles never overlap
    if (s.period_error() > st.max_period_error || s.exec_time() > st.max_exec_time) ++bad;
  }
  LIEACT_CHECK(bad == 0);
  // Missed deadlines only after overruns (a loaded machine may have some).
  LIEACT_CHECK(st.missed_periods >= st.overruns);
  lieact::test::print_u64("overruns on this machine ", st.overruns);
}

LIEACT_TEST(periodic_runner_counts_overruns_and_stays_on_the_grid) {
  constexpr TimeNs kPeriod = 1'000'000;
  std::array<CycleSample, 16> storage{};
  TimeNs first_deadline = -1;
  std::uint64_t off_grid = 0;
  auto fn = [&](const CycleInfo& c) {
    if (first_deadline < 0) first_deadline = c.deadline;
    if ((c.deadline - first_deadline) % kPeriod != 0) ++off_grid;
    if (c.index == 3) sleep_for_ns(5 * kPeriod / 2);  // ends >= 2.5 periods after its start
  };
  PeriodicRunner r;
  LIEACT_CHECK(r.start(quiet_config(kPeriod, 8), fn, storage) == HalStatus::Ok);
  r.join();
  const auto st = r.stats();
  LIEACT_CHECK(st.cycles == 8);
  LIEACT_CHECK(st.overruns >= 1);
  LIEACT_CHECK(st.missed_periods >= 2);  // the deadlines at +1 and +2 periods were skipped
  LIEACT_CHECK(off_grid == 0);
  std::array<CycleSample, 16> got{};
  const std::size_t n = r.samples(got.data(), got.size());
  LIEACT_CHECK(n == 8);
  LIEACT_CHECK(got[3].overrun);
  LIEACT_CHECK(got[3].exec_time() >= 5 * kPeriod / 2);
  LIEACT_CHECK(got[4].deadline - got[3].deadline >= 3 * kPeriod);
  LIEACT_CHECK(got[4].start >= got[3].end);
}

LIEACT_TEST(periodic_runner_stops_cleanly) {
  std::atomic<std::uint64_t> calls{0};
  auto fn = [&](const CycleInfo&) { calls.fetch_add(1); };
  PeriodicRunner r;
  LIEACT_CHECK(r.start(quiet_config(500'000, 0), fn) == HalStatus::Ok);
  while (calls.load() < 5) std::this_thread::yield();
  r.stop();
  const std::uint64_t at_stop = calls.load();
  LIEACT_CHECK(r.stats().cycles == at_stop);
  LIEACT_CHECK(!r.stats().running);
  sleep_for_ns(3'000'000);
  LIEACT_CHECK(calls.load() == at_stop);  // nothing runs after stop() returned
  LIEACT_CHECK(r.samples(nullptr, 0) == 0);  // no storage given

  // From inside the callable: the cycle in progress is the last.
  PeriodicRunner r2;
  std::uint64_t n2 = 0;
  auto self_stop = [&](const CycleInfo& c) {
    ++n2;
    if (c.index == 5) r2.request_stop();
  };
  LIEACT_CHECK(r2.start(quiet_config(500'000, 0), self_stop) == HalStatus::Ok);
  r2.join();
  LIEACT_CHECK(n2 == 6);
  LIEACT_CHECK(r2.stats().cycles == 6);

  // Restartable after a stop.
  LIEACT_CHECK(r2.start(quiet_config(500'000, 3), self_stop) == HalStatus::Ok);
  r2.join();
  LIEACT_CHECK(r2.stats().cycles == 3);
}

LIEACT_TEST(periodic_runner_asks_for_real_time_and_reports_what_it_got) {
  // SCHED_FIFO and mlockall where permitted; otherwise the documented fallback. Either way
  // the run completes and the stats say which one happened. A short, idle callable keeps a
  // real-time thread from starving the shared machine.
  RunnerConfig c = quiet_config(1'000'000, 5);
  c.priority = 10;
  c.lock_memory = true;
  c.quiet = false;
  std::uint64_t calls = 0;
  auto fn = [&](const CycleInfo&) { ++calls; };
  PeriodicRunner r;
  LIEACT_CHECK(r.start(c, fn) == HalStatus::Ok);
  r.join();
  LIEACT_CHECK(calls == 5);
  const auto st = r.stats();
  lieact::test::print(st.realtime ? "  SCHED_FIFO obtained\n" : "  SCHED_FIFO refused: default policy\n");
  lieact::test::print(st.memory_locked ? "  memory locked\n" : "  memory not locked\n");
  if (st.memory_locked) munlockall();
}
