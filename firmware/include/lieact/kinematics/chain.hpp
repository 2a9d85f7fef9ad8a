#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/detail/bounded_chain.hpp>
#include <lieact/kinematics/error.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/types.hpp>

#include <array>
#include <cstddef>

/// Serial chains of revolute joints by the product of exponentials (thesis eq. 2.57-2.65).
///
/// The chain is given by unit joint axes w_i and points q_i on them, in the base frame at the
/// zero configuration, and the flange pose `home` = base_T_flange(0). Its spatial joint screws
/// are xi_i = (w_i, q_i x w_i) in (w, v) order, and
///   base_T_flange(q) = exp(q_1 xi_1) ... exp(q_N xi_N) home                     (eq. 2.57).
/// Internally every joint gets a frame F_i (origin q_i, z axis w_i), so that
/// exp(t xi_i) = F_i Rz(t) F_i^-1 and the product collapses to
///   base_T_flange(q) = A_1 Rz(q_1) A_2 Rz(q_2) ... A_N Rz(q_N) A_{N+1},
/// A_1 = F_1, A_i = F_{i-1}^-1 F_i, A_{N+1} = F_N^-1 home: one rigid product and one
/// rotation about z per joint, no general SE(3) exponential. The frame of joint i at q,
/// B_i = A_1 Rz(q_1) ... A_i, gives its current spatial screw (eq. 2.65):
///   w_i(q) = B_i e_z,  xi_i(q) = (w_i(q), o_i(q) x w_i(q)),  o_i(q) = origin of B_i.
///
/// Jacobians (all 6 x N, rows in (w, v) order, eq. 2.76-2.77, corrected):
/// - spatial: columns xi_i(q); (w, v) with v the velocity of the point at the base origin.
/// - body (of the flange or the tool): Ad(base_T_frame^-1) J_spatial, in that frame.
/// - point: angular velocity and the linear velocity of a frame's origin p, both in base
///   coordinates, columns (w_i, w_i x (p - o_i)) (KDL's reference point and frame, but in
///   lieact's (w, v) order; KDL stacks (v, w)).
///
/// Preconditions of the unchecked constructor: finite inputs, unit axes (they are normalised
/// anyway), `home` a rigid transform. `from_axes_points_checked` reports violations.

namespace lieact {

namespace detail {

/// A rotation whose third column is the unit vector z (x chosen from the basis axis least
/// aligned with z, so the construction is deterministic and well conditioned).
template <typename S>
Mat3<S> frame_with_z(const Vec3<S>& z) noexcept {
  using T = ScalarTraits<S>;
  int k = 0;
  if (T::abs(z(1)) < T::abs(z(k))) k = 1;
  if (T::abs(z(2)) < T::abs(z(k))) k = 2;
  Vec3<S> e = Vec3<S>::Zero();
  e(k) = S(1);
  Vec3<S> x = e - z.dot(e) * z;
  x /= T::sqrt(x.squaredNorm());
  const Vec3<S> y = cross(z, x);
  Mat3<S> r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

/// r <- r Rz(t) given s = sin t, c = cos t: only the first two columns change (bounded
/// scalars: detail/bounded_chain.hpp).
template <typename S>
void rotate_z_right(Mat3<S>& r, S s, S c) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    rotate_z_right_bounded(r, s, c);
  } else {
    for (int k = 0; k < 3; ++k) {
      const S x = r(k, 0);
      const S y = r(k, 1);
      r(k, 0) = c * x + s * y;
      r(k, 1) = c * y - s * x;
    }
  }
}

}  // namespace detail

template <typename S, int N>
class Chain {
  static_assert(N >= 1 && N <= 16, "Chain<S, N>: 1 <= N <= 16 revolute joints");

 public:
  using Scalar = S;
  static constexpr int Joints = N;
  using JointVec = JointVector<S, N>;
  using Jac = Jacobian<S, N>;
  using Axes = std::array<Vec3<S>, detail::ix(N)>;

