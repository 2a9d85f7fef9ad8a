#pragma once
#include <lieact/config.hpp>

#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>

#include <type_traits>

/// The 6 x 6 kernels of the Jacobian inverse (lieact/kinematics/inverse.hpp): the fused
/// sums of the fixed-point path, the weighted Gram matrix A = Js W^-1 Js^T, and the LDL^T
/// factorisations (plain for float / double, diagonally pivoted for bounded scalars).

namespace lieact::detail {

/// Fixed<F> itself (the raw-value kernels below); not TracedFixed, which keeps its status.
template <typename S>
inline constexpr bool kRawFixed = false;
template <int F>
inline constexpr bool kRawFixed<Fixed<F>> = true;

/// s = x0 +- a_1 b_1 +- ... (at most 7 products). Fixed<F>: the exact sum in a wide
/// accumulator, rounded and saturated once (detail::fixed::ProductSum), so a dot product costs
/// one rounding instead of one per product and no partial sum saturates; other scalars: the
/// same operations in order (float and double unchanged bit for bit).
template <typename S>
class FusedSum {
 public:
  explicit FusedSum(S x0) noexcept {
    if constexpr (kRawFixed<S>) acc_.template add_value<S::kFracBits>(x0.raw());
    else v_ = x0;
  }
  void add(S a, S b) noexcept {
    if constexpr (kRawFixed<S>) acc_.add(a.raw(), b.raw());
    else v_ += a * b;
  }
  void sub(S a, S b) noexcept {
    if constexpr (kRawFixed<S>) acc_.sub(a.raw(), b.raw());
    else v_ -= a * b;
  }
  S value() const noexcept {
    if constexpr (kRawFixed<S>) {
      std::uint8_t fl = 0;
      return S::from_raw(acc_.template result<S::kFracBits>(fl));
    } else {
      return v_;
    }
  }

 private:
  struct Empty {};
  [[no_unique_address]] std::conditional_t<kRawFixed<S>, fixed::ProductSum, Empty> acc_{};
  S v_{};
};

/// A = Js W^-1 Js^T (6 x 6, symmetric): the lower triangle summed term by term in joint
/// order, then mirrored. Shared by the floating-point and the bounded solve. Fixed: the
/// rows of Js W^-1 formed once (exact for unit weights), each entry one fused dot product.
template <typename S, int N>
Mat6<S> weighted_gram(const Jacobian<S, N>& js, const JointVector<S, N>& w_inv) noexcept {
  Mat6<S> a;
  if constexpr (kRawFixed<S>) {
    Jacobian<S, N> jw;
    for (int i = 0; i < N; ++i)
      for (int r = 0; r < 6; ++r) jw(r, i) = js(r, i) * w_inv(i);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c <= r; ++c) {
        FusedSum<S> v(S(0));
        for (int i = 0; i < N; ++i) v.add(jw(r, i), js(c, i));
        a(r, c) = v.value();
        a(c, r) = a(r, c);
      }
  } else {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c <= r; ++c) {
        S v = S(0);
        for (int i = 0; i < N; ++i) v += js(r, i) * w_inv(i) * js(c, i);
        a(r, c) = v;
        a(c, r) = v;
      }
  }
  return a;
}

/// a . b of two vectors of at most 7 entries as one FusedSum.
template <typename S, typename A, typename B>
S fused_dot(const A& a, const B& b) noexcept {
  FusedSum<S> v(S(0));
  for (int i = 0; i < a.size(); ++i) v.add(a(i), b(i));
  return v.value();
}
/// m v for a 6 x 6 m, each entry one FusedSum.
template <typename S>
Twist<S> fused_mat6_vec(const Mat6<S>& m, const Twist<S>& v) noexcept {
  Twist<S> r;
  for (int i = 0; i < 6; ++i) r(i) = fused_dot<S>(m.row(i).transpose(), v);
  return r;
}

/// LDL^T of a symmetric positive definite 6 x 6 matrix (lower triangle read).
template <typename S>
struct Ldlt6 {
  Mat6<S> l;
  Twist<S> d;
  Twist<S> d_inv;

