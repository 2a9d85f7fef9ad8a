#pragma once
#include <lieact/config.hpp>

#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>

#include <type_traits>

/// The 6 x 6 kernels of the Jacobian inverse (lieact/kinematics/inverse.hpp): the fused
/// sums of the fixed-point path, the weighted Gram matrix A = Js W^-1 Js^T, and the LDL^T
/// factorisations (plain for float / double, diagonally pivoted for bounded scalars).
///
/// Saturation (Fixed<F>): these kernels saturate as the operators do but keep no FixedStatus
/// (FusedSum::value, fixed::dot_promised, PivotReciprocal::divide discard their flags). Where
/// it matters the bounded solve checks the values instead: every entry of the Gram matrix is
/// bounded by its diagonal, which must stay below 6 (OutOfRange otherwise; a saturated entry
/// would be 8); a substitution that saturates leaves |y| >= 4 or 7.5, which solve_scaled
/// refuses, and the inverse iteration retries while |z| >= 2.

namespace lieact::detail {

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
/// js_below_4 (Fixed<F> only, a promise of the caller: every |raw| of js <= 2^30, as the
/// bounded solve's Js / 2) with unit weights: each entry's exact sum of N <= 7 products stays
/// below 7 2^60, so it is the range-promised dot kernel (fixed::dot_promised: multiply-
/// accumulate without ProductSum's overflow bookkeeping): the same values.
template <typename S, int N>
Mat6<S> weighted_gram(const Jacobian<S, N>& js, const JointVector<S, N>& w_inv, bool js_below_4 = false) noexcept {
  Mat6<S> a;
  if constexpr (kRawFixed<S>) {
    static_assert(N <= 7);
    bool unit = true;
    for (int i = 0; i < N; ++i) unit = unit && w_inv(i) == S(1);
    if (unit && js_below_4) {
      std::int32_t t[6][7];  // rows of js, contiguous (N <= 7)
      for (int i = 0; i < N; ++i)
        for (int r = 0; r < 6; ++r) t[r][i] = js(r, i).raw();
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c <= r; ++c) {
          std::uint8_t fl = 0;  // (a saturated entry cannot occur: 7 2^60 < 2^63 - 2^F)
          a(r, c) = S::from_raw(fixed::dot_promised<S::kFracBits, N>(
              0, N, [&](int i) { return t[r][i]; }, [&](int i) { return t[c][i]; }, fl));
          a(c, r) = a(r, c);
        }
      return a;
    }
    Jacobian<S, N> jw;
    for (int i = 0; i < N; ++i) {
      if (w_inv(i) == S(1)) jw.col(i) = js.col(i);  // x 1 is exact: the same values, no products
      else
        for (int r = 0; r < 6; ++r) jw(r, i) = js(r, i) * w_inv(i);
    }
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

/// x / d for Fixed<F> scalars as a product with a reciprocal formed once per divisor d > 0:
/// 1/d leaves the format for d < 2^(F-31) (Q28: below 1/8), so it is kept as a normalised
/// 31-bit mantissa r = floor((2^62 - 1) / (d 2^n)) in [2^30, 2^31) (n the leading zeros of
/// d's raw value) and a shift: x / d = round(x r 2^-(F + 34 - n - 28)) (raw values), one
/// signed 32 x 32 product and a rounded shift instead of a 64 / 32 division. The quotient is
/// within 0.5 LSB + |x / d| 2^-30 of the exactly rounded one (at most 2.5 LSB, for quotients
/// near the format's limit; 0.75 LSB for |x / d| <= 1), saturated like the division.
template <typename S>
struct PivotReciprocal {
  std::int32_t mant = 0;
  int shift = 0;

  void set(S d) noexcept {
    const auto ud = static_cast<std::uint32_t>(d.raw());  // > 0
    const int n = __builtin_clz(ud);                       // >= 1
    std::uint32_t rem = 0;
    mant = static_cast<std::int32_t>(fixed::udivrem64_32(0x3FFFFFFFFFFFFFFFull, ud << n, rem));
    shift = 34 - n;  // 1 / d raw = r 2^(n - 62); divide() adds the format's 2^F
  }
  S divide(S x) const noexcept {
    std::uint8_t fl = 0;
    const std::int64_t p = std::int64_t{x.raw()} * mant;  // |p| < 2^62
    return S::from_raw(fixed::round_shift_saturate(p, shift + 28 - S::kFracBits, fl));
  }
};

/// LDL^T with diagonal pivoting, P A P^T = L D L^T, for bounded (fixed-point) scalars: the
/// largest remaining diagonal is the next pivot, so |l_ij| <= 1, every Schur complement entry
/// stays below the largest diagonal of A, and the small pivots come last. 1/d leaves Q28 for
/// d < 1/8, so no reciprocal is formed in the format: Fixed<F> divides by a pivot through its
/// normalised reciprocal (PivotReciprocal, formed once per pivot: 6 divisions a factorisation
/// instead of 15, none in a solve instead of 6), other bounded scalars divide.
template <typename S>
struct Ldlt6Pivoted {
  Mat6<S> l;
  Twist<S> d;
  int perm[6] = {0, 1, 2, 3, 4, 5};
  /// Fixed<F>: every |l_ij| <= 2 (|raw| <= 2^29; the pivoting keeps |l_ij| <= 1 up to the
  /// rounding of the complements): solve() sums its rows by multiply-accumulate.
  bool l_below_2 = false;
  struct NoReciprocal {};
  [[no_unique_address]] std::conditional_t<kRawFixed<S>, PivotReciprocal<S>[6], NoReciprocal> rd{};

  /// x / d(k).
  S div_pivot(S x, int k) const noexcept {
    if constexpr (kRawFixed<S>) return rd[k].divide(x);
    else return x / d(k);
  }

  /// a symmetric (exactly: the callers' Gram matrices and their damped copies are). Only the
  /// lower triangle of the working copy is kept: every entry read below is some (i, c) with
  /// i >= c >= j, the symmetric swap of rows and columns j and p moves those entries among
  /// themselves, and the complement's update writes them; the same values as the full copy
  /// with its row and column swaps and mirrored updates (issue 16: 5 - j swaps a pivot
  /// instead of 12, no mirror stores, 21 entries copied instead of 36).
  bool factor(const Mat6<S>& a) noexcept {
    Mat6<S> m;
    for (int c = 0; c < 6; ++c)
      for (int i = c; i < 6; ++i) m(i, c) = a(i, c);
    for (int k = 0; k < 6; ++k) perm[k] = k;
    l.setIdentity();
    for (int j = 0; j < 6; ++j) {
      int p = j;
      for (int i = j + 1; i < 6; ++i)
        if (m(i, i) > m(p, p)) p = i;
      if (p != j) {
        const auto swap = [](S& x, S& y) {
          const S t = x;
          x = y;
          y = t;
        };
        swap(m(j, j), m(p, p));  // (p, j) stays: it is (j, p) after the swap
        for (int k = j + 1; k < p; ++k) swap(m(k, j), m(p, k));
        for (int k = p + 1; k < 6; ++k) swap(m(k, j), m(k, p));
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
      if constexpr (kRawFixed<S>) rd[j].set(dj);
      for (int i = j + 1; i < 6; ++i) l(i, j) = div_pivot(m(i, j), j);
      // The Schur complement is symmetric: its lower triangle updated (half the products).
      for (int i = j + 1; i < 6; ++i)
        for (int c = j + 1; c <= i; ++c) m(i, c) -= l(i, j) * m(c, j);
    }
    if constexpr (kRawFixed<S>) {
      std::uint32_t any = 0;  // the OR of |raw| over the strict lower triangle
      for (int j = 0; j < 6; ++j)
        for (int i = j + 1; i < 6; ++i) {
          const std::int32_t r = l(i, j).raw();
          any |= static_cast<std::uint32_t>(r < 0 ? -static_cast<std::int64_t>(r) : r);
        }
      l_below_2 = any <= (std::uint32_t{1} << S::kFracBits) * 2u && S::kFracBits <= 28;
    }
    return true;
  }

  S min_pivot() const noexcept { return d.minCoeff(); }

  /// A^-1 b.
  Twist<S> solve(const Twist<S>& b) const noexcept {
    if constexpr (kRawFixed<S>)
      if (l_below_2) return solve_raw(b);
    Twist<S> y;
    for (int i = 0; i < 6; ++i) {  // each row one fused sum (one rounding)
      FusedSum<S> v(b(perm[i]));
      for (int k = 0; k < i; ++k) v.sub(l(i, k), y(k));
      y(i) = v.value();
    }
    for (int i = 0; i < 6; ++i) y(i) = div_pivot(y(i), i);
    for (int i = 5; i >= 0; --i) {
      FusedSum<S> v(y(i));
      for (int k = i + 1; k < 6; ++k) v.sub(l(k, i), y(k));
      y(i) = v.value();
    }
    Twist<S> x;
    for (int i = 0; i < 6; ++i) x(perm[i]) = y(i);
    return x;
  }

 private:
  /// solve() for Fixed<F> with every |l_ij| <= 2: each row's exact sum (one value times 2^F,
  /// |raw| <= 2^31, and at most 5 products of |raw| <= 2^29 x 2^31) stays below 2^62.5, so it
  /// is the range-promised dot kernel (fixed::dot_promised: multiply-accumulate in int64, one
  /// rounding): the values of the FusedSum rows above, without their overflow bookkeeping.
  /// Saturation flags are not kept: a saturated entry of y is beyond 4 or 7.5, which the
  /// callers' range checks of the solution refuse (solve_increment_bounded).
  Twist<S> solve_raw(const Twist<S>& b) const noexcept {
    constexpr int F = S::kFracBits;
    std::uint8_t fl = 0;
    std::int32_t y[6];
#pragma GCC unroll 6
    for (int i = 0; i < 6; ++i)
      y[i] = fixed::dot_promised<F, 5, -1>(
          b(perm[i]).raw(), i, [&](int k) { return l(i, k).raw(); }, [&](int k) { return y[k]; }, fl);
#pragma GCC unroll 6
    for (int i = 0; i < 6; ++i) y[i] = div_pivot(S::from_raw(y[i]), i).raw();
    Twist<S> x;
#pragma GCC unroll 6
    for (int i = 5; i >= 0; --i) {
      y[i] = fixed::dot_promised<F, 5, -1>(
          y[i], 5 - i, [&](int k) { return l(i + 1 + k, i).raw(); }, [&](int k) { return y[i + 1 + k]; }, fl);
      x(perm[i]) = S::from_raw(y[i]);
    }
    return x;
  }
};

}  // namespace lieact::detail
