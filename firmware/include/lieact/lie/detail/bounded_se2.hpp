#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/lie/detail/coefficients.hpp>
#include <lieact/lie/types.hpp>

/// SE(2) exp for bounded scalars (Fixed) and the scalar untrace of the SE2 FixedStatus
/// members, reached from SE2<S> in lieact/lie/se2.hpp (which includes this header).
/// float / double keep the plain forms there.
/// always_inline: the body stays inside its public caller, as when it was written there.

namespace lieact {

template <typename S>
class SE2;
template <typename S>
class SO2;

namespace detail {

/// Scalar untraced: the value, its flags ORed into st (other scalars are their own twin).
template <int F>
Fixed<F> untraced_scalar(TracedFixed<F> x, FixedStatus& st) noexcept {
  st.set(x.flags());
  return x.value();
}
template <typename S>
S untraced_scalar(S x, FixedStatus&) noexcept {
  return x;
}

/// exp of (w, vx, vy): theta^2 overflows Q28 for |theta| > 2.83: decide on |theta|. Below 1
/// the series to t^10 (truncation < 0.1 LSB at 1): sin t / t and (1 - cos t) / t from sincos
/// just above the threshold 0.163 would turn 1 LSB of sin t into 6 LSB of a (30 LSB of t at
/// |v| = 2). From 1 on, one sincos of the half angle as for float / double.
template <typename S>
[[gnu::always_inline]] inline SE2<S> se2_exp_bounded(const Twist2<S>& x) noexcept {
  using T = ScalarTraits<S>;
  const S theta = x(0);
  S c;
  S s;
  S a;  // sin t / t
  S b;  // (1 - cos t) / t
  if (T::abs(theta) < S(1)) {
    const S t2 = theta * theta;
    a = S(1) - t2 * (detail::lit<S>(1.0 / 6.0) -
                     t2 * (detail::lit<S>(1.0 / 120.0) -
                           t2 * (detail::lit<S>(1.0 / 5040.0) - t2 * (detail::lit<S>(1.0 / 362880.0) - t2 * detail::lit<S>(1.0 / 39916800.0)))));
    b = theta *
        (detail::lit<S>(0.5) - t2 * (detail::lit<S>(1.0 / 24.0) -
                        t2 * (detail::lit<S>(1.0 / 720.0) -
                              t2 * (detail::lit<S>(1.0 / 40320.0) - t2 * (detail::lit<S>(1.0 / 3628800.0) - t2 * detail::lit<S>(1.0 / 479001600.0))))));
    c = S(1) - theta * b;
    s = theta * a;
    const Vec2<S> t(a * x(1) - b * x(2), b * x(1) + a * x(2));
    return SE2<S>(SO2<S>::from_complex_unchecked(c, s), t);
  }
  se2_exp_half_angle(theta, c, s, a, b);
  const Vec2<S> t(a * x(1) - b * x(2), b * x(1) + a * x(2));
  return SE2<S>(SO2<S>::from_complex_unchecked(c, s), t);
}

}  // namespace detail
}  // namespace lieact
