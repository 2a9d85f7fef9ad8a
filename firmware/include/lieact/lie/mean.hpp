#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/traits.hpp>

#include <array>
#include <cstddef>

/// Averages and geodesic interpolation on any lieact group G (SO2, SE2, SO3, SE3,
/// DualQuaternion: anything with exp, log, inverse, operator* and a Tangent type).
///
/// ERRATA 4.53-4.59: the plain average of algebra elements (thesis eq. 4.53) is only a
/// first-order approximation of the combination; `mean` iterates on the group instead
/// (Karcher / Frechet mean in the left-invariant sense): mu <- mu exp(sum_i w_i log(mu^-1 x_i)),
/// which is exact for identical inputs and converges quadratically near the solution when the
/// inputs lie within a geodesic ball of radius < pi/2.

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
  for (std::size_t i = 0; i < n; ++i) sum += x[i].log();
  return G::exp(typename G::Tangent(sum * (S(1) / static_cast<S>(n))));
}

/// Weighted iterative mean; weights are normalised by their sum (must be > 0), started at
/// x[0], at most max_iterations steps, stopping once the update is below epsilon.
/// Precondition: n >= 1, weights >= 0 with a positive sum.
template <class G>
G mean_weighted(const G* x, const typename G::Scalar* weights, std::size_t n,
                int max_iterations = 10) noexcept {
  using S = typename G::Scalar;
  using T = ScalarTraits<S>;
  LIEACT_ASSERT(n >= 1);
  S wsum = S(0);
  for (std::size_t i = 0; i < n; ++i) wsum += weights[i];
  LIEACT_ASSERT(wsum > S(0));
  const S inv = S(1) / wsum;
  G mu = x[0];
  for (int it = 0; it < max_iterations; ++it) {
    const G mu_inv = mu.inverse();
    typename G::Tangent delta = G::Tangent::Zero();
    for (std::size_t i = 0; i < n; ++i) delta += (weights[i] * inv) * (mu_inv * x[i]).log();
    mu = mu * G::exp(delta);
    if (!(delta.squaredNorm() > T::epsilon() * T::epsilon())) break;
  }
  return mu;
}

/// Unweighted iterative mean on the group (see mean_weighted).
template <class G>
G mean(const G* x, std::size_t n, int max_iterations = 10) noexcept {
  using S = typename G::Scalar;
  using T = ScalarTraits<S>;
  LIEACT_ASSERT(n >= 1);
  const S inv = S(1) / static_cast<S>(n);
  G mu = x[0];
  for (int it = 0; it < max_iterations; ++it) {
    const G mu_inv = mu.inverse();
    typename G::Tangent delta = G::Tangent::Zero();
    for (std::size_t i = 0; i < n; ++i) delta += (mu_inv * x[i]).log();
    delta *= inv;
    mu = mu * G::exp(delta);
    if (!(delta.squaredNorm() > T::epsilon() * T::epsilon())) break;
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

}  // namespace lieact
