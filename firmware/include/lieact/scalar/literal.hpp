#pragma once
#include <lieact/config.hpp>

namespace lieact::detail {

/// A literal of scalar S, converted at compile time. Fixed(double) is constexpr but GCC does
/// not always fold it at run time (-O2 on the M3 calls the out-of-line constructor, which
/// pulls soft-double code into FPU-less images); consteval forces the fold. For float and
/// double the value is S(x), as before.
template <typename S>
consteval S lit(double x) noexcept {
  return S(x);
}

/// round(x 2^-N), to nearest, ties to even, the one compile-time halving of the project: on a
/// fixed-point scalar (raw() / from_raw: Fixed, WideFixed, TracedFixed) a shift of the raw value
/// and the tie's correction, the value lit<S>(2^-N) * x rounds to (a Q40 product is about 45
/// instructions on the Cortex-M3, a Q28 division more, for a halving); a halving cannot leave
/// the format, so nothing saturates and no flag is lost. Float and double: that product (their
/// values unchanged). The run-time, saturating x 2^k of the bounded solve is
/// kinematics/detail/bounded_solve.hpp's scale_pow2.
template <int N, typename S>
constexpr S scaled_pow2(S x) noexcept {
  static_assert(N >= 1 && N < 31);
  if constexpr (requires { S::from_raw(x.raw()); }) {
    using R = decltype(x.raw());
    const R r = x.raw();
    if constexpr (N == 1 && sizeof(R) == 4) {
      // 32-bit halving: floor(r / 2) plus 1 where r is odd and floor(r / 2) is odd (the tie
      // to even), branch-free; the same value as below (measured cheaper on the M3 for Q28,
      // the branch below cheaper for the 64-bit raws of Q40).
      return S::from_raw(static_cast<R>((r >> 1) + ((r & (r >> 1)) & 1)));
    } else {
      R k = r >> N;  // floor(r 2^-N); r = k 2^N + rem, 0 <= rem < 2^N
      const R rem = r & ((R{1} << N) - 1);
      constexpr R kHalf = R{1} << (N - 1);
      if (rem > kHalf || (rem == kHalf && (k & 1) != 0)) ++k;
      return S::from_raw(k);
    }
  } else {
    return lit<S>(1.0 / static_cast<double>(1 << N)) * x;
  }
}

}  // namespace lieact::detail
