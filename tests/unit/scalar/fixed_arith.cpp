/// Unit tests of lieact/scalar/fixed.hpp: constexpr construction, conversions from/to double
/// and between formats, + - * / against exact integer references (round to nearest even
/// checked exactly: 2|error| <= 1 LSB, ties even), saturation both ways, division by zero,
/// and the caller-owned FixedStatus. Seeded random raws of all magnitudes plus edge raws
/// (0, +-1 LSB, +-1, max, lowest, lowest + 1).

#include <lieact/scalar/fixed.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>
#include <type_traits>

namespace {

using lieact::Fixed;
using lieact::FixedStatus;
using Q28 = Fixed<28>;
using Q16 = Fixed<16>;

// Constant expressions.
static_assert(Q28(0.5).raw() == (1 << 27));
static_assert(Q28(1).raw() == (1 << 28));
static_assert(Q28(-2.25f).raw() == -(9 << 26));
static_assert(Q28(100.0) == Q28::max());
static_assert(Q28(-100) == Q28::lowest());
static_assert((Q28(0.5) * Q28(0.25)).raw() == (1 << 25));
static_assert(Q28(1.5) + Q28(2) == Q28(3.5));
static_assert(Q28(0.75).convert<16>() == Q16(0.75));
static_assert(Q28(1) / Q28(0) == Q28::max());
static_assert(Q28(0.1).to_double() > 0.0999999 && Q28(0.1).to_double() < 0.1000001);
// Ties to even when constructing: 0.5 LSB -> 0, 1.5 LSB -> 2, -2.5 LSB -> -2.
static_assert(Q28(0x1.0p-29).raw() == 0);
static_assert(Q28(3 * 0x1.0p-29).raw() == 2);
static_assert(Q28(-5 * 0x1.0p-29).raw() == -2);

constexpr std::int64_t kMax = 2147483647;
constexpr std::int64_t kMin = -2147483648LL;

std::int32_t random_raw(lieact::test::Rng& rng) noexcept {
  // Magnitudes spread over all bit lengths, plus edges.
  const std::uint32_t kind = rng.below(8);
  if (kind == 0) {
    constexpr std::int32_t edges[] = {0, 1, -1, 2, -2, 1 << 28, -(1 << 28), INT32_MAX, INT32_MIN,
                                      INT32_MIN + 1, INT32_MAX - 1, 1 << 27, -(1 << 27)};
    return edges[rng.below(sizeof(edges) / sizeof(edges[0]))];
  }
  const int bits = static_cast<int>(rng.below(32));
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1u;
  const std::int64_t mag = static_cast<std::int64_t>(rng.next_u64() & mask);
  return static_cast<std::int32_t>((rng.below(2) == 0u) ? mag : -mag);
}

std::uint32_t count(std::uint32_t host, std::uint32_t target) noexcept {
  return (lieact::test::on_target() ? target : host) * lieact::test::scale();
}

/// Exact check that r is n / 2^sh rounded to nearest even, or the saturated value.
template <int F>
void check_rounded(std::int64_t r, std::int64_t num, std::int64_t den, FixedStatus st) {
  // Value n/d (den > 0). Saturation expected when the true quotient leaves the range.
  const std::int64_t err = r * den - num;  // (r - n/d) * d
  const bool sat_hi = r == kMax && err < 0;
  const bool sat_lo = r == kMin && err > 0;
  if (sat_hi || sat_lo) {
    LIEACT_CHECK(2 * (err < 0 ? -err : err) > den || r == kMax || r == kMin);
    LIEACT_CHECK(st.overflow() || 2 * (err < 0 ? -err : err) <= den);
    return;
  }
  const std::int64_t aerr = err < 0 ? -err : err;
  LIEACT_CHECK(2 * aerr <= den);
  if (2 * aerr == den) LIEACT_CHECK((r & 1) == 0);
  LIEACT_CHECK(!st.overflow());
}

template <int F>
void arith_against_integers(std::uint64_t salt) {
  using Q = Fixed<F>;
  auto rng = lieact::test::rng_for(salt);
  const std::uint32_t n = count(200000, 3000);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Q a = Q::from_raw(random_raw(rng));
    const Q b = Q::from_raw(random_raw(rng));
    const std::int64_t ra = a.raw();
    const std::int64_t rb = b.raw();

    FixedStatus s_add;
    const Q sum = lieact::add(a, b, s_add);
    const std::int64_t es = ra + rb;
    LIEACT_CHECK(sum == a + b);
    LIEACT_CHECK(sum.raw() == (es > kMax ? kMax : es < kMin ? kMin : es));
    LIEACT_CHECK(s_add.overflow() == (es > kMax || es < kMin));

    FixedStatus s_sub;
    const Q dif = lieact::sub(a, b, s_sub);
    const std::int64_t ed = ra - rb;
    LIEACT_CHECK(dif == a - b);
    LIEACT_CHECK(dif.raw() == (ed > kMax ? kMax : ed < kMin ? kMin : ed));
    LIEACT_CHECK(s_sub.overflow() == (ed > kMax || ed < kMin));

    FixedStatus s_mul;
    const Q prod = lieact::mul(a, b, s_mul);
    LIEACT_CHECK(prod == a * b);
    check_rounded<F>(prod.raw(), ra * rb, std::int64_t{1} << F, s_mul);

    FixedStatus s_div;
    const Q quo = lieact::div(a, b, s_div);
    LIEACT_CHECK(quo == a / b);
    if (rb == 0) {
      LIEACT_CHECK(s_div.div_by_zero());
      LIEACT_CHECK(quo.raw() == (ra > 0 ? kMax : ra < 0 ? kMin : 0));
    } else {
      const std::int64_t num = (rb < 0 ? -ra : ra) * (std::int64_t{1} << F);
      check_rounded<F>(quo.raw(), num, rb < 0 ? -rb : rb, s_div);
      LIEACT_CHECK(!s_div.div_by_zero());
    }

    FixedStatus s_neg;
    const Q ng = lieact::neg(a, s_neg);
    LIEACT_CHECK(ng == -a);
    LIEACT_CHECK(ng.raw() == (ra == kMin ? kMax : -ra));
    LIEACT_CHECK(s_neg.overflow() == (ra == kMin));

    // Round trip through double is exact (31 bits fit in 53).
    LIEACT_CHECK(Q(a.to_double()) == a);

    // dot3: the exact sum of three products rounded once. Reference without a 128-bit type:
    // products split as 4 (p >> 2) + (p & 3), so the sum of the high parts cannot overflow.
    const Q c = Q::from_raw(random_raw(rng));
    const Q d = Q::from_raw(random_raw(rng));
    const Q e = Q::from_raw(random_raw(rng));
    const Q g = Q::from_raw(random_raw(rng));
    const Q h4 = Q::from_raw(random_raw(rng));
    const Q k4 = Q::from_raw(random_raw(rng));
    FixedStatus s_dot;
    const Q dt = lieact::dot3(a, b, c, d, e, g, s_dot);
    LIEACT_CHECK(dt == lieact::dot3(a, b, c, d, e, g));
    FixedStatus s_dot4;
    const Q dt4 = lieact::dot4(a, b, c, d, e, g, h4, k4, s_dot4);
    const std::int64_t p[4] = {ra * rb, std::int64_t{c.raw()} * d.raw(), std::int64_t{e.raw()} * g.raw(),
                               std::int64_t{h4.raw()} * k4.raw()};
    for (int terms = 3; terms <= 4; ++terms) {
      std::int64_t hi = 0;
      std::int64_t lo = 0;
      for (int t = 0; t < terms; ++t) {
        hi += p[t] >> 2;
        lo += p[t] & 3;
      }
      const Q got = terms == 3 ? dt : dt4;
      const FixedStatus st = terms == 3 ? s_dot : s_dot4;
      if (hi >= (std::int64_t{1} << 60) || hi < -(std::int64_t{1} << 60)) {
        LIEACT_CHECK(got.raw() == (hi > 0 ? kMax : kMin));  // |sum| >= 2^62 - 12: out of range
        LIEACT_CHECK(st.overflow());
      } else {
        check_rounded<F>(got.raw(), 4 * hi + lo, std::int64_t{1} << F, st);
      }
    }
  }
}

