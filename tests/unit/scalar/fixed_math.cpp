/// Unit tests of lieact/scalar/fixed_math.hpp: max error in LSBs of sqrt, rsqrt, sin, cos,
/// sincos, atan2, asin, acos of Fixed<F> (F = 16, 24, 28) against the C library in double
/// (the exact fixed-point argument converted exactly), over seeded random raws of every
/// magnitude, the reduction boundaries (multiples of pi/4) and the domain edges; domain
/// and overflow statuses; constant evaluation.

#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstdint>

namespace {

using lieact::Fixed;
using lieact::FixedStatus;
using Q28 = Fixed<28>;

static_assert(lieact::sqrt(Q28(4)) == Q28(2));
static_assert(lieact::sqrt(Q28(0.25)) == Q28(0.5));
static_assert(lieact::rsqrt(Q28(4)) == Q28(0.5));
static_assert(lieact::sin(Q28(0)) == Q28(0));
static_assert(lieact::cos(Q28(0)) == Q28(1));

std::uint32_t count(std::uint32_t host, std::uint32_t target) noexcept {
  return (lieact::test::on_target() ? target : host) * lieact::test::scale();
}

std::int32_t random_raw(lieact::test::Rng& rng) noexcept {
  const int bits = static_cast<int>(rng.below(32));
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1u;
  const std::int64_t mag = static_cast<std::int64_t>(rng.next_u64() & mask);
  return static_cast<std::int32_t>((rng.below(2) == 0u) ? mag : -mag);
}

template <int F>
double lsb_err(Fixed<F> got, double ref) noexcept {
  return std::fabs(got.to_double() - ref) * std::ldexp(1.0, F);
}

struct Max {
  double sqrt = 0, rsqrt = 0, sin = 0, cos = 0, atan2 = 0, asin = 0, acos = 0;
};

template <int F>
Max measure(std::uint64_t salt) {
  using Q = Fixed<F>;
  auto rng = lieact::test::rng_for(salt);
  Max m;
  const std::uint32_t n = count(200000, 1500);
  const double one_lsb = std::ldexp(1.0, -F);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::int32_t r = random_raw(rng);
    const Q x = Q::from_raw(r);
    const Q ax = Q::from_raw(r < 0 ? -r : r);
    const double axd = ax.to_double();

    FixedStatus st;
    m.sqrt = std::fmax(m.sqrt, lsb_err(lieact::sqrt(ax, st), std::sqrt(axd)));
    LIEACT_CHECK(st.ok());
    if (r != 0) {
      const double ref = 1.0 / std::sqrt(axd);
      const Q got = lieact::rsqrt(ax, st);
      if (ref < Q::max().to_double()) {
        m.rsqrt = std::fmax(m.rsqrt, lsb_err(got, ref));
      } else {
        LIEACT_CHECK(got == Q::max());
      }
      st.clear();
    }

    // Angles: random raws, and points near multiples of pi/4 (+- a few LSB).
    Q a = x;
    if (rng.below(4) == 0u) {
      const double k = static_cast<double>(static_cast<int>(rng.below(16)) - 8);
      const double v = k * 0.78539816339744830962 +
                       static_cast<double>(static_cast<int>(rng.below(9)) - 4) * one_lsb;
      if (std::fabs(v) < Q::max().to_double()) a = Q(v);
    }
    Q s;
    Q c;
    lieact::sincos(a, s, c);
    LIEACT_CHECK(s == lieact::sin(a) && c == lieact::cos(a));
    m.sin = std::fmax(m.sin, lsb_err(s, std::sin(a.to_double())));
    m.cos = std::fmax(m.cos, lsb_err(c, std::cos(a.to_double())));

    const Q y = Q::from_raw(random_raw(rng));
    const Q xx = (rng.below(8) == 0u) ? y : x;  // includes |y| == |x| (octant edge)
    const Q yy = (rng.below(8) == 0u) ? -y : y;
    if (!(xx.raw() == 0 && yy.raw() == 0)) {
      m.atan2 = std::fmax(m.atan2, lsb_err(lieact::atan2(yy, xx),
                                             std::atan2(yy.to_double(), xx.to_double())));
    }

    const double u = rng.uniform(-1.0, 1.0);
    Q w(u);
    const std::uint32_t edge = rng.below(8);
    if (edge == 0u) w = Q::from_raw(Q::kOneRaw - static_cast<std::int32_t>(rng.below(4)));
    if (edge == 1u) w = Q::from_raw(-Q::kOneRaw + static_cast<std::int32_t>(rng.below(4)));
    m.asin = std::fmax(m.asin, lsb_err(lieact::asin(w, st), std::asin(w.to_double())));
    m.acos = std::fmax(m.acos, lsb_err(lieact::acos(w, st), std::acos(w.to_double())));
    LIEACT_CHECK(st.ok());
  }
  return m;
}

