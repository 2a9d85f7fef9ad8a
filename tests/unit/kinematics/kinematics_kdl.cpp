/// FK and Jacobians of the four shipped robots against Orocos KDL (an independent
/// implementation: chains built from the same DH numbers with KDL's own Frame::DH /
/// Frame::DH_Craig1989, recursive FK and ChainJntToJacSolver). 1000 seeded random
/// configurations within limits per robot. Tolerances: double 1e-12 (matrix entries, metres,
/// Jacobian entries); float 5e-6 (float rounding of ~20 chained products on lengths <= 1.3 m; measured <= 6e-7);
/// fixed point (LieFixed = Fixed<28>, joint values rounded to Q28 and KDL fed the same rounded
/// values) 5e-8 (~13 LSB of 3.7e-9: model constants rounded to Q28 plus the chained products).
#include "kinematics_support.hpp"

#include <lieact/kinematics/chain.hpp>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

template <int N>
KDL::Chain kdl_chain(const RobotModelTable<N>& t) {
  KDL::Chain c;
  const auto& f = t.last_T_flange;
  const KDL::Frame flange(KDL::Rotation(f[0][0], f[0][1], f[0][2], f[1][0], f[1][1], f[1][2], f[2][0], f[2][1], f[2][2]),
                          KDL::Vector(f[0][3], f[1][3], f[2][3]));
  if (t.convention == DhConvention::Standard) {
    for (int i = 0; i < N; ++i) {
      KDL::Frame tip = KDL::Frame::DH(t.dh[i][0], t.dh[i][1], t.dh[i][2], t.dh[i][3]);
      if (i == N - 1) tip = tip * flange;
      c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), tip));
    }
  } else {
    // Craig: Rx(alpha) Tx(a) Rz(theta + q) Tz(d); KDL's joint sits at a segment's root, so the
    // Rx Tx part of row i+1 goes into segment i's tip.
    auto pre = [&](int i) { return KDL::Frame(KDL::Rotation::RotX(t.dh[i][1])) * KDL::Frame(KDL::Vector(t.dh[i][0], 0, 0)); };
    auto post = [&](int i) { return KDL::Frame(KDL::Rotation::RotZ(t.dh[i][3])) * KDL::Frame(KDL::Vector(0, 0, t.dh[i][2])); };
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), pre(0)));
    for (int i = 0; i < N; ++i)
      c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), i == N - 1 ? post(i) * flange : post(i) * pre(i + 1)));
  }
  return c;
}

Mat4<double> kdl_matrix(const KDL::Frame& f) {
  Mat4<double> m = Mat4<double>::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = f.M(r, c);
    m(r, 3) = f.p(r);
  }
  return m;
}

/// KDL's FK and Jacobian of a chain at q, the Jacobian (reference point at the tip, base
/// coordinates) in lieact's (w, v) row order (KDL stacks (v, w)).
template <int N>
class KdlArm {
 public:
  explicit KdlArm(const KDL::Chain& c) : chain_(c), fk_(chain_), js_(chain_), kq_(N), kj_(N) {}
  KdlArm(const KdlArm&) = delete;  // the solvers keep a reference to chain_
  KdlArm& operator=(const KdlArm&) = delete;

  unsigned joints() const { return chain_.getNrOfJoints(); }

  /// False if a KDL solver reports an error.
  bool at(const JointVector<double, N>& q, Mat4<double>& pose, Jacobian<double, N>& jac) {
    for (int i = 0; i < N; ++i) kq_(i) = q(i);
    KDL::Frame kf;
    if (fk_.JntToCart(kq_, kf) < 0 || js_.JntToJac(kq_, kj_) < 0) return false;
    pose = kdl_matrix(kf);
    for (int c = 0; c < N; ++c)
      for (int r = 0; r < 3; ++r) {
        jac(r, c) = kj_(r + 3, c);
        jac(r + 3, c) = kj_(r, c);
      }
    return true;
  }

 private:
  KDL::Chain chain_;
  KDL::ChainFkSolverPos_recursive fk_;
  KDL::ChainJntToJacSolver js_;
  KDL::JntArray kq_;
  KDL::Jacobian kj_;
};

/// A KDL frame from a lieact pose.
KDL::Frame kdl_frame(const SE3<double>& t) {
  KDL::Frame f;
  const Mat4<double> m = t.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) f.M(r, c) = m(r, c);
    f.p(r) = m(r, 3);
  }
  return f;
}

struct Errors {
  double fk_d = 0, jac_d = 0, fk_f = 0, jac_f = 0, fk_fx = 0, jac_fx = 0;
};

