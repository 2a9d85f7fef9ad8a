/// The MXT backend on fixed point (the Cortex-M3 image): the integer binary32 conversions of
/// hal/mxt/binary32.hpp against the platform's own floating-point conversions, over seeded
/// random values and the edge cases written out by hand. The reference is double through the
/// platform's conversions (the C library and, on the boards, libgcc's soft float: an
/// implementation independent of the integer code), magnitudes above 53 bits rounded to odd
/// first so that the one rounding to float stays correct. Then MxtArm<LieFixed, 6> against the
/// model.
#include <lieact/control/fixed_config.hpp>
#include <lieact/hal/control_loop.hpp>
#include <lieact/hal/mxt/binary32.hpp>
#include <lieact/hal/mxt/chain_pose.hpp>
#include <lieact/hal/sim/sim_gripper.hpp>
#include <lieact/hal/mxt/mxt_arm.hpp>
#include <lieact/hal/mxt/sim_peer.hpp>
#include <lieact/hal/sim/sim_clock.hpp>
#include <lieact/hal/sim/sim_datagram.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/lie/types.hpp>
#include <lieact_test/test.hpp>

#include <algorithm>
#include <bit>
#include <cfenv>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

namespace {

using namespace lieact::hal;
using namespace lieact::hal::mxt;
namespace b32 = lieact::hal::mxt::binary32;

// The references are double on every platform (x87's long double is not one under valgrind,
// which computes it in 64 bits). A magnitude of more than 53 bits is first rounded to odd at 53
// bits (the bits below OR-ed into the last one): with at least two bits more than binary32's
// 24, the one rounding of that double to float is then the correctly rounded n 2^e.
using Ref = double;
#if LDBL_MANT_DIG >= 64
constexpr int kRandomCases = 200000;
#else
constexpr int kRandomCases = 20000;  // soft float under QEMU
#endif
constexpr int kRefBits = 63;  // magnitudes of the random cases: 1 to 63 bits

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

/// The reference of from_scaled: n 2^e in double (exact, or rounded to odd at 53 bits), one
/// rounding to float by the platform's conversion.
std::uint32_t ref_from_scaled(std::int64_t n, int e) {
  std::uint64_t m = n < 0 ? 0u - static_cast<std::uint64_t>(n) : static_cast<std::uint64_t>(n);
  const int extra = std::bit_width(m) > 53 ? std::bit_width(m) - 53 : 0;
  if (extra > 0) m = (m >> extra) | ((m & ((std::uint64_t{1} << extra) - 1u)) != 0 ? 1u : 0u);
  const double x = std::ldexp(static_cast<double>(m), e + extra);  // exact: m < 2^53, |e| < 450
  return bits(static_cast<float>(n < 0 ? -x : x));
}

/// The reference of to_scaled: v 2^frac / div in Ref (exact for div = 1; for div = 1000 the
/// division is correctly rounded, so a half-integer quotient stays one, and no other lands on
/// one: it lies at least 2^s / 1000 away, far above Ref's rounding), nearbyint to even.
b32::Scaled ref_to_scaled(std::uint32_t w, int frac, std::uint32_t div, std::int32_t lo, std::int32_t hi) {
  b32::Scaled r;
  const float f = std::bit_cast<float>(w);
  if (!std::isfinite(f)) {
    r.reason = b32::Reason::NonFinite;
    return r;
  }
  const Ref x = std::nearbyint(std::ldexp(static_cast<Ref>(f), frac) / static_cast<Ref>(div));
  if (x < static_cast<Ref>(lo) || x > static_cast<Ref>(hi)) {
    r.reason = b32::Reason::OutOfRange;
    r.value = x < static_cast<Ref>(lo) ? lo : hi;
    return r;
  }
  r.value = static_cast<std::int32_t>(x);
  return r;
}

using lieact::test::print;
using lieact::test::print_u64;
using lieact::test::print_value;

LIEACT_TEST(binary32_from_scaled_edge_cases) {
#if LDBL_MANT_DIG >= 64
  LIEACT_CHECK(std::fegetround() == FE_TONEAREST);
#endif
  struct Case {
    std::int64_t n;
    int e;
    std::uint32_t want;
  };
  const Case cases[] = {
      {0, 0, 0x00000000u},                      // +0 (an integer zero has no sign)
      {1, 0, 0x3F800000u},                      // 1
      {-3, -1, 0xBFC00000u},                    // -1.5
      {(1 << 24) + 1, 0, 0x4B800000u},          // 2^24 + 1: the tie, to the even 2^24
      {(1 << 24) + 3, 0, 0x4B800002u},          // 2^24 + 3: the tie, to the even 2^24 + 4
      {(1 << 25) - 1, 0, 0x4C000000u},          // rounds up to the next power of two
      {1, -149, 0x00000001u},                   // the smallest subnormal
      {-1, -149, 0x80000001u},
      {1, -150, 0x00000000u},                   // half of it: the tie, to the even 0
      {-1, -150, 0x80000000u},                  // -0
      {3, -150, 0x00000002u},                   // 1.5 of it: the tie, to the even 2
      {1, -151, 0x00000000u},
      {(1 << 23) - 1, -149, 0x007FFFFFu},       // the largest subnormal
      {(1 << 24) - 1, -150, 0x00800000u},       // rounds up into the smallest normal
      {1, -126, 0x00800000u},                   // the smallest normal
      {(1 << 24) - 1, 104, 0x7F7FFFFFu},        // the largest finite value
      {(1 << 25) - 1, 103, 0x7F800000u},        // above it by half an ulp: infinity
      {-1, 128, 0xFF800000u},                   // -2^128: -infinity
      {1, 127, 0x7F000000u},                    // 2^127
      {std::numeric_limits<std::int64_t>::min(), 0, 0xDF000000u},  // -2^63
      {std::numeric_limits<std::int64_t>::max(), 0, 0x5F000000u},  // 2^63 - 1 rounds to 2^63
      {1, -400, 0x00000000u},
      {1, 400, 0x7F800000u},
      {268435456, -28, 0x3F800000u},            // Q28 1.0
      {843314857, -28, 0x40490FDBu},            // Q28 of pi: float(pi)
  };
  for (const Case& c : cases) {
    const std::uint32_t got = b32::from_scaled(c.n, c.e);
    if (got != c.want) {
      print_u64("from_scaled n (as u64)", static_cast<std::uint64_t>(c.n));
      print_u64("  got bits", got);
    }
    LIEACT_CHECK(got == c.want);
    LIEACT_CHECK(got == ref_from_scaled(c.n, c.e));
  }
  // constexpr: usable at compile time.
  static_assert(b32::from_scaled(1, 0) == 0x3F800000u && b32::from_scaled(-1, -150) == 0x80000000u);
}

LIEACT_TEST(binary32_from_scaled_matches_the_host) {
  auto rng = lieact::test::rng_for(0xb32);
  const int n_cases = kRandomCases * static_cast<int>(lieact::test::scale());
  int bad = 0, subnormal = 0, infinite = 0, ties = 0;
  for (int k = 0; k < n_cases; ++k) {
    // Magnitudes of 1 to 63 bits, both signs, exponents across the whole binary32 range.
    const int len = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(kRefBits)));
    std::uint64_t m = rng.next_u64() >> (64 - len);
    if (len > 25 && rng.below(4) == 0) {  // exact ties and near-ties at the 24-bit cut
      const int cut = len - 24;
      m = (m & ~((std::uint64_t{1} << cut) - 1u)) | (std::uint64_t{1} << (cut - 1)) | rng.below(2);
      ++ties;
    }
    const std::int64_t n = rng.below(2) != 0 ? -static_cast<std::int64_t>(m) : static_cast<std::int64_t>(m);
    const int e = -220 + static_cast<int>(rng.below(360));
    const std::uint32_t got = b32::from_scaled(n, e);
    const std::uint32_t want = ref_from_scaled(n, e);
    if ((got & 0x7F800000u) == 0 && (got & 0x7FFFFFu) != 0) ++subnormal;
    if ((got & 0x7FFFFFFFu) == 0x7F800000u) ++infinite;
    if (got != want && bad++ < 5) {
      print_u64("from_scaled n (as u64)", static_cast<std::uint64_t>(n));
      print_value("  e", e);
      print_u64("  got bits", got);
      print_u64("  want bits", want);
    }
  }
  print_u64("binary32 from_scaled: cases", static_cast<std::uint64_t>(n_cases));
  print_u64("  subnormal results", static_cast<std::uint64_t>(subnormal));
  print_u64("  infinite results", static_cast<std::uint64_t>(infinite));
  print_u64("  at the rounding cut", static_cast<std::uint64_t>(ties));
  print_u64("  differ from the reference", static_cast<std::uint64_t>(bad));
  LIEACT_CHECK(bad == 0);
  LIEACT_CHECK(subnormal > 100 && infinite > 100);
}

