/// Robot model files -> RobotDescription, with messages that name the file and the field.
#include <lieact/host/robot_model.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lieact::host {
namespace {

using nlohmann::json;

/// A parse failure carrying "<field>: <what>".
struct Bad : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const json& field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object()) throw Bad(where + ": expected an object");
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) throw Bad(where + "." + key + ": missing");
  return *it;
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) throw Bad(where + ": expected a number, got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Bad(where + ": not finite");
  return v;
}

std::vector<double> numbers(const json& j, std::size_t n, const std::string& where) {
  if (!j.is_array()) throw Bad(where + ": expected an array of " + std::to_string(n) + " numbers");
  if (j.size() != n)
    throw Bad(where + ": expected " + std::to_string(n) + " entries, got " + std::to_string(j.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(number(j[i], where + "[" + std::to_string(i) + "]"));
  return out;
}

Vec3<double> vec3(const json& j, const std::string& where) {
  const std::vector<double> v = numbers(j, 3, where);
  return Vec3<double>(v[0], v[1], v[2]);
}

double max_pose_diff(const SE3<double>& a, const SE3<double>& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

void parse_model(const json& m, RobotDescription& d) {
  d.name = field(m, "name", "model").get<std::string>();
  const json& dof = field(m, "dof", "model");
  if (!dof.is_number_integer() || dof.get<int>() < 1 || dof.get<int>() > 16)
    throw Bad("model.dof: expected an integer in [1, 16]");
  d.dof = dof.get<int>();
  const auto n = static_cast<std::size_t>(d.dof);
  const std::string conv = field(m, "dh_convention", "model").get<std::string>();
  if (conv.rfind("standard", 0) == 0) d.convention = DhConvention::Standard;
  else if (conv.rfind("modified", 0) == 0) d.convention = DhConvention::Modified;
  else throw Bad("model.dh_convention: must start with 'standard' or 'modified'");
  const json& dh = field(m, "dh", "model");
  if (!dh.is_array() || dh.size() != n) throw Bad("model.dh: expected " + std::to_string(n) + " rows");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string w = "model.dh[" + std::to_string(i) + "]";
    d.dh.push_back(DhRow<double>{number(field(dh[i], "a", w), w + ".a"), number(field(dh[i], "alpha", w), w + ".alpha"),
                                 number(field(dh[i], "d", w), w + ".d"),
                                 number(field(dh[i], "theta_offset", w), w + ".theta_offset")});
  }
  const json& lim = field(m, "joint_limits_rad", "model");
  d.lower = numbers(field(lim, "lower", "model.joint_limits_rad"), n, "model.joint_limits_rad.lower");
  d.upper = numbers(field(lim, "upper", "model.joint_limits_rad"), n, "model.joint_limits_rad.upper");
  if (m.contains("velocity_limits_rad_s") && !m["velocity_limits_rad_s"].is_null())
    d.velocity = numbers(m["velocity_limits_rad_s"], n, "model.velocity_limits_rad_s");

  // DH product at q = 0 (flange not yet applied).
  SE3<double> dh_home;
  for (std::size_t i = 0; i < n; ++i) dh_home = dh_home * dh_transform(d.dh[i], d.convention, 0.0);
  d.last_T_flange = SE3<double>();
  if (m.contains("poe")) {
    const json& poe = m["poe"];
    const json& joints = field(poe, "joints", "model.poe");
    if (!joints.is_array() || joints.size() != n) throw Bad("model.poe.joints: expected " + std::to_string(n) + " joints");
    for (std::size_t i = 0; i < n; ++i) {
      const std::string w = "model.poe.joints[" + std::to_string(i) + "]";
      const Vec3<double> axis = vec3(field(joints[i], "w", w), w + ".w");
      const double len = axis.norm();
      if (!(len > 1e-9)) throw Bad(w + ".w: degenerate (zero) joint axis");
      if (std::fabs(len - 1.0) > 1e-9) throw Bad(w + ".w: joint axis not unit (|w| = " + std::to_string(len) + ")");
      d.poe_w.push_back(axis);
      d.poe_q.push_back(vec3(field(joints[i], "q", w), w + ".q"));
    }
    const json& mm = field(poe, "M", "model.poe");
    if (!mm.is_array() || mm.size() != 4) throw Bad("model.poe.M: expected a 4x4 matrix");
    Mat4<double> home;
    for (std::size_t r = 0; r < 4; ++r) {
      const std::vector<double> row = numbers(mm[r], 4, "model.poe.M[" + std::to_string(r) + "]");
      for (std::size_t c = 0; c < 4; ++c) home(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = row[c];
    }
    const Result<SE3<double>, LieError> h = SE3<double>::from_matrix_checked(home, 1e-9);
    if (!h) throw Bad("model.poe.M: not a rigid transform");
    d.poe_home = h.value;
    d.last_T_flange = dh_home.inverse() * h.value;
    // The POE block and the DH table must describe the same arm.
    for (int k = 0; k < 4; ++k) {
      SE3<double> a = dh_home * d.last_T_flange;
      SE3<double> b = *d.poe_home;
      SE3<double> dh_t, poe_t;
      for (std::size_t i = 0; i < n; ++i) {
        const double qi = (k == 0) ? 0.0 : 0.37 * static_cast<double>(k) * ((i % 2 == 0) ? 1.0 : -0.8) + 0.1 * static_cast<double>(i);
        dh_t = dh_t * dh_transform(d.dh[i], d.convention, qi);
        Twist<double> x;
        x.head<3>() = qi * d.poe_w[i];
        x.tail<3>() = qi * cross(d.poe_q[i], d.poe_w[i]);
        poe_t = poe_t * SE3<double>::exp(x);
      }
      a = dh_t * d.last_T_flange;
      b = poe_t * *d.poe_home;
      if (max_pose_diff(a, b) > 1e-9)
        throw Bad("model.poe: disagrees with the DH table by " + std::to_string(max_pose_diff(a, b)) +
                  " at test configuration " + std::to_string(k));
    }
  }
}

void parse_overlay(const json& o, RobotDescription& d) {
  const auto n = static_cast<std::size_t>(d.dof);
  d.id = field(o, "id", "overlay").get<std::string>();
  if (o.contains("velocity_limits_rad_s")) {
    if (!d.velocity.empty()) throw Bad("overlay.velocity_limits_rad_s: the model file already gives them");
    d.velocity = numbers(o["velocity_limits_rad_s"], n, "overlay.velocity_limits_rad_s");
  }
  d.acceleration = numbers(field(o, "acceleration_limits_rad_s2", "overlay"), n, "overlay.acceleration_limits_rad_s2");
  d.jerk = numbers(field(o, "jerk_limits_rad_s3", "overlay"), n, "overlay.jerk_limits_rad_s3");
  const json& c = field(o, "cartesian_limits", "overlay");
  const std::string cw = "overlay.cartesian_limits";
  d.cartesian = CartesianLimits<double>{number(field(c, "v_lin", cw), cw + ".v_lin"), number(field(c, "a_lin", cw), cw + ".a_lin"),
                                        number(field(c, "j_lin", cw), cw + ".j_lin"), number(field(c, "v_ang", cw), cw + ".v_ang"),
                                        number(field(c, "a_ang", cw), cw + ".a_ang"), number(field(c, "j_ang", cw), cw + ".j_ang")};
  const json& ws = field(o, "workspace", "overlay");
  const std::string ww = "overlay.workspace";
  d.workspace = Workspace<double>{number(field(ws, "r_min", ww), ww + ".r_min"), number(field(ws, "r_max", ww), ww + ".r_max"),
                                  number(field(ws, "z_min", ww), ww + ".z_min"), number(field(ws, "z_max", ww), ww + ".z_max"),
                                  number(field(ws, "reach", ww), ww + ".reach"), vec3(field(ws, "center", ww), ww + ".center")};
  if (!(d.workspace.r_min >= 0 && d.workspace.r_min < d.workspace.r_max && d.workspace.z_min < d.workspace.z_max &&
        d.workspace.reach > 0))
    throw Bad("overlay.workspace: need 0 <= r_min < r_max, z_min < z_max, reach > 0");
  const double* cl = &d.cartesian.v_lin;
  for (int k = 0; k < 6; ++k)
    if (!(cl[k] > 0)) throw Bad("overlay.cartesian_limits: every limit must be > 0");
  const json& g = field(o, "singularity_geometry", "overlay");
  const std::string gw = "overlay.singularity_geometry";
  auto index = [&](const json& j, const std::string& where) {
    if (!j.is_number_integer() || j.get<int>() < -1 || j.get<int>() >= d.dof)
      throw Bad(where + ": expected a joint index in [-1, dof)");
    return j.get<int>();
  };
  d.geometry.shoulder = index(field(g, "shoulder", gw), gw + ".shoulder");
  d.geometry.upper_arm = index(field(g, "upper_arm", gw), gw + ".upper_arm");
  d.geometry.elbow = index(field(g, "elbow", gw), gw + ".elbow");
  const json& wr = field(g, "wrist", gw);
  if (!wr.is_array() || wr.size() != 3) throw Bad(gw + ".wrist: expected 3 joint indices");
  for (std::size_t k = 0; k < 3; ++k) d.geometry.wrist[k] = index(wr[k], gw + ".wrist[" + std::to_string(k) + "]");
  d.ready = numbers(field(o, "ready_rad", "overlay"), n, "overlay.ready_rad");
  for (const char* key : {"velocity_source", "rate_source", "cartesian_source", "workspace_source"})
    d.provenance.push_back(std::string(key) + ": " + field(o, key, "overlay").get<std::string>());
}

void validate(const RobotDescription& d) {
  const auto n = static_cast<std::size_t>(d.dof);
  if (d.velocity.size() != n) throw Bad("velocity limits: missing (neither the model nor the overlay gives them)");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string j = "joint " + std::to_string(i + 1);
    if (!(d.lower[i] < d.upper[i])) throw Bad(j + ": lower limit >= upper limit");
    if (!(d.velocity[i] > 0 && d.acceleration[i] > 0 && d.jerk[i] > 0))
      throw Bad(j + ": velocity, acceleration and jerk limits must be > 0");
    if (d.ready[i] < d.lower[i] || d.ready[i] > d.upper[i]) throw Bad(j + ": ready position outside the joint limits");
  }
}

std::string read_file(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = static_cast<bool>(f);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

LoadResult parse_robot(const std::string& model_text, const std::string& overlay_text, const std::string& origin) {
  RobotDescription d;
  try {
    json m;
    try {
      m = json::parse(model_text);
    } catch (const json::exception& e) {  // syntax errors and number overflow (1e999)
      throw Bad(std::string("model: malformed JSON: ") + e.what());
    }
    parse_model(m, d);
    if (!overlay_text.empty()) {
      json o;
      try {
        o = json::parse(overlay_text);
      } catch (const json::exception& e) {
        throw Bad(std::string("overlay: malformed JSON: ") + e.what());
      }
      parse_overlay(o, d);
      validate(d);
    }
  } catch (const Bad& e) {
    return {std::nullopt, origin + ": " + e.what()};
  } catch (const json::exception& e) {  // type errors of get<std::string>() and similar
    return {std::nullopt, origin + ": " + e.what()};
  }
  return {std::move(d), {}};
}

LoadResult load_robot(const std::string& model_path, const std::string& overlay_path) {
  bool ok = false;
  const std::string model = read_file(model_path, ok);
  if (!ok) return {std::nullopt, model_path + ": cannot open"};
  std::string overlay;
  if (!overlay_path.empty()) {
    overlay = read_file(overlay_path, ok);
    if (!ok) return {std::nullopt, overlay_path + ": cannot open"};
  }
  return parse_robot(model, overlay, model_path + (overlay_path.empty() ? "" : " + " + overlay_path));
}

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string list(const std::vector<double>& v) {
  std::string s = "{";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "}";
}

}  // namespace

std::string model_header(const RobotDescription& d) {
  std::ostringstream o;
  const std::string n = std::to_string(d.dof);
  o << "#pragma once\n"
    << "#include <lieact/config.hpp>\n\n"
    << "#include <lieact/kinematics/models.hpp>\n\n"
    << "/// GENERATED by host/tools/gen_robot_models from host/data/robots (" << d.id << "): do not edit.\n"
    << "/// " << d.name << "\n";
  for (const std::string& p : d.provenance) o << "/// " << p << "\n";
  o << "\nnamespace lieact::models {\n\n"
    << "inline constexpr RobotModelTable<" << n << "> " << d.id << "_table{\n"
    << "    \"" << d.id << "\",\n"
    << "    DhConvention::" << (d.convention == DhConvention::Standard ? "Standard" : "Modified") << ",\n"
    << "    {";
  for (std::size_t i = 0; i < d.dh.size(); ++i)
    o << (i ? ",\n     " : "") << "{" << num(d.dh[i].a) << ", " << num(d.dh[i].alpha) << ", " << num(d.dh[i].d) << ", "
      << num(d.dh[i].theta_offset) << "}";
  o << "},\n    {";
  const Mat3<double>& r = d.last_T_flange.rotation_matrix();
  const Vec3<double>& t = d.last_T_flange.translation();
  for (int a = 0; a < 3; ++a)
    o << (a ? ",\n     " : "") << "{" << num(r(a, 0)) << ", " << num(r(a, 1)) << ", " << num(r(a, 2)) << ", " << num(t(a)) << "}";
  o << "},\n"
    << "    " << list(d.lower) << ",\n"
    << "    " << list(d.upper) << ",\n"
    << "    " << list(d.velocity) << ",\n"
    << "    " << list(d.acceleration) << ",\n"
    << "    " << list(d.jerk) << ",\n"
    << "    " << list({d.cartesian.v_lin, d.cartesian.a_lin, d.cartesian.j_lin, d.cartesian.v_ang, d.cartesian.a_ang, d.cartesian.j_ang}) << ",\n"
    << "    " << list({d.workspace.r_min, d.workspace.r_max, d.workspace.z_min, d.workspace.z_max, d.workspace.reach,
                       d.workspace.center(0), d.workspace.center(1), d.workspace.center(2)}) << ",\n"
    << "    {" << d.geometry.shoulder << ", " << d.geometry.upper_arm << ", " << d.geometry.elbow << ", " << d.geometry.wrist[0]
    << ", " << d.geometry.wrist[1] << ", " << d.geometry.wrist[2] << "},\n"
    << "    " << list(d.ready) << "};\n\n"
    << "/// The " << d.id << " model for scalar S (its table converted to S at compile time, the chain built\n"
    << "/// at run time, no heap).\n"
    << "template <typename S>\n"
    << "RobotModel<S, " << n << "> " << d.id << "() noexcept {\n"
    << "  return make_model<S, " << n << ", " << d.id << "_table>();\n"
    << "}\n\n"
    << "}  // namespace lieact::models\n";
  return o.str();
}

}  // namespace lieact::host