/// FixedDivisor (one divisor, its reciprocal precomputed) gives operator/'s value bit for bit:
/// random dividends and divisors of every magnitude, the edges, and the control periods.
template <int F>
void divisor_against_division(std::uint64_t salt) {
  using Q = Fixed<F>;
  auto rng = lieact::test::rng_for(salt);
  const std::uint32_t divisors = count(2000, 60);
  const std::uint32_t per = count(200, 50);
  constexpr std::int32_t fixed_divisors[] = {1, -1, 2, 3, 268435, 268436, 1073742, 1 << F >> 1,
                                             INT32_MAX, INT32_MIN, INT32_MIN + 1, 0};
  constexpr std::uint32_t kFixed = sizeof(fixed_divisors) / sizeof(fixed_divisors[0]);
  for (std::uint32_t k = 0; k < divisors + kFixed; ++k) {
    const Q d = Q::from_raw(k < kFixed ? fixed_divisors[k] : random_raw(rng));
    const lieact::FixedDivisor<F> by(d);
    for (std::uint32_t i = 0; i < per; ++i) {
      const Q a = Q::from_raw(random_raw(rng));
      LIEACT_CHECK(by.divide(a).raw() == (a / d).raw());
      // dividends next to multiples of d and of d / 2 (ties, exact quotients)
      const std::int64_t m = static_cast<std::int64_t>(random_raw(rng)) >> (rng.below(31));
      for (std::int64_t e = -1; e <= 1; ++e) {
        const std::int64_t x = m * d.raw() / (std::int64_t{1} << F) + e;
        if (x < kMin || x > kMax) continue;
        const Q b = Q::from_raw(static_cast<std::int32_t>(x));
        LIEACT_CHECK(by.divide(b).raw() == (b / d).raw());
      }
    }
  }
}
LIEACT_TEST(fixed_divisor_matches_division) {
  divisor_against_division<28>(11);
  divisor_against_division<16>(12);
  divisor_against_division<30>(13);
}

