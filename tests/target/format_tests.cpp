// The board-side text formatting used by reports and the test runner, against known strings.
#include <lieact/util/format.hpp>
#include <lieact_test/test.hpp>

#include <cstring>

namespace {
bool sci_is(double v, int digits, const char* expected) {
  char buf[40];
  lieact::fmt::put_sci(buf, sizeof buf, v, digits);
  if (std::strcmp(buf, expected) != 0) {
    lieact::test::print("  got: ");
    lieact::test::print(buf);
    lieact::test::print("\n");
    return false;
  }
  return true;
}
}  // namespace

LIEACT_TEST(format_scientific_matches_printf_forms) {
  LIEACT_CHECK(sci_is(0.0, 6, "0.000000e+00"));
  LIEACT_CHECK(sci_is(-0.0, 3, "-0.000e+00"));
  LIEACT_CHECK(sci_is(1.0, 6, "1.000000e+00"));
  LIEACT_CHECK(sci_is(-1.2345678e-7, 6, "-1.234568e-07"));
  LIEACT_CHECK(sci_is(9.9999996, 6, "1.000000e+01"));
  LIEACT_CHECK(sci_is(3.141592653589793, 9, "3.141592654e+00"));
  LIEACT_CHECK(sci_is(1e300, 2, "1.00e+300"));
  LIEACT_CHECK(sci_is(2.2250738585072014e-308, 4, "2.2251e-308"));
  LIEACT_CHECK(sci_is(1.0 / 0.0, 6, "inf"));
  LIEACT_CHECK(sci_is(0.0 / 0.0, 6, "nan"));
}

LIEACT_TEST(format_integers_and_hex) {
  char buf[32];
  lieact::fmt::put_u64(buf, sizeof buf, 18446744073709551615ull);
  LIEACT_CHECK(std::strcmp(buf, "18446744073709551615") == 0);
  lieact::fmt::put_i64(buf, sizeof buf, -9223372036854775807ll - 1);
  LIEACT_CHECK(std::strcmp(buf, "-9223372036854775808") == 0);
  lieact::fmt::put_i64(buf, sizeof buf, 0);
  LIEACT_CHECK(std::strcmp(buf, "0") == 0);
  lieact::fmt::put_hex32(buf, sizeof buf, 0xE000ED28u);
  LIEACT_CHECK(std::strcmp(buf, "0xe000ed28") == 0);
}

LIEACT_TEST(rng_is_deterministic_and_uniform) {
  lieact::test::Rng a(42), b(42);
  double sum = 0;
  for (int i = 0; i < 10000; ++i) {
    const double x = a.uniform();
    LIEACT_CHECK(x == b.uniform());
    LIEACT_CHECK(x >= 0.0 && x < 1.0);
    sum += x;
  }
  LIEACT_CHECK_NEAR(sum / 10000.0, 0.5, 0.01);
  // splitmix64 reference value for state 42 (first output).
  lieact::test::Rng c(42);
  LIEACT_CHECK(c.next_u64() == 0xBDD732262FEB6E95ull);
}
