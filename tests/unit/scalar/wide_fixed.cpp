/// WideFixed<F> (scalar/wide_fixed.hpp), the planning scalar of the fixed-point motion module:
/// + - * / sqrt against exact references (long double / __int128 on the host, exact integer
/// identities on the boards), rounding to nearest even, saturation, division by zero, the
/// portable 32-bit path against the __int128 path (host), hypot3 and conversions to Fixed<28>.
/// Seeded random raw values over the whole range and over the motion envelope.

#include <lieact/scalar/wide_fixed.hpp>
#include <lieact_test/test.hpp>

#include <cmath>
#include <cstdint>

namespace {

using W = lieact::WideFixed<32>;
using W40 = lieact::WideFixed<40>;  // PlanFixed

std::uint32_t count(std::uint32_t host, std::uint32_t target) noexcept {
  return (lieact::test::on_target() ? target : host) * lieact::test::scale();
}

/// Random raw value with a log-uniform magnitude (2^0 .. 2^62) and a random sign.
std::int64_t random_raw(lieact::test::Rng& rng) {
  const int bits = static_cast<int>(rng.below(63));
  std::uint64_t m = rng.next_u64() >> (64 - (bits + 1));
  if ((rng.next_u64() & 1u) != 0) return -static_cast<std::int64_t>(m);
  return static_cast<std::int64_t>(m);
}

/// Exact references on 2x64-bit magnitudes (valid on every target, no __int128 needed):
/// a * b = q 2^F + r checked through the identity q_lo*2^F ~ a*b with |error| <= 2^(F-1).
using lieact::detail::wide::U128;

LIEACT_TEST(wide_fixed_constants_and_conversions) {
  constexpr W one(1.0);
  static_assert(one.raw() == (std::int64_t{1} << 32));
  static_assert(W(0.5).raw() == (std::int64_t{1} << 31));
  static_assert(W(-2).raw() == -(std::int64_t{2} << 32));
  static_assert(W(1e30).raw() == INT64_MAX);
  static_assert(W(-1e30).raw() == INT64_MIN);
  // ties to even: 1.5 LSB -> 2, 2.5 LSB -> 2, -0.5 LSB -> 0
  static_assert(W(1.5 * 0x1.0p-32).raw() == 2);
  static_assert(W(2.5 * 0x1.0p-32).raw() == 2);
  static_assert(W(-0.5 * 0x1.0p-32).raw() == 0);
  static_assert(W(lieact::Fixed<28>::from_raw(-3)).raw() == -48);
  LIEACT_CHECK(W(std::nan("")).raw() == 0);
  // to_fixed<28>: round to nearest even on 4 bits, saturate beyond +-8.
  LIEACT_CHECK(W::from_raw(24).to_fixed<28>().raw() == 2);   // 1.5 -> 2
  LIEACT_CHECK(W::from_raw(40).to_fixed<28>().raw() == 2);   // 2.5 -> 2
  LIEACT_CHECK(W::from_raw(-24).to_fixed<28>().raw() == -2);
  lieact::FixedStatus st;
  LIEACT_CHECK(W(9.0).to_fixed<28>(st).raw() == INT32_MAX);
  LIEACT_CHECK(st.overflow());
  st.clear();
  LIEACT_CHECK(W(-8.0).to_fixed<28>(st).raw() == INT32_MIN);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(lieact::ScalarTraits<W>::epsilon().raw() == 1);
}

LIEACT_TEST(wide_fixed_saturation_and_division_by_zero) {
  const W mx = W::max();
  const W lo = W::lowest();
  LIEACT_CHECK(mx + W::lsb() == mx);
  LIEACT_CHECK(lo - W::lsb() == lo);
  LIEACT_CHECK(-lo == mx);
  LIEACT_CHECK(lieact::abs(lo) == mx);
  LIEACT_CHECK(W(70000) * W(70000) == mx);
  LIEACT_CHECK(W(70000) * W(-70000) == lo);
  LIEACT_CHECK(W(1) / W(0) == mx);
  LIEACT_CHECK(W(-1) / W(0) == lo);
  LIEACT_CHECK(W(0) / W(0) == W(0));
  LIEACT_CHECK(W(1e9) / W::lsb() == mx);
  lieact::FixedStatus st;
  (void)lieact::div(W(1), W(0), st);
  LIEACT_CHECK(st.div_by_zero() && st.overflow());
  st.clear();
  (void)lieact::mul(W(3), W(4), st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(lieact::sqrt(W(-1)) == W(0));
  LIEACT_CHECK(lieact::sqrt(W(4)) == W(2));
  LIEACT_CHECK(lieact::sqrt(mx).raw() > 0);
}

/// Exact check of a rounded product: |a b - q 2^F| <= 2^(F-1), with ties to even, on the
/// 128-bit magnitudes (independent of the operators).
template <int F>
bool product_exact(std::int64_t a, std::int64_t b, std::int64_t q) {
  using namespace lieact::detail::wide;
  const bool neg = (a < 0) != (b < 0);
  const U128 p = mul_u64(mag(a), mag(b));
  // saturated results: the exact product must be beyond the range
  const U128 lim = shl(U128{0, neg ? kMagMin : kMagMax}, F);
  if (q == INT64_MAX || q == INT64_MIN) {
    if (!less(p, sub(lim, shl(U128{0, 1}, F - 1)))) return true;
  }
  const std::uint64_t mq = mag(q);
  if ((q < 0) != neg && q != 0) return false;
  const U128 qs = shl(U128{0, mq}, F);
  const U128 half = shl(U128{0, 1}, F - 1);
  const U128 diff = less(p, qs) ? sub(qs, p) : sub(p, qs);
  if (less(half, diff)) return false;
  if (diff.hi == half.hi && diff.lo == half.lo) return (mq & 1u) == 0;
  return true;
}

/// Exact check of a rounded quotient: |a 2^F - q b| <= |b| / 2, ties to even.
template <int F>
bool quotient_exact(std::int64_t a, std::int64_t b, std::int64_t q) {
  using namespace lieact::detail::wide;
  const bool neg = (a < 0) != (b < 0);
  const U128 n = shl(U128{0, mag(a)}, F);
  const std::uint64_t mq = mag(q);
  const U128 qb = mul_u64(mq, mag(b));
  if (q == INT64_MAX || q == INT64_MIN) {
    // exact quotient beyond the range: n >= (|q| - 1/2) |b|
    const U128 lower = sub(qb, shr(U128{0, mag(b)}, 1));
    if (!less(n, lower)) return true;
  }
  if ((q < 0) != neg && q != 0) return false;
  const U128 diff = less(n, qb) ? sub(qb, n) : sub(n, qb);
  const U128 d2 = shl(diff, 1);
  const U128 bb{0, mag(b)};
  if (less(bb, d2)) return false;
  if (d2.hi == bb.hi && d2.lo == bb.lo) return (mq & 1u) == 0;
  return true;
}

template <class V>
void check_mul_div(std::uint64_t salt) {
  auto rng = lieact::test::rng_for(salt);
  const std::uint32_t n = count(200000, 3000);
  std::uint32_t bad_mul = 0;
  std::uint32_t bad_div = 0;
  std::uint32_t bad_port = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const V a = V::from_raw(random_raw(rng));
    V b = V::from_raw(random_raw(rng));
    if (b.raw() == 0) b = V::lsb();
    const V p = a * b;
    const V q = a / b;
    if (!product_exact<V::kFracBits>(a.raw(), b.raw(), p.raw())) ++bad_mul;
    if (!quotient_exact<V::kFracBits>(a.raw(), b.raw(), q.raw())) ++bad_div;
    std::uint8_t fl = 0;
    if (V::mul_portable(a, b, fl) != p || V::div_portable(a, b, fl) != q) ++bad_port;
  }
  lieact::test::print_u64("F", static_cast<std::uint64_t>(V::kFracBits));
  lieact::test::print_u64("cases", n);
  lieact::test::print_u64("products not correctly rounded", bad_mul);
  lieact::test::print_u64("quotients not correctly rounded", bad_div);
  lieact::test::print_u64("portable path != operator (host: __int128 path)", bad_port);
  LIEACT_CHECK(bad_mul == 0);
  LIEACT_CHECK(bad_div == 0);
  LIEACT_CHECK(bad_port == 0);
}

LIEACT_TEST(wide_fixed_mul_div_exactly_rounded) {
  check_mul_div<W>(501);
  check_mul_div<W40>(504);
}

/// The operators' out-of-line product off the host (FixedRawOps<int64_t>::mul_checked: an
/// operand below 2^32 from two partial products; mul, the operators' dispatch, with its flag
/// recovered from mul_flag at the ends of the range) against mul_portable, value and flag: random
/// raw values (log-uniform, so about half the operands are below 2^32), one of them forced
/// below 2^32 in a third of the cases, and every pair of the edge values (0, 1, 2^32 - 1,
/// 2^32, the ends of the range, both signs), for formats on both sides of F = 32.
template <int F>
std::uint32_t mul_checked_disagreements(std::uint64_t salt) {
  using Ops = lieact::detail::FixedRawOps<std::int64_t>;
  auto rng = lieact::test::rng_for(salt);
  const std::uint32_t n = count(400000, 6000);
  std::uint32_t bad = 0;
  const auto check = [&](std::int64_t a, std::int64_t b) {
    std::uint8_t f1 = 0;
    std::uint8_t f2 = 0;
    std::uint8_t f3 = 0;
    const std::int64_t r1 = Ops::mul_checked<F>(a, b, f1);
    const std::int64_t r2 = Ops::mul_portable<F>(a, b, f2);
    // The operators' own dispatch (boards: the value without its flag, the flag formed only
    // for a result at an end of the range; host: __int128).
    const std::int64_t r3 = Ops::mul<F>(a, b, f3);
    if (r1 != r2 || f1 != f2 || r3 != r2 || f3 != f2) ++bad;
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    std::int64_t a = random_raw(rng);
    const std::int64_t b = random_raw(rng);
    if (rng.below(3) == 0) a = static_cast<std::int64_t>(a % (std::int64_t{1} << 32));
    check(a, b);
    check(b, a);
  }
  const std::int64_t e[] = {0, 1, 0xffffffffll, 0x100000000ll, 0x1ffffffffll, 1ll << 40, 1ll << 62,
                            INT64_MAX, INT64_MAX - 1, 0x7fffffff00000000ll};
  for (const std::int64_t x : e) {
    for (const std::int64_t y : e) {
      check(x, y);
      check(-x, y);
      check(x, -y);
      check(-x, -y);
    }
    check(INT64_MIN, x);
    check(x, INT64_MIN);
    check(INT64_MIN, -x);
  }
  return bad;
}

LIEACT_TEST(wide_fixed_mul_checked_matches_portable) {
  const std::uint32_t bad = mul_checked_disagreements<32>(508) + mul_checked_disagreements<33>(509) +
                            mul_checked_disagreements<40>(510) + mul_checked_disagreements<48>(511) +
                            mul_checked_disagreements<62>(512);
  lieact::test::print_u64("mul_checked or mul != mul_portable (value or flag)", bad);
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(wide_fixed_sqrt_and_hypot3_correctly_rounded) {
  using namespace lieact::detail::wide;
  auto rng = lieact::test::rng_for(502);
  const std::uint32_t n = count(100000, 1500);
  std::uint32_t bad_sqrt = 0;
  std::uint32_t bad_hyp = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::int64_t r = random_raw(rng);
    const W x = W::from_raw(r < 0 ? -r : r);
    const W s = lieact::sqrt(x);
    // correctly rounded: (s - 1/2)^2 <= x 2^32 < (s + 1/2)^2 on raw values, i.e.
    // s^2 - s < x 2^32 <= s^2 + s (ties impossible: x 2^32 is an integer).
    const std::uint64_t m = static_cast<std::uint64_t>(s.raw());
    const U128 rad = shl(U128{0, static_cast<std::uint64_t>(x.raw())}, 32);
    const U128 sq = mul_u64(m, m);
    const U128 lo = sub(sq, U128{0, m});
    const U128 hi = add(sq, U128{0, m});
    if (!(less(lo, rad) && !less(hi, rad)) && x.raw() != 0) ++bad_sqrt;
    // hypot3 on the motion envelope (entries up to 2^20) against long double.
    const double c[3] = {rng.uniform(-1, 1) * std::ldexp(1.0, -static_cast<int>(rng.below(50))),
                         rng.uniform(-1, 1) * std::ldexp(1.0, -static_cast<int>(rng.below(50))),
                         rng.uniform(-1, 1) * std::ldexp(1.0, 20 - static_cast<int>(rng.below(70)))};
    const W v[3] = {W(c[0]), W(c[1]), W(c[2])};
    const W h = lieact::ScalarTraits<W>::hypot3(v[0], v[1], v[2]);
    const long double e0 = static_cast<long double>(v[0].raw());
    const long double e1 = static_cast<long double>(v[1].raw());
    const long double e2 = static_cast<long double>(v[2].raw());
    const long double exact = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
    const long double err = std::fabs(static_cast<long double>(h.raw()) - exact);
    // 0.5 LSB plus the long double rounding of the reference (64-bit mantissa on x86,
    // 53 on the boards: relative 2^-52 of values < 2^53 LSB).
    if (!(err <= 0.5L + exact * 0x1.0p-51L)) ++bad_hyp;
  }
  lieact::test::print_u64("cases", n);
  lieact::test::print_u64("sqrt not correctly rounded", bad_sqrt);
  lieact::test::print_u64("hypot3 beyond 0.5 LSB", bad_hyp);
  LIEACT_CHECK(bad_sqrt == 0);
  LIEACT_CHECK(bad_hyp == 0);
  // tiny vectors keep their precision (x^2 would be 0 in Q32): |(3, 4, 0) LSB| = 5 LSB
  LIEACT_CHECK(lieact::ScalarTraits<W>::hypot3(W::from_raw(3), W::from_raw(4), W(0)).raw() == 5);
  // large entries: pre-shifted, still within 4 LSB
  const W big = lieact::ScalarTraits<W>::hypot3(W(1e9), W(1e9), W(0));
  LIEACT_CHECK_NEAR(big.to_double(), 1e9 * std::sqrt(2.0), 4 * 0x1.0p-32 * 1e9);
  LIEACT_CHECK(lieact::ScalarTraits<W>::hypot3(W::max(), W::max(), W(0)) == W::max());
}

LIEACT_TEST(wide_fixed_matches_double_on_motion_quantities) {
  // The planner's typical expressions in SI units (T = 1 ms, J up to 1e4): relative error of
  // the fixed result against double of the same (converted) inputs.
  auto rng = lieact::test::rng_for(503);
  const std::uint32_t n = count(20000, 500);
  double worst = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double J = std::exp(rng.uniform(0.0, std::log(1e4)));
    const double v = rng.uniform(-5, 5);
    const double T = 1e-3;
    const W Jw(J), vw(v), Tw(T);
    const double ref = 2.0 * vw.to_double() / Jw.to_double();
    const double got = (W(2) * vw / Jw).to_double();
    const double e = std::fabs(got - ref) / 0x1.0p-32;
    worst = e > worst ? e : worst;
    const double ref2 = Jw.to_double() * Tw.to_double();
    const double got2 = (Jw * Tw).to_double();
    const double e2 = std::fabs(got2 - ref2) / 0x1.0p-32;
    worst = e2 > worst ? e2 : worst;
  }
  lieact::test::print_value("max error of 2v/J and J T (LSB)", worst);
  LIEACT_CHECK_LE(worst, 1.0 + 1e-6);
}

}  // namespace

