// The association layer (include/lieact/host/association/association.hpp).
#include <lieact/host/association/association.hpp>
#include <lieact/host/stream/scenario.hpp>

#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>
#include <lieact/kinematics/models/ur5.hpp>
#include <lieact/lie/bch.hpp>
#include <lieact/lie/distance.hpp>
#include <lieact/lie/mean.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace lieact::association {

namespace {

template <typename S>
std::optional<RobotModel<S, kJoints>> model_named(const std::string& name) {
  if (name == "rv6s") return models::rv6s<S>();
  if (name == "rv6sl") return models::rv6sl<S>();
  if (name == "ur5") return models::ur5<S>();
  return std::nullopt;
}

double norm_w(const Tw& s) { return s.head<3>().norm(); }
double norm_v(const Tw& s) { return s.tail<3>().norm(); }

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, sep)) {
    const auto b = cur.find_first_not_of(" \t\r");
    const auto e = cur.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : cur.substr(b, e - b + 1));
  }
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

/// n numbers from tokens [from, from + n), or nothing when one is not a finite number.
std::optional<std::vector<double>> numbers(const std::vector<std::string>& tok, std::size_t from, std::size_t n) {
  if (tok.size() < from + n) return std::nullopt;
  std::vector<double> v;
  for (std::size_t i = from; i < from + n; ++i) {
    const std::optional<double> x = host::stream::parse_number(tok[i]);
    if (!x) return std::nullopt;
    v.push_back(*x);
  }
  return v;
}

/// A number of ns (x * scale) as a time: nothing unless it lies in [lo, kTimeMax] (so the cast
/// is defined; a double beyond int64 would be undefined behaviour).
std::optional<TimeNs> as_time(double x, double scale = 1.0, double lo = 0.0) {
  const double v = std::round(x * scale);
  if (!(v >= lo && v <= static_cast<double>(kTimeMax))) return std::nullopt;
  return static_cast<TimeNs>(v);
}

/// A feature id: an integer in [0, 2^32).
std::optional<std::uint32_t> as_id(double x) {
  if (!(x >= 0 && x < 4294967296.0) || x != std::floor(x)) return std::nullopt;
  return static_cast<std::uint32_t>(x);
}

/// x y z rx ry rz (m, rotation vector in rad) -> pose.
Pose pose_of(const std::vector<double>& v, std::size_t at = 0) {
  return Pose(SO3<double>::exp(Vec3<double>(v[at + 3], v[at + 4], v[at + 5])), Vec3<double>(v[at], v[at + 1], v[at + 2]));
}

/// The twist scaled along its own screw so that |w| <= max_w and |v| <= max_v.
Tw clamp_twist(const Tw& s, double max_w, double max_v, bool& clamped) {
  double k = 1.0;
  const double nw = norm_w(s), nv = norm_v(s);
  if (nw > max_w) k = std::min(k, max_w / nw);
  if (nv > max_v) k = std::min(k, max_v / nv);
  clamped = k < 1.0;
  return k * s;
}

}  // namespace

Config default_config(const std::string& model) {
  Config c;
  c.model = model;
  const auto m = model_named<CtrlScalar>(model);
  const RobotModel<CtrlScalar, kJoints> rm = m ? *m : models::rv6s<CtrlScalar>();
  c.control = control::default_config(rm, 7'110'000);
  // The Linux controller's window and bounds (boards/apps/controller_node.hpp).
  c.control.freshness = FreshnessWindow{150'000'000, 20'000'000};
  return c;
}

