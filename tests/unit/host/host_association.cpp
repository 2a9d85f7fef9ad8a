/// Association layer (host/association, docs/association.md): lifting, ego-motion inhibition,
/// reflexive propagation, anti-features, exact and first-order combination, output bounds and
/// rate limit, and the admission rule shared with the control task, each against a closed
/// form or the task itself.
#include "../control/control_support.hpp"

#include <lieact/control/fixed_config.hpp>
#include <lieact/host/association/association.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/lie/bch.hpp>
#include <lieact/lie/mean.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace lieact;
using namespace lieact::association;

namespace {

constexpr TimeNs kMs = 1'000'000;

/// A camera on the flange looking along the base's -z at the ready pose, so that turning joint
/// 1 (about base z) keeps the depth of every point: tool_T_camera = R_tool^T R_down.
Camera downward_camera_on_arm(const Pose& base_T_tool0) {
  Camera c;
  c.mount = Mount::OnArm;
  const Mat3<double> down = (Mat3<double>() << 1, 0, 0, 0, -1, 0, 0, 0, -1).finished();
  c.tool_T_camera = Pose(SO3<double>::from_matrix(base_T_tool0.rotation_matrix().transpose() * down),
                         Vec3<double>(0.0, 0.0, 0.05));
  return c;
}

JointVec ready() { return models::rv6s<double>().ready; }
Pose tool_of(const JointVec& q) { return models::rv6s<double>().chain.forward_tool(q); }

/// Pixel coordinates and depth of base point x seen by a camera at base_T_camera.
Vec3<double> project(const Intrinsics& k, const Pose& base_T_camera, const Vec3<double>& x) {
  const Vec3<double> p = base_T_camera.inverse() * x;
  return Vec3<double>(k.fx * p(0) / p(2) + k.cx, k.fy * p(1) / p(2) + k.cy, p(2));
}

Config test_config() {
  Config c = default_config("rv6s");
  c.min_period_ns = 0;
  return c;
}

/// A pixel feature of base point x0 moving to x1 while the camera goes from c0 to c1.
PixelFeature seen(const Intrinsics& k, const Pose& c0, const Pose& c1, const Vec3<double>& x0,
                  const Vec3<double>& x1, TimeSpan t, std::uint32_t id = 1) {
  const Vec3<double> a = project(k, c0, x0), b = project(k, c1, x1);
  PixelFeature f;
  f.id = id;
  f.t = t;
  f.u = a(0);
  f.v = a(1);
  f.du = b(0) - a(0);
  f.dv = b(1) - a(1);
  f.depth = a(2);
  return f;
}

double twist_error(const Tw& a, const Tw& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

LIEACT_TEST(assoc_target_moving_in_image) {
  // Static camera 1 m above the table looking down; a target 0.9 m away moves 12 px right and
  // 5 px up (v down): the arm's target moves by gain Z (du/fx, dv/fy) rotated into the base.
  Config c = test_config();
  c.gain = 0.8;
  c.camera.base_T_camera = Pose(SO3<double>::exp(Vec3<double>(M_PI, 0, 0)), Vec3<double>(0.45, 0.0, 1.2));
  Layer layer(c);
  const TimeNs t0 = 1000 * kMs;
  layer.joints({t0, ready()});
  PixelFeature f;
  f.id = 3;
  f.t = TimeSpan{t0, t0 + 33 * kMs};
  f.u = 300;
  f.v = 250;
  f.du = 12;
  f.dv = -5;
  f.depth = 0.9;
  layer.pixel(f);
  const std::optional<Output> o = layer.tick(t0 + 40 * kMs);
  LIEACT_CHECK(o.has_value());
  if (!o) return;
  Tw expect = Tw::Zero();
  expect.tail<3>() = 0.8 * (c.camera.base_T_camera.rotation_matrix() * Vec3<double>(0.9 * 12 / 500.0, 0.9 * -5 / 500.0, 0));
  LIEACT_CHECK_NEAR(twist_error(o->feature.s, expect), 0.0, 1e-12);
  LIEACT_CHECK(o->sent);
  LIEACT_CHECK_NEAR((o->feature.p.translation() - tool_of(ready()).translation()).norm(), 0.0, 1e-12);
  LIEACT_CHECK(o->feature.t == (TimeSpan{t0, t0 + 33 * kMs}));
  // The target in force moved by exactly that translation.
  LIEACT_CHECK_NEAR((layer.target()->translation() - tool_of(ready()).translation() - expect.tail<3>()).norm(), 0.0,
                    1e-12);
}

LIEACT_TEST(assoc_camera_rotating_with_arm_static_target) {
  // Joint 1 turns 0.06 rad in 50 ms; the camera on the flange sees a static point sweep the
  // image. With ego-motion inhibition (eq. 4.58) no activation reaches the arm; without it the
  // naive lift (camera taken at rest at its t1 pose) does, R_bc1 (p1 - p0).
  const JointVec q0 = ready();
  JointVec q1 = q0;
  q1(0) += 0.06;
  const Pose tool0 = tool_of(q0), tool1 = tool_of(q1);
  for (int ego = 0; ego < 2; ++ego) {
    Config c = test_config();
    c.camera = downward_camera_on_arm(tool0);
    c.ego_inhibition = ego == 1;
    Layer layer(c);
    const TimeNs t0 = 2000 * kMs, t1 = t0 + 50 * kMs;
    layer.joints({t0, q0});
    layer.joints({t1, q1});
    const Pose c0 = base_T_camera(c.camera, tool0), c1 = base_T_camera(c.camera, tool1);
    const Vec3<double> x = c0 * Vec3<double>(0.04, -0.03, 0.6);
    const PixelFeature f = seen(c.camera.k, c0, c1, x, x, TimeSpan{t0, t1});
    LIEACT_CHECK_NEAR(f.depth, project(c.camera.k, c1, x)(2), 1e-12);  // depth kept, as the lift assumes
    layer.pixel(f);
    const std::optional<Output> o = layer.tick(t1 + 5 * kMs);
    LIEACT_CHECK(o.has_value());
    if (!o) continue;
    if (ego == 1) {
      LIEACT_CHECK_NEAR(o->feature.s.norm(), 0.0, 1e-12);
    } else {
      Tw naive = Tw::Zero();
      naive.tail<3>() = c1.rotation_matrix() * ((c1.inverse() * x) - (c0.inverse() * x));
      LIEACT_CHECK_NEAR(twist_error(o->feature.s, naive), 0.0, 1e-12);
      LIEACT_CHECK(naive.norm() > 0.01);  // the sweep is not small: inhibition matters
    }
  }
}

LIEACT_TEST(assoc_moving_target_seen_from_rotating_camera) {
  // The camera turns with joint 1 while the target really moves by D: the arm gets gain D.
  const JointVec q0 = ready();
  JointVec q1 = q0;
  q1(0) -= 0.04;
  Config c = test_config();
  c.gain = 0.5;
  c.camera = downward_camera_on_arm(tool_of(q0));
  Layer layer(c);
  const TimeNs t0 = 3000 * kMs, t1 = t0 + 40 * kMs;
  layer.joints({t0, q0});
  layer.joints({t1, q1});
  const Pose c0 = base_T_camera(c.camera, tool_of(q0)), c1 = base_T_camera(c.camera, tool_of(q1));
  const Vec3<double> x0 = c0 * Vec3<double>(-0.02, 0.05, 0.55);
  const Vec3<double> d(0.013, -0.021, 0.0);  // in the plane of constant depth
  layer.pixel(seen(c.camera.k, c0, c1, x0, x0 + d, TimeSpan{t0, t1}));
  const std::optional<Output> o = layer.tick(t1 + kMs);
  LIEACT_CHECK(o.has_value());
  if (!o) return;
  Tw expect = Tw::Zero();
  expect.tail<3>() = 0.5 * d;
  LIEACT_CHECK_NEAR(twist_error(o->feature.s, expect), 0.0, 1e-12);
}

LIEACT_TEST(assoc_tracked_pose_with_ego_motion) {
  // A tracked target undergoes W (rotation and translation) while the camera moves with three
  // joints: the output is log(W) exactly (gain 1), whatever the camera did.
  const JointVec q0 = ready();
  JointVec q1 = q0;
  q1(1) += 0.03;
  q1(3) -= 0.05;
  q1(4) += 0.04;
  Config c = test_config();
  c.camera.mount = Mount::OnArm;
  c.camera.tool_T_camera = Pose(SO3<double>::exp(Vec3<double>(0.1, -0.2, 0.3)), Vec3<double>(0.02, 0.01, 0.06));
  Layer layer(c);
  const TimeNs t0 = 4000 * kMs, t1 = t0 + 30 * kMs;
  layer.joints({t0, q0});
  layer.joints({t1, q1});
  const Pose c0 = base_T_camera(c.camera, tool_of(q0)), c1 = base_T_camera(c.camera, tool_of(q1));
  Tw w;
  w << 0.02, -0.03, 0.05, 0.01, 0.02, -0.015;
  const Pose x0 = c0 * Pose(SO3<double>::exp(Vec3<double>(0.3, 0.1, -0.2)), Vec3<double>(0.05, 0.0, 0.5));
  const Pose x1 = Pose::exp(w) * x0;
  PoseFeature f;
  f.id = 9;
  f.t = TimeSpan{t0, t1};
  f.camera_T_target0 = c0.inverse() * x0;
  f.camera_T_target1 = c1.inverse() * x1;
  layer.pose(f);
  const std::optional<Output> o = layer.tick(t1 + kMs);
  LIEACT_CHECK(o.has_value());
  if (!o) return;
  LIEACT_CHECK_NEAR(twist_error(o->feature.s, w), 0.0, 1e-12);
  // And the naive increment differs from it by the camera's motion.
  LIEACT_CHECK(twist_error(lift_pose(f, c1), w) > 1e-3);
}

LIEACT_TEST(assoc_anti_feature_cancels_an_input) {
  // Two targets in a static camera; the anti-feature against target 2 (eq. 4.60):
  // strength 1, drop -> target 1 alone; strength 1, keep -> half of it (the thesis's 1/n);
  // strength 0.5 -> the mean of target 1 and half of target 2.
  Config base = test_config();
  base.camera.base_T_camera = Pose(SO3<double>::exp(Vec3<double>(M_PI, 0, 0)), Vec3<double>(0.45, 0.0, 1.2));
  const TimeNs t0 = 5000 * kMs;
  PixelFeature a, b;
  a.id = 1;
  b.id = 2;
  a.t = b.t = TimeSpan{t0, t0 + 20 * kMs};
  a.u = 100, a.v = 100, a.du = 8, a.dv = 2, a.depth = 1.0;
  b.u = 500, b.v = 300, b.du = -6, b.dv = 7, b.depth = 1.0;
  const Tw la = lift_pixel(base.camera.k, a, base.camera.base_T_camera);
  const Tw lb = lift_pixel(base.camera.k, b, base.camera.base_T_camera);
  struct Case {
    double strength;
    bool drop;
    Tw expect;
  };
  const Case cases[] = {{1.0, true, la}, {1.0, false, 0.5 * la}, {0.5, true, 0.5 * (la + 0.5 * lb)}, {0.0, true, 0.5 * (la + lb)}};
  for (const Case& k : cases) {
    Config c = base;
    c.drop_inhibited = k.drop;
    Layer layer(c);
    layer.joints({t0, ready()});
    layer.pixel(a);
    layer.pixel(b);
    layer.anti({2, k.strength});
    const std::optional<Output> o = layer.tick(t0 + 25 * kMs);
    LIEACT_CHECK(o.has_value());
    if (!o) continue;
    LIEACT_CHECK_NEAR(twist_error(o->feature.s, k.expect), 0.0, 1e-12);
    LIEACT_CHECK(layer.stats().inhibited == 1u);
  }
  // The anti-feature applies to the next output only: afterwards target 2 passes again.
  Config c = base;
  Layer layer(c);
  layer.joints({t0, ready()});
  layer.pixel(b);
  layer.anti({2, 1.0});
  LIEACT_CHECK(!layer.tick(t0 + 25 * kMs).has_value());  // everything inhibited: nothing sent
  layer.pixel(b);
  const std::optional<Output> o = layer.tick(t0 + 30 * kMs);
  LIEACT_CHECK(o.has_value() && twist_error(o->feature.s, lb) < 1e-12);
}

LIEACT_TEST(assoc_combination_exact_and_first_order) {
  lieact::test::Rng rng = lieact::test::rng_for(0xA550C);
  for (int i = 0; i < 200; ++i) {
    const double r = rng.uniform(0.01, 0.3);
    std::vector<Tw> s;
    for (int k = 0; k < 3; ++k) {
      Tw x;
      for (int j = 0; j < 6; ++j) x(j) = rng.uniform(-r, r);
      s.push_back(x);
    }
    // compose: exactly log(exp(a) exp(b) exp(c)) = BCH(a, BCH(b, c)).
    const Combined comp = combine(s, Combine::Compose, Mode::Exact, 1e-4, 1.0);
    LIEACT_CHECK_NEAR(twist_error(comp.s, bch(s[0], bch(s[1], s[2]))), 0.0, 1e-12);
    // mean: the group mean's defining property, sum_i log(mu^-1 x_i) = 0.
    const Combined m = combine(s, Combine::Mean, Mode::Exact, 1e-4, 1.0);
    Tw sum = Tw::Zero();
    for (const Tw& x : s) sum += (Pose::exp(m.s).inverse() * Pose::exp(x)).log();
    LIEACT_CHECK_NEAR(sum.norm(), 0.0, 1e-11);
    // first order: the reported error is the distance to the exact result, and above the
    // tolerance the exact one is sent.
    const Combined f = combine(s, Combine::Mean, Mode::FirstOrder, 1e-4, 1.0);
    const Tw avg = (s[0] + s[1] + s[2]) / 3.0;
    LIEACT_CHECK_NEAR(f.first_order_error, lieact::distance(Pose::exp(avg), Pose::exp(m.s), 1.0), 1e-15);
    LIEACT_CHECK(f.fell_back == (f.first_order_error > 1e-4));
    LIEACT_CHECK_NEAR(twist_error(f.s, f.fell_back ? m.s : avg), 0.0, 1e-15);
    LIEACT_CHECK_LE(lieact::distance(Pose::exp(f.s), Pose::exp(m.s), 1.0), 1e-4);
  }
  // Orders of the first-order error: compose loses 1/2 [a, b] (second order: halving the
  // inputs quarters it), the mean of two only third-order terms (halving divides by 8).
  Tw a, b;
  a << 0.2, -0.1, 0.05, 0.1, 0.3, -0.2;
  b << -0.05, 0.15, 0.1, -0.2, 0.1, 0.25;
  const double e1 = combine({a, b}, Combine::Compose, Mode::FirstOrder, 1.0, 1.0).first_order_error;
  const double e2 = combine({0.5 * a, 0.5 * b}, Combine::Compose, Mode::FirstOrder, 1.0, 1.0).first_order_error;
  LIEACT_CHECK_NEAR(e2, 0.125 * bracket(a, b).norm(), 0.05 * e2);  // |1/2 [a/2, b/2]| = |[a, b]| / 8
  LIEACT_CHECK_NEAR(e1 / e2, 4.0, 0.6);
  const double m1 = combine({a, b}, Combine::Mean, Mode::FirstOrder, 1.0, 1.0).first_order_error;
  const double m2 = combine({0.5 * a, 0.5 * b}, Combine::Mean, Mode::FirstOrder, 1.0, 1.0).first_order_error;
  LIEACT_CHECK_NEAR(m1 / m2, 8.0, 1.5);
  lieact::test::print_value("assoc first-order error compose (|a|~0.4)", e1);
  lieact::test::print_value("assoc first-order error mean (|a|~0.4)", m1);
}

LIEACT_TEST(assoc_tool_frame_intention_and_deadband) {
  Config c = test_config();
  c.deadband_lin = 0.002;
  c.camera.base_T_camera = Pose(SO3<double>::exp(Vec3<double>(M_PI, 0, 0)), Vec3<double>(0.45, 0.0, 1.2));
  Layer layer(c);
  const TimeNs t0 = 6000 * kMs;
  layer.joints({t0, ready()});
  // 1 px at depth 1 m = 2 mm: inside the deadband, dropped; noise of 0.5 px never passes.
  lieact::test::Rng rng = lieact::test::rng_for(77);
  for (int i = 0; i < 100; ++i) {
    PixelFeature f;
    f.t = TimeSpan{t0, t0 + 10 * kMs};
    f.du = rng.uniform(-0.5, 0.5);
    f.dv = rng.uniform(-0.5, 0.5);
    layer.pixel(f);
  }
  LIEACT_CHECK(layer.stats().deadband == 100u);
  LIEACT_CHECK(!layer.tick(t0 + 12 * kMs).has_value());
  // A tool-frame intention: Ad(base_T_tool) maps it (w = 0: v_base = R_tool v_tool).
  IntentionFeature in;
  in.t = TimeSpan{t0, t0 + 10 * kMs};
  in.frame = Frame::Tool;
  in.s << 0, 0, 0, 0, 0, 0.01;
  layer.intention(in);
  const std::optional<Output> o = layer.tick(t0 + 14 * kMs);
  LIEACT_CHECK(o.has_value());
  if (!o) return;
  LIEACT_CHECK_NEAR((o->feature.s.tail<3>() - tool_of(ready()).rotation_matrix() * Vec3<double>(0, 0, 0.01)).norm(),
                    0.0, 1e-12);
  LIEACT_CHECK_NEAR(o->feature.s.head<3>().norm(), 0.0, 1e-15);
}

LIEACT_TEST(assoc_output_bounded_rate_limited_and_admitted) {
  Config c = test_config();
  c.min_period_ns = 10 * kMs;
  c.clock_offset_ns = 250 * kMs;  // controller clock ahead of the host's
  Layer layer(c);
  const TimeNs t0 = 7000 * kMs;
  layer.joints({t0, ready()});
  IntentionFeature big;
  big.t = TimeSpan{t0, t0 + 5 * kMs};
  // |w| and |v| far above 0.5 rad / 0.2 m: a turn about base z and a move toward the axis
  // (both keep the tool inside the cylindrical workspace when cut to the bounds).
  const Vec3<double> in = -Vec3<double>(tool_of(ready()).translation()(0), tool_of(ready()).translation()(1), 0).normalized();
  big.s << 0.0, 0.0, 0.9, 0.5 * in(0), 0.5 * in(1), 0.0;
  layer.intention(big);
  const std::optional<Output> o = layer.tick(t0 + 6 * kMs);
  if (o && !o->sent) lieact::test::print(control::to_string(o->refused));
  LIEACT_CHECK(o.has_value() && o->sent && o->clamped);
  if (!o) return;
  const double mw = 0.95 * static_cast<double>(c.control.max_feature_rotation);
  const double mv = 0.95 * static_cast<double>(c.control.max_feature_translation);
  LIEACT_CHECK_LE(o->feature.s.head<3>().norm(), mw + 1e-12);
  LIEACT_CHECK_LE(o->feature.s.tail<3>().norm(), mv + 1e-12);
  LIEACT_CHECK_NEAR((o->feature.s.normalized() - big.s.normalized()).norm(), 0.0, 1e-12);  // same screw
  LIEACT_CHECK(o->feature.t == (TimeSpan{t0 + 250 * kMs, t0 + 255 * kMs}));  // controller time
  // Within the rate limit nothing leaves; afterwards the pending input does.
  IntentionFeature small;
  small.t = TimeSpan{t0 + 8 * kMs, t0 + 9 * kMs};
  small.s << 0, 0, 0.01, 0, 0, 0;
  layer.intention(small);
  LIEACT_CHECK(!layer.tick(t0 + 12 * kMs).has_value());
  const std::optional<Output> o2 = layer.tick(t0 + 16 * kMs);
  LIEACT_CHECK(o2.has_value() && o2->sent);
  // A stale input (older than the controller's 150 ms) is refused with that reason, not sent,
  // and the target in force stays.
  const Pose before = *layer.target();
  IntentionFeature old = small;
  old.t = TimeSpan{t0 - 400 * kMs, t0 - 390 * kMs};
  layer.intention(old);
  const std::optional<Output> o3 = layer.tick(t0 + 30 * kMs);
  LIEACT_CHECK(o3.has_value() && !o3->sent && o3->refused == control::Reject::Stale);
  LIEACT_CHECK_NEAR((layer.target()->translation() - before.translation()).norm(), 0.0, 0.0);
  // A target outside the workspace is refused as the controller would.
  Config far = test_config();
  far.control.max_feature_translation = 5.0f;
  far.margin = 1.0;
  Layer l2(far);
  l2.joints({t0, ready()});
  IntentionFeature out;
  out.t = TimeSpan{t0, t0 + kMs};
  out.s << 0, 0, 0, 3.0, 0, 0;
  l2.intention(out);
  const std::optional<Output> o4 = l2.tick(t0 + 2 * kMs);
  LIEACT_CHECK(o4.has_value() && !o4->sent && o4->refused == control::Reject::OutOfWorkspace);
}

LIEACT_TEST(assoc_admission_agrees_with_the_control_task) {
  // admit_feature against ControlTask::handle_feature on the same feature stream: random
  // spans (fresh, stale, future, long, inverted), magnitudes, non-finite values, non-rigid
  // contexts, targets outside the workspace. Every verdict must agree.
  using namespace lieact::control_test;
  ControlConfig<double, 6> cfg = ur5_config<double>();
  Task<double>& task = fresh_task(cfg);
  Bench<double> bench(task);
  bench.run(3);
  lieact::test::Rng rng = lieact::test::rng_for(0xAD417);
  std::optional<TimeNs> last_end;
  int compared = 0;
  for (int i = 0; i < 400; ++i) {
    wire::FeatureMessage<double> m;
    const TimeNs now = bench.now;
    const double pick = rng.uniform();
    TimeNs end = now - static_cast<TimeNs>(rng.uniform(0, 20)) * kMs;
    TimeNs begin = end - static_cast<TimeNs>(rng.uniform(0, 10)) * kMs;
    if (pick < 0.05) end = now - 300 * kMs, begin = end;                  // stale
    else if (pick < 0.10) begin = now + 50 * kMs, end = begin;            // future
    else if (pick < 0.15) begin = end - 2000 * kMs;                       // long span
    else if (pick < 0.18) std::swap(begin, end), end -= kMs;              // inverted
    m.feature.t = TimeSpan{begin, end};
    for (int j = 0; j < 3; ++j) m.feature.s(j) = rng.uniform(-0.02, 0.02);
    for (int j = 3; j < 6; ++j) m.feature.s(j) = rng.uniform(-0.01, 0.01);
    m.feature.p = task.target();
    const double kind = rng.uniform();
    if (kind < 0.05) m.feature.s(4) = 0.5;                                             // too large
    else if (kind < 0.08) m.feature.s(1) = std::nan("");                               // non-finite
    else if (kind < 0.11) m.feature.p = Pose(SO3<double>::exp(Vec3<double>(0, 0, 0.1)), Vec3<double>(3, 0, 0));  // outside
    const auto adm = control::admit_feature(cfg, m.feature, now, last_end ? &*last_end : nullptr);
    const auto before = task.counters();
    LIEACT_CHECK(task.push_feature(m));
    bench.cycle();
    const auto after = task.counters();
    if (bench.out->state == State::ProtectiveStop || bench.out->state == State::Fault) break;
    const bool accepted = after.features_accepted == before.features_accepted + 1;
    LIEACT_CHECK(accepted == adm.accepted);
    if (!adm.accepted) LIEACT_CHECK(after.count(adm.reason) == before.count(adm.reason) + 1);
    if (accepted) last_end = m.feature.t.end;
    ++compared;
  }
  lieact::test::print_u64("assoc admission verdicts compared", static_cast<std::uint64_t>(compared));
  LIEACT_CHECK(compared >= 300);
}

LIEACT_TEST(assoc_config_and_records_parse) {
  std::string err;
  const auto c = parse_config(
      "model = ur5\ncamera.mount = arm\ncamera.intrinsics = 600 610 320 240\n"
      "camera.tool_T_camera = 0 0 0.05 0 0 0\ngain = 0.7\ndeadband = 0.001 0.002 # rad m\n"
      "combine = compose\nmode = first_order\nfreshness_ms = 100 10\nmax_feature = 0.3 0.1\n",
      err);
  LIEACT_CHECK(c.has_value());
  if (c) {
    LIEACT_CHECK(c->model == "ur5" && c->camera.mount == Mount::OnArm && c->combine == Combine::Compose);
    LIEACT_CHECK_NEAR(c->camera.k.fy, 610, 0);
    LIEACT_CHECK(c->control.freshness.max_age == 100 * kMs);
    LIEACT_CHECK_NEAR(c->control.max_feature_translation, 0.1, 1e-7);
  }
  LIEACT_CHECK(!parse_config("gain = -1\n", err).has_value() && err.find("line 1") == 0);
  LIEACT_CHECK(!parse_config("\nbogus = 1\n", err).has_value() && err.find("line 2") == 0);
  LIEACT_CHECK(!parse_config("gain = 1 2\n", err).has_value());
  LIEACT_CHECK(!parse_config("camera.intrinsics = 0 500 1 1\n", err).has_value());
  const auto r = parse_records(
      "# recorded\njoints,1000,0,0.1,0.2,0.3,0.4,0.5\npixel,1,1000,2000,1,2,3,4,0.8\n"
      "intention,2,1000,1500,tool,0,0,0,0,0,0.01\nanti,1,0.5\ntick,3000\n",
      err);
  LIEACT_CHECK(r.has_value() && r->size() == 5u);
  LIEACT_CHECK(!parse_records("pixel,1,2000,1000,1,2,3,4,0.8\n", err).has_value());  // inverted span
  LIEACT_CHECK(!parse_records("pixel,1,1000,2000,1,2,3,4,-1\n", err).has_value());   // depth
  LIEACT_CHECK(!parse_records("joints,1,2,3\n", err).has_value());
  LIEACT_CHECK(!parse_records("pixel,1,1000,2000,1,2,nan,4,1\n", err).has_value());
  LIEACT_CHECK(!parse_records("anti,1,1.5\n", err).has_value());
  // Numbers beyond int64 / uint32 (their cast would be undefined) and fractional ids.
  LIEACT_CHECK(!parse_records("tick,1e30\n", err).has_value());
  LIEACT_CHECK(!parse_records("joints,-5,0,0,0,0,0,0\n", err).has_value());
  LIEACT_CHECK(!parse_records("pixel,1e12,1000,2000,1,2,3,4,0.8\n", err).has_value());
  LIEACT_CHECK(!parse_records("pixel,1.5,1000,2000,1,2,3,4,0.8\n", err).has_value());
  LIEACT_CHECK(!parse_records("pixel,1,1000,1e300,1,2,3,4,0.8\n", err).has_value());
  LIEACT_CHECK(!parse_config("min_period_ms = 1e300\n", err).has_value());
  LIEACT_CHECK(!parse_config("freshness_ms = 1e300 1\n", err).has_value());
  LIEACT_CHECK(!parse_config("clock_offset_ns = -1e300\n", err).has_value());
  Config unknown = default_config("rv6s");
  unknown.model = "no such arm";
  bool threw = false;
  try {
    Layer l(unknown);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  LIEACT_CHECK(threw);
}

LIEACT_TEST(assoc_flood_and_reordered_input) {
  // A flood of 2000 seeded features between two outputs leaves as one (the rate limit), their
  // mean; translations commute, so the exact mean is the plain average. Then an input whose
  // span ends before the last output (reordered, or replayed) is refused Older, as the
  // controller would, and the target in force stays.
  Config c = test_config();
  c.min_period_ns = 10 * kMs;
  c.camera.base_T_camera = Pose(SO3<double>::exp(Vec3<double>(M_PI, 0, 0)), Vec3<double>(0.45, 0.0, 1.2));
  Layer layer(c);
  const TimeNs t0 = 8000 * kMs;
  layer.joints({t0, ready()});
  lieact::test::Rng rng = lieact::test::rng_for(0xF100D);
  Tw sum = Tw::Zero();
  for (int i = 0; i < 2000; ++i) {
    PixelFeature f;
    f.id = static_cast<std::uint32_t>(i);
    f.t = TimeSpan{t0 + 10 * kMs, t0 + 12 * kMs};
    f.u = rng.uniform(0, 640);
    f.v = rng.uniform(0, 480);
    f.du = rng.uniform(-3, 3);
    f.dv = rng.uniform(-3, 3);
    f.depth = rng.uniform(0.5, 1.5);
    sum += lift_pixel(c.camera.k, f, c.camera.base_T_camera);
    layer.pixel(f);
  }
  const std::optional<Output> o = layer.tick(t0 + 13 * kMs);
  LIEACT_CHECK(o.has_value() && o->sent && o->inputs == 2000u);
  if (!o) return;
  LIEACT_CHECK_NEAR(twist_error(o->feature.s, sum / 2000.0), 0.0, 1e-12);
  LIEACT_CHECK(!layer.tick(t0 + 14 * kMs).has_value());  // nothing pending
  const Pose before = *layer.target();
  PixelFeature late;
  late.id = 1;
  late.t = TimeSpan{t0 + 5 * kMs, t0 + 8 * kMs};  // ends before the output's t0 + 12 ms
  late.du = 5;
  layer.pixel(late);
  const std::optional<Output> o2 = layer.tick(t0 + 30 * kMs);
  LIEACT_CHECK(o2.has_value() && !o2->sent && o2->refused == control::Reject::Older);
  LIEACT_CHECK_NEAR((layer.target()->translation() - before.translation()).norm(), 0.0, 0.0);
}

LIEACT_TEST(assoc_late_tick_composes_one_source) {
  // A late tick (a loaded host) finds three frames of source 1 and one of source 2 pending.
  // Source 1's frames are consecutive increments: they compose, exactly log(exp(s3) exp(s2)
  // exp(s1)); only then are the sources averaged. Per-frame ticks and one late tick must leave
  // the target in force at the same pose (source 1 alone, exact mode: up to rounding).
  Config c = test_config();
  c.mode = Mode::Exact;
  c.deadband_lin = c.deadband_rot = 0;
  const TimeNs t0 = 9000 * kMs;
  lieact::test::Rng rng = lieact::test::rng_for(0x1A7E);
  std::vector<IntentionFeature> one;
  for (int i = 0; i < 3; ++i) {
    IntentionFeature f;
    f.id = 1;
    f.t = TimeSpan{t0 + i * 10 * kMs, t0 + (i + 1) * 10 * kMs};
    for (int j = 0; j < 3; ++j) f.s(j) = rng.uniform(-0.05, 0.05);
    for (int j = 3; j < 6; ++j) f.s(j) = rng.uniform(-0.01, 0.01);
    one.push_back(f);
  }
  IntentionFeature other;
  other.id = 2;
  other.t = one[2].t;
  other.s << 0.0, 0.0, 0.0, 0.004, -0.002, 0.001;
  // Per-frame ticks, source 1 only: the target walks exp(s_i) p three times.
  Layer a(c);
  a.joints({t0, ready()});
  for (const IntentionFeature& f : one) {
    a.intention(f);
    const std::optional<Output> o = a.tick(f.t.end + kMs);
    LIEACT_CHECK(o.has_value() && o->sent && o->inputs == 1u && o->sources == 1u);
  }
  // One late tick, source 1 only: one output, the composition, the same target.
  Layer b(c);
  b.joints({t0, ready()});
  for (const IntentionFeature& f : one) b.intention(f);
  const std::optional<Output> ob = b.tick(one[2].t.end + kMs);
  LIEACT_CHECK(ob.has_value() && ob->sent && ob->inputs == 3u && ob->sources == 1u);
  if (!ob) return;
  const Tw composed = bch(one[2].s, bch(one[1].s, one[0].s));
  LIEACT_CHECK_NEAR(twist_error(ob->feature.s, composed), 0.0, 1e-12);
  LIEACT_CHECK_NEAR(lieact::distance(*a.target(), *b.target(), 1.0), 0.0, 1e-12);
  // The sum is not the mean: the old averaging would have moved a third as far.
  LIEACT_CHECK(twist_error(ob->feature.s, (one[0].s + one[1].s + one[2].s) / 3.0) > 1e-3);
  // With a second source: the exact mean of source 1's composition and source 2's frame.
  Layer m(c);
  m.joints({t0, ready()});
  for (const IntentionFeature& f : one) m.intention(f);
  m.intention(other);
  const std::optional<Output> om = m.tick(one[2].t.end + kMs);
  LIEACT_CHECK(om.has_value() && om->inputs == 4u && om->sources == 2u);
  if (!om) return;
  const Pose g[2] = {Pose::exp(composed), Pose::exp(other.s)};
  LIEACT_CHECK_NEAR(twist_error(om->feature.s, lieact::mean(g, 2, 50).log()), 0.0, 1e-12);
  // First order: the per-source composition is a plain sum, its error measured and bounded.
  c.mode = Mode::FirstOrder;
  c.first_order_tolerance = 1e-9;
  Layer f(c);
  f.joints({t0, ready()});
  for (const IntentionFeature& x : one) f.intention(x);
  const std::optional<Output> of = f.tick(one[2].t.end + kMs);
  LIEACT_CHECK(of.has_value() && of->fell_back && of->first_order_error > 1e-9);
  if (of) LIEACT_CHECK_NEAR(twist_error(of->feature.s, composed), 0.0, 1e-12);
}

LIEACT_TEST(assoc_admission_on_fixed_point) {
  // admit_feature is firmware code: it must also build and decide for the fixed-point task
  // (LieFixed poses, PlanFixed planning), as the M3 board would run it.
  using control::FixedControlConfig;
  const FixedControlConfig<6> cfg = control::fixed_config<6>(models::ur5_table, 4000000);
  FeatureSE3<LieFixed> f;
  f.p = cfg.model.chain.forward_tool(cfg.model.ready);
  const TimeNs now = 2'000'000'000;
  f.t = TimeSpan::at(now);
  const auto ok = control::admit_feature(cfg, f, now, nullptr);
  LIEACT_CHECK(ok.accepted);
  f.t = TimeSpan::at(now - 10 * cfg.freshness.max_age - 1);
  const auto stale = control::admit_feature(cfg, f, now, nullptr);
  LIEACT_CHECK(!stale.accepted && stale.reason == control::Reject::Stale);
  f.t = TimeSpan::at(now);
  f.s(4) = LieFixed(1);  // 1 m: far above the translation bound
  const auto big = control::admit_feature(cfg, f, now, nullptr);
  LIEACT_CHECK(!big.accepted && big.reason == control::Reject::TooLarge);
}