/// The fused rounding + saturation (fixed::round_shift_saturate<F>, the Q28 product's, and its
/// run-time-shift form, PivotReciprocal's; on ARMv7-M its four-instruction form for F in
/// 25..30) gives
/// saturate(round_shift(v, F)) bit for bit, with the same flag: random v over round_shift's
/// domain at every magnitude, and v next to the ties and the saturation edges.
template <int F>
void round_shift_saturate_against_parts(std::uint64_t salt) {
  namespace fx = lieact::detail::fixed;
  auto rng = lieact::test::rng_for(salt);
  const std::uint32_t n = count(200000, 3000);
  auto check = [](std::int64_t v) {
    std::uint8_t f1 = 0, f2 = 0, f3 = 0;
    const std::int32_t a = fx::round_shift_saturate<F>(v, f1);
    const std::int32_t b = fx::saturate(fx::round_shift(v, F), f2);
    const std::int32_t c = fx::round_shift_saturate(v, F, f3);  // the run-time shift's form
    LIEACT_CHECK(a == b && f1 == f2 && c == b && f3 == f2);
  };
  constexpr std::int64_t kLim = std::int64_t{1} << 62;
  const std::int64_t edges[] = {0, 1, -1, kLim - 1, -kLim + 1, (kMax * (std::int64_t{1} << F)), (kMax * (std::int64_t{1} << F)) + (std::int64_t{1} << (F - 1)),
                                (kMin * (std::int64_t{1} << F)), (kMin * (std::int64_t{1} << F)) - (std::int64_t{1} << (F - 1)), std::int64_t{1} << (F - 1),
                                -(std::int64_t{1} << (F - 1)), 3 * (std::int64_t{1} << (F - 1))};
  for (const std::int64_t e : edges)
    for (std::int64_t d = -2; d <= 2; ++d)
      if (e + d < kLim && e + d > -kLim) check(e + d);
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto v = static_cast<std::int64_t>(rng.next_u64()) >> (2 + rng.below(60));  // |v| < 2^62
    check(v);
    const std::int64_t tie = (v >> F) * (std::int64_t{1} << F) + (std::int64_t{1} << (F - 1));
    check(tie);
    check(tie - 1);
  }
}
LIEACT_TEST(fixed_round_shift_saturate_matches_parts) {
  round_shift_saturate_against_parts<28>(14);
  round_shift_saturate_against_parts<16>(15);
  round_shift_saturate_against_parts<30>(16);
  round_shift_saturate_against_parts<3>(17);
  round_shift_saturate_against_parts<31>(18);
  round_shift_saturate_against_parts<25>(20);  // the ARMv7-M form's smallest F (25..30)
  // run-time shifts of 32 and 33 (PivotReciprocal's largest) take the general form
  auto rng = lieact::test::rng_for(19);
  for (int i = 0; i < 2000; ++i) {
    const auto v = static_cast<std::int64_t>(rng.next_u64()) >> (2 + rng.below(60));
    for (const int sh : {32, 33}) {
      std::uint8_t f1 = 0, f2 = 0;
      const std::int32_t a = lieact::detail::fixed::round_shift_saturate(v, sh, f1);
      const std::int32_t b = lieact::detail::fixed::saturate(lieact::detail::fixed::round_shift(v, sh), f2);
      LIEACT_CHECK(a == b && f1 == f2);
    }
  }
}