std::optional<Config> parse_config(const std::string& text, std::string& error) {
  Config c = default_config();
  // Overrides of the controller's bounds, applied to the model's defaults at the end.
  struct {
    std::string model = "rv6s";
    std::optional<FreshnessWindow> freshness;
    std::optional<CtrlScalar> rotation, translation;
    std::optional<TimeNs> max_span_ns;
  } bounds;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  auto fail = [&](const std::string& what) {
    error = "line " + std::to_string(no) + ": " + what;
    return std::nullopt;
  };
  while (std::getline(in, line)) {
    ++no;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) return fail("expected key = value");
    const std::vector<std::string> k = words(line.substr(0, eq));
    const std::vector<std::string> v = words(line.substr(eq + 1));
    if (k.size() != 1 || v.empty()) return fail("expected key = value");
    const std::string& key = k[0];
    auto nums = [&](std::size_t n) { return v.size() == n ? numbers(v, 0, n) : std::nullopt; };
    auto one_of = [&](std::initializer_list<const char*> opts) -> int {
      int i = 0;
      for (const char* o : opts) {
        if (v.size() == 1 && v[0] == o) return i;
        ++i;
      }
      return -1;
    };
    if (key == "model") {
      if (v.size() != 1 || !model_named<double>(v[0])) return fail("model: rv6s, rv6sl or ur5");
      c.model = v[0];
      bounds.model = v[0];
    } else if (key == "camera.mount") {
      const int i = one_of({"static", "arm"});
      if (i < 0) return fail("camera.mount: static or arm");
      c.camera.mount = i == 0 ? Mount::Static : Mount::OnArm;
    } else if (key == "camera.intrinsics") {
      const auto n = nums(4);
      if (!n || !((*n)[0] > 0) || !((*n)[1] > 0)) return fail("camera.intrinsics: fx fy cx cy (px, fx, fy > 0)");
      c.camera.k = Intrinsics{(*n)[0], (*n)[1], (*n)[2], (*n)[3]};
    } else if (key == "camera.base_T_camera" || key == "camera.tool_T_camera") {
      const auto n = nums(6);
      if (!n) return fail(key + ": x y z rx ry rz (m, rad)");
      (key == "camera.base_T_camera" ? c.camera.base_T_camera : c.camera.tool_T_camera) = pose_of(*n);
    } else if (key == "gain") {
      const auto n = nums(1);
      if (!n || !((*n)[0] > 0)) return fail("gain: a number > 0");
      c.gain = (*n)[0];
    } else if (key == "deadband") {
      const auto n = nums(2);
      if (!n || (*n)[0] < 0 || (*n)[1] < 0) return fail("deadband: rad m (>= 0)");
      c.deadband_rot = (*n)[0];
      c.deadband_lin = (*n)[1];
    } else if (key == "combine") {
      const int i = one_of({"mean", "compose"});
      if (i < 0) return fail("combine: mean or compose");
      c.combine = i == 0 ? Combine::Mean : Combine::Compose;
    } else if (key == "mode") {
      const int i = one_of({"exact", "first_order"});
      if (i < 0) return fail("mode: exact or first_order");
      c.mode = i == 0 ? Mode::Exact : Mode::FirstOrder;
    } else if (key == "first_order_tolerance" || key == "length_scale" || key == "margin") {
      const auto n = nums(1);
      if (!n || !((*n)[0] > 0) || (key == "margin" && (*n)[0] > 1)) return fail(key + ": a number > 0 (margin <= 1)");
      (key == "margin" ? c.margin : key == "length_scale" ? c.length_scale : c.first_order_tolerance) = (*n)[0];
    } else if (key == "min_period_ms") {
      const auto n = nums(1);
      const auto t = n ? as_time((*n)[0], 1e6) : std::nullopt;
      if (!t) return fail("min_period_ms: >= 0");
      c.min_period_ns = *t;
    } else if (key == "clock_offset_ns") {
      const auto n = nums(1);
      const auto t = n ? as_time((*n)[0], 1.0, -static_cast<double>(kTimeMax)) : std::nullopt;
      if (!t) return fail("clock_offset_ns: a number within +-2^62");
      c.clock_offset_ns = *t;
    } else if (key == "ego_inhibition") {
      const int i = one_of({"on", "off"});
      if (i < 0) return fail("ego_inhibition: on or off");
      c.ego_inhibition = i == 0;
    } else if (key == "inhibited") {
      const int i = one_of({"drop", "keep"});
      if (i < 0) return fail("inhibited: drop or keep");
      c.drop_inhibited = i == 0;
    } else if (key == "context") {
      const int i = one_of({"target", "measured"});
      if (i < 0) return fail("context: target or measured");
      c.context = i == 0 ? Context::Target : Context::Measured;
    } else if (key == "freshness_ms") {
      const auto n = nums(2);
      const auto age = n ? as_time((*n)[0], 1e6) : std::nullopt;
      const auto lead = n ? as_time((*n)[1], 1e6) : std::nullopt;
      if (!age || !lead) return fail("freshness_ms: max_age max_lead (>= 0)");
      bounds.freshness = FreshnessWindow{*age, *lead};
    } else if (key == "max_feature") {
      const auto n = nums(2);
      if (!n || !((*n)[0] > 0) || !((*n)[1] > 0)) return fail("max_feature: rad m (> 0)");
      bounds.rotation = static_cast<CtrlScalar>((*n)[0]);
      bounds.translation = static_cast<CtrlScalar>((*n)[1]);
    } else if (key == "max_span_ms") {
      const auto n = nums(1);
      const auto t = n ? as_time((*n)[0], 1e6, 1.0) : std::nullopt;
      if (!t) return fail("max_span_ms: > 0");
      bounds.max_span_ns = *t;
    } else {
      return fail("unknown key '" + key + "'");
    }
  }
  c.control = default_config(bounds.model).control;
  if (bounds.freshness) c.control.freshness = *bounds.freshness;
  if (bounds.rotation) c.control.max_feature_rotation = *bounds.rotation;
  if (bounds.translation) c.control.max_feature_translation = *bounds.translation;
  if (bounds.max_span_ns) c.control.max_span_ns = *bounds.max_span_ns;
  if (control::validate(c.control) != control::ConfigError::None)
    return fail(std::string("controller bounds refused: ") + control::to_string(control::validate(c.control)));
  return c;
}