template <int F>
void check_bounds(const Max& m, const char* tag) {
  lieact::test::print(tag);
  lieact::test::print_value("  max LSB sqrt ", m.sqrt);
  lieact::test::print_value("  max LSB rsqrt", m.rsqrt);
  lieact::test::print_value("  max LSB sin  ", m.sin);
  lieact::test::print_value("  max LSB cos  ", m.cos);
  lieact::test::print_value("  max LSB atan2", m.atan2);
  lieact::test::print_value("  max LSB asin ", m.asin);
  lieact::test::print_value("  max LSB acos ", m.acos);
  // The documented bounds (fixed_math.hpp): Q31 internals add up to 2^(F-31) * 2 LSB.
  const double internal = std::ldexp(0.25, F - 28);
  LIEACT_CHECK_LE(m.sqrt, 0.5);
  LIEACT_CHECK_LE(m.rsqrt, 1.0);
  LIEACT_CHECK_LE(m.sin, 0.5 + internal);
  LIEACT_CHECK_LE(m.cos, 0.5 + internal);
  LIEACT_CHECK_LE(m.atan2, 0.5 + internal);
  LIEACT_CHECK_LE(m.asin, 1.0 + internal);
  LIEACT_CHECK_LE(m.acos, 1.0 + internal);
}

LIEACT_TEST(fixed_math_q28) { check_bounds<28>(measure<28>(11), "Q28"); }
LIEACT_TEST(fixed_math_q24) { check_bounds<24>(measure<24>(12), "Q24"); }
LIEACT_TEST(fixed_math_q16) { check_bounds<16>(measure<16>(13), "Q16"); }

LIEACT_TEST(fixed_math_special_values_and_status) {
  FixedStatus st;
  LIEACT_CHECK(lieact::sqrt(Q28(-1), st) == Q28(0));
  LIEACT_CHECK(st.domain());
  st.clear();
  LIEACT_CHECK(lieact::sqrt(Q28::max(), st).raw() ==
               static_cast<std::int32_t>(std::lround(std::sqrt(Q28::max().to_double()) * 0x1.0p28)));
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(lieact::rsqrt(Q28(0), st) == Q28::max());
  LIEACT_CHECK(st.domain());
  st.clear();
  LIEACT_CHECK(lieact::rsqrt(Q28::lsb(), st) == Q28::max());  // 2^14 out of range
  LIEACT_CHECK(st.overflow() && !st.domain());
  st.clear();
  constexpr double kPi = 3.14159265358979323846;
  LIEACT_CHECK_LE(lsb_err(lieact::asin(Q28(1.5), st), kPi / 2), 0.75);
  LIEACT_CHECK(st.domain());
  st.clear();
  LIEACT_CHECK_LE(lsb_err(lieact::acos(Q28(-1.5), st), kPi), 0.75);
  LIEACT_CHECK(st.domain());
  st.clear();
  LIEACT_CHECK_LE(lsb_err(lieact::acos(Q28(-1)), kPi), 0.75);
  LIEACT_CHECK(lieact::acos(Q28(1)) == Q28(0));
  LIEACT_CHECK(lieact::asin(Q28(0)) == Q28(0));
  LIEACT_CHECK(lieact::atan2(Q28(0), Q28(0)) == Q28(0));
  LIEACT_CHECK_LE(lsb_err(lieact::atan2(Q28(0), Q28(-1)), kPi), 0.75);
  LIEACT_CHECK_LE(lsb_err(lieact::atan2(Q28(-1), Q28(0)), -kPi / 2), 0.75);
  LIEACT_CHECK_LE(lsb_err(lieact::atan2(Q28::lowest(), Q28::lowest()), -0.75 * kPi), 0.75);
  LIEACT_CHECK_LE(lsb_err(lieact::atan2(Q28::max(), Q28::lowest()),
                          std::atan2(Q28::max().to_double(), -8.0)), 0.75);
  // sin/cos at the ends of the range.
  for (const Q28 x : {Q28::max(), Q28::lowest(), Q28::lsb(), -Q28::lsb()}) {
    LIEACT_CHECK_LE(lsb_err(lieact::sin(x), std::sin(x.to_double())), 0.75);
    LIEACT_CHECK_LE(lsb_err(lieact::cos(x), std::cos(x.to_double())), 0.75);
  }
}

