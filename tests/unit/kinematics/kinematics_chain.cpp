/// Chain properties on every platform: Jacobians against central finite differences of FK
/// (spatial, body, point, tool), DH construction against the closed-form DH product, the tool
/// frame, the checked constructors, and float against double.
#include "kinematics_support.hpp"

#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/dh.hpp>

using namespace lieact;
using namespace lieact::kin_test;

namespace {

/// Central differences with step h: spatial columns log(T(q + h e_i) T(q)^-1) (and the
/// mirrored step), body columns log(T(q)^-1 T(q + h e_i)), point columns from positions.
template <int N>
void check_fd(const RobotModel<double, N>& m, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const double h = 1e-5;
  double es = 0, eb = 0, ep = 0, et = 0;
  double ets = 0, etf = 0, etp = 0, etpf = 0;  // forward_and_jacobian_tool: J, J float, pose, pose float
  Chain<double, N> chain = m.chain;
  const SE3<double> flange_T_tool = SE3<double>::exp((Twist<double>() << -0.2, 0.1, 0.3, 0.02, -0.01, 0.12).finished());
  chain.set_flange_T_tool(flange_T_tool);
  const Chain<float, N> chain_f = chain.template cast<float>();
  const int n = cases(200, 10);
  for (int k = 0; k < n; ++k) {
    const JointVector<double, N> q = random_q(m, rng);
    const SE3<double> t = chain.forward(q);
    const SE3<double> tt = chain.forward_tool(q);
    const Jacobian<double, N> js = chain.spatial_jacobian(q);
    const Jacobian<double, N> jb = chain.body_jacobian(q);
    const Jacobian<double, N> jp = chain.point_jacobian_tool(q);
    const Jacobian<double, N> jbt = chain.body_jacobian_tool(q);
    SE3<double> tt_j;
    Jacobian<double, N> jt;
    chain.forward_and_jacobian_tool(q, tt_j, jt);
    SE3<float> tt_jf;
    Jacobian<float, N> jtf;
    chain_f.forward_and_jacobian_tool(q.template cast<float>(), tt_jf, jtf);
    etp = std::max(etp, max_abs(tt_j.matrix() - tt.matrix()));
    etpf = std::max(etpf, max_abs(tt_jf.matrix().template cast<double>() - tt.matrix()));
    for (int i = 0; i < N; ++i) {
      JointVector<double, N> qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const SE3<double> tp = chain.forward(qp), tm = chain.forward(qm);
      const Twist<double> fs = ((tp * t.inverse()).log() - (tm * t.inverse()).log()) / (2 * h);
      const Twist<double> fb = ((t.inverse() * tp).log() - (t.inverse() * tm).log()) / (2 * h);
      const SE3<double> ttp = chain.forward_tool(qp), ttm = chain.forward_tool(qm);
      Twist<double> fp;
      fp.head<3>() = fs.head<3>();
      fp.tail<3>() = (ttp.translation() - ttm.translation()) / (2 * h);
      const Twist<double> fbt = ((tt.inverse() * ttp).log() - (tt.inverse() * ttm).log()) / (2 * h);
      // Spatial twist of the tool frame: log(T_tool(q + h e_i) T_tool(q)^-1) / h, centred.
      const Twist<double> fst = ((ttp * tt.inverse()).log() - (ttm * tt.inverse()).log()) / (2 * h);
      ets = std::max(ets, max_abs(Twist<double>(jt.col(i)) - fst));
      etf = std::max(etf, max_abs(Twist<double>(jtf.col(i).template cast<double>()) - fst));
      es = std::max(es, max_abs(Twist<double>(js.col(i)) - fs));
      eb = std::max(eb, max_abs(Twist<double>(jb.col(i)) - fb));
      ep = std::max(ep, max_abs(Twist<double>(jp.col(i)) - fp));
      et = std::max(et, max_abs(Twist<double>(jbt.col(i)) - fbt));
    }
  }
  lieact::test::print(m.name);
  lieact::test::print_value("  max |J_spatial - FD|", es);
  lieact::test::print_value("  max |J_body - FD|", eb);
  lieact::test::print_value("  max |J_point(tool) - FD|", ep);
  lieact::test::print_value("  max |J_body(tool) - FD|", et);
  lieact::test::print_value("  forward_and_jacobian_tool: max |J - FD(forward_tool)|", ets);
  lieact::test::print_value("  forward_and_jacobian_tool: max |J float - FD(forward_tool)|", etf);
  lieact::test::print_value("  forward_and_jacobian_tool: max |pose - forward_tool|", etp);
  lieact::test::print_value("  forward_and_jacobian_tool: max |pose float - forward_tool|", etpf);
  // FD error: O(h^2 |d3T|) ~ 1e-10 plus rounding eps / h ~ 2e-11.
  LIEACT_CHECK_LE(es, 1e-8);
  LIEACT_CHECK_LE(eb, 1e-8);
  LIEACT_CHECK_LE(ep, 1e-8);
  LIEACT_CHECK_LE(et, 1e-8);
  LIEACT_CHECK_LE(ets, 1e-8);
  LIEACT_CHECK_LE(etp, 0.0);  // the same products as forward_tool
  // float: rounding of ~20 chained products and of q (as the float comparisons below).
  LIEACT_CHECK_LE(etf, 2e-5);
  LIEACT_CHECK_LE(etpf, 2e-5);
}

/// FK against the plain DH product (closed form per row) and float against double.
template <int N>
void check_dh_and_float(const RobotModelTable<N>& table, std::uint64_t salt) {
  Rng rng = lieact::test::rng_for(salt);
  const RobotModel<double, N> md = make_model<double, N>(table);
  const RobotModel<float, N> mf = make_model<float, N>(table);
  std::array<DhRow<double>, N> rows;
  for (int i = 0; i < N; ++i) rows[detail::ix(i)] = DhRow<double>{table.dh[i][0], table.dh[i][1], table.dh[i][2], table.dh[i][3]};
  Mat3<double> fr;
  Vec3<double> ft;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) fr(a, b) = table.last_T_flange[a][b];
    ft(a) = table.last_T_flange[a][3];
  }
  const SE3<double> flange = SE3<double>::from_rotation_translation_unchecked(fr, ft);
  double e_dh = 0, e_f = 0, e_jf = 0;
  const int n = cases(300, 20);
  for (int k = 0; k < n; ++k) {
    const JointVector<double, N> q = random_q(md, rng);
    SE3<double> t;
    for (int i = 0; i < N; ++i) t = t * dh_transform(rows[detail::ix(i)], table.convention, q(i));
    t = t * flange;
    const SE3<double> c = md.chain.forward(q);
    e_dh = std::max(e_dh, max_abs(c.matrix() - t.matrix()));
    const JointVector<float, N> qf = q.template cast<float>();
    e_f = std::max(e_f, max_abs(mf.chain.forward(qf).matrix().template cast<double>() - md.chain.forward(qf.template cast<double>()).matrix()));
    e_jf = std::max(e_jf, max_abs(mf.chain.spatial_jacobian(qf).template cast<double>() -
                                  md.chain.spatial_jacobian(qf.template cast<double>())));
  }
  lieact::test::print(table.name);
  lieact::test::print_value("  max |FK - DH product| double", e_dh);
  lieact::test::print_value("  max |FK float - FK double|", e_f);
  lieact::test::print_value("  max |J_spatial float - double|", e_jf);
  LIEACT_CHECK_LE(e_dh, 1e-13);
  LIEACT_CHECK_LE(e_f, 2e-5);
  LIEACT_CHECK_LE(e_jf, 2e-5);
}

}  // namespace