  Chain() noexcept = default;

  /// Unit axes w, points q on them (base frame, zero configuration), home = base_T_flange(0).
  static Chain from_axes_points(const Axes& w, const Axes& q, const SE3<S>& home) noexcept;
  /// ZeroAxis if |w_i| <= tol, NotUnitAxis if ||w_i| - 1| > tol, NonFinite, NotRigid if
  /// max |R^T R - I| > tol or det R <= 0 for home, BadArgument if tol is not in [0, 0.5).
  /// On error the value is an empty chain (all axes z through the origin, home identity).
  static Result<Chain, KinError> from_axes_points_checked(const Axes& w, const Axes& q,
                                                    const SE3<S>& home, S tol) noexcept;

  /// base_T_flange(q) (eq. 2.57). Non-finite q propagate (forward_checked reports them).
  SE3<S> forward(const JointVec& q) const noexcept {
    SE3<S> t;
    sweep(q, &t, nullptr, nullptr);
    return t;
  }
  /// base_T_tool(q) = base_T_flange(q) flange_T_tool.
  SE3<S> forward_tool(const JointVec& q) const noexcept { return forward(q) * flange_T_tool_; }
  /// NonFinite (value: identity) if any q_i is NaN or infinite. Bounded scalars (Fixed):
  /// OutOfRange (value: identity) if a joint frame origin or the flange position reaches
  /// kTranslationEnvelope (the base frame too far from the robot: a translation would saturate).
  Result<SE3<S>, KinError> forward_checked(const JointVec& q) const noexcept {
    if (!detail::all_finite(q)) return {SE3<S>(), KinError::NonFinite};
    if constexpr (ScalarTraits<S>::bounded) return detail::forward_checked_bounded(*this, q);
    else return {forward(q), KinError::None};
  }

  /// Columns = current spatial joint screws xi_i(q) (eq. 2.76-2.77, corrected). The same
  /// for flange and tool: a spatial twist does not depend on the frame that moves.
  Jac spatial_jacobian(const JointVec& q) const noexcept {
    Jac j;
    sweep(q, nullptr, &j, nullptr);
    return j;
  }
  /// base_T_flange(q) and the spatial Jacobian from one pass (what a control cycle needs).
  void forward_and_jacobian(const JointVec& q, SE3<S>& base_T_flange, Jac& j_spatial) const noexcept {
    sweep(q, &base_T_flange, &j_spatial, nullptr);
  }
  /// base_T_tool(q) = base_T_flange(q) flange_T_tool and the spatial Jacobian from one pass:
  /// the tool-frame counterpart of forward_and_jacobian, with the same conventions (rows in
  /// (w, v) order, base coordinates, v the velocity of the point at the base origin). The
  /// Jacobian is the flange one: a spatial twist does not depend on the frame that moves
  /// (x = J dq gives base_T_tool' = exp(x) base_T_tool as well as base_T_flange' = exp(x)
  /// base_T_flange). The tool point's velocity is v + w x p_tool (point_jacobian_tool).
  void forward_and_jacobian_tool(const JointVec& q, SE3<S>& base_T_tool, Jac& j_spatial) const noexcept {
    SE3<S> base_T_flange;
    sweep(q, &base_T_flange, &j_spatial, nullptr);
    base_T_tool = base_T_flange * flange_T_tool_;
  }

  /// Body Jacobian of the flange: Ad(base_T_flange^-1) J_spatial (twists in flange frame).
  Jac body_jacobian(const JointVec& q) const noexcept { return body_of(q, SE3<S>()); }
  /// Body Jacobian of the tool frame.
  Jac body_jacobian_tool(const JointVec& q) const noexcept { return body_of(q, flange_T_tool_); }
  /// (w, linear velocity of the flange origin), both in base coordinates.
  Jac point_jacobian(const JointVec& q) const noexcept { return point_of(q, SE3<S>()); }
  /// (w, linear velocity of the tool origin), both in base coordinates.
  Jac point_jacobian_tool(const JointVec& q) const noexcept { return point_of(q, flange_T_tool_); }

