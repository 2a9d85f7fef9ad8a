/// Host-only races: a writer thread against reader threads on Clock64 (no torn or
/// non-monotonic reads), and a producer against a consumer on SpscQueue (every element
/// arrives once, in order). The written values make a torn read visible: the high and low
/// 32-bit words of each stored value are equal, so a mix of two stores breaks the equality.

#include <lieact/activation/clock64.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact_test/test.hpp>

#include <atomic>
#include <cstdint>
#include <thread>

using namespace lieact;

LIEACT_TEST(clock64_writer_races_readers) {
  Clock64 clock;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> torn{0};
  std::atomic<std::uint64_t> backwards{0};
  std::atomic<std::uint64_t> reads{0};
  std::atomic<std::uint64_t> distinct{0};
  std::atomic<int> ready{0};
  std::atomic<int> satisfied{0};  // readers that have seen kMinChanges changes of the value
  const std::uint32_t writes = 1000000u * lieact::test::scale();
  static constexpr std::uint64_t kMinChanges = 1000;

  auto reader = [&] {
    std::uint64_t last = 0;
    std::uint64_t n = 0;
    std::uint64_t changes = 0;
    ready.fetch_add(1);
    while (!stop.load(std::memory_order_relaxed)) {
      const auto v = static_cast<std::uint64_t>(clock.load());
      if ((v >> 32) != (v & 0xFFFFFFFFu)) torn.fetch_add(1, std::memory_order_relaxed);
      if (v < last) backwards.fetch_add(1, std::memory_order_relaxed);
      if (v != last && ++changes == kMinChanges) satisfied.fetch_add(1);
      last = v;
      ++n;
    }
    reads.fetch_add(n, std::memory_order_relaxed);
    distinct.fetch_add(changes, std::memory_order_relaxed);
  };
  std::thread r1(reader);
  std::thread r2(reader);
  while (ready.load() < 2) std::this_thread::yield();  // race for real: readers are running
  // Values k * (2^32 + 1): both words equal k, and every store changes both words.
  // The writer goes on until it has made `writes` stores and both readers have seen the
  // value change kMinChanges times, so the race happens even when the scheduler is unkind
  // (bounded at 2^31 stores, where the test would fail on `satisfied`).
  std::uint32_t k = 0;
  while ((k < writes || satisfied.load(std::memory_order_relaxed) < 2) && k < 0x7FFFFFFFu) {
    ++k;
    // A short pause between stores, like a timer interrupt, so readers also get clean reads.
    for (int spin = 0; spin < 64; ++spin) std::atomic_signal_fence(std::memory_order_seq_cst);
    clock.store(static_cast<TimeNs>((static_cast<std::uint64_t>(k) << 32) | k));
  }
  stop.store(true);
  r1.join();
  r2.join();
  lieact::test::print_u64("  clock64 writes", k);
  lieact::test::print_u64("  clock64 reads", reads.load());
  lieact::test::print_u64("  clock64 value changes seen by readers", distinct.load());
  LIEACT_CHECK(torn.load() == 0);
  LIEACT_CHECK(backwards.load() == 0);
  LIEACT_CHECK(reads.load() > 0);
  LIEACT_CHECK(satisfied.load() == 2);  // both readers did race the writer
}

LIEACT_TEST(spsc_queue_producer_races_consumer) {
  static SpscQueue<std::uint64_t, 64> q;
  const std::uint64_t n = 1000000ull * lieact::test::scale();
  std::uint64_t bad = 0;
  std::uint64_t received = 0;
  std::thread consumer([&] {
    std::uint64_t expect = 0;
    std::uint64_t v = 0;
    while (expect < n) {
      if (q.try_pop(v)) {
        // The payload's two halves are tied together as in the clock test.
        if (v != ((expect << 32) | (expect & 0xFFFFFFFFu))) ++bad;
        ++expect;
      }
    }
    received = expect;
  });
  for (std::uint64_t i = 0; i < n;)
    if (q.try_push((i << 32) | (i & 0xFFFFFFFFu))) ++i;
  consumer.join();
  LIEACT_CHECK(bad == 0);
  LIEACT_CHECK(received == n);
  LIEACT_CHECK(q.empty());
}
