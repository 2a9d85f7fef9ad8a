/// Host: the robot model files load, their POE block agrees with the DH table and the generated
/// compile-time tables, and malformed files give clear errors naming the field.
#include "kinematics_support.hpp"

#include <lieact/host/robot_model.hpp>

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

}  // namespace

LIEACT_TEST(models_load_and_agree) {
  check_file("mitsubishi_rv6s.json", "rv6s.lieact.json", models::rv6s_table, 4501);
  check_file("mitsubishi_rv6sl.json", "rv6sl.lieact.json", models::rv6sl_table, 4502);
  check_file("ur5.json", "ur5.lieact.json", models::ur5_table, 4503);
  check_file("franka_panda.json", "panda.lieact.json", models::panda_table, 4504);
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
