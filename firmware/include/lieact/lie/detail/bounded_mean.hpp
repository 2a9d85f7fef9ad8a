#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/traits.hpp>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

/// The scalar-dependent steps of the means of lieact/lie/mean.hpp (which includes this header)
/// and their bounded (Fixed) forms: see the comment there for why each differs.

namespace lieact::detail {

/// 1 / n in S; bounded scalars round 2^F / n on the raw value.
template <typename S>
S reciprocal_of_count(std::size_t n) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    const auto d = static_cast<std::int64_t>(n);
    return S::from_raw(static_cast<std::int32_t>(((std::int64_t{1} << S::kFracBits) + d / 2) / d));
  } else {
    return S(1) / static_cast<S>(n);
  }
}

/// The stopping test of the iterative means: the update is below the scalar's resolution.
template <class V>
bool update_is_negligible(const V& delta) noexcept {
  using S = typename V::Scalar;
  using T = ScalarTraits<S>;
  if constexpr (T::bounded) {
    const S tol = S::from_raw(8);
    for (Eigen::Index i = 0; i < delta.size(); ++i)
      if (T::abs(delta(i)) > tol) return false;
    return true;
  } else {
    return !(delta.squaredNorm() > T::epsilon() * T::epsilon());
  }
}

/// w_i / sum of the weights; bounded scalars divide (<= 1; 1 / sum overflows Q28 for sums
/// below 1/8), float / double multiply by inv = 1 / sum.
template <typename S>
S weight_fraction(S w, [[maybe_unused]] S wsum, [[maybe_unused]] S inv) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return w / wsum;
  } else {
    return w * inv;
  }
}

/// Bounded scalars: exp((1/n) sum log x_i) with every term weighted before the sum (a sum of
/// n logs would overflow).
template <class G>
G average_first_order_bounded(const G* x, std::size_t n) noexcept {
  using S = typename G::Scalar;
  typename G::Tangent sum = G::Tangent::Zero();
  const S inv = reciprocal_of_count<S>(n);
  for (std::size_t i = 0; i < n; ++i) sum += inv * x[i].log();
  return G::exp(sum);
}

/// Bounded scalars: delta += sum inv log(mu^-1 x_i), each term weighted before the sum.
template <class G>
void add_scaled_logs_bounded(typename G::Tangent& delta, const G& mu_inv, const G* x, std::size_t n,
                             typename G::Scalar inv) noexcept {
  for (std::size_t i = 0; i < n; ++i) delta += inv * (mu_inv * x[i]).log();
}

}  // namespace lieact::detail
