#pragma once
/// The association layer (thesis 3.1, 4.3; docs/association.md), host only.
///
/// Sensor, actuator and intention activation meet in se(3) in the robot's base frame (the
/// common space of eq. 4.52) and leave as one actuator activation feature {s, p, t} that the
/// control task applies as target = exp(s) p (eq. 3.2). Frames are named a_T_b (the pose of b
/// in a); every increment is a spatial twist in the base frame, (w, v) order (eq. 4.5, corrected).
///
/// Per input:
///   image-plane point  (u, v) -> (u + du, v + dv) at depth Z over [t0, t1]: lifted through the
///     intrinsics and base_T_camera(t0), base_T_camera(t1) (static, or on the arm:
///     base_T_tool(q(t)) tool_T_camera) to the naive increment A (camera taken at its t1 pose)
///     and the camera's own increment E = base_T_camera(t1) base_T_camera(t0)^-1;
///   tracked pose camera_T_target(t0), camera_T_target(t1): the same with a full SE(3) A;
///   joints q(t): the actuator feature (FK through the model's chain), kept as a history;
///   intention: a twist in the base or the tool frame (Ad(base_T_tool) maps the latter);
///   anti-feature: strength k in [0, 1] against one feature id (eq. 4.60).
/// Ego-motion inhibition (eq. 4.58): the anticipated activation of a static target is
/// F_IOR = -log E; inhibiting it exactly gives the target's motion W = A E, w = BCH(a, e)
/// (zero for a static target whatever the camera did).
/// Reflexive propagation (4.3.1): a sensor feature below the deadband is dropped, otherwise
/// scaled by the gain along its own screw, s_i = gain * w_i.
/// Anti-feature (4.60): s_i <- BCH(-k s_i, s_i) = (1 - k) s_i (exact: the two commute); a
/// feature inhibited with k = 1 leaves the combination (or, inhibited = keep, stays as zero,
/// the thesis's 1/n normalisation).
/// Combination (4.53, 4.57, 4.59, corrected: docs/thesis-corrections.md): mean = the iterated mean on SE(3) (exact) or the
/// algebra average (first order); compose = log(exp(s_1) ... exp(s_n)) (exact) or the plain
/// sum (first order). The first-order error (distance to the exact result, metres scaled by
/// length_scale) is measured at every output and bounded: above first_order_tolerance the
/// exact result is sent instead (counted).
/// Output: at most one feature per min_period_ns, its twist clamped (along its screw) to
/// margin * the control task's magnitude bounds, the span the hull of its inputs' spans in
/// controller time (controller = host + clock_offset_ns), cut to max_span_ns (an input older
/// than the previous output is not re-stamped: it is refused, Older), and checked with control::admit_feature against the same
/// ControlConfig the controller uses. Nothing refused by that check is sent.
#include <lieact/activation/feature.hpp>
#include <lieact/control/admission.hpp>
#include <lieact/control/types.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/lie/se3.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace lieact::association {

inline constexpr int kJoints = 6;
using Pose = SE3<double>;
using Tw = Twist<double>;
using JointVec = JointVector<double, kJoints>;
/// The scalar and configuration the controller validates with (the Linux board runs float).
using CtrlScalar = float;
using CtrlConfig = control::ControlConfig<CtrlScalar, kJoints>;

struct Intrinsics {
  double fx = 500, fy = 500;  ///< focal lengths (px)
  double cx = 320, cy = 240;  ///< principal point (px)
};

enum class Mount : std::uint8_t { Static, OnArm };

struct Camera {
  Intrinsics k{};
  Mount mount = Mount::Static;
  Pose base_T_camera{};  ///< Static mount
  Pose tool_T_camera{};  ///< OnArm mount (hand-eye calibration)
};

enum class Combine : std::uint8_t { Mean, Compose };
enum class Mode : std::uint8_t { Exact, FirstOrder };
enum class Context : std::uint8_t { Target, Measured };

struct Config {
  std::string model = "rv6s";  ///< compile-time model of the controller (rv6s, ur5, panda)
  Camera camera{};
  double gain = 1.0;           ///< reflexive gain (dimensionless, > 0)
  double deadband_rot = 0.0;   ///< rad: |w| and |v| both below their deadbands -> dropped
  double deadband_lin = 0.0;   ///< m
  Combine combine = Combine::Mean;
  Mode mode = Mode::Exact;
  double first_order_tolerance = 1e-4;  ///< bound of the first-order error (rad / scaled m)
  double length_scale = 1.0;   ///< m per rad in the error distance
  TimeNs min_period_ns = 10'000'000;  ///< rate limit of the output
  TimeNs clock_offset_ns = 0;  ///< controller time = host time + offset
  bool ego_inhibition = true;
  bool drop_inhibited = true;  ///< false: a fully inhibited feature stays in the mean as zero
  Context context = Context::Target;  ///< p = the target in force, or the measured tool pose
  double margin = 0.95;        ///< output magnitudes <= margin * the controller's bounds
  CtrlConfig control;          ///< the controller's bounds (freshness, magnitude, span, model)
};

/// Defaults = the Linux controller's (boards/apps/controller_node.hpp) for `model`.
Config default_config(const std::string& model = "rv6s");
/// Parses a "key = value" configuration text (docs/association.md); error names the line.
std::optional<Config> parse_config(const std::string& text, std::string& error);