  /// Frames B_i(q) of the joints (origin on axis i, z along it), base coordinates.
  void joint_frames(const JointVec& q, std::array<SE3<S>, detail::ix(N)>& base_T_joint) const noexcept {
    sweep(q, nullptr, nullptr, &base_T_joint);
  }

  void set_flange_T_tool(const SE3<S>& flange_T_tool) noexcept { flange_T_tool_ = flange_T_tool; }
  const SE3<S>& flange_T_tool() const noexcept { return flange_T_tool_; }
  /// base_T_flange at the zero configuration.
  const SE3<S>& home() const noexcept { return home_; }
  /// Spatial screw of joint i at the zero configuration.
  const Twist<S>& screw(int i) const noexcept { return screw0_[detail::ix(i)]; }
  /// A_i of the factorised product (i = 0..N), for incremental kinematics.
  const SE3<S>& link(int i) const noexcept { return link_[detail::ix(i)]; }

  template <typename T>
  Chain<T, N> cast() const noexcept {
    typename Chain<T, N>::Axes w, q;
    for (int i = 0; i < N; ++i) {
      const Twist<S>& x = screw0_[detail::ix(i)];
      const Vec3<S> wi = x.template head<3>();
      const Vec3<S> vi = x.template tail<3>();
      w[detail::ix(i)] = wi.template cast<T>();
      q[detail::ix(i)] = cross(wi, vi).template cast<T>();  // foot of the axis: w x (o x w)
    }
    Chain<T, N> c = Chain<T, N>::from_axes_points(w, q, home_.template cast<T>());
    c.set_flange_T_tool(flange_T_tool_.template cast<T>());
    return c;
  }

 private:
  /// One pass over the factorised product; fills what is asked for (null = not wanted).
  void sweep(const JointVec& q, SE3<S>* pose, Jac* j, std::array<SE3<S>, detail::ix(N)>* frames) const noexcept;
  Jac body_of(const JointVec& q, const SE3<S>& flange_T_frame) const noexcept;
  Jac point_of(const JointVec& q, const SE3<S>& flange_T_frame) const noexcept;

  std::array<SE3<S>, detail::ix(N + 1)> link_{};
  std::array<Twist<S>, detail::ix(N)> screw0_{};
  SE3<S> home_{};
  SE3<S> flange_T_tool_{};
};

template <typename S, int N>
Chain<S, N> Chain<S, N>::from_axes_points(const Axes& w, const Axes& q, const SE3<S>& home) noexcept {
  using T = ScalarTraits<S>;
  Chain c;
  c.home_ = home;
  SE3<S> prev_inv;  // F_{i-1}^-1, identity for i = 0
  for (int i = 0; i < N; ++i) {
    const Vec3<S> wi = w[detail::ix(i)] / T::sqrt(w[detail::ix(i)].squaredNorm());
    const SE3<S> f(SO3<S>::from_matrix_unchecked(detail::frame_with_z(wi)), q[detail::ix(i)]);
    c.link_[detail::ix(i)] = prev_inv * f;
    prev_inv = f.inverse();
    Twist<S> x;
    x.template head<3>() = wi;
    x.template tail<3>() = cross(q[detail::ix(i)], wi);
    c.screw0_[detail::ix(i)] = x;
  }
  c.link_[detail::ix(N)] = prev_inv * home;
  return c;
}

