/// Host: the robot model files load, their POE block agrees with the DH table and the generated
/// compile-time tables, and malformed files give clear errors naming the field.
#include "kinematics_support.hpp"

#include <lieact/control/fixed_config.hpp>
#include <lieact/host/robot_model.hpp>

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

const std::string kDir = LIEACT_HOST_DATA_DIR;

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

/// Replaces the first occurrence of `from` in text (the edit must apply).
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  LIEACT_CHECK(at != std::string::npos);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

template <int N>
void check_file(const char* model, const char* overlay, const RobotModelTable<N>& table, std::uint64_t salt) {
  const host::LoadResult r = host::load_robot(kDir + "/" + model, kDir + "/" + overlay);
  if (!r) lieact::test::print(r.error.c_str());
  LIEACT_CHECK(static_cast<bool>(r));
  if (!r) return;
  const auto dh = host::chain_of<N>(*r.model);
  const auto poe = host::poe_chain_of<N>(*r.model);
  LIEACT_CHECK(dh.has_value() && poe.has_value());
  const RobotModel<double, N> gen = make_model<double, N>(table);
  Rng rng = lieact::test::rng_for(salt);
  double e_poe = 0, e_gen = 0;
  for (int k = 0; k < 200; ++k) {
    const JointVector<double, N> q = random_q(gen, rng);
    e_poe = std::max(e_poe, max_abs(dh->forward(q).matrix() - poe->forward(q).matrix()));
    e_gen = std::max(e_gen, max_abs(dh->forward(q).matrix() - gen.chain.forward(q).matrix()));
    e_poe = std::max(e_poe, max_abs(dh->spatial_jacobian(q) - poe->spatial_jacobian(q)));
  }
  lieact::test::print(model);
  lieact::test::print_value("  max |DH chain - POE chain| (FK, J)", e_poe);
  lieact::test::print_value("  max |loaded - generated|", e_gen);
  LIEACT_CHECK_LE(e_poe, 1e-12);
  LIEACT_CHECK_LE(e_gen, 0.0);
  for (int i = 0; i < N; ++i) {
    LIEACT_CHECK(r.model->velocity[static_cast<std::size_t>(i)] == table.velocity[i]);
    LIEACT_CHECK(r.model->jerk[static_cast<std::size_t>(i)] == table.jerk[i]);
  }
  LIEACT_CHECK(gen.limits.validate() == KinError::None);
  LIEACT_CHECK(gen.check_joints(gen.ready) == KinError::None);
  LIEACT_CHECK(gen.check_target(gen.chain.forward(gen.ready), 1e-9) == KinError::None);
}

/// The same bytes (every scalar bit for bit; Eigen objects and SE3 are dense storage).
template <typename T>
bool same_bytes(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// The model of the compile-time table in S (models::X<S>()) is the model converted from the
/// double table at run time (make_model(table)), bit for bit, field by field.
template <typename S, int N, const RobotModelTable<N>& Table>
void check_scalar_table() {
  const RobotModel<S, N> a = make_model<S, N>(Table);
  const RobotModel<S, N> b = make_model<S, N, Table>();
  const ScalarModelTable<S, N>& t = scalar_table_of<S, N, Table>;
  LIEACT_CHECK(a.name == b.name && t.name == Table.name);
  LIEACT_CHECK(same_bytes(a.chain.home(), b.chain.home()));
  LIEACT_CHECK(same_bytes(a.chain.flange_T_tool(), b.chain.flange_T_tool()));
  for (int i = 0; i < N; ++i) {
    LIEACT_CHECK(same_bytes(a.chain.screw(i), b.chain.screw(i)));
    LIEACT_CHECK(same_bytes(a.chain.link(i), b.chain.link(i)));
  }
  LIEACT_CHECK(same_bytes(a.limits.lower, b.limits.lower) && same_bytes(a.limits.upper, b.limits.upper));
  LIEACT_CHECK(same_bytes(a.limits.velocity, b.limits.velocity));
  LIEACT_CHECK(same_bytes(a.limits.acceleration, b.limits.acceleration) && same_bytes(a.limits.jerk, b.limits.jerk));
  LIEACT_CHECK(same_bytes(a.cartesian, b.cartesian) && same_bytes(a.ready, b.ready));
  LIEACT_CHECK(same_bytes(a.workspace.center, b.workspace.center));
  const S wa[5] = {a.workspace.r_min, a.workspace.r_max, a.workspace.z_min, a.workspace.z_max, a.workspace.reach};
  const S wb[5] = {b.workspace.r_min, b.workspace.r_max, b.workspace.z_min, b.workspace.z_max, b.workspace.reach};
  LIEACT_CHECK(same_bytes(wa, wb));
  LIEACT_CHECK(same_bytes(a.geometry, b.geometry));
  for (int i = 0; i < N; ++i) {
    const S l = detail::table_value<S>(Table.lower[i]);
    LIEACT_CHECK(same_bytes(t.lower[i], l) && same_bytes(a.limits.lower(i), l));
  }
  Rng rng = lieact::test::rng_for(4600 + N);
  for (int k = 0; k < 50; ++k) {
    const JointVector<double, N> qd = random_q(a, rng);
    JointVector<S, N> q;
    for (int i = 0; i < N; ++i) q(i) = detail::table_value<S>(qd(i));
    LIEACT_CHECK(same_bytes(a.chain.forward(q), b.chain.forward(q)));
  }
}

}  // namespace