LIEACT_TEST(wide_fixed_hypot3_le_exact) {
  auto rng = lieact::test::rng_for(505);
  const std::uint32_t n = count(100000, 1500);
  std::uint32_t bad = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const W v[3] = {W::from_raw(random_raw(rng) >> 2), W::from_raw(random_raw(rng) >> 2),
                    W::from_raw(random_raw(rng) >> 2)};
    const W h = lieact::ScalarTraits<W>::hypot3(v[0], v[1], v[2]);
    // around the rounded norm: h - 1 LSB is below the exact norm only if h rounded up, etc.
    for (int dr = -1; dr <= 1; ++dr) {
      const W r = W::from_raw(h.raw() + dr);
      if (r.raw() < 0) {  // |x| <= negative: never
        if (lieact::ScalarTraits<W>::hypot3_le(v[0], v[1], v[2], r)) ++bad;
        continue;
      }
      const long double e0 = static_cast<long double>(v[0].raw());
      const long double e1 = static_cast<long double>(v[1].raw());
      const long double e2 = static_cast<long double>(v[2].raw());
      const long double rr = static_cast<long double>(r.raw());
      const long double sum = e0 * e0 + e1 * e1 + e2 * e2;
      const long double rsq = rr * rr;
      // decide only where long double is exact enough (relative gap > 2^-50)
      if (std::fabs(sum - rsq) <= sum * 0x1.0p-50L) continue;
      if (lieact::ScalarTraits<W>::hypot3_le(v[0], v[1], v[2], r) != (sum <= rsq)) ++bad;
    }
  }
  lieact::test::print_u64("hypot3_le disagreements with the exact comparison", bad);
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(wide_fixed_div_128_64_matches_bitwise) {
  // the digit-estimate division against the 64-step restoring reference, on numerators and
  // divisors with random magnitudes (n.hi < d), including divisors with few significant bits
  using namespace lieact::detail::wide;
  auto rng = lieact::test::rng_for(506);
  const std::uint32_t n = count(200000, 3000);
  std::uint32_t bad = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint64_t d = rng.next_u64() >> rng.below(64);
    if (d == 0) d = 1;
    const std::uint64_t hi = (rng.next_u64() >> rng.below(64)) % d;
    const std::uint64_t lo = rng.next_u64() >> rng.below(64);
    std::uint64_t r1 = 0;
    std::uint64_t r2 = 0;
    const std::uint64_t q1 = div_128_64(U128{hi, lo}, d, r1);
    const std::uint64_t q2 = div_128_64_bitwise(U128{hi, lo}, d, r2);
    if (q1 != q2 || r1 != r2) ++bad;
  }
  lieact::test::print_u64("div_128_64 != bitwise reference", bad);
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(wide_fixed_isqrt_128_matches_bitwise) {
  // the Newton-step square root against the bitwise reference: radicands with random
  // magnitudes below 2^126, perfect squares and their neighbours (where floor and the
  // rounding change), and the normalisation edges (top word just above / below 2^64)
  using namespace lieact::detail::wide;
  auto rng = lieact::test::rng_for(507);
  const std::uint32_t n = count(200000, 3000);
  std::uint32_t bad = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    U128 x{(rng.next_u64() >> 2) >> rng.below(64), rng.next_u64() >> rng.below(64)};
    const std::uint32_t kind = static_cast<std::uint32_t>(rng.below(4));
    if (kind == 1) {  // r^2 + e, r^2 - e, (r + 1/2)^2 neighbours
      const std::uint64_t r = (rng.next_u64() >> 1) >> rng.below(63);
      const U128 sq = mul_u64(r, r);
      const std::uint64_t e = rng.below(3);
      x = (rng.next_u64() & 1u) != 0 ? add(sq, U128{0, e + (rng.below(2) != 0 ? r : 0)}) : sq;
      if (!less(x, U128{std::uint64_t{1} << 62, 0})) x = shr(x, 2);
    } else if (kind == 2) {  // top word 0, 1, or a single high bit
      x.hi = rng.below(3);
    }
    if (isqrt_128_round(x) != isqrt_128_round_bitwise(x)) ++bad;
  }
  const U128 edges[] = {{0, 0}, {0, 1}, {0, ~std::uint64_t{0}}, {1, 0}, {1, ~std::uint64_t{0}},
                        {(std::uint64_t{1} << 62) - 1, ~std::uint64_t{0}}, {std::uint64_t{1} << 60, 0},
                        mul_u64((std::uint64_t{1} << 63) - 1, (std::uint64_t{1} << 63) - 1)};
  for (const U128& e : edges) {
    if (isqrt_128_round(e) != isqrt_128_round_bitwise(e)) ++bad;
  }
  lieact::test::print_u64("isqrt_128_round != bitwise reference", bad);
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(wide_fixed_isqrt_128_one_division_matches_bitwise) {
  // the one-division square root (isqrt_128_round_one_division, behind WideFixed's sqrt and
  // hypot3) against the bitwise reference: the radicands of wide_fixed_isqrt_128_matches_bitwise,
  // top words s1^2 + 2 s1 (r1 = 2 s1: the quotient 2^32 case) and s1^2 (r1 = 0) at every even
  // normalisation shift, and Q40 radicands x 2^40 (WideFixed<40>::sqrt) against isqrt_128_round
  using namespace lieact::detail::wide;
  auto rng = lieact::test::rng_for(513);
  const std::uint32_t n = count(400000, 6000);
  std::uint32_t bad = 0;
  const auto check = [&](U128 x) {
    if (isqrt_128_round_one_division(x) != isqrt_128_round_bitwise(x)) ++bad;
  };
  for (std::uint32_t i = 0; i < n; ++i) {
    U128 x{(rng.next_u64() >> 2) >> rng.below(64), rng.next_u64() >> rng.below(64)};
    const std::uint32_t kind = static_cast<std::uint32_t>(rng.below(5));
    if (kind == 1) {  // r^2 + e, r^2 - e, (r + 1/2)^2 neighbours
      const std::uint64_t r = (rng.next_u64() >> 1) >> rng.below(63);
      const U128 sq = mul_u64(r, r);
      const std::uint64_t e = rng.below(3);
      x = (rng.next_u64() & 1u) != 0 ? add(sq, U128{0, e + (rng.below(2) != 0 ? r : 0)}) : sq;
      if (!less(x, U128{std::uint64_t{1} << 62, 0})) x = shr(x, 2);
    } else if (kind == 2) {  // top word 0, 1, or a single high bit
      x.hi = rng.below(3);
    } else if (kind == 3) {  // normalised top word s1^2 + 2 s1 or s1^2, shifted back by 2j
      const std::uint64_t s1 = (std::uint64_t{1} << 31) | (rng.next_u64() >> 33) | (rng.below(4) == 0 ? 0x7fffffffu : 0u);
      const U128 m{s1 * s1 + (rng.below(2) != 0 ? 2 * s1 : 0), rng.below(3) == 0 ? ~std::uint64_t{0} : rng.next_u64()};
      x = shr(m, 2 * static_cast<int>(1 + rng.below(31)));
    } else if (kind == 4) {  // x 2^40 for a raw Q40 value x
      x = shl(U128{0, rng.next_u64() >> (1 + rng.below(63))}, 40);
      if (isqrt_128_round_one_division(x) != isqrt_128_round(x)) ++bad;
    }
    check(x);
  }
  const U128 edges[] = {{0, 0}, {0, 1}, {0, ~std::uint64_t{0}}, {1, 0}, {1, ~std::uint64_t{0}},
                        {(std::uint64_t{1} << 62) - 1, ~std::uint64_t{0}}, {std::uint64_t{1} << 60, 0},
                        {(std::uint64_t{1} << 62) - 1, 0}, {0x3fffffffffffffffull >> 2, ~std::uint64_t{0}},
                        mul_u64((std::uint64_t{1} << 63) - 1, (std::uint64_t{1} << 63) - 1)};
  for (const U128& e : edges) check(e);
  lieact::test::print_u64("isqrt_128_round_one_division != bitwise reference", bad);
  LIEACT_CHECK(bad == 0);
}

