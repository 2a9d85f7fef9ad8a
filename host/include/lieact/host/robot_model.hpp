#pragma once
/// Host-side loading of robot model files (host/data/robots/*.json, format in
/// docs/kinematics.md) into lieact's kinematics types. Host only: uses the heap, strings
/// and nlohmann-json; errors come back as messages naming the file and the field.
#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/dh.hpp>
#include <lieact/kinematics/models.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace lieact::host {

/// Everything a model file plus its lieact overlay (<id>.lieact.json) says, in SI units.
struct RobotDescription {
  std::string id;    ///< short name (rv6s, ur5, ...)
  std::string name;  ///< the model file's "name"
  int dof = 0;
  DhConvention convention = DhConvention::Standard;
  std::vector<DhRow<double>> dh;
  SE3<double> last_T_flange;  ///< derived from the POE block: (DH home)^-1 M, identity without it
  std::vector<double> lower, upper, velocity, acceleration, jerk;
  CartesianLimits<double> cartesian{};
  Workspace<double> workspace{};
  SingularityGeometry geometry{};
  std::vector<double> ready;
  /// Independent POE description of the same arm, when the file has one.
  std::vector<Vec3<double>> poe_w, poe_q;
  std::optional<SE3<double>> poe_home;
  std::vector<std::string> provenance;  ///< source notes of the overlay values
};

struct LoadResult {
  std::optional<RobotDescription> model;
  std::string error;  ///< empty on success, otherwise "<file>: <field>: <what is wrong>"
  explicit operator bool() const noexcept { return model.has_value(); }
};

/// Parses a model file's text and (optionally, may be empty) its overlay's text. `origin`
/// names them in messages. Errors: malformed JSON, missing or mistyped fields, wrong array
/// lengths, non-finite values, degenerate POE axes (zero, non-unit), a non-rigid POE home,
/// limits with lower >= upper or non-positive rates, and a POE block disagreeing with the DH
/// table (max pose difference > 1e-9 at test configurations).
LoadResult parse_robot(const std::string& model_text, const std::string& overlay_text,
                       const std::string& origin);

/// Reads <dir>/<model file> and, if it exists, the overlay <dir>/<id>.lieact.json naming it.
LoadResult load_robot(const std::string& model_path, const std::string& overlay_path);

/// The kinematic chain from the DH table (with last_T_flange); N must equal dof.
template <int N>
std::optional<Chain<double, N>> chain_of(const RobotDescription& d) {
  if (d.dof != N) return std::nullopt;
  std::array<DhRow<double>, N> rows;
  for (int i = 0; i < N; ++i) rows[static_cast<std::size_t>(i)] = d.dh[static_cast<std::size_t>(i)];
  return chain_from_dh<double, N>(rows, d.convention, d.last_T_flange);
}

/// The chain of the POE block, when present.
template <int N>
std::optional<Chain<double, N>> poe_chain_of(const RobotDescription& d) {
  if (d.dof != N || !d.poe_home) return std::nullopt;
  typename Chain<double, N>::Axes w, q;
  for (int i = 0; i < N; ++i) {
    w[static_cast<std::size_t>(i)] = d.poe_w[static_cast<std::size_t>(i)];
    q[static_cast<std::size_t>(i)] = d.poe_q[static_cast<std::size_t>(i)];
  }
  return Chain<double, N>::from_axes_points(w, q, *d.poe_home);
}

/// C++ source of the compile-time model header for `d` (what gen_robot_models writes).
std::string model_header(const RobotDescription& d);

}  // namespace lieact::host