LIEACT_TEST(models_load_and_agree) {
  check_file("mitsubishi_rv6s.json", "rv6s.lieact.json", models::rv6s_table, 4501);
  check_file("mitsubishi_rv6sl.json", "rv6sl.lieact.json", models::rv6sl_table, 4502);
  check_file("ur5.json", "ur5.lieact.json", models::ur5_table, 4503);
  check_file("franka_panda.json", "panda.lieact.json", models::panda_table, 4504);
}

LIEACT_TEST(models_scalar_tables_build_the_same_models) {
  check_scalar_table<double, 6, models::rv6s_table>();
  check_scalar_table<float, 6, models::rv6s_table>();
  check_scalar_table<LieFixed, 6, models::rv6s_table>();
  check_scalar_table<float, 6, models::rv6sl_table>();
  check_scalar_table<LieFixed, 6, models::rv6sl_table>();
  check_scalar_table<float, 6, models::ur5_table>();
  check_scalar_table<LieFixed, 6, models::ur5_table>();
  check_scalar_table<double, 7, models::panda_table>();
  check_scalar_table<float, 7, models::panda_table>();
  check_scalar_table<LieFixed, 7, models::panda_table>();
}

// The fixed configuration from the compile-time tables is the one converted at run time.
LIEACT_TEST(models_fixed_config_of_the_scalar_table_is_the_same) {
  const control::FixedControlConfig<6> a = control::fixed_config<6>(models::rv6s_table, 7110000);
  const control::FixedControlConfig<6> b = control::fixed_config<6, models::rv6s_table>(7110000);
  LIEACT_CHECK(same_bytes(a.motion, b.motion));
  LIEACT_CHECK(same_bytes(a.rates.velocity, b.rates.velocity) && same_bytes(a.rates.acceleration, b.rates.acceleration));
  LIEACT_CHECK(same_bytes(a.rates.jerk, b.rates.jerk));
  LIEACT_CHECK(same_bytes(a.model.limits.lower, b.model.limits.lower) && same_bytes(a.model.ready, b.model.ready));
  LIEACT_CHECK(same_bytes(a.model.chain.home(), b.model.chain.home()));
  LIEACT_CHECK(same_bytes(a.inverse.geometry, b.inverse.geometry));
  LIEACT_CHECK(a.period_ns == b.period_ns && a.cycle_budget_ns == b.cycle_budget_ns && a.watchdog_ns == b.watchdog_ns);
  LIEACT_CHECK(control::validate(a) == control::validate(b) && control::validate(b) == control::ConfigError::None);
}

LIEACT_TEST(models_bad_files_give_clear_errors) {
  const std::string model = slurp(kDir + "/ur5.json");
  const std::string overlay = slurp(kDir + "/ur5.lieact.json");
  LIEACT_CHECK(static_cast<bool>(host::parse_robot(model, overlay, "ur5")));
  struct Case {
    std::string model, overlay;
    const char* expect;
  };
  const Case cases[] = {
      {model.substr(0, model.size() / 2), overlay, "malformed JSON"},
      {edit(model, "\"dof\": 6", "\"dof\": \"six\""), overlay, "model.dof"},
      {edit(model, "\"d\": 0.089159", "\"dx\": 0.089159"), overlay, "model.dh[0].d: missing"},
      {edit(model, "\"d\": 0.089159", "\"d\": 1e999"), overlay, "malformed JSON: [json.exception.out_of_range.406]"},  // overflow to inf
      {edit(model, "\"w\": [\n     0.0,\n     0.0,\n     1\n    ]", "\"w\": [0.0, 0.0, 0.0]"), overlay, "degenerate (zero) joint axis"},
      {edit(model, "\"w\": [\n     0.0,\n     0.0,\n     1\n    ]", "\"w\": [0.0, 0.0, 1.5]"), overlay, "not unit"},
      {edit(model, "\"q\": [\n     -0.425,", "\"q\": [\n     -0.5,"), overlay, "disagrees with the DH table"},
      {edit(model, "\"a\": -0.425", "\"a\": \"long\""), overlay, "expected a number"},
      {model, edit(overlay, "\"acceleration_limits_rad_s2\": [\n  6.283185307179586,", "\"acceleration_limits_rad_s2\": [\n  -1.0,"),
       "must be > 0"},
      {model, edit(overlay, "\"ready_rad\"", "\"unready\""), "overlay.ready_rad: missing"},
      {edit(model, "\"lower\": [\n   -6.283185307179586,", "\"lower\": [\n   7.0,"), overlay, "lower limit >= upper limit"},
  };
  for (const Case& c : cases) {
    const host::LoadResult r = host::parse_robot(c.model, c.overlay, "ur5");
    LIEACT_CHECK(!r);
    lieact::test::print(r.error.c_str());
    lieact::test::print("\n");
    LIEACT_CHECK(contains(r.error, "ur5: "));
    LIEACT_CHECK(contains(r.error, c.expect));
  }
  LIEACT_CHECK(contains(host::load_robot(kDir + "/nope.json", "").error, "cannot open"));
}
