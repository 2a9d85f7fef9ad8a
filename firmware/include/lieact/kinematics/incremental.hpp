#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/chain.hpp>
#include <lieact/lie/se3.hpp>

#include <array>

/// Incremental forward kinematics (thesis eq. 2.58-2.65): keep the current joint screws
/// xi_j = (z_j, o_j x z_j) (unit axis z_j through the point o_j, eq. 2.65) and the flange pose,
/// and move them by the joint increments of each cycle:
///   E_j = exp(dq_j xi_j): R_j = I + sin(dq_j) Z + (1 - cos(dq_j)) Z^2, t_j = o_j - R_j o_j
///   (z_j, o_j)' = P_{j-1} (z_j, o_j),  P_{j-1} = E_1 ... E_{j-1}   (eq. 2.64, running product,
///                                                                  screws of the previous cycle)
///   base_T_flange' = E_1 ... E_N base_T_flange                     (eq. 2.59)
/// E_j is rebuilt from the re-normalised unit axis every cycle, so it is rigid to rounding and
/// errors only add up (a random walk, ~eps sqrt(cycles)); propagating whole joint frames
/// instead (E = B Rz B^T) feeds their non-orthogonality back and grows exponentially. The
/// flange rotation is projected back onto SO(3) every `renormalise_every` cycles, and every
/// `rederive_every` cycles (0 = never) everything is re-derived from absolute FK at the
/// accumulated q. Fixed<28>: the joint increments dq_j are small (|dq| < 8 rad per cycle), the
/// accumulated q is kept for reset() (wrap it into (-pi, pi] before it leaves +-8 if a joint turns
/// endlessly); the re-projection is the Newton-Schulz step SE3::reorthonormalized.

namespace lieact {

template <typename S, int N>
class IncrementalFk {
 public:
  IncrementalFk(const Chain<S, N>& chain, const JointVector<S, N>& q0, int renormalise_every = 64,
                int rederive_every = 0) noexcept
      : chain_(&chain), renormalise_every_(renormalise_every), rederive_every_(rederive_every) {
    reset(q0);
  }

  /// Re-derives everything from absolute FK at q.
  void reset(const JointVector<S, N>& q) noexcept {
    q_ = q;
    std::array<SE3<S>, detail::ix(N)> frames;
    chain_->joint_frames(q_, frames);
    for (int j = 0; j < N; ++j) {
      axis_[detail::ix(j)] = frames[detail::ix(j)].rotation_matrix().col(2);
      point_[detail::ix(j)] = frames[detail::ix(j)].translation();
    }
    base_T_flange_ = chain_->forward(q_);
    cycles_ = 0;
  }

  /// One cycle with joint increments dq (preconditions: finite).
  void step(const JointVector<S, N>& dq) noexcept {
    using T = ScalarTraits<S>;
    q_ += dq;
    Mat3<S> pr = Mat3<S>::Identity();  // P = E_1 ... E_{j-1}
    Vec3<S> pt = Vec3<S>::Zero();
    for (int j = 0; j < N; ++j) {
      Vec3<S> z = pr * axis_[detail::ix(j)];
      z /= T::sqrt(z.squaredNorm());
      const Vec3<S> o = pr * point_[detail::ix(j)] + pt;
      axis_[detail::ix(j)] = z;
      point_[detail::ix(j)] = o;
      S s, c;
      T::sincos(dq(j), s, c);
      const Mat3<S> zh = hat(z);
      const Mat3<S> re = Mat3<S>::Identity() + s * zh + (S(1) - c) * (zh * zh);
      const Vec3<S> te = o - re * o;
      // P <- P E_j (E_j already in base coordinates of the updated screw: P E_j = E_j' P with
      // E_j' about the moved axis; composing on the left keeps the product in base frame).
      pt = re * pt + te;
      pr = Mat3<S>(re * pr);
    }
    base_T_flange_ = SE3<S>::from_rotation_translation_unchecked(Mat3<S>(pr * base_T_flange_.rotation_matrix()),
                                                                 Vec3<S>(pr * base_T_flange_.translation() + pt));
    ++cycles_;
    if (rederive_every_ > 0 && cycles_ % rederive_every_ == 0) {
      reset(q_);
    } else if (renormalise_every_ > 0 && cycles_ % renormalise_every_ == 0) {
      // Bounded scalars: one Newton-Schulz step (SE3::reorthonormalized, no Jacobi sweeps).
      if constexpr (ScalarTraits<S>::bounded) base_T_flange_ = base_T_flange_.reorthonormalized();
      else base_T_flange_ = base_T_flange_.normalized();
    }
  }

  const JointVector<S, N>& q() const noexcept { return q_; }
  const SE3<S>& base_T_flange() const noexcept { return base_T_flange_; }
  /// Spatial Jacobian from the current joint screws (eq. 2.65, 2.76).
  Jacobian<S, N> spatial_jacobian() const noexcept {
    Jacobian<S, N> j;
    for (int i = 0; i < N; ++i) {
      j.template block<3, 1>(0, i) = axis_[detail::ix(i)];
      j.template block<3, 1>(3, i) = cross(point_[detail::ix(i)], axis_[detail::ix(i)]);
    }
    return j;
  }

 private:
  const Chain<S, N>* chain_;
  int renormalise_every_;
  int rederive_every_;
  long cycles_ = 0;
  JointVector<S, N> q_;
  std::array<Vec3<S>, detail::ix(N)> axis_;
  std::array<Vec3<S>, detail::ix(N)> point_;
  SE3<S> base_T_flange_;
};

}  // namespace lieact
