/// The float-only unit conversions of the production MXT image (LIEACT_NO_SOFT_DOUBLE,
/// docs/mxt.md "Production image"): control::detail::float_of_int64, float_from_decimal and
/// gripper_units_float, against exact references (the int64 and the decimal quotient held in
/// double / long double, the float ulp by nextafter) and against the double path every other
/// float build keeps (scalar_from_decimal<float>, gripper_units<float> without the macro).
#include "control_support.hpp"

#include <cmath>
#include <limits>

using namespace lieact;
using namespace lieact::control;

namespace {

/// One float ulp at f (the gap to the next float away from zero).
double ulp_at(float f) {
  const float a = std::fabs(f);
  return static_cast<double>(std::nextafter(a, std::numeric_limits<float>::infinity()) - a);
}

/// |f - x| in ulp of f; x exact or nearly (long double: 64-bit mantissa on x86, the int64 exact).
double ulps(float f, long double x) {
  return static_cast<double>(std::fabs(static_cast<long double>(f) - x) / static_cast<long double>(ulp_at(f)));
}

std::int64_t pow10(int k) {
  std::int64_t p = 1;
  for (int i = 0; i < k; ++i) p *= 10;
  return p;
}

}  // namespace

LIEACT_TEST(control_float_of_int64_within_stated_ulp) {
  auto rng = lieact::test::rng_for(1701);
  const int n = lieact::test::on_target() ? 4000 : 200000;
  double worst_small = 0.0, worst_large = 0.0;
  std::uint32_t inexact_small = 0;
  for (int k = 0; k < n; ++k) {
    const std::uint64_t r = rng.next_u64();
    const int bits = static_cast<int>(rng.below(63)) + 1;  // magnitudes 2^0 .. 2^63
    std::int64_t v = static_cast<std::int64_t>(r >> (64 - bits));
    if ((r & 1u) != 0u) v = -v;
    const float f = control::detail::float_of_int64(v);
    const double e = ulps(f, static_cast<long double>(v));
    const bool in32 = v >= std::numeric_limits<std::int32_t>::min() && v <= std::numeric_limits<std::int32_t>::max();
    if (in32) {
      if (e > worst_small) worst_small = e;
      if (std::llabs(v) < (std::int64_t{1} << 24) && e != 0.0) ++inexact_small;
    } else if (e > worst_large) {
      worst_large = e;
    }
  }
  lieact::test::print_value("float_of_int64: worst ulp below 2^31", worst_small);
  lieact::test::print_value("float_of_int64: worst ulp above 2^31", worst_large);
  LIEACT_CHECK(inexact_small == 0u);  // exact below 2^24
  LIEACT_CHECK(worst_small <= 0.5);   // the FPU's correctly rounded conversion
  LIEACT_CHECK(worst_large <= 2.0);   // two conversions and a sum
  const std::int64_t edges[] = {0, 1, -1, 16777217, -16777217, 2147483647, -2147483647 - 1, 2147483648ll,
                                -2147483649ll, 4294967296ll, -4294967296ll, std::numeric_limits<std::int64_t>::max(),
                                std::numeric_limits<std::int64_t>::min()};
  for (std::int64_t v : edges) LIEACT_CHECK(ulps(control::detail::float_of_int64(v), static_cast<long double>(v)) <= 2.0);
  LIEACT_CHECK(control::detail::float_of_int64(std::numeric_limits<std::int64_t>::min()) == -0x1p63f);
}

