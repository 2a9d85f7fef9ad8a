#pragma once
#include <lieact/config.hpp>

#include <cstdint>

#include <lieact/control/types.hpp>
#include <lieact/wire/codec.hpp>

/// The fixed-point form of the gripper request's unit conversion (control/gripper.hpp,
/// decide_gripper_request): exact integer arithmetic on the raw values.

namespace lieact::control::detail {

/// A Gripper command's width, speed and force in um, um/s and mN (rounded half up) and
/// whether they lie in the configured ranges; the values are set only when they do.
struct GripperUnits {
  bool in_range = false;
  std::int32_t w_um = 0, v_um = 0, f_mN = 0;
  bool v_pos = false, f_pos = false;
};

/// In range: the width, speed and force products w, v, f rounded by `round`, and whether the
/// speed and the force are positive.
template <typename X, typename Round>
void set_units(GripperUnits& u, X w, X v, X f, Round round) noexcept {
  if (!u.in_range) return;
  u.w_um = round(w);
  u.v_um = round(v);
  u.f_mN = round(f);
  u.v_pos = v > X(0);
  u.f_pos = f > X(0);
}

template <typename S>
GripperUnits gripper_units_bounded(const wire::Command<S>& c, const GripperConfig& g) noexcept {
  GripperUnits u;
  // Exact: x = raw 10^k 2^-F in units of 2^-F (|raw| < 2^31, so below 2^51); the double
  // path computes the same products exactly.
  constexpr int F = S::kFracBits;
  const std::int64_t W = static_cast<std::int64_t>(c.gripper_width.raw()) * 1000000;
  const std::int64_t V = static_cast<std::int64_t>(c.gripper_speed.raw()) * 1000000;
  const std::int64_t Fo = static_cast<std::int64_t>(c.gripper_force.raw()) * 1000;
  // x >= b - 0.5  <=>  2 x 2^F >= (2 b - 1) 2^F
  auto ge = [](std::int64_t x, std::int32_t b) { return 2 * x >= (2 * static_cast<std::int64_t>(b) - 1) * (std::int64_t{1} << F); };
  auto le = [](std::int64_t x, std::int32_t b) { return 2 * x <= (2 * static_cast<std::int64_t>(b) + 1) * (std::int64_t{1} << F); };
  u.in_range = ge(W, g.min_width_um) && le(W, g.max_width_um) && V >= 0 && le(V, g.max_speed_um_s) && Fo >= 0 &&
               le(Fo, g.max_force_mN);
  auto round = [](std::int64_t x) {  // x >= -2^(F-1) here
    return static_cast<std::int32_t>((x + (std::int64_t{1} << (F - 1))) >> F);
  };
  set_units(u, W, V, Fo, round);
  return u;
}

/// The float form (the production MXT image with LIEACT_NO_SOFT_DOUBLE, docs/mxt.md): the same
/// products and bounds in float. The configured bounds (integers below 2^24) are exact in
/// float and the products carry one rounding (relative 6e-8: 0.006 um at a width of 0.1 m), so
/// a decision can differ from the double one only for a value within that of a bound +- 0.5.
inline GripperUnits gripper_units_float(const wire::Command<float>& c, const GripperConfig& g) noexcept {
  GripperUnits u;
  const float w = c.gripper_width * 1e6f;
  const float v = c.gripper_speed * 1e6f;
  const float f = c.gripper_force * 1e3f;
  u.in_range = w >= static_cast<float>(g.min_width_um) - 0.5f && w <= static_cast<float>(g.max_width_um) + 0.5f &&
               v >= 0.0f && v <= static_cast<float>(g.max_speed_um_s) + 0.5f && f >= 0.0f &&
               f <= static_cast<float>(g.max_force_mN) + 0.5f;
  auto round = [](float x) { return static_cast<std::int32_t>(x + 0.5f); };
  set_units(u, w, v, f, round);
  return u;
}

}  // namespace lieact::control::detail