  /// False if a pivot is not positive (then the matrix is not numerically SPD).
  bool factor(const Mat6<S>& a) noexcept {
    for (int j = 0; j < 6; ++j) {
      S dj = a(j, j);
      for (int k = 0; k < j; ++k) dj -= l(j, k) * l(j, k) * d(k);
      if (!(dj > S(0))) return false;
      d(j) = dj;
      d_inv(j) = S(1) / dj;
      for (int i = j + 1; i < 6; ++i) {
        S v = a(i, j);
        for (int k = 0; k < j; ++k) v -= l(i, k) * l(j, k) * d(k);
        l(i, j) = v * d_inv(j);
      }
    }
    return true;
  }

  Twist<S> solve(const Twist<S>& b) const noexcept {
    Twist<S> y;
    for (int i = 0; i < 6; ++i) {
      S v = b(i);
      for (int k = 0; k < i; ++k) v -= l(i, k) * y(k);
      y(i) = v;
    }
    for (int i = 0; i < 6; ++i) y(i) *= d_inv(i);
    for (int i = 5; i >= 0; --i) {
      S v = y(i);
      for (int k = i + 1; k < 6; ++k) v -= l(k, i) * y(k);
      y(i) = v;
    }
    return y;
  }
};

/// LDL^T with diagonal pivoting, P A P^T = L D L^T, for bounded (fixed-point) scalars: the
/// largest remaining diagonal is the next pivot, so |l_ij| <= 1, every Schur complement entry
/// stays below the largest diagonal of A, and the small pivots come last. No reciprocal of a
/// pivot is formed (1/d leaves Q28 for d < 1/8); the solve divides.
template <typename S>
struct Ldlt6Pivoted {
  Mat6<S> l;
  Twist<S> d;
  int perm[6] = {0, 1, 2, 3, 4, 5};

  bool factor(const Mat6<S>& a) noexcept {
    Mat6<S> m = a;
    for (int k = 0; k < 6; ++k) perm[k] = k;
    l.setIdentity();
    for (int j = 0; j < 6; ++j) {
      int p = j;
      for (int i = j + 1; i < 6; ++i)
        if (m(i, i) > m(p, p)) p = i;
      if (p != j) {
        m.row(j).swap(m.row(p));
        m.col(j).swap(m.col(p));
        for (int k = 0; k < j; ++k) {
          const S t = l(j, k);
          l(j, k) = l(p, k);
          l(p, k) = t;
        }
        const int t = perm[j];
        perm[j] = perm[p];
        perm[p] = t;
      }
      const S dj = m(j, j);
      if (!(dj > S(0))) return false;
      d(j) = dj;
      for (int i = j + 1; i < 6; ++i) l(i, j) = m(i, j) / dj;
      // The Schur complement is symmetric: its lower triangle updated, then mirrored (half
      // the products, and the complement stays exactly symmetric).
      for (int i = j + 1; i < 6; ++i)
        for (int c = j + 1; c <= i; ++c) {
          m(i, c) -= l(i, j) * m(c, j);
          m(c, i) = m(i, c);
        }
    }
    return true;
  }

  S min_pivot() const noexcept { return d.minCoeff(); }

  /// A^-1 b.
  Twist<S> solve(const Twist<S>& b) const noexcept {
    Twist<S> y;
    for (int i = 0; i < 6; ++i) {  // each row one fused sum (one rounding)
      FusedSum<S> v(b(perm[i]));
      for (int k = 0; k < i; ++k) v.sub(l(i, k), y(k));
      y(i) = v.value();
    }
    for (int i = 0; i < 6; ++i) y(i) /= d(i);
    for (int i = 5; i >= 0; --i) {
      FusedSum<S> v(y(i));
      for (int k = i + 1; k < 6; ++k) v.sub(l(k, i), y(k));
      y(i) = v.value();
    }
    Twist<S> x;
    for (int i = 0; i < 6; ++i) x(perm[i]) = y(i);
    return x;
  }
};

}  // namespace lieact::detail
