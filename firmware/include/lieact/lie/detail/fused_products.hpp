#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/traits.hpp>

#include <Eigen/Core>

/// Products of the Lie core for bounded scalars (Fixed): 3x3 matrix products, matrix-vector
/// products and the cheap re-orthonormalisation step of SO3, each entry one fused sum.

namespace lieact::detail {

/// Fused sums of products for bounded scalars: ScalarTraits<S>::dot3 / dot4 form the exact
/// sum in a wide accumulator and round and saturate once (Fixed: int64), so every entry of a
/// 3x3 product or a matrix-vector product costs one rounding instead of three roundings and
/// five saturations, and no partial sum can saturate. Only the bounded forms use them
/// (float and double keep Eigen's products, bit for bit).
///
/// Fixed<F> with every |raw| of the matrix a <= 2^29 (|a_ik| <= 2: a rotation, checked per
/// call): each product is at most 2^29 x 2^31 = 2^60, an entry's exact sum of three stays
/// below 2^62, so the entry is the range-promised dot kernel (fixed::dot_promised:
/// multiply-accumulate, one rounding), the value dot3 gives for the same terms without its
/// overflow bookkeeping (issue 16; fused_mat3_mul only: for the matrix-vector products'
/// three entries the check of nine costs more than it saves, measured).
template <typename S>
bool mat3_below_2(const Eigen::Matrix<S, 3, 3>& a) noexcept {
  std::uint32_t any = 0;
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < 3; ++i) {
      const std::int32_t x = a(i, c).raw();
      any |= static_cast<std::uint32_t>(x ^ (x >> 31));  // |x| or |x| - 1
    }
  return any < (std::uint32_t{1} << 29);
}
/// round((x 2^F + a_0 b_0 + a_1 b_1 + a_2 b_2) 2^-F) of raws under mat3_below_2's promise.
template <typename S, typename A, typename B>
[[gnu::always_inline]] inline S dot3_promised(std::int32_t x, A a, B b) noexcept {
  std::uint8_t fl = 0;
  return S::from_raw(fixed::dot_promised<S::kFracBits, 3>(x, 3, a, b, fl));
}

template <typename S>
Eigen::Matrix<S, 3, 3> fused_mat3_mul(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 3>& b) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 3> m;
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (left out of images built for size: flash)
  if constexpr (kRawFixed<S>) {
    if (mat3_below_2(a)) {
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          m(i, j) = dot3_promised<S>(0, [&](int k) { return a(i, k).raw(); }, [&](int k) { return b(k, j).raw(); });
      return m;
    }
  }
#endif
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) m(i, j) = T::dot3(a(i, 0), b(0, j), a(i, 1), b(1, j), a(i, 2), b(2, j));
  return m;
}
/// a v.
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3_vec(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot3(a(i, 0), v(0), a(i, 1), v(1), a(i, 2), v(2));
  return r;
}
/// a^T v.
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3t_vec(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot3(a(0, i), v(0), a(1, i), v(1), a(2, i), v(2));
  return r;
}
/// a v + t, t entering the same exact sum (t_i * 1 is exact).
template <typename S>
Eigen::Matrix<S, 3, 1> fused_mat3_vec_add(const Eigen::Matrix<S, 3, 3>& a, const Eigen::Matrix<S, 3, 1>& v,
                                          const Eigen::Matrix<S, 3, 1>& t) noexcept {
  using T = ScalarTraits<S>;
  Eigen::Matrix<S, 3, 1> r;
  for (int i = 0; i < 3; ++i) r(i) = T::dot4(a(i, 0), v(0), a(i, 1), v(1), a(i, 2), v(2), t(i), S(1));
  return r;
}

/// SO3::reorthonormalized for bounded scalars: R' = R + R (I - R^T R) / 2, both products
/// fused.
template <typename S>
Mat3<S> reorthonormalized_bounded(const Mat3<S>& r) noexcept {
  const Mat3<S> e = Mat3<S>::Identity() - fused_mat3_mul(transpose3(r), r);
  return Mat3<S>(r + detail::lit<S>(0.5) * fused_mat3_mul(r, e));
}

}  // namespace lieact::detail