// A default-constructed Fixed is uninitialised like an int (Eigen matrices of Fixed are not
// zeroed on construction: docs/fixed_point.md); value-initialised it is 0.
static_assert(std::is_trivially_default_constructible_v<lieact::Fixed<28>>);
static_assert(std::is_trivially_copyable_v<lieact::Fixed<28>>);
LIEACT_TEST(fixed_value_initialised_is_zero) {
  const lieact::Fixed<28> a{};
  LIEACT_CHECK(a.raw() == 0);
  const lieact::Fixed<16> b = lieact::Fixed<16>();
  LIEACT_CHECK(b.raw() == 0);
}

LIEACT_TEST(fixed_arith_q28) { arith_against_integers<28>(1); }
LIEACT_TEST(fixed_arith_q16) { arith_against_integers<16>(2); }
LIEACT_TEST(fixed_arith_q30) { arith_against_integers<30>(3); }

LIEACT_TEST(fixed_edges_and_saturation) {
  const Q28 mx = Q28::max();
  const Q28 lo = Q28::lowest();
  const Q28 e = Q28::lsb();
  FixedStatus st;
  LIEACT_CHECK(lieact::add(mx, e, st) == mx);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::sub(lo, e, st) == lo);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::add(mx, -e, st).raw() == INT32_MAX - 1);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(lieact::mul(mx, mx, st) == mx);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::mul(mx, lo, st) == lo);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::mul(lo, lo, st) == mx);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(-lo == mx);
  LIEACT_CHECK(lieact::abs(lo) == mx);
  LIEACT_CHECK(lieact::abs(-e) == e);
  // Ties in multiplication: (1 LSB) * 0.5 = 0.5 LSB -> 0; (3 LSB) * 0.5 -> 2; (-3 LSB) * 0.5 -> -2.
  LIEACT_CHECK((e * Q28(0.5)).raw() == 0);
  LIEACT_CHECK((Q28::from_raw(3) * Q28(0.5)).raw() == 2);
  LIEACT_CHECK((Q28::from_raw(-3) * Q28(0.5)).raw() == -2);
  LIEACT_CHECK((Q28::from_raw(-5) * Q28(0.5)).raw() == -2);
  LIEACT_CHECK((Q28::from_raw(5) * Q28(0.5)).raw() == 2);
  // Ties in division: 1 LSB / 2 -> 0, 3 LSB / 2 -> 2, -3 LSB / 2 -> -2, 5 LSB / -2 -> -2.
  LIEACT_CHECK((e / Q28(2)).raw() == 0);
  LIEACT_CHECK((Q28::from_raw(3) / Q28(2)).raw() == 2);
  LIEACT_CHECK((Q28::from_raw(-3) / Q28(2)).raw() == -2);
  LIEACT_CHECK((Q28::from_raw(5) / Q28(-2)).raw() == -2);
  // Division by zero.
  LIEACT_CHECK(lieact::div(Q28(3), Q28(0), st) == mx);
  LIEACT_CHECK(st.div_by_zero() && st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::div(-e, Q28(0), st) == lo);
  LIEACT_CHECK(st.div_by_zero());
  st.clear();
  LIEACT_CHECK(lieact::div(Q28(0), Q28(0), st) == Q28(0));
  LIEACT_CHECK(st.div_by_zero() && !st.overflow());
  st.clear();
  LIEACT_CHECK(lieact::div(Q28(1), e, st) == mx);  // 2^28 out of range
  LIEACT_CHECK(st.overflow() && !st.div_by_zero());
  st.clear();
  // Conversions from double: saturation, NaN, infinities, status.
  LIEACT_CHECK(Q28::from_double(8.0, st) == mx);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(Q28::from_double(-8.0, st) == lo);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(Q28::from_double(-8.0 - 0x1.0p-29, st) == lo);  // tie to even = lowest, exact
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(Q28::from_double(-8.0 - 0x1.0p-28, st) == lo);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(Q28::from_double(__builtin_inf(), st) == mx);
  LIEACT_CHECK(Q28::from_double(-__builtin_inf(), st) == lo);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(Q28::from_double(__builtin_nan(""), st) == Q28(0));
  LIEACT_CHECK(st.domain());
  st.clear();
  LIEACT_CHECK(mx.to_double() == 8.0 - 0x1.0p-28);
  LIEACT_CHECK(lo.to_double() == -8.0);
  LIEACT_CHECK(Q28(0.1).to_float() == 0.1f);
  LIEACT_CHECK(Q28(7) == Q28(7.0));
  LIEACT_CHECK(Q28(8) == mx);
  // Compound ops and comparisons.
  Q28 x(1.25);
  x += Q28(0.5);
  x -= Q28(0.25);
  x *= Q28(2);
  x /= Q28(4);
  LIEACT_CHECK(x == Q28(0.75));
  LIEACT_CHECK(Q28(-1) < Q28(0.5) && Q28(0.5) <= Q28(0.5) && Q28(2) > Q28(1) && Q28(1) != Q28(2));
}

