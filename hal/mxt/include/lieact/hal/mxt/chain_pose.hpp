#pragma once
// The kinematics MXT's XYZ data need, from a lieact Chain: the tool pose of joint values as
// x, y, z (mm) and A, B, C (rad) (the XYZ feedback of a controller and the XYZ moves of
// MxtArm's CommandMode::Pose) and, for the controller side, the joints of such a pose next to
// a seed (an XYZ move). Allocation-free; the callbacks' signatures are ControllerConfig's
// pose / joints and MxtArmConfig's pose.
#include <Eigen/Core>
#include <Eigen/Dense>
#include <cstdint>
#include <lieact/hal/mxt/binary32.hpp>
#include <lieact/hal/mxt/controller_model.hpp>
#include <lieact/hal/mxt/wire_scalar.hpp>
#include <lieact/kinematics/chain.hpp>
#include <lieact/lie/se3.hpp>

namespace lieact::hal::mxt {

template <typename S, int N>
struct ChainPose {
  static_assert(N >= 1 && N <= kAxes);
  using Vector = Eigen::Matrix<S, N, 1>;

  /// x, y, z (mm), A, B, C (rad) of the tool frame at joint values q[0..N).
  static void pose(const float* q, float* out, const void* ctx) noexcept {
    const Chain<S, N>& chain = *static_cast<const Chain<S, N>*>(ctx);
    Vector v;
    for (int i = 0; i < N; ++i) v(i) = static_cast<S>(q[i]);
    xyz_abc(chain.forward_tool(v), out);
  }

  /// The same as binary32 words, in integers (fixed-point S, the Cortex-M3: MxtArmConfig's
  /// pose there): x, y, z (mm) the nearest binary32 of the Q metres times 1000 (exact product),
  /// A, B, C the nearest binary32 of the Q angles (abc_of in fixed point).
  static void pose_words(const S* q, std::uint32_t* out, const void* ctx) noexcept {
    const Chain<S, N>& chain = *static_cast<const Chain<S, N>*>(ctx);
    Vector v;
    for (int i = 0; i < N; ++i) v(i) = q[i];
    const SE3<S> t = chain.forward_tool(v);
    S r[9], abc[3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r[3 * i + j] = t.rotation_matrix()(i, j);
    abc_of(r, abc);
    for (int i = 0; i < 3; ++i) {
      out[i] = binary32::from_scaled(static_cast<std::int64_t>(t.translation()(i).raw()) * 1000, -S::kFracBits);
      out[3 + i] = WireScalar<S>::word(abc[i]);
    }
  }

  static void xyz_abc(const SE3<S>& t, float* out) noexcept {
    S r[9], p[3];
    for (int i = 0; i < 3; ++i) {
      p[i] = t.translation()(i);
      for (int j = 0; j < 3; ++j) r[3 * i + j] = t.rotation_matrix()(i, j);
    }
    xyz_abc_of(r, p, out);
  }

  /// Joint values whose tool pose is `pose`, by Gauss-Newton steps on the spatial Jacobian
  /// from `seed` (damped least squares, damping kDamping^2): converged when the remaining
  /// twist is below kTolerance (rad, m) within kIterations steps; false otherwise (no
  /// solution next to the seed: unreachable, or across a singularity). An XYZ move of one
  /// controller cycle is a small step from the commanded joints, so two or three steps do.
  static bool joints(const float* pose, const float* seed, float* q_out, const void* ctx) noexcept {
    const Chain<S, N>& chain = *static_cast<const Chain<S, N>*>(ctx);
    S rm[9], tm[3];
    rotation_translation_of(pose, rm, tm);
    Mat3<S> r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = rm[3 * i + j];
    const SE3<S> target = SE3<S>::from_rotation_translation_unchecked(r, Vec3<S>(tm[0], tm[1], tm[2]));
    Vector q;
    for (int i = 0; i < N; ++i) q(i) = static_cast<S>(seed[i]);
    for (int k = 0; k < kIterations; ++k) {
      const Twist<S> e = (target * chain.forward_tool(q).inverse()).log();
      if (e.template head<3>().norm() < kTolerance && e.template tail<3>().norm() < kTolerance) {
        for (int i = 0; i < N; ++i) q_out[i] = static_cast<float>(q(i));
        return true;
      }
      const Eigen::Matrix<S, 6, N> j = chain.spatial_jacobian(q);
      const Eigen::Matrix<S, 6, 6> jjt = j * j.transpose() + Eigen::Matrix<S, 6, 6>::Identity() * (kDamping * kDamping);
      q += j.transpose() * jjt.ldlt().solve(e);
    }
    return false;
  }

  static constexpr int kIterations = 8;
  static constexpr S kTolerance = S(1e-6);
  static constexpr S kDamping = S(1e-6);
};

}  // namespace lieact::hal::mxt