Pose base_T_camera(const Camera& c, const Pose& base_T_tool) noexcept {
  return c.mount == Mount::Static ? c.base_T_camera : base_T_tool * c.tool_T_camera;
}

Tw lift_pixel(const Intrinsics& k, const PixelFeature& f, const Pose& base_T_camera1) noexcept {
  // p = Z K^-1 (u, v, 1): the displacement at constant depth is Z (du / fx, dv / fy, 0).
  const Vec3<double> d_camera(f.depth * f.du / k.fx, f.depth * f.dv / k.fy, 0.0);
  Tw a = Tw::Zero();
  a.tail<3>() = base_T_camera1.rotation_matrix() * d_camera;
  return a;
}

Tw lift_pose(const PoseFeature& f, const Pose& base_T_camera1) noexcept {
  return (base_T_camera1 * f.camera_T_target1 * f.camera_T_target0.inverse() * base_T_camera1.inverse()).log();
}

Tw inhibit_ego(const Tw& a, const Pose& base_T_camera0, const Pose& base_T_camera1) noexcept {
  const Tw e = (base_T_camera1 * base_T_camera0.inverse()).log();  // F_ego; F_IOR = -e
  return bch(a, e);
}

Combined combine(const std::vector<Tw>& s, Combine how, Mode mode, double tolerance, double length_scale) {
  Combined c;
  if (s.empty()) return c;
  Tw exact = Tw::Zero();
  Tw first = Tw::Zero();
  if (how == Combine::Mean) {
    std::vector<Pose> g;
    for (const Tw& x : s) {
      g.push_back(Pose::exp(x));
      first += x;
    }
    first /= static_cast<double>(s.size());
    exact = lieact::mean(g.data(), g.size(), 50).log();
  } else {
    Pose p{};
    for (const Tw& x : s) {  // s_1 acts last: exp(s_1) exp(s_2) ... exp(s_n)
      p = p * Pose::exp(x);
      first += x;
    }
    exact = p.log();
  }
  if (mode == Mode::Exact) {
    c.s = exact;
    return c;
  }
  c.first_order_error = lieact::distance(Pose::exp(first), Pose::exp(exact), length_scale);
  c.fell_back = !(c.first_order_error <= tolerance);
  c.s = c.fell_back ? exact : first;
  return c;
}