/// v = max(v, x), NaN propagating as the maximum.
void worst(double& v, double x) {
  if (!(x <= v)) v = x;
}

/// Prints the worst errors and checks them against the tolerances of the file comment.
void report(const Errors& e) {
  lieact::test::print_value("  max |FK - KDL| double", e.fk_d);
  lieact::test::print_value("  max |J_point - KDL| double", e.jac_d);
  lieact::test::print_value("  max |FK - KDL| float", e.fk_f);
  lieact::test::print_value("  max |J_point - KDL| float", e.jac_f);
  lieact::test::print_value("  max |FK - KDL| fixed Q28", e.fk_fx);
  lieact::test::print_value("  max |J_point - KDL| fixed Q28", e.jac_fx);
  LIEACT_CHECK_LE(e.fk_fx, 5e-8);
  LIEACT_CHECK_LE(e.jac_fx, 5e-8);
  LIEACT_CHECK_LE(e.fk_d, 1e-12);
  LIEACT_CHECK_LE(e.jac_d, 1e-12);
  LIEACT_CHECK_LE(e.fk_f, 5e-6);
  LIEACT_CHECK_LE(e.jac_f, 5e-6);
}

/// n seeded random configurations within the limits of md, rounded to Q28 first so the
/// fixed-point chain and KDL see the same joint values; measure(qq, q, kdl_pose, kdl_jacobian, e)
/// adds the errors at each.
template <int N, typename Measure>
Errors against_kdl(const RobotModel<double, N>& md, KdlArm<N>& kdl, Rng& rng, int n, const Measure& measure) {
  Errors e;
  for (int k = 0; k < n; ++k) {
    const JointVector<LieFixed, N> qq = random_q(md, rng).template cast<LieFixed>();
    const JointVector<double, N> q = qq.template cast<double>();
    Mat4<double> kt;
    Jacobian<double, N> ref;
    LIEACT_CHECK(kdl.at(q, kt, ref));
    measure(qq, q, kt, ref, e);
  }
  return e;
}

template <int N>
Errors compare(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<double, N> md = make_model<double, N>(table);
  const RobotModel<float, N> mf = make_model<float, N>(table);
  const RobotModel<LieFixed, N> mq = make_model<LieFixed, N>(table);
  KdlArm<N> kdl(kdl_chain(table));
  LIEACT_CHECK(kdl.joints() == static_cast<unsigned>(N));
  const Errors e = against_kdl(md, kdl, rng, cases(1000, 0), [&](const JointVector<LieFixed, N>& qq,
                                                                const JointVector<double, N>& q, const Mat4<double>& kt,
                                                                const Jacobian<double, N>& ref, Errors& w) {
    const double efk = max_abs(md.chain.forward(q).matrix() - kt);
    const double ej = max_abs(md.chain.point_jacobian(q) - ref);
    const JointVector<float, N> qf = q.template cast<float>();
    const double efkf = max_abs(mf.chain.forward(qf).matrix().template cast<double>() - kt);
    const double ejf = max_abs(mf.chain.point_jacobian(qf).template cast<double>() - ref);
    const double efkq = max_abs(mq.chain.forward(qq).matrix().template cast<double>() - kt);
    const double ejq = max_abs(mq.chain.point_jacobian(qq).template cast<double>() - ref);
    worst(w.fk_fx, efkq);
    worst(w.jac_fx, ejq);
    worst(w.fk_d, efk);
    worst(w.jac_d, ej);
    worst(w.fk_f, efkf);
    worst(w.jac_f, ejf);
  });
  lieact::test::print(table.name);
  report(e);
  return e;
}

}  // namespace

LIEACT_TEST(kdl_rv6s) { (void)compare(models::rv6s_table, 4101); }
LIEACT_TEST(kdl_rv6sl) { (void)compare(models::rv6sl_table, 4102); }
LIEACT_TEST(kdl_ur5) { (void)compare(models::ur5_table, 4103); }
LIEACT_TEST(kdl_panda) { (void)compare(models::panda_table, 4104); }