LIEACT_TEST(fixed_format_conversion) {
  FixedStatus st;
  // Widening fraction: exact or saturating.
  LIEACT_CHECK(Q16(7.5).convert<28>(st) == Q28(7.5));
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(Q16(9).convert<28>(st) == Q28::max());
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(Q16(-9).convert<28>(st) == Q28::lowest());
  LIEACT_CHECK(st.overflow());
  st.clear();
  // Narrowing: round to nearest even. 2^-17 (half a Q16 LSB) -> 0, 3*2^-17 -> 2 LSB.
  LIEACT_CHECK(Q28(0x1.0p-17).convert<16>(st).raw() == 0);
  LIEACT_CHECK(Q28(3 * 0x1.0p-17).convert<16>(st).raw() == 2);
  LIEACT_CHECK(Q28(-3 * 0x1.0p-17).convert<16>(st).raw() == -2);
  LIEACT_CHECK(Q28::max().convert<16>(st).raw() == 8 << 16);  // 8 - 2^-28 rounds to 8
  LIEACT_CHECK(st.ok());
  auto rng = lieact::test::rng_for(4);
  const std::uint32_t n = count(100000, 2000);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Q28 a = Q28::from_raw(random_raw(rng));
    LIEACT_CHECK(a.convert<16>() == Q16(a.to_double()));  // both round to nearest even
    const Q16 b = Q16::from_raw(random_raw(rng));
    LIEACT_CHECK(b.convert<28>() == Q28(b.to_double()));
    LIEACT_CHECK(b.convert<28>().convert<16>() == b || b.convert<28>() == Q28::max() ||
                 b.convert<28>() == Q28::lowest());
  }
}

}  // namespace