LIEACT_TEST(binary32_to_scaled_edge_cases) {
  constexpr std::int32_t kLo = std::numeric_limits<std::int32_t>::min(), kHi = std::numeric_limits<std::int32_t>::max();
  struct Case {
    std::uint32_t w;
    std::uint32_t div;
    std::int32_t want;
    b32::Reason reason;
  };
  using R = b32::Reason;
  const Case cases[] = {
      {0x00000000u, 1, 0, R::Ok},                // +0
      {0x80000000u, 1, 0, R::Ok},                // -0: 0 (fixed point has one zero)
      {0x00000001u, 1, 0, R::Ok},                // the smallest subnormal
      {0x807FFFFFu, 1, 0, R::Ok},                // the largest negative subnormal
      {0x3F800000u, 1, 268435456, R::Ok},        // 1
      {0xC0490FDBu, 1, -843314880, R::Ok},       // -float(pi) (exact in Q28: 24 bits at 2^-22)
      {0x31000000u, 1, 0, R::Ok},                // 2^-29: half of Q28's step, the tie to the even 0
      {0x31400000u, 1, 1, R::Ok},                // 0.75 steps
      {0x31C00000u, 1, 2, R::Ok},                // 1.5 steps: the tie to the even 2
      {0x32200000u, 1, 2, R::Ok},                // 2.5 steps: the tie to the even 2
      {0xB1C00000u, 1, -2, R::Ok},
      {0x41000000u, 1, kHi, R::OutOfRange},      // 8 = 2^31 raw: one above the largest
      {0xC1000000u, 1, kLo, R::Ok},              // -8 = -2^31 raw: the smallest, exact
      {0x7F7FFFFFu, 1, kHi, R::OutOfRange},      // the largest finite value
      {0xFF7FFFFFu, 1, kLo, R::OutOfRange},
      {0x7F800000u, 1, 0, R::NonFinite},         // +inf
      {0xFF800000u, 1, 0, R::NonFinite},         // -inf
      {0x7FC00000u, 1, 0, R::NonFinite},         // quiet NaN
      {0x7F800001u, 1, 0, R::NonFinite},         // signalling NaN
      {0xFFFFFFFFu, 1, 0, R::NonFinite},         // negative NaN
      {0x447A0000u, 1000, 268435456, R::Ok},     // 1000 mm = 1 m
      {0xC4FA0000u, 1000, -536870912, R::Ok},    // -2000 mm
      {0x3F800000u, 1000, 268435, R::Ok},        // 1 mm: 268435.456 steps
  };
  for (const Case& c : cases) {
    const b32::Scaled got = b32::to_scaled(c.w, 28, c.div, kLo, kHi);
    const b32::Scaled ref = ref_to_scaled(c.w, 28, c.div, kLo, kHi);
    if (got.value != c.want || got.reason != c.reason) {
      print_u64("to_scaled word", c.w);
      print_value("  got", got.value);
      print(b32::to_string(got.reason));
    }
    LIEACT_CHECK(got.value == c.want && got.reason == c.reason);
    LIEACT_CHECK(got.value == ref.value && got.reason == ref.reason);
  }
  // A narrower range saturates at its bounds with the reason.
  const b32::Scaled s = b32::to_scaled(0x40400000u, 28, 1, -(1 << 29), 1 << 29);  // 3 rad in [-2, 2]
  LIEACT_CHECK(s.value == (1 << 29) && s.reason == R::OutOfRange);
  const b32::Scaled t = b32::to_scaled(0xC0400000u, 28, 1, -(1 << 29), 1 << 29);
  LIEACT_CHECK(t.value == -(1 << 29) && t.reason == R::OutOfRange);
  LIEACT_CHECK(std::string_view(b32::to_string(R::NonFinite)) == "non-finite");
}

