/// The board images' word parser (boards/common/include/lieact/board/options.hpp) and the
/// controllers' table (boards/apps/controller_options.hpp), against command lines written out
/// here: valid words (defaults kept for the words not given, the program name skipped, extra
/// spaces), and every refusal with the word it names: an unknown key, a word that only starts
/// like a key, a bad number (sign, fraction, hexadecimal, exponent), out of range on both sides and beyond 2^32, a
/// key given twice, an empty value, a value on a flag. The scripts' own command lines
/// (tests/hil/*.sh, lieact_hil, lieact_timing) parse with the image's table.
#include "controller_options.hpp"

#include <lieact/board/options.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>
#include <cstring>
#include <iterator>

namespace {

namespace bo = lieact::board::options;
namespace words = lieact::app::words;

constexpr bo::Option kTable[] = {
    {"cycles", "cycles", 1400, 1, 100'000, "cycles to run", bo::Kind::Number},
    {"period_us", "us", 7110, 250, 20'000, "the period", bo::Kind::Number},
    {"key", "", 0, 0, 0, "a key file", bo::Kind::Text},
    {"insecure-v1", "", 0, 0, 1, "v1 by name", bo::Kind::Flag},
};
using Words = bo::Words<std::size(kTable)>;

/// The error of parsing `cmd` (program name first) and its description.
bo::Error refusal(const char* cmd, char* line, std::size_t cap) {
  Words w(kTable);
  const bo::Error e = w.parse(cmd, true);
  w.describe_error(line, cap);
  return e;
}

bool contains(const char* text, const char* part) { return std::strstr(text, part) != nullptr; }

}  // namespace

LIEACT_TEST(board_words_valid_and_defaults) {
  Words w(kTable);
  LIEACT_CHECK(w.parse("image.elf  cycles=700   key=/tmp/k.key insecure-v1 ", true) == bo::Error::None);
  LIEACT_CHECK(w.number("cycles") == 700u);
  LIEACT_CHECK(w.number("period_us") == 7110u);  // not given: the default
  LIEACT_CHECK(w.given("cycles") && !w.given("period_us"));
  LIEACT_CHECK(w.flag("insecure-v1"));
  char path[32];
  LIEACT_CHECK(w.text("key", path, sizeof path) && std::strcmp(path, "/tmp/k.key") == 0);
  LIEACT_CHECK(!w.text("key", path, 5));  // does not fit: refused, not cut
  char line[8];
  LIEACT_CHECK(w.describe_error(line, sizeof line) == 0 && line[0] == '\0');
  // The bounds themselves are in range; the program's name is never read as a word.
  Words b(kTable);
  LIEACT_CHECK(b.parse("cycles=99 period_us=250 cycles=1", false) == bo::Error::Duplicate);
  Words c(kTable);
  LIEACT_CHECK(c.parse("period_us=5 period_us=20000 cycles=100000", true) == bo::Error::None);
  LIEACT_CHECK(c.number("period_us") == 20000u && c.number("cycles") == 100000u);
  Words e(kTable);
  LIEACT_CHECK(e.parse("", true) == bo::Error::None && e.number("cycles") == 1400u && !e.flag("insecure-v1"));
}

LIEACT_TEST(board_words_unknown_key) {
  char line[160];
  LIEACT_CHECK(refusal("img cylces=5", line, sizeof line) == bo::Error::UnknownKey);
  LIEACT_CHECK(contains(line, "unknown word 'cylces=5'"));
  // A key's prefix or extension is another key, and so unknown.
  LIEACT_CHECK(refusal("img cycle=5", line, sizeof line) == bo::Error::UnknownKey);
  LIEACT_CHECK(refusal("img cyclesx=5", line, sizeof line) == bo::Error::UnknownKey);
  LIEACT_CHECK(refusal("img insecure", line, sizeof line) == bo::Error::UnknownKey && contains(line, "'insecure'"));
  LIEACT_CHECK(refusal("img =5", line, sizeof line) == bo::Error::UnknownKey);
}

LIEACT_TEST(board_words_bad_number) {
  char line[160];
  for (const char* cmd : {"img cycles=abc", "img cycles=-5", "img cycles=1.5", "img cycles=0x10", "img cycles=7e2",
                          "img cycles=+5", "img cycles=5x", "img cycles=1,5"}) {
    LIEACT_CHECK(refusal(cmd, line, sizeof line) == bo::Error::BadNumber);
    LIEACT_CHECK(contains(line, cmd + 4) && contains(line, "not a whole number"));
    LIEACT_CHECK(contains(line, "cycles=<cycles> 1..100000, default 1400"));  // what the word takes
  }
}

LIEACT_TEST(board_words_out_of_range) {
  char line[160];
  LIEACT_CHECK(refusal("img period_us=249", line, sizeof line) == bo::Error::OutOfRange);
  LIEACT_CHECK(contains(line, "period_us=249: out of range (period_us=<us> 250..20000, default 7110)"));
  LIEACT_CHECK(refusal("img period_us=20001", line, sizeof line) == bo::Error::OutOfRange);
  LIEACT_CHECK(refusal("img cycles=0", line, sizeof line) == bo::Error::OutOfRange);
  // Numbers beyond 32 bits are out of range too (the digits saturate, they never wrap to a small value).
  for (const char* big : {"img cycles=4294967295", "img cycles=4294967296", "img cycles=4294968696", "img cycles=99999999999999999999999"})
    LIEACT_CHECK(refusal(big, line, sizeof line) == bo::Error::OutOfRange && contains(line, big + 4));
}

LIEACT_TEST(board_words_duplicate_empty_flag_value) {
  char line[160];
  LIEACT_CHECK(refusal("img cycles=5 cycles=5", line, sizeof line) == bo::Error::Duplicate);
  LIEACT_CHECK(contains(line, "cycles=5: given twice"));
  LIEACT_CHECK(refusal("img insecure-v1 insecure-v1", line, sizeof line) == bo::Error::Duplicate);
  LIEACT_CHECK(refusal("img cycles=", line, sizeof line) == bo::Error::EmptyValue && contains(line, "cycles=: no value"));
  LIEACT_CHECK(refusal("img cycles", line, sizeof line) == bo::Error::EmptyValue);
  LIEACT_CHECK(refusal("img key=", line, sizeof line) == bo::Error::EmptyValue);
  LIEACT_CHECK(refusal("img insecure-v1=1", line, sizeof line) == bo::Error::FlagWithValue);
  LIEACT_CHECK(contains(line, "insecure-v1=1: takes no value"));
  // The first bad word stops the parse: a later good word does not clear the error.
  Words w(kTable);
  LIEACT_CHECK(w.parse("img cycles=x period_us=1000", true) == bo::Error::BadNumber && w.error() == bo::Error::BadNumber);
  // A short buffer is cut, never overrun, and stays terminated.
  char small[10];
  std::memset(small, 'z', sizeof small);
  LIEACT_CHECK(refusal("img cycles=x", small, 6) == bo::Error::BadNumber);
  LIEACT_CHECK(std::strlen(small) == 5 && small[6] == 'z');
}

LIEACT_TEST(board_words_controller_tables) {
  // The command lines the scripts and tools pass to each image parse with its table.
  bo::Words<std::size(words::kMps2)> m(words::kMps2);
  LIEACT_CHECK(m.parse("lieact_controller.elf cycles=4500 period_us=7110 key=/w/k.key boot=/w/k.key.boot idle_spin=200", true) ==
               bo::Error::None);
  LIEACT_CHECK(m.number("cycles") == 4500u && m.number("idle_spin") == 200u && m.number("status_every") == 2u &&
               m.number("deadman_ms") == 500u && m.number("selffeed") == 0u);
  bo::Words<std::size(words::kMps2)> s(words::kMps2);
  LIEACT_CHECK(s.parse("lieact_controller.elf cycles=700 selffeed=1 insecure-v1", true) == bo::Error::None && s.flag("insecure-v1"));
  // run-v2-refused.sh keeps the late-cycle stop out of its security runs (default 3).
  LIEACT_CHECK(s.number("overrun_stop") == 3u);
  bo::Words<std::size(words::kMps2)> ov(words::kMps2);
  LIEACT_CHECK(ov.parse("lieact_controller.elf cycles=420 key=/k boot=/k.boot overrun_stop=1000000", true) == bo::Error::None &&
               ov.number("overrun_stop") == 1000000u);
  bo::Words<std::size(words::kMps2Mxt)> p(words::kMps2Mxt);
  LIEACT_CHECK(p.parse("lieact_controller_mxt.elf cycles=1400 ip=10.0.0.2 robot=10.0.0.1:10000 overrun_stop=1000000 key=/k boot=/k.boot",
                       true) == bo::Error::None);
  LIEACT_CHECK(p.number("overrun_stop") == 1000000u);
  bo::Words<std::size(words::kMps2Mxt)> p0(words::kMps2Mxt);
  LIEACT_CHECK(p0.parse("x.elf", true) == bo::Error::None && p0.number("cycles") == 0u);  // production: until reset
  bo::Words<std::size(words::kMps2MxtTest)> t(words::kMps2MxtTest);
  LIEACT_CHECK(t.parse("x.elf cycles=500 ip=10.0.0.2 robot=10.0.0.1:10000 overrun_stop=1000000", true) == bo::Error::None);
  // The HIL image has no host link: a link word is not one of its words.
  bo::Words<std::size(words::kMps2MxtTest)> t2(words::kMps2MxtTest);
  LIEACT_CHECK(t2.parse("x.elf insecure-v1", true) == bo::Error::UnknownKey);
  bo::Words<std::size(words::kLinux)> l(words::kLinux);
  LIEACT_CHECK(l.parse("lieact_controller cycles=420 mxt_lost_after=30 watchdog_cycles=30", true) == bo::Error::None);
  LIEACT_CHECK(l.number("mxt_lost_after") == 30u && l.number("mxt_deadline_cycles") == 2u && l.number("period_us") == 7110u);
  // Every default is inside its own range.
  for (const bo::Option& o : words::kMps2) LIEACT_CHECK(o.kind != bo::Kind::Number || (o.def >= o.min && o.def <= o.max));
  for (const bo::Option& o : words::kMps2Mxt) LIEACT_CHECK(o.kind != bo::Kind::Number || (o.def >= o.min && o.def <= o.max));
  for (const bo::Option& o : words::kLinux) LIEACT_CHECK(o.kind != bo::Kind::Number || (o.def >= o.min && o.def <= o.max));
}

namespace {

/// parse_robot of the whole text `v`.
bool robot(const char* v, words::RobotWord& r) { return words::parse_robot(v, std::strlen(v), r); }
/// parse_ipv4 of the whole text `v`.
bool ipv4(const char* v, std::uint32_t& a) { return words::parse_ipv4(v, std::strlen(v), a); }

}  // namespace

LIEACT_TEST(board_words_mxt_robot_and_addresses) {
  // robot=<a.b.c.d>[:<port>][:joint|:xyz], as the Linux controller's --robot after "mxt:".
  words::RobotWord r;
  LIEACT_CHECK(robot("10.0.0.1:10000", r) && r.ip == 0x0A000001u && r.port == 10000 && !r.xyz);
  LIEACT_CHECK(robot("192.168.0.20:10001:xyz", r) && r.ip == 0xC0A80014u && r.port == 10001 && r.xyz);
  LIEACT_CHECK(robot("10.0.0.1:10000:joint", r) && r.port == 10000 && !r.xyz);
  LIEACT_CHECK(robot("255.255.255.255:65535", r) && r.ip == 0xFFFFFFFFu && r.port == 65535);
  LIEACT_CHECK(robot("0.0.0.0:1", r) && r.ip == 0u && r.port == 1);
  // Port and mode keep their defaults when not given.
  LIEACT_CHECK(robot("10.1.2.3", r) && r.ip == 0x0A010203u && r.port == 10000 && !r.xyz);
  LIEACT_CHECK(robot("10.1.2.3:xyz", r) && r.port == 10000 && r.xyz);
  // Refused, the result untouched: anything after the port that is not a mode, a mode with
  // more after it, a bad port, a bad address.
  const words::RobotWord before = r;
  for (const char* bad : {"10.0.0.1:10000:xy", "10.0.0.1:10000:XYZ", "10.0.0.1:10000:xyzz", "10.0.0.1:10000:xyz:",
                          "10.0.0.1:10000:xyz:joint", "10.0.0.1:10000:", "10.0.0.1:10000x", "10.0.0.1:10000 ",
                          "10.0.0.1:10000:joints", "10.0.0.1::xyz", "10.0.0.1:", "10.0.0.1:0", "10.0.0.1:65536",
                          "10.0.0.1:100000", "10.0.0.1:-1", "10.0.0.1:+10", "10.0.0.256:10000", "10.0.0:10000",
                          "10.0.0.1.5:10000", "10..0.1:10000", "10.0.0.0001:10000", "a.b.c.d:10000", ":10000", ""}) {
    LIEACT_CHECK(!robot(bad, r));
    LIEACT_CHECK(r.ip == before.ip && r.port == before.port && r.xyz == before.xyz);
  }
  // ip= and mask=: the whole text is one address.
  std::uint32_t a = 7;
  LIEACT_CHECK(ipv4("10.0.0.2", a) && a == 0x0A000002u);
  LIEACT_CHECK(ipv4("255.255.255.0", a) && a == 0xFFFFFF00u);
  for (const char* bad : {"10.0.0.2:1", "10.0.0", "10.0.0.2.", "256.0.0.1", "1.2.3.4x", "", "."}) {
    LIEACT_CHECK(!ipv4(bad, a));
    LIEACT_CHECK(a == 0xFFFFFF00u);
  }
  // Only the given length is read: the text of a word, not the rest of the command line.
  LIEACT_CHECK(words::parse_robot("10.0.0.1:10000:xyz mask=1.2.3.4", 18, r) && r.xyz);
  // The words as the images read them: the value is the one on the command line.
  bo::Words<std::size(words::kMps2MxtTest)> t(words::kMps2MxtTest);
  LIEACT_CHECK(t.parse("x.elf cycles=500 robot=10.0.0.1:10000:xyz ip=10.0.0.2", true) == bo::Error::None);
  const char* v = nullptr;
  std::size_t n = 0;
  LIEACT_CHECK(t.text_view("robot", v, n) && n == 18 && words::parse_robot(v, n, r) && r.xyz && r.port == 10000);
  LIEACT_CHECK(!t.text_view("mask", v, n));  // not given
}
