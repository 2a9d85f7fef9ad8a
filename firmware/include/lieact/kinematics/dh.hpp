#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/error.hpp>
#include <lieact/lie/se3.hpp>

#include <array>

/// Chains from Denavit-Hartenberg tables, converted to joint screws (thesis 2.3.1 / 2.3.4).
///
/// Standard (distal) DH, row i = (a_i, alpha_i, d_i, theta_i):
///   {i-1}_T_{i} = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns about z_{i-1}.
/// Modified (Craig 1989) DH, row i = (a_{i-1}, alpha_{i-1}, d_i, theta_i):
///   {i-1}_T_{i} = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i); joint i turns about z_i.
/// In both, the joint's axis and a point on it are read from the base_T_frame product at
/// q = 0, and home = base_T_N(0) N_T_flange; so Chain::forward(q) equals the DH product at the
/// same q (the offsets theta_i are folded into home, not into q).

namespace lieact {

enum class DhConvention : std::uint8_t { Standard, Modified };

template <typename S>
struct DhRow {
  S a;
  S alpha;
  S d;
  S theta_offset;
};

namespace detail {

template <typename S>
SE3<S> rot_z(S angle) noexcept {
  S s, c;
  ScalarTraits<S>::sincos(angle, s, c);
  Mat3<S> r;
  r << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return SE3<S>::from_rotation_translation_unchecked(r, Vec3<S>::Zero());
}

template <typename S>
SE3<S> rot_x(S angle) noexcept {
  S s, c;
  ScalarTraits<S>::sincos(angle, s, c);
  Mat3<S> r;
  r << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return SE3<S>::from_rotation_translation_unchecked(r, Vec3<S>::Zero());
}

template <typename S>
SE3<S> trans(S x, S y, S z) noexcept {
  return SE3<S>(SO3<S>(), Vec3<S>(x, y, z));
}

}  // namespace detail

/// The DH transform {i-1}_T_{i} of one row at joint value q.
template <typename S>
SE3<S> dh_transform(const DhRow<S>& row, DhConvention conv, S q) noexcept {
  using detail::rot_x;
  using detail::rot_z;
  using detail::trans;
  if (conv == DhConvention::Standard)
    return rot_z(row.theta_offset + q) * trans(S(0), S(0), row.d) * trans(row.a, S(0), S(0)) *
           rot_x(row.alpha);
  return rot_x(row.alpha) * trans(row.a, S(0), S(0)) * rot_z(row.theta_offset + q) *
         trans(S(0), S(0), row.d);
}

/// Chain of the DH table; `last_T_flange` is the fixed transform after the last DH frame.
/// Preconditions: finite entries (chain_from_dh_checked reports non-finite ones).
template <typename S, int N>
Chain<S, N> chain_from_dh(const std::array<DhRow<S>, detail::ix(N)>& rows, DhConvention conv,
                          const SE3<S>& last_T_flange = SE3<S>()) noexcept {
  typename Chain<S, N>::Axes w, p;
  SE3<S> base_T_frame;
  for (int i = 0; i < N; ++i) {
    const DhRow<S>& row = rows[detail::ix(i)];
    if (conv == DhConvention::Standard) {
      // Joint i turns about z of frame i-1.
      w[detail::ix(i)] = base_T_frame.rotation_matrix().col(2);
      p[detail::ix(i)] = base_T_frame.translation();
      base_T_frame = base_T_frame * dh_transform(row, conv, S(0));
    } else {
      base_T_frame = base_T_frame * dh_transform(row, conv, S(0));
      w[detail::ix(i)] = base_T_frame.rotation_matrix().col(2);
      p[detail::ix(i)] = base_T_frame.translation();
    }
  }
  return Chain<S, N>::from_axes_points(w, p, base_T_frame * last_T_flange);
}

/// NonFinite if a table entry or last_T_flange is NaN / infinite; NotRigid if last_T_flange's
/// rotation is off by more than tol.
template <typename S, int N>
Result<Chain<S, N>, KinError> chain_from_dh_checked(const std::array<DhRow<S>, detail::ix(N)>& rows, DhConvention conv,
                                              const SE3<S>& last_T_flange, S tol) noexcept {
  for (const DhRow<S>& r : rows) {
    const Vec4<S> v(r.a, r.alpha, r.d, r.theta_offset);
    if (!detail::all_finite(v)) return {Chain<S, N>(), KinError::NonFinite};
  }
  const Chain<S, N> c = chain_from_dh<S, N>(rows, conv, last_T_flange);
  typename Chain<S, N>::Axes w, p;
  for (int i = 0; i < N; ++i) {
    w[detail::ix(i)] = c.screw(i).template head<3>();
    p[detail::ix(i)] = cross(Vec3<S>(c.screw(i).template head<3>()), Vec3<S>(c.screw(i).template tail<3>()));
  }
  const Result<Chain<S, N>, KinError> checked = Chain<S, N>::from_axes_points_checked(w, p, c.home(), tol);
  if (!checked) return checked;
  return {c, KinError::None};
}

}  // namespace lieact