static RobotModel<double, kJoints> model_or_throw(const std::string& name) {
  const auto m = model_named<double>(name);
  if (!m) throw std::invalid_argument("association: unknown model '" + name + "' (rv6s, rv6sl, ur5)");
  return *m;
}

Layer::Layer(const Config& c) : cfg_(c), model_(model_or_throw(c.model)) {}

std::optional<Pose> Layer::tool_at(TimeNs t, bool* extrapolated) const {
  if (extrapolated) *extrapolated = false;
  if (history_.empty()) return std::nullopt;
  if (t <= history_.front().first || t >= history_.back().first) {
    const bool before = t < history_.front().first;
    const bool after = t > history_.back().first;
    if (extrapolated) *extrapolated = before || after;
    return t <= history_.front().first ? history_.front().second : history_.back().second;
  }
  const auto hi = std::lower_bound(history_.begin(), history_.end(), t,
                                   [](const std::pair<TimeNs, Pose>& a, TimeNs x) { return a.first < x; });
  const auto lo = hi - 1;
  const double u = static_cast<double>(t - lo->first) / static_cast<double>(hi->first - lo->first);
  return interpolate(lo->second, hi->second, u);
}

void Layer::joints(const JointSample& j) {
  ++stats_.joints;
  const Pose tool = model_.chain.forward_tool(j.q);
  if (!history_.empty() && j.t <= history_.back().first) history_.clear();  // time went back: restart
  history_.emplace_back(j.t, tool);
  while (history_.size() > 4096) history_.pop_front();
  if (!target_) target_ = tool;
}

std::optional<Pose> Layer::camera_at(TimeNs t) {
  if (cfg_.camera.mount == Mount::Static) return cfg_.camera.base_T_camera;
  bool extra = false;
  const std::optional<Pose> tool = tool_at(t, &extra);
  if (!tool) return std::nullopt;
  if (extra) ++stats_.ego_extrapolated;
  return base_T_camera(cfg_.camera, *tool);
}

void Layer::add_sensor(std::uint32_t id, const TimeSpan& t, const Tw& a) {
  ++stats_.sensor;
  if (norm_w(a) <= cfg_.deadband_rot && norm_v(a) <= cfg_.deadband_lin) {
    ++stats_.deadband;
    return;
  }
  pending_.push_back(Pending{id, true, cfg_.gain * a, t});
}

void Layer::pixel(const PixelFeature& f) {
  const std::optional<Pose> c0 = camera_at(f.t.begin), c1 = camera_at(f.t.end);
  if (!c0 || !c1) {
    ++stats_.no_feedback;
    return;
  }
  const Tw a = lift_pixel(cfg_.camera.k, f, *c1);
  Tw m = a;
  if (cfg_.ego_inhibition) {
    // The point's own displacement under W = A E, starting where it really was at t0.
    const Vec3<double> p0 = *c0 * Vec3<double>(f.depth * (f.u - cfg_.camera.k.cx) / cfg_.camera.k.fx,
                                               f.depth * (f.v - cfg_.camera.k.cy) / cfg_.camera.k.fy, f.depth);
    m = Tw::Zero();
    m.tail<3>() = Pose::exp(inhibit_ego(a, *c0, *c1)) * p0 - p0;
  }
  add_sensor(f.id, f.t, m);
}

