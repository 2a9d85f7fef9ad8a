#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_nearest_rotation.hpp>
#include <lieact/lie/types.hpp>

/// Nearest rotation to an arbitrary 3x3 matrix M (Frobenius norm), det +1.
///
/// argmin_R |R - M|_F = argmax_R tr(R^T M). With R = R(q) for a unit quaternion q = (x,y,z,w)
/// tr(R^T M) = q^T K q (Horn 1987, Bar-Itzhack 2000), so the answer is the eigenvector of the
/// largest eigenvalue of the symmetric 4x4 K. For a proper rotation M this equals the polar
/// factor; for det M < 0 or rank-deficient M it is still the best proper rotation.
/// The eigenvector comes from cyclic Jacobi sweeps in a fixed maximum count (no allocation,
/// no library eigen solver); each sweep squares the off-diagonal residual.

namespace lieact::detail {

/// One Jacobi step's stopping test: the off-diagonal sum of squares against eps^2 |K|^2
/// (scale_sq). Bounded scalars (Fixed): detail/bounded_nearest_rotation.hpp.
template <typename S>
[[gnu::always_inline]] inline bool jacobi_converged(const Mat4<S>& k, S scale_sq) noexcept {
  using T = ScalarTraits<S>;
  if constexpr (T::bounded) return jacobi_converged_bounded(k);
  const S eps = T::epsilon();
  S off = S(0);
  for (int p = 0; p < 4; ++p)
    for (int r = p + 1; r < 4; ++r) off += k(p, r) * k(p, r);
  return !(off > eps * eps * scale_sq);
}

/// Rotation annihilating k(p, r) (apq != 0): tan of the angle is the smaller root of
/// t^2 + 2 theta t - 1 = 0 with theta = (a_rr - a_pp) / (2 a_pr). Bounded scalars (Fixed):
/// detail/bounded_nearest_rotation.hpp.
template <typename S>
[[gnu::always_inline]] inline S jacobi_tangent(const Mat4<S>& k, int p, int r, S apq) noexcept {
  using T = ScalarTraits<S>;
  if constexpr (T::bounded) return jacobi_tangent_bounded(k, p, r, apq);
  S t;
  const S theta = (k(r, r) - k(p, p)) / (S(2) * apq);
  const S at = T::abs(theta);
  if (at * T::sqrt_epsilon() > S(1)) {
    t = detail::lit<S>(0.5) / theta;
  } else {
    t = S(1) / (at + T::sqrt(at * at + S(1)));
    if (theta < S(0)) t = -t;
  }
  return t;
}

/// Returns (w, x, y, z) of the unit quaternion of the nearest rotation; w >= 0.
template <typename S>
Vec4<S> nearest_rotation_quaternion(const Mat3<S>& m) noexcept {
  using T = ScalarTraits<S>;
  // Index order (x, y, z, w).
  Mat4<S> k;
  k(0, 0) = m(0, 0) - m(1, 1) - m(2, 2);
  k(1, 1) = m(1, 1) - m(0, 0) - m(2, 2);
  k(2, 2) = m(2, 2) - m(0, 0) - m(1, 1);
  k(3, 3) = m(0, 0) + m(1, 1) + m(2, 2);
  k(0, 1) = k(1, 0) = m(0, 1) + m(1, 0);
  k(0, 2) = k(2, 0) = m(0, 2) + m(2, 0);
  k(1, 2) = k(2, 1) = m(1, 2) + m(2, 1);
  k(3, 0) = k(0, 3) = m(2, 1) - m(1, 2);
  k(3, 1) = k(1, 3) = m(0, 2) - m(2, 0);
  k(3, 2) = k(2, 3) = m(1, 0) - m(0, 1);

  Mat4<S> v = Mat4<S>::Identity();
  constexpr int kMaxSweeps = 10;
  // Bounded scalars (Fixed): no |K|^2 (it overflows); see jacobi_converged_bounded.
  S scale_sq = S(0);
  if constexpr (!T::bounded) scale_sq = k.squaredNorm();
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    if (jacobi_converged(k, scale_sq)) break;
    for (int p = 0; p < 3; ++p) {
      for (int r = p + 1; r < 4; ++r) {
        const S apq = k(p, r);
        if (apq == S(0)) continue;
        const S t = jacobi_tangent(k, p, r, apq);
        const S c = S(1) / T::sqrt(t * t + S(1));
        const S s = t * c;
        for (int i = 0; i < 4; ++i) {
          const S kip = k(i, p);
          const S kir = k(i, r);
          k(i, p) = c * kip - s * kir;
          k(i, r) = s * kip + c * kir;
        }
        for (int i = 0; i < 4; ++i) {
          const S kpi = k(p, i);
          const S kri = k(r, i);
          k(p, i) = c * kpi - s * kri;
          k(r, i) = s * kpi + c * kri;
        }
        for (int i = 0; i < 4; ++i) {
          const S vip = v(i, p);
          const S vir = v(i, r);
          v(i, p) = c * vip - s * vir;
          v(i, r) = s * vip + c * vir;
        }
      }
    }
  }
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (k(i, i) > k(best, best)) best = i;
  Vec4<S> q(v(3, best), v(0, best), v(1, best), v(2, best));
  q /= T::sqrt(q.squaredNorm());
  if (q(0) < S(0)) q = -q;
  return q;
}

}  // namespace lieact::detail