LIEACT_TEST(binary32_to_scaled_matches_the_host) {
  auto rng = lieact::test::rng_for(0x2b32);
  const int n_cases = kRandomCases * static_cast<int>(lieact::test::scale());
  int bad = 0;
  int reasons[3] = {0, 0, 0};
  const std::int32_t kNarrow = 3 << 28;
  for (int k = 0; k < n_cases; ++k) {
    // Half the cases any 32 bits (every exponent, NaN and inf included), half within +-16 of
    // the value's range (exponents 100-131), where the rounding and the bounds matter.
    std::uint32_t w = static_cast<std::uint32_t>(rng.next_u64());
    if (rng.below(2) == 0) w = (w & 0x807FFFFFu) | ((100u + static_cast<std::uint32_t>(rng.below(32))) << 23);
    const std::uint32_t div = rng.below(2) != 0 ? 1u : 1000u;
    const bool narrow = rng.below(4) == 0;
    const std::int32_t lo = narrow ? -kNarrow : std::numeric_limits<std::int32_t>::min();
    const std::int32_t hi = narrow ? kNarrow : std::numeric_limits<std::int32_t>::max();
    const b32::Scaled got = b32::to_scaled(w, 28, div, lo, hi);
    const b32::Scaled want = ref_to_scaled(w, 28, div, lo, hi);
    ++reasons[static_cast<int>(got.reason)];
    if ((got.value != want.value || got.reason != want.reason) && bad++ < 5) {
      print_u64("to_scaled word", w);
      print_u64("  div", div);
      print_value("  got", got.value);
      print_value("  want", want.value);
    }
  }
  print_u64("binary32 to_scaled: cases", static_cast<std::uint64_t>(n_cases));
  print_u64("  ok", static_cast<std::uint64_t>(reasons[0]));
  print_u64("  non-finite", static_cast<std::uint64_t>(reasons[1]));
  print_u64("  out of range", static_cast<std::uint64_t>(reasons[2]));
  print_u64("  differ from the reference", static_cast<std::uint64_t>(bad));
  LIEACT_CHECK(bad == 0);
  LIEACT_CHECK(reasons[0] > n_cases / 10 && reasons[1] > n_cases / 2000 && reasons[2] > n_cases / 10);
}