void Layer::pose(const PoseFeature& f) {
  const std::optional<Pose> c0 = camera_at(f.t.begin), c1 = camera_at(f.t.end);
  if (!c0 || !c1) {
    ++stats_.no_feedback;
    return;
  }
  const Tw a = lift_pose(f, *c1);
  add_sensor(f.id, f.t, cfg_.ego_inhibition ? inhibit_ego(a, *c0, *c1) : a);
}

void Layer::intention(const IntentionFeature& f) {
  ++stats_.intention;
  Tw s = f.s;
  if (f.frame == Frame::Tool) {
    const std::optional<Pose> tool = tool_at(f.t.end);
    if (!tool) {
      ++stats_.no_feedback;
      return;
    }
    s = tool->adjoint() * f.s;  // body (tool-frame) twist -> spatial twist in the base frame
  }
  pending_.push_back(Pending{f.id, false, s, f.t});
}

void Layer::anti(const AntiFeature& a) {
  ++stats_.anti;
  anti_[a.target_id] = std::clamp(a.strength, 0.0, 1.0);
}

std::optional<Output> Layer::tick(TimeNs now) {
  if (pending_.empty()) return std::nullopt;
  if (last_out_ && now - *last_out_ < cfg_.min_period_ns) return std::nullopt;
  if (!target_) {
    ++stats_.no_feedback;
    return std::nullopt;
  }
  // One source's features since the last output are consecutive increments of that source:
  // they compose (the newest acts last), whatever `combine` says; `combine` joins the sources.
  // (Averaging them instead would lose motion whenever a late tick finds two frames of one
  // camera pending: found by hil_assoc_dds_m4f on a loaded machine, 3 mm short after 60 frames.)
  std::vector<std::uint32_t> ids;        // sources in order of first arrival
  std::map<std::uint32_t, std::vector<Tw>> per_id;  // newest first, as combine(Compose) takes them
  TimeSpan span{kTimeMax, 0};
  std::size_t inputs = 0;
  for (const Pending& p : pending_) {
    Tw x = p.s;
    const auto h = anti_.find(p.id);
    if (h != anti_.end()) {
      ++stats_.inhibited;
      x = bch(Tw(-h->second * x), x);  // exp(-k s) exp(s) = exp((1 - k) s), eq. 4.60
      if (h->second >= 1.0 && cfg_.drop_inhibited) continue;
    }
    std::vector<Tw>& v = per_id[p.id];
    if (v.empty()) ids.push_back(p.id);
    v.insert(v.begin(), x);
    ++inputs;
    span = hull(span, p.t);
  }
  pending_.clear();
  anti_.clear();
  if (ids.empty()) return std::nullopt;
  last_out_ = now;
  Output o;
  o.inputs = inputs;
  o.sources = ids.size();
  std::vector<Tw> s;
  for (const std::uint32_t id : ids) {
    const std::vector<Tw>& v = per_id[id];
    if (v.size() == 1) {
      s.push_back(v.front());
      continue;
    }
    const Combined c = combine(v, Combine::Compose, cfg_.mode, cfg_.first_order_tolerance, cfg_.length_scale);
    o.first_order_error = std::max(o.first_order_error, c.first_order_error);
    o.fell_back = o.fell_back || c.fell_back;
    s.push_back(c.s);
  }
  const Combined c = combine(s, cfg_.combine, cfg_.mode, cfg_.first_order_tolerance, cfg_.length_scale);
  o.first_order_error = std::max(o.first_order_error, c.first_order_error);
  o.fell_back = o.fell_back || c.fell_back;
  const double mw = cfg_.margin * static_cast<double>(cfg_.control.max_feature_rotation);
  const double mv = cfg_.margin * static_cast<double>(cfg_.control.max_feature_translation);
  o.feature.s = clamp_twist(c.s, mw, mv, o.clamped);
  // p: the target in force, or the measured tool pose at the newest feedback.
  o.feature.p = cfg_.context == Context::Target ? *target_ : history_.back().second;
  // t: hull of the inputs in controller time, cut to max_span (its newest part). Never moved
  // forward: inputs older than the last output are stale data and refused as such (Older).
  TimeSpan t{span.begin + cfg_.clock_offset_ns, span.end + cfg_.clock_offset_ns};
  if (t.end - t.begin > cfg_.control.max_span_ns) t.begin = t.end - cfg_.control.max_span_ns;
  o.feature.t = t;
  // The controller's own admission, on the float feature it will decode.
  FeatureSE3<CtrlScalar> wire_f;
  wire_f.s = o.feature.s.cast<CtrlScalar>();
  wire_f.p = SE3<CtrlScalar>(SO3<CtrlScalar>::from_matrix(o.feature.p.rotation_matrix().cast<CtrlScalar>()),
                             o.feature.p.translation().cast<CtrlScalar>());
  wire_f.t = t;
  const TimeNs ctrl_now = now + cfg_.clock_offset_ns;
  const control::FeatureAdmission<CtrlScalar> adm =
      control::admit_feature(cfg_.control, wire_f, ctrl_now, last_end_ ? &*last_end_ : nullptr);
  ++stats_.outputs;
  if (o.clamped) ++stats_.clamped;
  if (o.fell_back) ++stats_.fell_back;
  stats_.worst_first_order_error = std::max(stats_.worst_first_order_error, o.first_order_error);
  o.sent = adm.accepted;
  if (!adm.accepted) {
    o.refused = adm.reason;
    ++stats_.refused;
    return o;
  }
  last_end_ = t.end;
  target_ = Pose::exp(o.feature.s) * o.feature.p;
  return o;
}

