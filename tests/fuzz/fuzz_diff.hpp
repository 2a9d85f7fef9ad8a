#pragma once
/// Differential fuzzing of the fixed-point decoders (LieFixed = Q28, the boards without an FPU)
/// against the double ones on the same bytes (issue 13: a gripper width in (-2^-29, 0) was
/// accepted by one and refused by the other). They must agree on the verdict and, when both
/// accept, on every value to within the Q28 rounding; the documented differences only:
///   - OutOfRange from the fixed decoder when a binary32 field is outside Q28 (|x| >= 8), which
///     the double decoder takes;
///   - NotUnit near the edges of the quaternion norm tolerance (the fixed test rounds the
///     components to Q30: within 1e-7 of |q| = 1 -+ kUnitTolerance).

#include "fuzz_common.hpp"

#include <cmath>
#include <cstring>

#include <lieact/lie/types.hpp>
#include <lieact/wire/codec.hpp>

namespace lieact::fuzz {

using Q = LieFixed;

inline float f32_at(const std::uint8_t* p) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= static_cast<std::uint32_t>(p[k]) << (8 * k);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

/// Any 4-byte aligned word of the payload that reads as a finite binary32 of magnitude >= 8
/// (an over-approximation of "a float field outside Q28").
inline bool has_big_f32(const std::uint8_t* frame, std::size_t n) {
  for (std::size_t at = wire::kHeaderSize; at + 4 <= n; at += 4) {
    const float f = f32_at(frame + at);
    if (std::isfinite(f) && std::fabs(f) >= 8.0f) return true;
  }
  return false;
}

/// The quaternion at payload offset `off` has a norm within 1e-7 of an edge of the tolerance.
inline bool near_unit_edge(const std::uint8_t* frame, std::size_t n, std::size_t off) {
  const std::size_t at = wire::kHeaderSize + off;
  if (at + 16 > n) return false;
  double n2 = 0;
  for (int k = 0; k < 4; ++k) {
    const double c = f32_at(frame + at + 4 * static_cast<std::size_t>(k));
    n2 += c * c;
  }
  const double norm = std::sqrt(n2);
  return std::fabs(norm - (1.0 - wire::kUnitTolerance)) < 1e-7 || std::fabs(norm - (1.0 + wire::kUnitTolerance)) < 1e-7;
}

/// The verdicts agree, or differ in a documented way.
inline bool verdicts_agree(wire::WireError d, wire::WireError q, const std::uint8_t* frame, std::size_t n,
                           std::size_t quat_off) {
  if (d == q) return true;
  if (q == wire::WireError::OutOfRange && has_big_f32(frame, n)) return true;
  const bool unit_pair = (d == wire::WireError::NotUnit && q == wire::WireError::None) ||
                         (d == wire::WireError::None && q == wire::WireError::NotUnit);
  return unit_pair && near_unit_edge(frame, n, quat_off);
}

inline bool close(Q a, double b, double tol) { return std::fabs(a.to_double() - b) <= tol; }

/// One Q28 LSB of rounding plus the binary32 value's own size relative error (none: the
/// double decoder holds the binary32 value exactly).
inline constexpr double kTol = 1.0 / (1 << 28);
/// Rotations: the fixed quaternion normalisation and conversion.
inline constexpr double kRotTol = 2e-6;

inline bool poses_close(const SE3<Q>& a, const SE3<double>& b) {
  for (int i = 0; i < 3; ++i) {
    if (!close(a.translation()(i), b.translation()(i), kTol)) return false;
    for (int j = 0; j < 3; ++j)
      if (!close(a.rotation_matrix()(i, j), b.rotation_matrix()(i, j), kRotTol)) return false;
  }
  return true;
}

}  // namespace lieact::fuzz