/// The straight-line integer square root and the 32-bit long division against their
/// references: the bit-by-bit isqrt64_bitwise and the 64-bit library division, on integers
/// of every bit length, perfect squares and their neighbours, and quotients up to 2^32 - 1.
LIEACT_TEST(fixed_integer_kernels) {
  namespace fx = lieact::detail::fixed;
  static_assert(fx::isqrt64(0) == 0 && fx::isqrt64(1) == 1 && fx::isqrt64(~std::uint64_t{0}) == 0xFFFFFFFFu);
  auto rng = lieact::test::rng_for(7);
  const std::uint32_t n = count(200000, 1500);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint64_t v = rng.next_u64() >> rng.below(64);
    LIEACT_CHECK(fx::isqrt64(v) == fx::isqrt64_bitwise(v));
    const std::uint64_t k = rng.next_u64() >> (32 + rng.below(32));
    for (const std::uint64_t sq : {k * k, k * k - 1, k * k + 1, k * k + 2 * k}) {
      LIEACT_CHECK(fx::isqrt64(sq) == fx::isqrt64_bitwise(sq));
    }
    const auto d = static_cast<std::uint32_t>(rng.next_u64() >> (32 + rng.below(32)));
    if (d != 0) {
      const std::uint64_t num = (rng.next_u64() >> rng.below(64)) % (std::uint64_t{d} << 32);
      std::uint32_t rem = 0;
      const std::uint32_t q = fx::udivrem64_32(num, d, rem);
      LIEACT_CHECK(q == num / d && rem == num % d);
    }
  }
}

/// The 32-bit square root of even formats (sqrt_raw_even<F>, what sqrt<F> takes for even F)
/// against isqrt64_round(x << F): random x of every bit length, x next to the squares of the
/// result's neighbourhood (ties of the rounding cannot occur; the neighbours of k^2 and
/// k^2 + k are where floor and round change), and the ends. Every x < 2^31 for F = 28 was
/// checked once on the host (0 differences).
template <int F>
void sqrt_even_against_isqrt64(std::uint64_t salt) {
  namespace fx = lieact::detail::fixed;
  auto rng = lieact::test::rng_for(salt);
  auto check = [](std::uint64_t x) {
    if (x == 0 || x >= (std::uint64_t{1} << 31)) return;
    LIEACT_CHECK(fx::sqrt_raw_even<F>(static_cast<std::uint32_t>(x)) == fx::isqrt64_round(x << F));
  };
  for (const std::uint64_t e : {std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{4},
                                (std::uint64_t{1} << 31) - 1, (std::uint64_t{1} << 30), (std::uint64_t{1} << 30) - 1})
    check(e);
  const std::uint32_t n = count(200000, 1500);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint64_t x = (rng.next_u64() >> 33) >> rng.below(31);
    check(x);
    // n = x 2^F near k^2 + k (the rounding edge of round(sqrt(n))) and k^2: x = n / 2^F
    const std::uint64_t k = fx::isqrt64(x << F);
    for (const std::uint64_t m : {k * k, k * k + k, (k + 1) * (k + 1)}) {
      const std::uint64_t xm = m >> F;
      for (std::uint64_t d = 0; d < 3; ++d) check(xm + d - 1);
    }
  }
}

LIEACT_TEST(fixed_sqrt_even_matches_isqrt64) {
  sqrt_even_against_isqrt64<28>(31);
  sqrt_even_against_isqrt64<30>(32);
  sqrt_even_against_isqrt64<16>(33);
  sqrt_even_against_isqrt64<2>(34);
}

}  // namespace
