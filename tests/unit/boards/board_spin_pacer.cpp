/// SpinPacer (boards/common/include/lieact/board/spin_pacer.hpp), the delay-loop idle of the
/// MPS2 clock under the HIL's instruction clock, against a simulated loop and counter: each
/// iteration costs c ns (1 to 16 ns per instruction as QEMU's -icount shift 0..4 gives a
/// three-instruction loop, and a 25 MHz board's 120 ns), each counter read r ns, interrupts of
/// up to 30 us land at random. Checked per wait: it ends at or after its deadline (the loop
/// re-reads until then), at most one minimum chunk + one read + the interrupt time taken in its
/// last chunk after it, and a settled wait of 0.1-4 ms reads the counter at most 8 times (the
/// short spin alone: up to 6 700 reads for 4 ms of 200 iterations at 3 ns). The rate estimate never falls below the true one.
#include <lieact/board/spin_pacer.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>

namespace {

using lieact::board::SpinPacer;
namespace lt = lieact::test;

struct SimLoop {
  std::uint64_t t = 0;      ///< the simulated counter's time, ns
  std::uint32_t c = 3;      ///< ns per iteration
  std::uint32_t r = 40;     ///< ns per counter read
  std::uint32_t irq_per_mille = 0;  ///< chance per chunk of an interrupt, 1/1000
  std::uint32_t irq_max_ns = 0;
  lt::Rng* rng = nullptr;

  struct Wait {
    std::uint64_t overshoot;
    std::uint64_t last_irq;
    std::uint32_t reads;
  };
  /// ApbTimerClock::wait_until's loop on the simulated counter.
  Wait wait(SpinPacer& p, std::uint64_t left_ns) {
    const std::uint64_t deadline = t + left_ns;
    std::uint32_t reads = 1;
    std::uint64_t last_irq = 0;
    t += r;
    while (t < deadline) {
      const std::uint64_t before = t;
      const std::uint32_t n = p.chunk(deadline - t);
      last_irq = 0;
      if (irq_per_mille != 0 && rng->below(1000) < irq_per_mille) last_irq = 1 + rng->below(irq_max_ns);
      t += static_cast<std::uint64_t>(n) * c + last_irq + r;
      ++reads;
      p.learn(t - before, n);
    }
    return {t - deadline, last_irq, reads};
  }
};

}  // namespace

LIEACT_TEST(board_spin_pacer_ends_soon_after_the_deadline) {
  lt::Rng rng = lt::rng_for(0x5b1);
  lt::print_u64("  seed salt", 0x5b1);
  const std::uint32_t costs[] = {3, 6, 12, 24, 48, 120};
  const std::uint32_t mins[] = {1, 200, 2000};
  std::uint64_t worst_over = 0, worst_reads = 0, waits = 0;
  for (std::uint32_t c : costs) {
    for (std::uint32_t m : mins) {
      for (int irq = 0; irq < 2; ++irq) {
        SpinPacer p(m);
        LIEACT_CHECK(p.chunk(1'000'000) == m);  // no rate yet: the short spin
        SimLoop s;
        s.c = c;
        s.rng = &rng;
        s.irq_per_mille = irq != 0 ? 300u : 0u;
        s.irq_max_ns = 30'000;
        for (int k = 0; k < (lt::on_target() ? 200 : 2000); ++k) {
          const std::uint64_t left = 100 + rng.below(k % 7 == 0 ? 10'000'000u : 4'000'000u);
          const SimLoop::Wait w = s.wait(p, left);
          const std::uint64_t bound = static_cast<std::uint64_t>(m) * c + s.r + w.last_irq;
          LIEACT_CHECK_LE(w.overshoot, bound);
          if (w.overshoot > worst_over) worst_over = w.overshoot;
          // The estimate errs long: never below the loop's true ns per iteration.
          LIEACT_CHECK(p.ns_q6() == 0 || p.ns_q6() >= (c << 6) - 1u);
          if (k > 20 && irq == 0 && left >= 100'000 && left <= 4'000'000 && static_cast<std::uint64_t>(m) * c * 8 < left) {
            LIEACT_CHECK_LE(w.reads, 8u);
            if (w.reads > worst_reads) worst_reads = w.reads;
          }
          ++waits;
        }
      }
    }
  }
  lt::print_u64("  waits", waits);
  lt::print_u64("  worst overshoot ns", worst_over);
  lt::print_u64("  worst counter reads in a settled 0.1-4 ms wait", worst_reads);
}

LIEACT_TEST(board_spin_pacer_recovers_from_a_long_interrupt) {
  // One chunk lengthened by a 2 ms interrupt makes the estimate long (shorter chunks, more
  // reads, never a later deadline); it fades by 1/8 per chunk back to the loop's rate.
  SpinPacer p(200);
  SimLoop s;
  s.c = 3;
  for (int k = 0; k < 50; ++k) s.wait(p, 1'000'000);
  const std::uint32_t settled = p.ns_q6();
  LIEACT_CHECK(settled >= (3u << 6) - 1u && settled <= (3u << 6) + 8u);
  p.learn(2'000'000 + 60'000, 20'000);  // a 20 000-iteration chunk that an interrupt made 2 ms longer
  LIEACT_CHECK(p.ns_q6() > 30u * settled);
  // A short chunk (under 256 iterations) is not learnt once a rate is known: mostly its read.
  {
    const std::uint32_t long_est = p.ns_q6();
    p.learn(100'000, 10);
    LIEACT_CHECK(p.ns_q6() == long_est);
  }
  std::uint32_t reads = 0;
  for (int k = 0; k < 50; ++k) {
    const SimLoop::Wait w = s.wait(p, 1'000'000);
    LIEACT_CHECK_LE(w.overshoot, 200u * 3u + s.r);
    reads = w.reads;
  }
  LIEACT_CHECK_LE(reads, 8u);
  LIEACT_CHECK(p.ns_q6() <= settled + 8u);
  // Chunks too long to be a rate (an interrupt of more than 8 ms) are not learnt.
  const std::uint32_t before = p.ns_q6();
  p.learn(9'000'000, 1000);
  LIEACT_CHECK(p.ns_q6() == before);
  p.learn(500, 0);
  LIEACT_CHECK(p.ns_q6() == before);
}

LIEACT_TEST(board_spin_pacer_chunk_arithmetic) {
  SpinPacer p(10);
  p.learn(3 * 1000, 1000);  // 3 ns per iteration: 192 in ns * 2^6
  LIEACT_CHECK(p.ns_q6() == 192u);
  LIEACT_CHECK(p.chunk(1'000'000) == 291'666u);      // 7/8 of 1 ms at 3 ns
  LIEACT_CHECK(p.chunk(4'000'000) == 1'166'666u);    // 7/8 of 4 ms
  LIEACT_CHECK(p.chunk(400'000'000) == 1'166'666u);  // capped at 4 ms per chunk
  LIEACT_CHECK(p.chunk(20) == 10u);                  // never below the short spin
  SpinPacer one(1);
  one.learn(1, 1000);  // under 1/64 ns per iteration: the estimate's floor
  LIEACT_CHECK(one.ns_q6() == 1u);
  LIEACT_CHECK(one.chunk(4'000'000) == 3'500'000u << 6);  // the largest chunk, no overflow
}
