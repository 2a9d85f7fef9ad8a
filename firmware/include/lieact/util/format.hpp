#pragma once
/// Freestanding number-to-text helpers for reports from boards (no printf, no heap).
///
/// Each writes a NUL-terminated string into `out` (capacity `cap`, at least 32 bytes) and
/// returns the number of characters written, excluding the NUL.

#include <cstddef>
#include <cstdint>

#include <lieact/util/divide.hpp>

namespace lieact::fmt {

inline std::size_t put_u64(char* out, std::size_t cap, std::uint64_t v) noexcept {
  char tmp[21];
  std::size_t n = 0;
  do {  // v % 10 and v / 10 in 32-bit steps (no C runtime 64-bit divide, util/divide.hpp)
    const util::UDiv64 d = util::udiv64_small(v, 10u);
    tmp[n++] = static_cast<char>('0' + static_cast<int>(d.rem));
    v = d.quot;
  } while (v != 0u && n < sizeof tmp);
  std::size_t k = 0;
  while (n > 0 && k + 1 < cap) out[k++] = tmp[--n];
  out[k] = '\0';
  return k;
}

inline std::size_t put_i64(char* out, std::size_t cap, std::int64_t v) noexcept {
  if (v >= 0) return put_u64(out, cap, static_cast<std::uint64_t>(v));
  out[0] = '-';
  const std::uint64_t mag = ~static_cast<std::uint64_t>(v) + 1u;
  return 1 + put_u64(out + 1, cap - 1, mag);
}

inline std::size_t put_hex32(char* out, std::size_t cap, std::uint32_t v) noexcept {
  static constexpr char digits[] = "0123456789abcdef";
  std::size_t k = 0;
  out[k++] = '0';
  out[k++] = 'x';
  for (int shift = 28; shift >= 0 && k + 1 < cap; shift -= 4)
    out[k++] = digits[(v >> shift) & 0xFu];
  out[k] = '\0';
  return k;
}

/// Scientific notation with `digits` fraction digits (1..15), e.g. "-1.234568e-07".
/// Exact to the last printed digit within a few ulp of double; meant for reports, not parsing.
inline std::size_t put_sci(char* out, std::size_t cap, double v, int digits = 6) noexcept {
  std::size_t k = 0;
  auto push = [&](char c) {
    if (k + 1 < cap) out[k++] = c;
  };
  if (digits < 1) digits = 1;
  if (digits > 15) digits = 15;
  if (v != v) {
    push('n'), push('a'), push('n');
    out[k] = '\0';
    return k;
  }
  if (v < 0 || (v == 0 && 1.0 / v < 0)) {
    push('-');
    v = -v;
  }
  if (v > 1.7976931348623157e308) {
    push('i'), push('n'), push('f');
    out[k] = '\0';
    return k;
  }
  int exp10 = 0;
  if (v != 0) {
    static constexpr double up[] = {1e256, 1e128, 1e64, 1e32, 1e16, 1e8, 1e4, 1e2, 1e1};
    static constexpr int upn[] = {256, 128, 64, 32, 16, 8, 4, 2, 1};
    for (int i = 0; i < 9; ++i) {
      if (v >= up[i]) {
        v /= up[i];
        exp10 += upn[i];
      }
    }
    for (int i = 0; i < 9; ++i) {
      if (v < 1.0 / up[i] * 10.0) {
        v *= up[i];
        exp10 -= upn[i];
      }
    }
    while (v >= 10.0) {  // at most a couple of corrections
      v /= 10.0;
      ++exp10;
    }
    while (v < 1.0) {
      v *= 10.0;
      --exp10;
    }
  }
  // Round to `digits` fraction digits.
  double scale = 1.0;
  for (int i = 0; i < digits; ++i) scale *= 10.0;
  std::uint64_t m = static_cast<std::uint64_t>(v * scale + 0.5);
  std::uint64_t limit = static_cast<std::uint64_t>(10.0 * scale);
  if (m >= limit) {
    m /= 10u;
    ++exp10;
  }
  char frac[20];
  for (int i = digits; i >= 0; --i) {
    frac[i] = static_cast<char>('0' + static_cast<int>(m % 10u));
    m /= 10u;
  }
  push(frac[0]);
  push('.');
  for (int i = 1; i <= digits; ++i) push(frac[i]);
  push('e');
  push(exp10 < 0 ? '-' : '+');
  const int e = exp10 < 0 ? -exp10 : exp10;
  if (e >= 100) push(static_cast<char>('0' + e / 100));
  push(static_cast<char>('0' + (e / 10) % 10));
  push(static_cast<char>('0' + e % 10));
  out[k] = '\0';
  return k;
}

}  // namespace lieact::fmt