LIEACT_TEST(chain_jacobians_vs_finite_differences) {
  check_fd(models::rv6s<double>(), 4201);
  check_fd(models::rv6sl<double>(), 4202);
  check_fd(models::ur5<double>(), 4203);
  check_fd(models::panda<double>(), 4204);
}

LIEACT_TEST(chain_fk_vs_dh_product_and_float) {
  check_dh_and_float(models::rv6s_table, 4211);
  check_dh_and_float(models::rv6sl_table, 4212);
  check_dh_and_float(models::ur5_table, 4213);
  check_dh_and_float(models::panda_table, 4214);
}

/// Published reference poses: RV-6S at q = 0 has the flange at (-0.015, 0, 1.030) m, at
/// q = (0, 0, 90, 0, 0, 0) deg at (0.485, 0, 0.730) m with R = Ry(+90 deg) (CTU test_fk0).
LIEACT_TEST(chain_rv6s_reference_poses) {
  const RobotModel<double, 6> m = models::rv6s<double>();
  const SE3<double> t0 = m.chain.forward(JointVector<double, 6>::Zero());
  LIEACT_CHECK_NEAR(t0.translation()(0), -0.015, 1e-12);
  LIEACT_CHECK_NEAR(t0.translation()(1), 0.0, 1e-12);
  LIEACT_CHECK_NEAR(t0.translation()(2), 1.030, 1e-12);
  JointVector<double, 6> q = JointVector<double, 6>::Zero();
  q(2) = 0.5 * 3.141592653589793;
  const SE3<double> t1 = m.chain.forward(q);
  LIEACT_CHECK_NEAR(t1.translation()(0), 0.485, 1e-12);
  LIEACT_CHECK_NEAR(t1.translation()(2), 0.730, 1e-12);
  Mat3<double> ry;
  ry << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  LIEACT_CHECK_LE(max_abs(t1.rotation_matrix() - ry), 1e-12);
}

