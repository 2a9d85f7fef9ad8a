/// The MXT production images' compiled-in task configurations (controller_config: the M4F
/// image's; fixed_controller_config: the M3 image's): every field but the timing ones (the
/// period, the watchdog, the overrun settings, the deadman) is a constant that passes
/// validate(), so the images build their task with control::FixedPartChecked (only
/// validate_timing at boot) and get, for any period, deadman and overrun words, the error
/// validate() gives and the same task (docs/mxt.md, "The validation step"). Host only; < 1 s.
#include "controller_node_fixed.hpp"

#include <lieact_test/test.hpp>

#include <cstdint>
#include <cstring>
#include <memory>

using namespace lieact;

namespace {

/// Options as the images' words make them (period_us x 1000, deadman_ms x 10^6, overrun_stop),
/// inside and outside the words' ranges, and the watchdog cycles, so every timing check fails
/// in some of them.
app::NodeOptions random_options(test::Rng& rng) noexcept {
  app::NodeOptions o;
  const std::uint32_t pick = rng.below(8);
  if (pick == 0) o.period_ns = -static_cast<TimeNs>(rng.below(2000000));
  else if (pick == 1) o.period_ns = 1000000000 + static_cast<TimeNs>(rng.below(1000000));
  else if (pick == 2) o.period_ns = 600000000 + static_cast<TimeNs>(rng.below(400000000));  // v_ang x period > 1
  else o.period_ns = static_cast<TimeNs>(rng.below(20000)) * 1000;
  o.command_timeout_ns = rng.below(4) == 0 ? 0 : static_cast<TimeNs>(rng.below(60)) * 1000000 - (rng.below(8) == 0 ? 1 : 0);
  o.overrun_stop_count = rng.below(5);
  o.watchdog_cycles = rng.below(10);
  return o;
}

template <class Task, class Config>
void check_task(const Config& c, int& bad, int (&seen)[32]) {
  const control::ConfigError full = control::validate(c);
  LIEACT_CHECK(full == control::validate_timing(c));
  using R = Result<Task, control::ConfigError>;  // neither copied nor moved: built in place
  const std::unique_ptr<R> a(new R(Task::create(c)));
  const std::unique_ptr<R> b(new R(Task::create(c, control::FixedPartChecked{})));
  LIEACT_CHECK(a->error == full && b->error == full);
  LIEACT_CHECK(a->value.config_error() == b->value.config_error());
  LIEACT_CHECK(a->value.servo().config_error() == b->value.servo().config_error());
  LIEACT_CHECK(a->value.state() == b->value.state());
  // Built in place (ConfigMaker, as the images build it): the same errors, state and configuration.
  const std::unique_ptr<Task> m(new Task(control::ConfigMaker{[&c]() noexcept { return c; }}, control::FixedPartChecked{}));
  LIEACT_CHECK(m->config_error() == full && m->servo().config_error() == a->value.servo().config_error());
  LIEACT_CHECK(m->state() == a->value.state());
  const auto& ca = a->value.config();
  const auto& cm = m->config();
  LIEACT_CHECK(cm.period_ns == ca.period_ns && cm.watchdog_ns == ca.watchdog_ns && cm.command_timeout_ns == ca.command_timeout_ns);
  LIEACT_CHECK(cm.overrun_stop_count == ca.overrun_stop_count && cm.cycle_budget_ns == ca.cycle_budget_ns);
  LIEACT_CHECK(std::memcmp(&cm.model.limits, &ca.model.limits, sizeof ca.model.limits) == 0);
  LIEACT_CHECK(std::memcmp(&cm.motion, &ca.motion, sizeof ca.motion) == 0);
  LIEACT_CHECK(std::memcmp(&cm.model.chain.home(), &ca.model.chain.home(), sizeof ca.model.chain.home()) == 0);
  LIEACT_CHECK(std::memcmp(&cm.model.ready, &ca.model.ready, sizeof ca.model.ready) == 0);
  if (full != control::ConfigError::None) ++bad;
  ++seen[static_cast<int>(full) & 31];
}

}  // namespace

// With the image's default words the whole configuration passes validate(): its constant part
// (the model, the motion and inverse settings, the margins, the workspace) is valid.
LIEACT_TEST(mxt_production_configs_pass_validate) {
  const app::NodeOptions o;
  LIEACT_CHECK(control::validate(app::controller_config(o)) == control::ConfigError::None);
  LIEACT_CHECK(control::validate(app::fixed_controller_config(o)) == control::ConfigError::None);
}

// For 3 000 option sets (each timing check failing in some), validate_timing gives what
// validate gives, and the task built with FixedPartChecked, copied or in place (ConfigMaker),
// is in the same state with the same errors and configuration as the one built with validate.
LIEACT_TEST(mxt_production_configs_timing_check_is_validate) {
  test::Rng rng = test::rng_for(1717);
  int bad = 0;
  int seen[32] = {};
  for (int k = 0; k < 1500; ++k) {
    const app::NodeOptions o = random_options(rng);
    check_task<control::ControlTask<app::Scalar, app::kJoints, 4, app::Scalar, false>>(app::controller_config(o), bad, seen);
    check_task<control::ControlTask<LieFixed, app::kJoints, 8, PlanFixed, false>>(app::fixed_controller_config(o), bad, seen);
  }
  test::print_value("  refused configurations", static_cast<double>(bad));
  LIEACT_CHECK(bad > 500 && bad < 2900);
  // Every timing check refused some (the order between them is validate's).
  for (const control::ConfigError e : {control::ConfigError::None, control::ConfigError::BadPeriod,
                                       control::ConfigError::BadMotionLimits, control::ConfigError::BadWatchdog,
                                       control::ConfigError::BadOverrun, control::ConfigError::BadLink}) {
    test::print_value(control::to_string(e), static_cast<double>(seen[static_cast<int>(e) & 31]));
    LIEACT_CHECK(seen[static_cast<int>(e) & 31] > 0);
  }
}