LIEACT_TEST(wide_fixed_hypot3_le_bounds_decide_as_the_squares) {
  // hypot3_le's shortcuts (max |x_i| > r: false; sum |x_i| <= r: true) against the exact
  // comparison of the squares (128-bit) on vectors and radii of unrelated sizes, so that the
  // vector is often far outside or inside the ball, with zero and equal components
  using namespace lieact::detail::wide;
  auto rng = lieact::test::rng_for(514);
  const std::uint32_t n = count(200000, 3000);
  std::uint32_t bad = 0;
  std::uint32_t decided = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    W v[3];
    for (W& c : v) {
      const std::uint32_t k = static_cast<std::uint32_t>(rng.below(4));
      c = W::from_raw(k == 0 ? 0 : random_raw(rng) >> 2);
    }
    if (rng.below(4) == 0) v[1] = v[0];
    const W r = W::from_raw(rng.below(3) == 0 ? static_cast<std::int64_t>(mag(v[rng.below(3)].raw()))
                                              : (random_raw(rng) & 0x3fffffffffffffffll));
    const U128 s = add(add(mul_u64(mag(v[0].raw()), mag(v[0].raw())), mul_u64(mag(v[1].raw()), mag(v[1].raw()))),
                       mul_u64(mag(v[2].raw()), mag(v[2].raw())));
    const std::uint64_t rr = static_cast<std::uint64_t>(r.raw());
    const bool exact = !less(mul_u64(rr, rr), s);
    const bool got = lieact::ScalarTraits<W>::hypot3_le(v[0], v[1], v[2], r);
    if (got != exact) ++bad;
    const std::uint64_t m0 = mag(v[0].raw()), m1 = mag(v[1].raw()), m2 = mag(v[2].raw());
    if (m0 > rr || m1 > rr || m2 > rr || m0 + m1 + m2 <= rr) ++decided;
  }
  lieact::test::print_u64("cases decided by a bound", decided);
  lieact::test::print_u64("hypot3_le != exact comparison of squares", bad);
  LIEACT_CHECK(bad == 0);
}