/// Every Q28 value that fits in 24 bits comes back exactly; the others come back as the Q28 of
/// their nearest float, i.e. within half a float ulp, and the float is the host's cast.
LIEACT_TEST(binary32_q28_round_trip) {
  using lieact::LieFixed;
  using W = WireScalar<LieFixed>;
  auto rng = lieact::test::rng_for(0x28);
  int bad = 0;
  for (int k = 0; k < kRandomCases / 2; ++k) {
    const std::int32_t raw = static_cast<std::int32_t>(rng.next_u64());
    const LieFixed v = LieFixed::from_raw(raw);
    const std::uint32_t w = W::word(v);
    if (w != bits(v.to_float())) ++bad;
    const std::int32_t back = W::value(w).raw();
    const std::int64_t err = static_cast<std::int64_t>(back) - raw;
    const auto mag = static_cast<std::uint64_t>(raw < 0 ? -static_cast<std::int64_t>(raw) : raw);
    const int width = static_cast<int>(std::bit_width(mag));
    const std::int64_t ulp_raw = std::int64_t{1} << (width > 24 ? width - 24 : 0);
    if (!W::representable(w) && raw != std::numeric_limits<std::int32_t>::max()) ++bad;
    if ((err < 0 ? -err : err) * 2 > ulp_raw) ++bad;
    if (raw > -(1 << 24) && raw < (1 << 24) && back != raw) ++bad;
  }
  LIEACT_CHECK(bad == 0);
  // Raw values near the top round up to 8.0 = 2^31 raw, which Q28 cannot hold.
  LIEACT_CHECK(!W::representable(W::word(LieFixed::from_raw(std::numeric_limits<std::int32_t>::max()))));
  LIEACT_CHECK(W::value(W::word(LieFixed::from_raw(std::numeric_limits<std::int32_t>::min()))).raw() ==
               std::numeric_limits<std::int32_t>::min());
  // The period in Q28 seconds from the nanoseconds.
  LIEACT_CHECK(W::seconds(7'110'000).raw() == 1908576);  // round(0.00711 2^28)
  LIEACT_CHECK(W::span(7'110'000, 3).raw() == 5725728);  // round(0.02133 2^28)
}