std::optional<std::vector<Record>> parse_records(const std::string& text, std::string& error) {
  std::vector<Record> out;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  auto fail = [&](const std::string& what) {
    error = "line " + std::to_string(no) + ": " + what;
    return std::nullopt;
  };
  auto span_of = [](const std::vector<double>& v, TimeSpan& t) {
    const auto b = as_time(v[0]), e = as_time(v[1]);
    if (!b || !e) return false;
    t = TimeSpan{*b, *e};
    return t.valid();
  };
  auto id_of = [](double x, std::uint32_t& id) {
    const auto i = as_id(x);
    if (i) id = *i;
    return i.has_value();
  };
  while (std::getline(in, line)) {
    ++no;
    if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> tok = split(line, ',');
    Record r;
    const std::string& kind = tok[0];
    if (kind == "joints") {
      const auto n = numbers(tok, 1, 1 + kJoints);
      if (!n || tok.size() != 2 + kJoints) return fail("joints,t_ns,q1..q6");
      r.kind = Record::Kind::Joints;
      const auto t = as_time((*n)[0]);
      if (!t) return fail("joints: time in [0, 2^62] ns");
      r.joints.t = *t;
      for (int i = 0; i < kJoints; ++i) r.joints.q(i) = (*n)[static_cast<std::size_t>(1 + i)];
    } else if (kind == "pixel") {
      const auto n = numbers(tok, 1, 8);
      if (!n || tok.size() != 9) return fail("pixel,id,t_begin,t_end,u,v,du,dv,depth");
      r.kind = Record::Kind::Pixel;
      if (!id_of((*n)[0], r.pixel.id)) return fail("id: an integer in [0, 2^32)");
      if (!span_of({(*n)[1], (*n)[2]}, r.pixel.t)) return fail("bad time span");
      r.pixel.u = (*n)[3];
      r.pixel.v = (*n)[4];
      r.pixel.du = (*n)[5];
      r.pixel.dv = (*n)[6];
      r.pixel.depth = (*n)[7];
      if (!(r.pixel.depth > 0)) return fail("depth must be > 0");
    } else if (kind == "pose") {
      const auto n = numbers(tok, 1, 15);
      if (!n || tok.size() != 16) return fail("pose,id,t_begin,t_end,x0,y0,z0,rx0,ry0,rz0,x1,y1,z1,rx1,ry1,rz1");
      r.kind = Record::Kind::TrackedPose;
      if (!id_of((*n)[0], r.pose.id)) return fail("id: an integer in [0, 2^32)");
      if (!span_of({(*n)[1], (*n)[2]}, r.pose.t)) return fail("bad time span");
      r.pose.camera_T_target0 = pose_of(*n, 3);
      r.pose.camera_T_target1 = pose_of(*n, 9);
    } else if (kind == "intention") {
      if (tok.size() != 11 || (tok[4] != "base" && tok[4] != "tool"))
        return fail("intention,id,t_begin,t_end,base|tool,wx,wy,wz,vx,vy,vz");
      const auto n = numbers(tok, 1, 3);
      const auto s = numbers(tok, 5, 6);
      if (!n || !s) return fail("intention: not a number");
      r.kind = Record::Kind::Intention;
      if (!id_of((*n)[0], r.intention.id)) return fail("id: an integer in [0, 2^32)");
      if (!span_of({(*n)[1], (*n)[2]}, r.intention.t)) return fail("bad time span");
      r.intention.frame = tok[4] == "base" ? Frame::Base : Frame::Tool;
      for (int i = 0; i < 6; ++i) r.intention.s(i) = (*s)[static_cast<std::size_t>(i)];
    } else if (kind == "anti") {
      const auto n = numbers(tok, 1, 2);
      if (!n || tok.size() != 3 || (*n)[1] < 0 || (*n)[1] > 1) return fail("anti,target_id,strength (0..1)");
      r.kind = Record::Kind::Anti;
      if (!id_of((*n)[0], r.anti.target_id)) return fail("id: an integer in [0, 2^32)");
      r.anti.strength = (*n)[1];
    } else if (kind == "tick") {
      const auto n = numbers(tok, 1, 1);
      if (!n || tok.size() != 2) return fail("tick,t_ns");
      r.kind = Record::Kind::Tick;
      const auto t = as_time((*n)[0]);
      if (!t) return fail("tick: time in [0, 2^62] ns");
      r.t = *t;
    } else {
      return fail("unknown record '" + kind + "'");
    }
    out.push_back(r);
  }
  return out;
}