struct JointSample {
  TimeNs t = 0;  ///< host time
  JointVec q = JointVec::Zero();
};
struct PixelFeature {
  std::uint32_t id = 0;
  TimeSpan t{};           ///< host time
  double u = 0, v = 0;    ///< image position at t.begin (px)
  double du = 0, dv = 0;  ///< displacement over the span (px)
  double depth = 1.0;     ///< along the optical axis (m), taken constant over the span
};
struct PoseFeature {
  std::uint32_t id = 0;
  TimeSpan t{};
  Pose camera_T_target0{}, camera_T_target1{};
};
enum class Frame : std::uint8_t { Base, Tool };
struct IntentionFeature {
  std::uint32_t id = 0;
  TimeSpan t{};
  Frame frame = Frame::Base;
  Tw s = Tw::Zero();
};
struct AntiFeature {
  std::uint32_t target_id = 0;
  double strength = 1.0;  ///< in [0, 1]
};

/// One output of the layer.
struct Output {
  FeatureSE3<double> feature{};   ///< in controller time
  std::size_t inputs = 0;         ///< features combined
  std::size_t sources = 0;        ///< distinct feature ids among them (each one's features composed)
  double first_order_error = 0;   ///< measured (0 in exact mode)
  bool fell_back = false;         ///< first-order error above the tolerance: exact sent
  bool clamped = false;           ///< magnitude cut to the bounds
  bool sent = false;              ///< admitted (else `refused` says why)
  control::Reject refused = control::Reject::Stale;
};

struct Stats {
  std::uint64_t sensor = 0, intention = 0, anti = 0, joints = 0;
  std::uint64_t deadband = 0, inhibited = 0, ego_extrapolated = 0, no_feedback = 0;
  std::uint64_t outputs = 0, refused = 0, clamped = 0, fell_back = 0;
  double worst_first_order_error = 0;
};

/// The pose of the camera in the base frame for a tool pose (OnArm) or the static one.
Pose base_T_camera(const Camera& c, const Pose& base_T_tool) noexcept;

/// Lifts an image-plane point feature to the naive base-frame increment A (camera fixed at its
/// t1 pose) given the camera poses at t0 and t1. Pure translation: A = (0, R_bc1 (p1 - p0)).
Tw lift_pixel(const Intrinsics& k, const PixelFeature& f, const Pose& base_T_camera1) noexcept;
/// The naive increment of a tracked pose, A = b_T_c1 c_T_x1 (c_T_x0)^-1 c1_T_b, as a twist.
Tw lift_pose(const PoseFeature& f, const Pose& base_T_camera1) noexcept;
/// Ego-motion inhibition (eq. 4.58): the motion W = A E of the target, E the camera's.
Tw inhibit_ego(const Tw& a, const Pose& base_T_camera0, const Pose& base_T_camera1) noexcept;

/// Combination of increments (see the file comment); `error` gets the first-order error.
struct Combined {
  Tw s = Tw::Zero();
  double first_order_error = 0;
  bool fell_back = false;
};
Combined combine(const std::vector<Tw>& s, Combine how, Mode mode, double tolerance, double length_scale);

class Layer {
 public:
  /// Throws std::invalid_argument for a model name default_config / parse_config do not know.
  explicit Layer(const Config& c);

  void joints(const JointSample& j);
  void pixel(const PixelFeature& f);
  void pose(const PoseFeature& f);
  void intention(const IntentionFeature& f);
  void anti(const AntiFeature& a);
  /// At host time now: combines what is pending, validates and returns the output, if any
  /// (none before the rate limit allows one or while nothing is pending or no feedback came).
  std::optional<Output> tick(TimeNs now);

  const Stats& stats() const noexcept { return stats_; }
  const Config& config() const noexcept { return cfg_; }
  /// The target in force (what the controller holds after the last sent output).
  const std::optional<Pose>& target() const noexcept { return target_; }
  /// The tool pose at host time t from the joint history (geodesic interpolation; clamped to
  /// the newest or oldest sample, `extrapolated` set then).
  std::optional<Pose> tool_at(TimeNs t, bool* extrapolated = nullptr) const;

 private:
  struct Pending {
    std::uint32_t id;
    bool sensor;
    Tw s;
    TimeSpan t;  ///< host time
  };
  void add_sensor(std::uint32_t id, const TimeSpan& t, const Tw& a);
  std::optional<Pose> camera_at(TimeNs t);

  Config cfg_;
  RobotModel<double, kJoints> model_;
  std::deque<std::pair<TimeNs, Pose>> history_;  ///< (host time, base_T_tool)
  std::vector<Pending> pending_;
  std::map<std::uint32_t, double> anti_;  ///< strength per feature id, for the next output
  std::optional<Pose> target_;
  std::optional<TimeNs> last_out_;       ///< host time of the last output
  std::optional<TimeNs> last_end_;       ///< controller time: end of the last sent span
  Stats stats_;
};

/// One line of a recorded feature file (docs/association.md "Recorded features").
struct Record {
  enum class Kind : std::uint8_t { Joints, Pixel, TrackedPose, Intention, Anti, Tick } kind = Kind::Tick;
  TimeNs t = 0;  ///< joints / tick time
  JointSample joints{};
  PixelFeature pixel{};
  PoseFeature pose{};
  IntentionFeature intention{};
  AntiFeature anti{};
};
/// Parses a recorded feature file; error names the line.
std::optional<std::vector<Record>> parse_records(const std::string& text, std::string& error);
/// Feeds the records to the layer in order; returns the outputs of the ticks.
std::vector<Output> replay(Layer& layer, const std::vector<Record>& records);
/// The output as a CSV line (docs/association.md) and its header.
std::string output_csv_header();
std::string to_csv(const Output& o);

}  // namespace lieact::association
