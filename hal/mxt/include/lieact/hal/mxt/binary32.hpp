#pragma once
// IEEE-754 binary32 bit patterns from and to scaled integers, in integer arithmetic only: the
// MXT datagram carries binary32 values, and a board without an FPU (the Cortex-M3, whose task
// runs on fixed point: Q28 radians, metres) must neither link the soft-float helpers nor lose
// the rounding. Both directions round to nearest, ties to even, as an FPU's conversion does.
// Allocation-free, exception-free, constexpr.
#include <cstdint>

namespace lieact::hal::mxt::binary32 {

/// Why a binary32 value was not taken as it is.
enum class Reason : std::uint8_t {
  Ok = 0,
  NonFinite,   ///< NaN or an infinity: refused, value 0
  OutOfRange,  ///< beyond the target's range: refused, value saturated to the nearer bound
};

constexpr const char* to_string(Reason r) noexcept {
  switch (r) {
    case Reason::Ok: return "ok";
    case Reason::NonFinite: return "non-finite";
    case Reason::OutOfRange: return "out of range";
  }
  return "?";
}

namespace detail {
/// floor(log2(m)) for m > 0.
constexpr int top_bit(std::uint64_t m) noexcept {
  int p = 0;
  while (m >> 1) {
    m >>= 1;
    ++p;
  }
  return p;
}
/// m / d rounded to nearest, ties to even (d > 0).
constexpr std::uint64_t div_even(std::uint64_t m, std::uint64_t d) noexcept {
  std::uint64_t q = m / d;
  const std::uint64_t r = m - q * d;
  if (r > d - r || (r == d - r && (q & 1u) != 0)) ++q;
  return q;
}
/// m / 2^k rounded to nearest, ties to even (0 <= k).
constexpr std::uint64_t shift_even(std::uint64_t m, int k) noexcept {
  if (k <= 0) return m;
  if (k >= 64) return m > (std::uint64_t{1} << 63) && k == 64 ? 1u : 0u;  // at k = 64, 2^63 is the tie (to 0)
  const std::uint64_t q = m >> k;
  const std::uint64_t rem = m & ((std::uint64_t{1} << k) - 1u);
  const std::uint64_t half = std::uint64_t{1} << (k - 1);
  return rem > half || (rem == half && (q & 1u) != 0) ? q + 1u : q;
}
}  // namespace detail

/// The binary32 nearest to n 2^e (ties to even): subnormals below 2^-126, +-infinity beyond the
/// largest finite value (as round-to-nearest does); n = 0 gives +0, a negative n that rounds
/// to zero gives -0.
constexpr std::uint32_t from_scaled(std::int64_t n, int e) noexcept {
  if (n == 0) return 0;
  const std::uint32_t sign = n < 0 ? 0x80000000u : 0u;
  const std::uint64_t m = n < 0 ? 0u - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  const int p = detail::top_bit(m);
  int biased = p + e + 127;  // the value lies in [2^(p+e), 2^(p+e+1))
  if (biased >= 255) return sign | 0x7F800000u;
  if (biased <= 0) {
    // Subnormal (or rounds up to the smallest normal): q 2^-149 with q <= 2^23; the bits are q.
    const int k = -(e + 149);
    const std::uint64_t q = k >= 0 ? detail::shift_even(m, k) : m << -k;
    return sign | static_cast<std::uint32_t>(q);
  }
  std::uint64_t q = p > 23 ? detail::shift_even(m, p - 23) : m << (23 - p);  // 24 significant bits
  if (q == (std::uint64_t{1} << 24)) {  // rounded up to the next power of two
    q >>= 1;
    ++biased;
    if (biased >= 255) return sign | 0x7F800000u;
  }
  return sign | (static_cast<std::uint32_t>(biased) << 23) | (static_cast<std::uint32_t>(q) & 0x7FFFFFu);
}

/// A decoded value and why it is not the binary32's (Reason::Ok: it is, rounded).
struct Scaled {
  std::int32_t value = 0;
  Reason reason = Reason::Ok;
  constexpr bool ok() const noexcept { return reason == Reason::Ok; }
};

/// round(v 2^frac / div) of the binary32 v with bits w, to nearest, ties to even, in [lo, hi]
/// (e.g. Q28 radians: frac 28, div 1; Q28 metres from millimetres: frac 28, div 1000). NaN and
/// infinities: NonFinite (value 0); beyond [lo, hi]: OutOfRange (value the nearer bound);
/// +-0 and subnormals that round to 0: 0. Preconditions: 0 <= frac <= 62, 1 <= div <= 512.
constexpr Scaled to_scaled(std::uint32_t w, int frac, std::uint32_t div, std::int32_t lo, std::int32_t hi) noexcept {
  Scaled r;
  const std::uint32_t ex = (w >> 23) & 0xFFu;
  if (ex == 0xFFu) {
    r.reason = Reason::NonFinite;
    return r;
  }
  const bool neg = (w & 0x80000000u) != 0;
  const std::uint64_t m = ex == 0 ? (w & 0x7FFFFFu) : ((w & 0x7FFFFFu) | 0x800000u);
  const int s = (ex == 0 ? -149 : static_cast<int>(ex) - 150) + frac;  // v 2^frac = m 2^s
  std::uint64_t q = 0;
  bool huge = false;
  if (m == 0) {
    q = 0;
  } else if (s >= 0) {
    // m < 2^24: m 2^s fits 64 bits up to s = 39; beyond, m 2^s / div >= 2^40 / 2^9 > 2^31.
    if (s > 39) huge = true;
    else q = detail::div_even(m << s, div);
  } else if (-s < 40) {
    q = detail::div_even(m, static_cast<std::uint64_t>(div) << -s);  // div 2^-s < 2^49
  }  // else m / (div 2^-s) < 2^24 / 2^40: rounds to 0
  const std::int64_t v = neg ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
  if (huge || v < lo || v > hi) {
    r.reason = Reason::OutOfRange;
    r.value = neg ? lo : hi;
    if (!huge) r.value = v < lo ? lo : hi;
    return r;
  }
  r.value = static_cast<std::int32_t>(v);
  return r;
}

}  // namespace lieact::hal::mxt::binary32