std::vector<Output> replay(Layer& layer, const std::vector<Record>& records) {
  std::vector<Output> out;
  for (const Record& r : records) {
    switch (r.kind) {
      case Record::Kind::Joints: layer.joints(r.joints); break;
      case Record::Kind::Pixel: layer.pixel(r.pixel); break;
      case Record::Kind::TrackedPose: layer.pose(r.pose); break;
      case Record::Kind::Intention: layer.intention(r.intention); break;
      case Record::Kind::Anti: layer.anti(r.anti); break;
      case Record::Kind::Tick:
        if (auto o = layer.tick(r.t)) out.push_back(*o);
        break;
    }
  }
  return out;
}

std::string output_csv_header() {
  return "t_begin,t_end,wx,wy,wz,vx,vy,vz,x,y,z,rx,ry,rz,inputs,first_order_error,fell_back,clamped,verdict";
}

std::string to_csv(const Output& o) {
  char buf[512];
  const Tw& s = o.feature.s;
  const Vec3<double> p = o.feature.p.translation();
  const Vec3<double> r = o.feature.p.rotation().log();
  std::snprintf(buf, sizeof buf, "%lld,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%zu,%.3e,%d,%d,%s",
                static_cast<long long>(o.feature.t.begin), static_cast<long long>(o.feature.t.end), s(0), s(1), s(2),
                s(3), s(4), s(5), p(0), p(1), p(2), r(0), r(1), r(2), o.inputs, o.first_order_error,
                o.fell_back ? 1 : 0, o.clamped ? 1 : 0, o.sent ? "sent" : control::to_string(o.refused));
  return buf;
}

}  // namespace lieact::association
