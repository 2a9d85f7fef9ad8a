#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/types.hpp>

/// SO(2) normalisation for bounded scalars (Fixed), reached from SO2<S>::from_complex_normalized
/// in lieact/lie/so2.hpp (which includes this header). float / double keep the plain form there.
/// always_inline: the body stays inside its public caller, as when it was written there.

namespace lieact {

template <typename S>
class SO2;

namespace detail {

/// |(c, s)| from ScalarTraits::hypot3 (no c^2 + s^2, which overflows Q28 for |(c, s)| > 2.83
/// and vanishes for tiny inputs), then c / n, s / n; any representable (c, s) != 0, zero
/// gives the identity.
template <typename S>
[[gnu::always_inline]] inline SO2<S> so2_normalized_bounded(S c, S s) noexcept {
  using T = ScalarTraits<S>;
  // Small inputs are first doubled (exactly) until max(|c|, |s|) >= 1, so that n and
  // the quotients keep full relative precision (n is rounded to 1 LSB absolute).
  S m = T::abs(c) > T::abs(s) ? T::abs(c) : T::abs(s);
  if (!(m > S(0))) return SO2<S>();
  while (m < S(1)) {
    c = c + c;
    s = s + s;
    m = m + m;
  }
  const S n = T::hypot3(c, s, S(0));
  return SO2<S>::from_complex_unchecked(c / n, s / n);
}

}  // namespace detail
}  // namespace lieact