/// The spatial Jacobian's columns are the current joint screws (eq. 2.65): unit axis w and
/// v = o x w, so w . v = 0 (pure rotations) and the frames of joint_frames agree with them.
LIEACT_TEST(chain_screws_are_revolute) {
  Rng rng = lieact::test::rng_for(4221);
  const RobotModel<double, 7> m = models::panda<double>();
  std::array<SE3<double>, 7> frames;
  for (int k = 0; k < cases(100, 5); ++k) {
    const JointVector<double, 7> q = random_q(m, rng);
    const Jacobian<double, 7> j = m.chain.spatial_jacobian(q);
    m.chain.joint_frames(q, frames);
    for (int i = 0; i < 7; ++i) {
      const Vec3<double> w = j.block<3, 1>(0, i);
      const Vec3<double> v = j.block<3, 1>(3, i);
      LIEACT_CHECK_NEAR(w.norm(), 1.0, 1e-14);
      LIEACT_CHECK_NEAR(w.dot(v), 0.0, 1e-14);
      const SE3<double>& f = frames[detail::ix(i)];
      LIEACT_CHECK_LE(max_abs(Vec3<double>(f.rotation_matrix().col(2)) - w), 1e-14);
      LIEACT_CHECK_LE(max_abs(cross(f.translation(), w) - v), 1e-14);
    }
  }
}

LIEACT_TEST(chain_checked_construction_reports_reasons) {
  using C = Chain<double, 2>;
  C::Axes w{Vec3<double>(0, 0, 1), Vec3<double>(0, 1, 0)};
  C::Axes p{Vec3<double>(0, 0, 0), Vec3<double>(0, 0, 0.3)};
  const SE3<double> home(SO3<double>(), Vec3<double>(0, 0, 0.6));
  LIEACT_CHECK(C::from_axes_points_checked(w, p, home, 1e-9).ok());
  C::Axes bad = w;
  bad[1] = Vec3<double>(0, 0, 0);
  LIEACT_CHECK(C::from_axes_points_checked(bad, p, home, 1e-9).error == KinError::ZeroAxis);
  bad[1] = Vec3<double>(0, 1.1, 0);
  LIEACT_CHECK(C::from_axes_points_checked(bad, p, home, 1e-9).error == KinError::NotUnitAxis);
  bad[1] = Vec3<double>(0, __builtin_nan(""), 0);
  LIEACT_CHECK(C::from_axes_points_checked(bad, p, home, 1e-9).error == KinError::NonFinite);
  C::Axes badp = p;
  badp[0](2) = __builtin_inf();
  LIEACT_CHECK(C::from_axes_points_checked(w, badp, home, 1e-9).error == KinError::NonFinite);
  Mat3<double> sheared = Mat3<double>::Identity();
  sheared(0, 1) = 0.1;
  const SE3<double> bad_home = SE3<double>::from_rotation_translation_unchecked(sheared, Vec3<double>::Zero());
  LIEACT_CHECK(C::from_axes_points_checked(w, p, bad_home, 1e-9).error == KinError::NotRigid);
  LIEACT_CHECK(C::from_axes_points_checked(w, p, home, -1.0).error == KinError::BadArgument);
  // Non-finite joints: the checked FK names them and returns the identity, never NaN.
  const C c = C::from_axes_points(w, p, home);
  Eigen::Matrix<double, 2, 1> q(0.1, __builtin_nan(""));
  const Result<SE3<double>, KinError> r = c.forward_checked(q);
  LIEACT_CHECK(r.error == KinError::NonFinite);
  LIEACT_CHECK_LE(max_abs(r.value.matrix() - Mat4<double>::Identity()), 0.0);
  std::array<DhRow<double>, 2> rows{DhRow<double>{0.1, 0.0, 0.2, 0.0}, DhRow<double>{0.0, __builtin_nan(""), 0.0, 0.0}};
  const Result<Chain<double, 2>, KinError> dh = chain_from_dh_checked<double, 2>(rows, DhConvention::Standard, SE3<double>(), 1e-9);
  LIEACT_CHECK(dh.error == KinError::NonFinite);
}