LIEACT_TEST(control_float_from_decimal_correctly_rounded_like_double) {
  auto rng = lieact::test::rng_for(1702);
  const int n = lieact::test::on_target() ? 4000 : 200000;
  double worst_exact = 0.0, worst = 0.0;
  std::uint32_t differs = 0;  // from the double path float(double(n) 10^-k): at most 1 ulp
  const int ks[] = {9, 6, 3, 0};
  for (int c = 0; c < n; ++c) {
    const int k = ks[rng.below(4)];
    const std::uint64_t r = rng.next_u64();
    std::int64_t v = static_cast<std::int64_t>(r % (std::uint64_t{1} << 24));  // periods, widths
    if ((r >> 62) == 1u) v = static_cast<std::int64_t>(r >> 2);                // up to 2^62 (jog durations)
    if ((r >> 62) == 2u) v = static_cast<std::int64_t>((r >> 8) % 2147483648ull);
    if ((r & 1u) != 0u) v = -v;
    const float f = control::detail::float_from_decimal(v, k);
    const long double exact = static_cast<long double>(v) / static_cast<long double>(pow10(k));
    const double e = ulps(f, exact);
    if (std::llabs(v) < (std::int64_t{1} << 24)) {
      if (e > worst_exact) worst_exact = e;
    } else if (e > worst) {
      worst = e;
    }
    const float d = scalar_from_decimal<float>(v, k);  // the double path (no macro on this build)
    if (d != f) {
      ++differs;
      LIEACT_CHECK(std::fabs(static_cast<double>(d) - static_cast<double>(f)) <= ulp_at(f));
    }
  }
  lieact::test::print_value("float_from_decimal: worst ulp below 2^24", worst_exact);
  lieact::test::print_value("float_from_decimal: worst ulp above", worst);
  lieact::test::print_u64("  differing from the double path by 1 ulp", differs);
  LIEACT_CHECK(worst_exact <= 0.5);  // the correctly rounded quotient
  LIEACT_CHECK(worst <= 2.5);
  LIEACT_CHECK(control::detail::float_from_decimal(7110000, 9) == 0.00711f);
  LIEACT_CHECK(control::detail::float_from_decimal(4000000, 9) == 0.004f);
  LIEACT_CHECK(control::detail::float_from_decimal(80000, 6) == 0.08f);
  LIEACT_CHECK(control::detail::float_from_decimal(0, 9) == 0.0f);
}

LIEACT_TEST(control_gripper_units_float_decides_as_double) {
  auto rng = lieact::test::rng_for(1703);
  const int n = lieact::test::on_target() ? 4000 : 200000;
  const GripperConfig g{};
  std::uint32_t near_bound = 0, differ = 0;
  for (int c = 0; c < n; ++c) {
    wire::Command<float> cmd;
    cmd.kind = wire::CommandKind::Gripper;
    // Widths, speeds and forces around and beyond the configured ranges, a share right at a
    // bound +- 0.5 (the rounding edges).
    const auto pick = [&](std::int32_t hi, double unit) {
      const std::uint32_t m = rng.below(8);
      double x = rng.uniform(-0.1, 1.1) * hi;
      if (m == 0) x = (rng.below(2) == 0 ? -0.5 : hi + 0.5) + rng.uniform(-0.01, 0.01);
      if (m == 1) x = std::floor(rng.uniform(0.0, hi)) + 0.5 + rng.uniform(-0.05, 0.05);
      return static_cast<float>(x / unit);
    };
    cmd.gripper_width = pick(g.max_width_um, 1e6);
    cmd.gripper_speed = pick(g.max_speed_um_s, 1e6);
    cmd.gripper_force = pick(g.max_force_mN, 1e3);
    const control::detail::GripperUnits f = control::detail::gripper_units_float(cmd, g);
    const control::detail::GripperUnits d = gripper_units(cmd, g);  // double products (no macro here)
    // Where the double products lie within 0.02 units of a decision edge (a bound +- 0.5, a
    // rounding half), the float products may fall on the other side.
    const double w = static_cast<double>(cmd.gripper_width) * 1e6, v = static_cast<double>(cmd.gripper_speed) * 1e6,
                 fo = static_cast<double>(cmd.gripper_force) * 1e3;
    const auto edge = [](double x) { return std::fabs(x - std::floor(x) - 0.5) < 0.02 || std::fabs(x) < 0.02; };
    if (edge(w) || edge(v) || edge(fo)) {
      ++near_bound;
      continue;
    }
    const bool same = f.in_range == d.in_range && f.w_um == d.w_um && f.v_um == d.v_um && f.f_mN == d.f_mN &&
                      f.v_pos == d.v_pos && f.f_pos == d.f_pos;
    if (!same) ++differ;
  }
  lieact::test::print_u64("gripper units: commands off the edges differing from double", differ);
  lieact::test::print_u64("  commands within 0.02 units of an edge (not compared)", near_bound);
  LIEACT_CHECK(differ == 0u);
  LIEACT_CHECK(near_bound < static_cast<std::uint32_t>(n));
}
