#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/detail/bounded_mean.hpp>
#include <lieact/lie/dual_quaternion.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/scalar/traits.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

/// Averages and geodesic interpolation on any lieact group G (SO2, SE2, SO3, SE3,
/// DualQuaternion: anything with exp, log, inverse, operator* and a Tangent type).
///
/// eq. 4.53-4.59, corrected: the plain average of algebra elements (thesis eq. 4.53) is only a
/// first-order approximation of the combination; `mean` iterates on the group instead
/// (Karcher / Frechet mean in the left-invariant sense): mu <- mu exp(sum_i w_i log(mu^-1 x_i)),
/// which is exact for identical inputs and converges quadratically near the solution when the
/// inputs lie within a geodesic ball of radius < pi/2.
///
/// Bounded scalars (Fixed): 1/n is formed on the raw value (n itself does not fit Q28 for
/// n >= 8), the sums accumulate the already weighted terms (a sum of n logs would overflow),
/// and the iteration stops once every entry of the update is <= 8 LSB (the rounding floor of
/// log; a squared norm would vanish below 2^-14.5 and stop it early). Envelope: the logs of
/// mu^-1 x_i within the group's log envelope (SE3fx: relative translations <= 5 m); for
/// mean_weighted the weights must sum to < 8 (pass normalised weights).

namespace lieact {

/// Geodesic interpolation a_T_b exp(t log(a_T_b^-1 a_T_c)): t = 0 gives a_T_b, t = 1 gives
/// a_T_c; the path is the constant-velocity body-frame screw between them.
template <class G>
G interpolate(const G& a_T_b, const G& a_T_c, typename G::Scalar t) noexcept {
  return a_T_b * G::exp(typename G::Tangent(t * (a_T_b.inverse() * a_T_c).log()));
}

/// First-order average exp((1/n) sum log x_i) (thesis eq. 4.53): error O(spread^2).
/// Precondition: n >= 1.
template <class G>
G average_first_order(const G* x, std::size_t n) noexcept {
  using S = typename G::Scalar;
  LIEACT_ASSERT(n >= 1);
  typename G::Tangent sum = G::Tangent::Zero();
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::average_first_order_bounded(x, n);
  } else {
    for (std::size_t i = 0; i < n; ++i) sum += x[i].log();
    return G::exp(typename G::Tangent(sum * (S(1) / static_cast<S>(n))));
  }
}

/// Weighted iterative mean; weights are normalised by their sum (must be > 0), started at
/// x[0], at most max_iterations steps, stopping once the update is below epsilon.
/// Precondition: n >= 1, weights >= 0 with a positive sum.
template <class G>
G mean_weighted(const G* x, const typename G::Scalar* weights, std::size_t n,
                int max_iterations = 10) noexcept {
  using S = typename G::Scalar;
  LIEACT_ASSERT(n >= 1);
  S wsum = S(0);
  for (std::size_t i = 0; i < n; ++i) wsum += weights[i];
  LIEACT_ASSERT(wsum > S(0));
  [[maybe_unused]] const S inv = S(1) / wsum;
  G mu = x[0];
  for (int it = 0; it < max_iterations; ++it) {
    const G mu_inv = mu.inverse();
    typename G::Tangent delta = G::Tangent::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      delta += detail::weight_fraction(weights[i], wsum, inv) * (mu_inv * x[i]).log();
    }
    mu = mu * G::exp(delta);
    if (detail::update_is_negligible(delta)) break;
  }
  return mu;
}

/// Unweighted iterative mean on the group (see mean_weighted).
template <class G>
G mean(const G* x, std::size_t n, int max_iterations = 10) noexcept {
  using S = typename G::Scalar;
  LIEACT_ASSERT(n >= 1);
  const S inv = detail::reciprocal_of_count<S>(n);
  G mu = x[0];
  for (int it = 0; it < max_iterations; ++it) {
    const G mu_inv = mu.inverse();
    typename G::Tangent delta = G::Tangent::Zero();
    if constexpr (ScalarTraits<S>::bounded) {
      detail::add_scaled_logs_bounded(delta, mu_inv, x, n, inv);
    } else {
      for (std::size_t i = 0; i < n; ++i) delta += (mu_inv * x[i]).log();
      delta *= inv;
    }
    mu = mu * G::exp(delta);
    if (detail::update_is_negligible(delta)) break;
  }
  return mu;
}

template <class G, std::size_t N>
G mean(const std::array<G, N>& x, int max_iterations = 10) noexcept {
  static_assert(N >= 1, "mean of no elements");
  return mean(x.data(), N, max_iterations);
}

template <class G, std::size_t N>
G average_first_order(const std::array<G, N>& x) noexcept {
  static_assert(N >= 1, "average of no elements");
  return average_first_order(x.data(), N);
}

#ifndef LIEACT_NO_EXTERN_TEMPLATES
// LieFixed (Q28) instances (firmware/src/lie_fixed.cpp).
extern template SO2fx interpolate<SO2fx>(const SO2fx&, const SO2fx&, LieFixed) noexcept;
extern template SE2fx interpolate<SE2fx>(const SE2fx&, const SE2fx&, LieFixed) noexcept;
extern template SO3fx interpolate<SO3fx>(const SO3fx&, const SO3fx&, LieFixed) noexcept;
extern template SE3fx interpolate<SE3fx>(const SE3fx&, const SE3fx&, LieFixed) noexcept;
extern template DualQuaternionfx interpolate<DualQuaternionfx>(const DualQuaternionfx&, const DualQuaternionfx&,
                                                             LieFixed) noexcept;
extern template SO2fx average_first_order<SO2fx>(const SO2fx*, std::size_t) noexcept;
extern template SE2fx average_first_order<SE2fx>(const SE2fx*, std::size_t) noexcept;
extern template SO3fx average_first_order<SO3fx>(const SO3fx*, std::size_t) noexcept;
extern template SE3fx average_first_order<SE3fx>(const SE3fx*, std::size_t) noexcept;
extern template SO2fx mean<SO2fx>(const SO2fx*, std::size_t, int) noexcept;
extern template SE2fx mean<SE2fx>(const SE2fx*, std::size_t, int) noexcept;
extern template SO3fx mean<SO3fx>(const SO3fx*, std::size_t, int) noexcept;
extern template SE3fx mean<SE3fx>(const SE3fx*, std::size_t, int) noexcept;
extern template DualQuaternionfx mean<DualQuaternionfx>(const DualQuaternionfx*, std::size_t, int) noexcept;
extern template SO3fx mean_weighted<SO3fx>(const SO3fx*, const LieFixed*, std::size_t, int) noexcept;
extern template SE3fx mean_weighted<SE3fx>(const SE3fx*, const LieFixed*, std::size_t, int) noexcept;
#endif

}  // namespace lieact