template <typename S, int N>
Result<Chain<S, N>, KinError> Chain<S, N>::from_axes_points_checked(const Axes& w, const Axes& q,
                                                              const SE3<S>& home, S tol) noexcept {
  using T = ScalarTraits<S>;
  if (!(tol >= S(0) && tol < S(0.5))) return {Chain(), KinError::BadArgument};
  for (int i = 0; i < N; ++i) {
    if (!detail::all_finite(w[detail::ix(i)]) || !detail::all_finite(q[detail::ix(i)]))
      return {Chain(), KinError::NonFinite};
    const S n = T::sqrt(w[detail::ix(i)].squaredNorm());
    if (!(n > tol)) return {Chain(), KinError::ZeroAxis};
    if (T::abs(n - S(1)) > tol) return {Chain(), KinError::NotUnitAxis};
  }
  if (!detail::all_finite(home.rotation_matrix()) || !detail::all_finite(home.translation()))
    return {Chain(), KinError::NonFinite};
  const Mat3<S>& r = home.rotation_matrix();
  const Mat3<S> e = detail::transpose3(r) * r - Mat3<S>::Identity();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (T::abs(e(a, b)) > tol) return {Chain(), KinError::NotRigid};
  if (!(det3(r) > S(0))) return {Chain(), KinError::NotRigid};
  return {from_axes_points(w, q, home), KinError::None};
}

template <typename S, int N>
void Chain<S, N>::sweep(const JointVec& q, SE3<S>* pose, Jac* j,
                        std::array<SE3<S>, detail::ix(N)>* frames) const noexcept {
  using T = ScalarTraits<S>;
  Mat3<S> r = link_[0].rotation_matrix();
  Vec3<S> t = link_[0].translation();
  for (int i = 0; i < N; ++i) {
    // Here (r, t) = B_i: the joint frame before its own rotation.
    if (j != nullptr) {
      const Vec3<S> z = r.col(2);
      j->template block<3, 1>(0, i) = z;
      j->template block<3, 1>(3, i) = cross(t, z);
    }
    if (frames != nullptr)
      (*frames)[detail::ix(i)] = SE3<S>::from_rotation_translation_unchecked(r, t);
    S s, c;
    T::sincos(detail::wrap_angle(q(i)), s, c);
    detail::rotate_z_right(r, s, c);
    const SE3<S>& a = link_[detail::ix(i + 1)];
    if constexpr (T::bounded) {
      detail::compose_link_bounded(r, t, a);
    } else {
      t = r * a.translation() + t;
      r = Mat3<S>(r * a.rotation_matrix());
    }
  }
  if (pose != nullptr) *pose = SE3<S>::from_rotation_translation_unchecked(r, t);
}

template <typename S, int N>
Jacobian<S, N> Chain<S, N>::body_of(const JointVec& q, const SE3<S>& flange_T_frame) const noexcept {
  SE3<S> base_T_flange;
  Jac js;
  sweep(q, &base_T_flange, &js, nullptr);
  const SE3<S> frame_T_base = (base_T_flange * flange_T_frame).inverse();
  Jac jb;
  for (int i = 0; i < N; ++i) jb.col(i) = frame_T_base.adjoint_times(Twist<S>(js.col(i)));
  return jb;
}

template <typename S, int N>
Jacobian<S, N> Chain<S, N>::point_of(const JointVec& q, const SE3<S>& flange_T_frame) const noexcept {
  SE3<S> base_T_flange;
  Jac j;
  sweep(q, &base_T_flange, &j, nullptr);
  const Vec3<S> p = base_T_flange.act(flange_T_frame.translation());
  for (int i = 0; i < N; ++i) {
    // v_p = v + w x p with v = o x w the velocity of the base origin.
    const Vec3<S> w = j.template block<3, 1>(0, i);
    j.template block<3, 1>(3, i) += cross(w, p);
  }
  return j;
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
extern template class Chain<double, 6>;
extern template class Chain<double, 7>;
extern template class Chain<float, 6>;
extern template class Chain<float, 7>;
extern template class Chain<LieFixed, 6>;
extern template class Chain<LieFixed, 7>;
#endif

}  // namespace lieact
