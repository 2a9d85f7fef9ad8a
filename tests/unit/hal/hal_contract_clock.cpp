/// Clock contract on every backend: SimClock everywhere, PosixClock on the host.
#include <lieact/hal/sim/sim_clock.hpp>

#include "hal_contract/clock.hpp"

#ifdef LIEACT_HAL_POSIX
#include <lieact/hal/posix/posix_clock.hpp>
#endif

namespace {

struct SimClockFixture {
  static constexpr const char* kName = "SimClock";
  lieact::hal::SimClock c{1'000'000};
  lieact::hal::Clock& clock() { return c; }
  void let_time_pass() { (void)c.advance(1000); }
};

}  // namespace

LIEACT_CLOCK_CONTRACT(hal_clock_sim, SimClockFixture)

#ifdef LIEACT_HAL_POSIX
namespace {
struct PosixClockFixture {
  static constexpr const char* kName = "PosixClock";
  lieact::hal::PosixClock c;
  lieact::hal::Clock& clock() { return c; }
  void let_time_pass() {}
};
}  // namespace
LIEACT_CLOCK_CONTRACT(hal_clock_posix, PosixClockFixture)
#endif

/// SimClock specifics: wait_until moves time exactly to the deadline; advance saturates.
LIEACT_TEST(hal_clock_sim_manual_time) {
  lieact::hal::SimClock c{500};
  LIEACT_CHECK(c.now() == 500);
  LIEACT_CHECK(c.wait_until(2000) == lieact::hal::HalStatus::Ok);
  LIEACT_CHECK(c.now() == 2000);
  LIEACT_CHECK(c.wait_until(1000) == lieact::hal::HalStatus::Ok);
  LIEACT_CHECK(c.now() == 2000);
  LIEACT_CHECK(c.advance(-1) == lieact::hal::HalStatus::BadArgument);
  LIEACT_CHECK(c.advance(lieact::kTimeMax) == lieact::hal::HalStatus::Ok);
  LIEACT_CHECK(c.now() == lieact::kTimeMax);
  LIEACT_CHECK(c.set(5) == lieact::hal::HalStatus::BadArgument);
  LIEACT_CHECK(c.waits() == 2u);
}