/// The tool frame: KDL with an extra fixed segment vs forward_tool / point_jacobian_tool.
LIEACT_TEST(kdl_tool_frame_ur5) {
  Rng rng = lieact::test::rng_for(4105);
  RobotModel<double, 6> m = models::ur5<double>();
  const SE3<double> flange_T_tool = SE3<double>::exp((Twist<double>() << 0.3, -0.2, 0.5, 0.01, 0.02, 0.15).finished());
  m.chain.set_flange_T_tool(flange_T_tool);
  KDL::Chain kc = kdl_chain(models::ur5_table);
  kc.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl_frame(flange_T_tool)));
  KdlArm<6> kdl(kc);
  double efk = 0, ej = 0;
  for (int k = 0; k < 200; ++k) {
    const JointVector<double, 6> q = random_q(m, rng);
    Mat4<double> kt;
    Jacobian<double, 6> ref;
    (void)kdl.at(q, kt, ref);
    const double a = max_abs(m.chain.forward_tool(q).matrix() - kt);
    const double b = max_abs(m.chain.point_jacobian_tool(q) - ref);
    if (a > efk) efk = a;
    if (b > ej) ej = b;
  }
  lieact::test::print_value("ur5 tool: max |FK - KDL|", efk);
  lieact::test::print_value("ur5 tool: max |J_point - KDL|", ej);
  LIEACT_CHECK_LE(efk, 1e-12);
  LIEACT_CHECK_LE(ej, 1e-12);
}

namespace {

/// forward_and_jacobian_tool of the shipped arms against KDL with the tool as an extra fixed
/// segment: the pose against KDL's FK, the spatial Jacobian turned into the tool point's
/// (columns (w, v + w x p_tool), p_tool from the returned pose) against ChainJntToJacSolver.
/// The tool and the joint values are rounded to Q28 first, so the three scalars and KDL see the
/// same numbers. Tolerances as the flange comparison above (double 1e-12, float 5e-6, Q28 5e-8).
template <typename S, int N>
Jacobian<double, N> tool_point_jacobian(const RobotModel<S, N>& m, const JointVector<S, N>& q, Mat4<double>& pose) {
  SE3<S> t;
  Jacobian<S, N> j;
  m.chain.forward_and_jacobian_tool(q, t, j);
  pose = t.matrix().template cast<double>();
  const Vec3<double> p = pose.template block<3, 1>(0, 3);
  Jacobian<double, N> jp = j.template cast<double>();
  for (int i = 0; i < N; ++i) {
    const Vec3<double> w = jp.template block<3, 1>(0, i);
    jp.template block<3, 1>(3, i) += cross(w, p);
  }
  return jp;
}

template <int N>
void compare_tool(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  RobotModel<double, N> md = make_model<double, N>(table);
  RobotModel<float, N> mf = make_model<float, N>(table);
  RobotModel<LieFixed, N> mq = make_model<LieFixed, N>(table);
  const SE3<double> tool0 = SE3<double>::exp((Twist<double>() << 0.3, -0.2, 0.5, 0.01, 0.02, 0.15).finished());
  const SE3<LieFixed> tool_fx = SE3<LieFixed>::from_rotation_translation_unchecked(tool0.rotation_matrix().cast<LieFixed>(),
                                                                                 tool0.translation().cast<LieFixed>());
  const SE3<double> tool = SE3<double>::from_rotation_translation_unchecked(tool_fx.rotation_matrix().cast<double>(),
                                                                            tool_fx.translation().cast<double>());
  md.chain.set_flange_T_tool(tool);
  mf.chain.set_flange_T_tool(SE3<float>::from_rotation_translation_unchecked(tool.rotation_matrix().cast<float>(),
                                                                             tool.translation().cast<float>()));
  mq.chain.set_flange_T_tool(tool_fx);
  KDL::Chain kc = kdl_chain(table);
  kc.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), kdl_frame(tool)));
  KdlArm<N> kdl(kc);
  const Errors e = against_kdl(md, kdl, rng, cases(300, 0), [&](const JointVector<LieFixed, N>& qq,
                                                               const JointVector<double, N>& q, const Mat4<double>& kp,
                                                               const Jacobian<double, N>& ref, Errors& w) {
    Mat4<double> pd, pf, pq;
    const Jacobian<double, N> jd = tool_point_jacobian(md, q, pd);
    const Jacobian<double, N> jf = tool_point_jacobian(mf, JointVector<float, N>(q.template cast<float>()), pf);
    const Jacobian<double, N> jq = tool_point_jacobian(mq, qq, pq);
    worst(w.fk_d, max_abs(pd - kp));
    worst(w.jac_d, max_abs(jd - ref));
    worst(w.fk_f, max_abs(pf - kp));
    worst(w.jac_f, max_abs(jf - ref));
    worst(w.fk_fx, max_abs(pq - kp));
    worst(w.jac_fx, max_abs(jq - ref));
  });
  lieact::test::print(table.name);
  lieact::test::print("  forward_and_jacobian_tool, tool point:");
  report(e);
}

}  // namespace

LIEACT_TEST(kdl_forward_and_jacobian_tool) {
  compare_tool(models::rv6s_table, 4106);
  compare_tool(models::rv6sl_table, 4107);
  compare_tool(models::ur5_table, 4108);
  compare_tool(models::panda_table, 4109);
}