// MxtArm<LieFixed, 6> against the controller model (which works in float, as a CR controller).

constexpr lieact::TimeNs kPeriod = 7'110'000;
using FArm = MxtArm<lieact::LieFixed, 6>;
using FVec = FArm::Vector;

struct FixedRig {
  SimDatagramNetwork<2, 8> net;
  SimClock clock{1'000'000'000};
  SimPeer<> peer;
  FArm arm;
  explicit FixedRig(const FArm::Config& c) : peer(net.socket(1), controller(), 7), arm(net.socket(0), clock, c) {
    LIEACT_CHECK(peer.open() == HalStatus::Ok);
  }
  static ControllerConfig controller() {
    const auto m = lieact::models::rv6s<float>();
    return controller_config(m.limits, m.ready, kPeriod);
  }
  static FArm::Config config() {
    const auto m = lieact::models::rv6s<lieact::LieFixed>();
    FArm::Config c;
    c.period_ns = kPeriod;
    c.check_limits = true;
    c.q_min = m.limits.lower;
    c.q_max = m.limits.upper;
    c.limit_step = true;
    c.qd_max = m.limits.velocity;
    return c;
  }
  HalStatus loop(const FVec& q, JointFeedback<lieact::LieFixed, 6>& fb) {
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
    const HalStatus s = arm.read_feedback(fb);
    (void)arm.command(q, clock.now());
    return s;
  }
};

/// The joints the model received are the nearest floats of the fixed set-points (bit for bit,
/// the host's cast), the feedback is the nearest Q28 of the model's float encoders, the step
/// limit holds in Q28 seconds, and nothing else changes: handshake, one datagram per cycle,
/// the end on stop.
LIEACT_TEST(mxt_arm_fixed_point_against_model) {
  using lieact::LieFixed;
  FixedRig r(FixedRig::config());
  LIEACT_CHECK(FixedRig::config().valid());
  LIEACT_CHECK(r.arm.start() == HalStatus::Ok);
  const auto ready = lieact::models::rv6s<LieFixed>().ready;
  JointFeedback<LieFixed, 6> fb;
  FVec q = ready;
  auto rng = lieact::test::rng_for(0xf1);
  int ok = 0, bad_bits = 0, bad_feedback = 0;
  FVec sent = r.arm.setpoint();
  for (int k = 0; k < 400; ++k) {
    // A seeded walk of small steps (within the per-cycle limit), raw Q28 values.
    for (int i = 0; i < 6; ++i) q(i) = LieFixed::from_raw(q(i).raw() + static_cast<std::int32_t>(rng.below(2000001)) - 1000000);
    if (r.loop(q, fb) == HalStatus::Ok) {
      ++ok;
      for (int i = 0; i < 6; ++i)
        if (fb.q(i).raw() != b32::to_scaled(bits(r.peer.model().encoder()[static_cast<std::size_t>(i)]), 28, 1, INT32_MIN, INT32_MAX).value)
          ++bad_feedback;
    }
    if (k > 0) {
      const Datagram& d = r.peer.last_command();
      for (int i = 0; i < 6; ++i)
        if (d.payload.axis[static_cast<std::size_t>(i)] != bits(sent(i).to_float())) ++bad_bits;
    }
    sent = r.arm.setpoint();  // the model receives it in the next cycle
  }
  LIEACT_CHECK(ok >= 398);
  LIEACT_CHECK(bad_bits == 0);
  LIEACT_CHECK(bad_feedback == 0);
  LIEACT_CHECK(r.arm.counters().misses == 0u && r.arm.counters().implausible == 0u);
  LIEACT_CHECK(r.peer.model().error() == ControllerError::None);
  // A jump beyond the per-cycle limit is cut to qd_max x period in Q28 seconds.
  FVec far = r.arm.setpoint();
  far(0) = far(0) + LieFixed(1);
  const LieFixed before = r.arm.setpoint()(0);
  static_cast<void>(r.loop(far, fb));
  const std::int64_t step = static_cast<std::int64_t>(r.arm.setpoint()(0).raw()) - before.raw();
  const std::int64_t want = (FixedRig::config().qd_max(0) * WireScalar<LieFixed>::seconds(kPeriod)).raw();
  LIEACT_CHECK(step == want);
  LIEACT_CHECK(r.arm.counters().rate_limited >= 1u);
  r.arm.stop();
  r.peer.pump(r.clock.now());
  LIEACT_CHECK(r.peer.last_command().command == 255);
}

/// A reply whose joint Q28 cannot hold (|q| >= 8 rad, finite) is dropped as implausible even
/// without the range check, rather than taken saturated.
LIEACT_TEST(mxt_arm_fixed_point_refuses_unrepresentable_feedback) {
  using lieact::LieFixed;
  FArm::Config c = FixedRig::config();
  c.check_limits = false;
  c.limit_step = false;
  SimDatagramNetwork<2, 8> net;
  SimClock clock{1'000'000'000};
  DatagramSocket& peer = net.socket(1);
  LIEACT_CHECK(peer.open(c.robot) == HalStatus::Ok);
  FArm arm(net.socket(0), clock, c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  std::uint8_t buf[kDatagramSize + 1];
  std::size_t n = 0;
  Endpoint from{};
  LIEACT_CHECK(peer.receive(buf, sizeof buf, n, from) == HalStatus::Ok && n == kDatagramSize);
  const Decoded hs = decode(buf, n, false);
  LIEACT_CHECK(hs.ok());
  Datagram reply = hs.value;
  reply.set_monitor_type(0, DataType::Joint);
  for (int s = 0; s < 3; ++s)
    for (int i = 0; i < 6; ++i) reply.monitor(s).set_real(i, 0.25f);
  reply.slot2.data.set_real(2, 9.0f);  // the encoder beyond Q28
  std::uint8_t out[kDatagramSize];
  static_cast<void>(encode(reply, out, sizeof out));
  LIEACT_CHECK(peer.send_to(from, out, sizeof out) == HalStatus::Ok);
  JointFeedback<LieFixed, 6> fb;
  static_cast<void>(clock.advance(1000));
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::WouldBlock);
  LIEACT_CHECK(arm.counters().implausible == 1u && !arm.handshaken());
  // The same reply within range is taken: 0.25 rad exactly.
  reply.slot2.data.set_real(2, 0.25f);
  static_cast<void>(encode(reply, out, sizeof out));
  LIEACT_CHECK(peer.send_to(from, out, sizeof out) == HalStatus::Ok);
  LIEACT_CHECK(arm.read_feedback(fb) == HalStatus::Ok);
  LIEACT_CHECK(arm.handshaken() && fb.q(2).raw() == (1 << 26));
}

/// The fixed-point task over the fixed backend against the model: it syncs on the
/// handshake's joints and follows a relative target of 5 cm (the M3 production image's loop).
LIEACT_TEST(mxt_fixed_task_follows_a_relative_target) {
  using lieact::LieFixed;
  using lieact::control::State;
  FixedRig r(FixedRig::config());
  auto cfg = lieact::control::fixed_config<6>(lieact::models::rv6s_table, kPeriod);
  cfg.joint_filter = true;  // as the board image (controller_node.hpp, apply_node_options)
  cfg.cycle_budget_ns = kPeriod / 4 * 3;
  cfg.command_timeout_ns = 0;
  cfg.freshness = lieact::FreshnessWindow{150'000'000, 20'000'000};
  cfg.following_error = lieact::detail::lit<decltype(cfg.following_error)>(0.2);
  cfg.late_tolerance_ns = kPeriod / 2;
  auto made = lieact::control::FixedControlTask::create(cfg);
  LIEACT_CHECK(made.ok());
  SimGripper gripper;
  ControlLoop<LieFixed, 6, 16, lieact::PlanFixed> loop(r.clock, r.arm, gripper, made.value);
  LIEACT_CHECK(loop.start() == HalStatus::Ok);
  auto cycle = [&] {
    r.peer.pump(r.clock.now());
    (void)r.clock.advance(kPeriod);
    (void)loop.run_cycle();
  };
  for (int k = 0; k < 10; ++k) cycle();
  LIEACT_CHECK(made.value.synced());
  // Idle and synced for 2 s without a command (the deadman only watches a command link).
  for (int k = 0; k < 280; ++k) cycle();
  LIEACT_CHECK(made.value.state() == State::Idle);
  const std::array<float, kAxes> before = r.peer.model().commanded();
  print(lieact::control::to_string(made.value.state()));
  lieact::wire::Command<LieFixed> m;
  m.kind = lieact::wire::CommandKind::RelativeTarget;
  m.stamp = r.clock.now();
  m.increment(3) = LieFixed::from_raw(static_cast<std::int32_t>(0.05 * 268435456.0));
  LIEACT_CHECK(made.value.push_command(m, 1));
  for (int k = 0; k < 300; ++k) cycle();
  print(lieact::control::to_string(made.value.state()));
  LIEACT_CHECK(made.value.state() == State::Holding || made.value.state() == State::Following);
  LIEACT_CHECK(r.peer.model().error() == ControllerError::None);
  float moved = 0;
  for (int i = 0; i < 6; ++i) moved = std::max(moved, std::fabs(r.peer.model().commanded()[static_cast<std::size_t>(i)] - before[static_cast<std::size_t>(i)]));
  print_value("largest joint move for the 5 cm target (rad)", static_cast<double>(moved));
  LIEACT_CHECK(moved > 0.02f);
}

/// XYZ poses on fixed point: ChainPose<LieFixed>::pose_words (forward kinematics in Q28, the
/// angles by the fixed atan2, x, y, z as binary32 of the exact Q28 metres x 1000) against the
/// double chain's forward kinematics of the same joints.
LIEACT_TEST(mxt_chain_pose_words_fixed_against_double) {
  using lieact::LieFixed;
  static const auto mx = lieact::models::rv6s<LieFixed>();
  static const auto md = lieact::models::rv6s<double>();
  auto rng = lieact::test::rng_for(0x9e);
  double worst_mm = 0, worst_rot = 0;
  for (int k = 0; k < 500; ++k) {
    LieFixed q[6];
    Eigen::Matrix<double, 6, 1> qd;
    for (int i = 0; i < 6; ++i) {
      const double v = md.ready(i) + rng.uniform(-0.8, 0.8);
      q[i] = LieFixed::from_raw(static_cast<std::int32_t>(std::llround(v * 268435456.0)));
      qd(i) = static_cast<double>(q[i].raw()) / 268435456.0;  // the same joints, exactly
    }
    std::uint32_t w[6];
    ChainPose<LieFixed, 6>::pose_words(q, w, &mx.chain);
    float v[6];
    for (int i = 0; i < 6; ++i) v[i] = std::bit_cast<float>(w[i]);
    const lieact::SE3<double> t = md.chain.forward_tool(qd);
    for (int i = 0; i < 3; ++i) worst_mm = std::max(worst_mm, std::fabs(static_cast<double>(v[i]) - 1e3 * t.translation()(i)));
    double rm[9], tm[3];
    rotation_translation_of(v, rm, tm);
    for (int i = 0; i < 9; ++i) worst_rot = std::max(worst_rot, std::fabs(rm[i] - t.rotation_matrix()(i / 3, i % 3)));
  }
  print_value("fixed xyz poses: worst |x - fk| (mm)", worst_mm);
  print_value("  worst rotation entry", worst_rot);
  LIEACT_CHECK(worst_mm < 2e-4);
  LIEACT_CHECK(worst_rot < 2e-6);
}

/// MxtArm<LieFixed> in CommandMode::Pose against the model solving each pose for its joints
/// (in double): every move is XYZ, the model's joints follow the fixed set-points, no refusal.
LIEACT_TEST(mxt_arm_fixed_point_xyz_mode_against_model) {
  using lieact::LieFixed;
  static const auto mx = lieact::models::rv6s<LieFixed>();
  static const auto md = lieact::models::rv6s<double>();
  FArm::Config c = FixedRig::config();
  c.command_mode = CommandMode::Pose;
  LIEACT_CHECK(!c.valid());
  c.pose = ChainPose<LieFixed, 6>::pose_words;
  c.pose_ctx = &mx.chain;
  LIEACT_CHECK(c.valid());
  ControllerConfig cc = FixedRig::controller();
  cc.joints = ChainPose<double, 6>::joints;
  cc.joints_ctx = &md.chain;
  SimDatagramNetwork<2, 8> net;
  SimClock clock{1'000'000'000};
  SimPeer<> peer(net.socket(1), cc, 1);
  LIEACT_CHECK(peer.open() == HalStatus::Ok);
  FArm arm(net.socket(0), clock, c);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);
  JointFeedback<LieFixed, 6> fb;
  FVec q = mx.ready;
  FVec sent = q;
  double worst_joint = 0;
  int moves = 0;
  for (int k = 0; k < 300; ++k) {
    const double s = std::sin(0.01 * k);
    for (int i = 0; i < 6; ++i)
      q(i) = LieFixed::from_raw(mx.ready(i).raw() + static_cast<std::int32_t>(0.3 * s * (i % 2 == 0 ? 1 : -1) * 268435456.0));
    peer.pump(clock.now());
    (void)clock.advance(kPeriod);
    (void)arm.read_feedback(fb);
    const Datagram d = peer.last_command();
    const FVec sp = sent;
    LIEACT_CHECK(arm.command(q, clock.now()) == HalStatus::Ok);
    sent = arm.setpoint();
    if (k < 2 || d.command != 1) continue;
    LIEACT_CHECK(d.send_type == 1);
    ++moves;
    for (int i = 0; i < 6; ++i)
      worst_joint = std::max(worst_joint, std::fabs(static_cast<double>(peer.model().commanded()[static_cast<std::size_t>(i)]) -
                                                    static_cast<double>(sp(i).raw()) / 268435456.0));
  }
  print_u64("fixed xyz mode: moves", static_cast<std::uint64_t>(moves));
  print_value("  worst |model joint - set-point| (rad)", worst_joint);
  LIEACT_CHECK(moves >= 290);
  LIEACT_CHECK(worst_joint < 1e-5);
  LIEACT_CHECK(peer.model().error() == ControllerError::None && arm.counters().misses == 0u);
}

}  // namespace
