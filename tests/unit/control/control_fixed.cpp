/// The control task on fixed point (docs/fixed_point.md, "The control task on fixed point"):
/// FixedControlTask = ControlTask<LieFixed, 6, 16, PlanFixed> against ControlTask<double, 6>,
/// both on the shipped UR5 model (the fixed task from the integer table builder fixed_config),
/// each closing the loop over its own ideal arm (feedback = last set-point). The same inputs
/// reach both as the same wire frames: every command and feature is encoded once and decoded
/// by the double and by the fixed-point codec.
///
/// Asserted per scenario: the same sequence of (state, reason) transitions, the transition
/// cycles within kCycleSlack of each other, the same Reject counters, the same wire states at
/// the end, and the joint set-points within kJointTol (rad) of the double run at every cycle;
/// in the normal scenarios no saturation (no set-point at the Q28 bounds, no rescaling, speed
/// override 1). The binary32 <-> Fixed<28> conversions of the codec are bit-exact against the
/// double path over a seeded fuzz; the integer ns / um conversions against Fixed(double).
/// Case counts: cases(host, board) x scale.
#include "control_support.hpp"

#include <lieact/control/fixed_config.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/crc.hpp>
#include <lieact/wire/f32_fixed.hpp>
#include <lieact_test/helpers.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

using namespace lieact;
using namespace lieact::control;
using namespace lieact::control_test;
using lieact::test::rng_for;
using wire::CommandKind;

namespace {

using Q = LieFixed;
using TD = ControlTask<double, 6>;
using TQ = FixedControlTask;

constexpr double kLsb = 0x1.0p-28;
/// Joint set-point tolerance against double during a motion (rad). The runs differ by the Q28
/// rounding of the model (DH values within 0.5 LSB), of each pose, Jacobian and DLS solve (a
/// few 1e-8 rad per increment, docs/kinematics.md) and by the Q40 rounding of the plan: its
/// durations and synchronisation factors differ from double in the last bits, which shifts the
/// trajectory in time by microseconds; at joint speeds up to pi rad/s a 10 us shift is 3e-5 rad.
/// Errors do not integrate (each increment is solved from the set-point's own forward
/// kinematics). Measured max over 8 seeds x scale 4: 9.2e-6 rad (2460 LSB); bound 2^13 LSB =
/// 3.1e-5 rad. At rest (both holding the same target) the bound is kRestTol.
constexpr double kJointTol = 8192.0 * kLsb;
/// Both at rest on the same target: the joint solutions of the same pose, apart by the Q28
/// forward kinematics (a few LSB in position, J^-1 up to ~10) and the hold jitter; 256 LSB.
constexpr double kRestTol = 256.0 * kLsb;
/// Transitions may happen some cycles apart: the fixed generator's reach tolerance is 64 LSB of
/// Q28 in rotation (2.4e-7 rad) against 64 eps of double, and its plan ends microseconds off.
/// Measured max 13 cycles (feature targets with rotation); bound 25.
constexpr int kCycleSlack = 25;

using lieact::test::cases;

template <class T>
T& fresh(const typename T::Config& cfg) noexcept {
  alignas(T) static unsigned char storage[sizeof(T)];
  static bool built = false;
  if (built) reinterpret_cast<T*>(storage)->~T();
  built = true;
  return *::new (static_cast<void*>(storage)) T(cfg);
}

/// Ideal arm of one task (as control_support's Bench, for any task type).
template <class T, typename S>
struct Arm {
  using Vec = JointVector<S, 6>;
  T& task;
  TimeNs now = 1000000000;
  TimeNs period;
  Vec q_arm;
  Vec qd_arm = Vec::Zero();
  std::uint32_t seq = 0;
  bool feedback = true;
  std::uint32_t fault_code = 0;
  bool override_q = false;  ///< report q_bad instead of the set-point
  Vec q_bad = Vec::Zero();
  const CycleOutput<S, 6>* out = nullptr;
  explicit Arm(T& t) noexcept : task(t), period(t.config().period_ns), q_arm(t.config().model.ready) {}
  const CycleOutput<S, 6>& cycle() noexcept {
    CycleInput<S, 6> in;
    in.now = now;
    in.arm.time = now;
    in.arm.sequence = ++seq;
    in.arm.q = override_q ? q_bad : q_arm;
    in.arm.qd = qd_arm;
    in.arm.fault_code = fault_code;
    in.arm.fresh = feedback;
    in.arm.valid = true;
    out = &task.cycle(in);
    if (out->send_command) {
      qd_arm = (out->q_command - q_arm) / task.period_s();
      q_arm = out->q_command;
    }
    now += period;
    return *out;
  }
};

struct Transition {
  State to;
  Reason reason;
  int cycle;
};

/// The double and the fixed task in lock step.
struct Pair {
  TD& td;
  TQ& tq;
  Arm<TD, double> d;
  Arm<TQ, Q> q;
  static constexpr int kLog = 32;
  Transition log_d[kLog];
  Transition log_fx[kLog];
  int nd = 0;
  int nq = 0;
  int cycles = 0;
  double max_dq = 0.0;       ///< max |q_fixed - q_double| over all cycles (rad)
  bool saturated = false;    ///< a fixed set-point at the Q28 bounds
  bool rescaled = false;     ///< limit_scale < 1 or override < 1 in either run
  bool decode_mismatch = false;
  std::uint32_t sequence = 0;
  std::uint64_t hash = 0xcbf29ce484222325ull;  ///< FNV-1a of the fixed set-points (host = board)

  Pair(TD& a, TQ& b) noexcept : td(a), tq(b), d(a), q(b) {}

  void cycle() noexcept {
    const CycleOutput<double, 6>& od = d.cycle();
    const CycleOutput<Q, 6>& oq = q.cycle();
    for (std::uint32_t i = 0; i < od.event_count; ++i)
      if (od.events[i].kind == EventKind::Transition && nd < kLog)
        log_d[nd++] = {od.events[i].to, od.events[i].reason, cycles};
    for (std::uint32_t i = 0; i < oq.event_count; ++i)
      if (oq.events[i].kind == EventKind::Transition && nq < kLog)
        log_fx[nq++] = {oq.events[i].to, oq.events[i].reason, cycles};
    for (int i = 0; i < 6; ++i) {
      const double e = std::fabs(oq.q_command(i).to_double() - od.q_command(i));
      if (e > max_dq) max_dq = e;
      if (oq.q_command(i) == Q::max() || oq.q_command(i) == Q::lowest()) saturated = true;
      hash = (hash ^ static_cast<std::uint32_t>(oq.q_command(i).raw())) * 0x100000001b3ull;
    }
    if (od.limit_scale < 1.0 || oq.limit_scale < Q(1) || od.speed_override < 1.0 || oq.speed_override < Q(1))
      rescaled = true;
    ++cycles;
  }
  void run(int n) noexcept {
    for (int i = 0; i < n; ++i) cycle();
  }
  /// max |q_fixed - q_double| of the current set-points (rad).
  double gap() const noexcept {
    double g = 0.0;
    for (int i = 0; i < 6; ++i) g = std::fmax(g, std::fabs(q.q_arm(i).to_double() - d.q_arm(i)));
    return g;
  }
  /// Runs until both tasks left `s` (at most n cycles).
  void run_while(State s, int n) noexcept {
    for (int i = 0; i < n && (td.state() == s || tq.state() == s); ++i) cycle();
  }

  /// Encodes c once (double encoder) and pushes what each codec decodes.
  bool command(const wire::Command<double>& c) noexcept {
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_command(c, ++sequence, buf, sizeof buf);
    if (!e.ok()) return false;
    return command_bytes(buf, e.size);
  }
  bool command_bytes(const std::uint8_t* buf, std::size_t n) noexcept {
    const wire::Decoded<wire::Command<double>> a = wire::decode_command<double>(buf, n);
    const wire::Decoded<wire::Command<Q>> b = wire::decode_command<Q>(buf, n);
    if (a.error != b.error) decode_mismatch = true;
    if (!a.ok() || !b.ok()) return false;
    const bool pa = td.push_command(a.value);
    const bool pb = tq.push_command(b.value);
    return pa && pb;
  }
  bool feature(const wire::FeatureMessage<double>& m) noexcept {
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_feature(m, ++sequence, buf, sizeof buf);
    if (!e.ok()) return false;
    const wire::Decoded<wire::FeatureMessage<double>> a = wire::decode_feature<double>(buf, e.size);
    const wire::Decoded<wire::FeatureMessage<Q>> b = wire::decode_feature<Q>(buf, e.size);
    if (a.error != b.error) decode_mismatch = true;
    if (!a.ok() || !b.ok()) return false;
    const bool pa = td.push_feature(a.value);
    const bool pb = tq.push_feature(b.value);
    return pa && pb;
  }

  /// The checks every scenario ends with (prints the measured deviations).
  void check_same(const char* name) const noexcept {
    lieact::test::print(name);
    lieact::test::print_value("  max |dq| fixed - double (rad)", max_dq);
    lieact::test::print_value("  max |dq| (LSB)", max_dq / kLsb);
    lieact::test::print_u64("  fixed set-point hash", hash);
    LIEACT_CHECK_LE(max_dq, kJointTol);
    LIEACT_CHECK(!decode_mismatch);
    LIEACT_CHECK(nd == nq);
    int slack = 0;
    const int n = nd < nq ? nd : nq;
    for (int i = 0; i < n; ++i) {
      LIEACT_CHECK(log_d[i].to == log_fx[i].to);
      LIEACT_CHECK(log_d[i].reason == log_fx[i].reason);
      const int dc = log_d[i].cycle > log_fx[i].cycle ? log_d[i].cycle - log_fx[i].cycle : log_fx[i].cycle - log_d[i].cycle;
      if (dc > slack) slack = dc;
    }
    if (nd != nq || slack > kCycleSlack) {
      for (int i = 0; i < nd; ++i) {
        lieact::test::print(to_string(log_d[i].reason));
        lieact::test::print_u64("  double cycle", static_cast<std::uint64_t>(log_d[i].cycle));
      }
      for (int i = 0; i < nq; ++i) {
        lieact::test::print(to_string(log_fx[i].reason));
        lieact::test::print_u64("  fixed cycle", static_cast<std::uint64_t>(log_fx[i].cycle));
      }
    }
    lieact::test::print_u64("  max transition cycle offset", static_cast<std::uint64_t>(slack));
    LIEACT_CHECK(slack <= kCycleSlack);
    LIEACT_CHECK(td.state() == tq.state());
    LIEACT_CHECK(td.wire_state() == tq.wire_state());
    for (std::size_t r = 0; r < kRejectCount; ++r)
      LIEACT_CHECK(td.counters().rejected[r] == tq.counters().rejected[r]);
    LIEACT_CHECK(td.counters().features_accepted == tq.counters().features_accepted);
    LIEACT_CHECK(td.counters().commands_accepted == tq.counters().commands_accepted);
    LIEACT_CHECK(!saturated);
  }
};

/// The double reference runs the algorithm the fixed task runs: the fixed-point servo has no
/// joint filter (docs/control.md "Joint limits that always hold"), so the double task's default
/// filter is off here; the filter itself is checked in test_control_unit / test_control_servo.
ControlConfig<double, 6> double_config() noexcept {
  ControlConfig<double, 6> c = default_config<double, 6>(models::ur5<double>(), 4000000);
  c.joint_filter = false;
  return c;
}

Pair& fresh_pair() noexcept {
  TD& a = fresh<TD>(double_config());
  TQ& b = fresh<TQ>(fixed_config<6>(models::ur5_table, 4000000));
  alignas(Pair) static unsigned char storage[sizeof(Pair)];
  static bool built = false;
  if (built) reinterpret_cast<Pair*>(storage)->~Pair();
  built = true;
  return *::new (static_cast<void*>(storage)) Pair(a, b);
}

const Twist<double> kZeroTwist = Twist<double>::Zero();

SE3<double> tool_d(const Pair& p) noexcept { return p.td.config().model.chain.forward_tool(p.d.q_arm); }

}  // namespace

// ------------------------------------------------------------------------------------------
// Conversions

LIEACT_TEST(control_fixed_f32_conversions_bit_exact) {
  auto rng = rng_for(701);
  const int n = cases(400000, 20000);
  // Special values first, then random bit patterns, then values near the Q28 grid and range.
  const std::uint32_t specials[] = {0x00000000u, 0x80000000u, 0x00000001u, 0x80000001u, 0x007fffffu,
                                    0x00800000u, 0x7f7fffffu, 0xff7fffffu, 0x7f800000u, 0xff800000u,
                                    0x7fc00000u, 0xffc00001u, 0x7f800001u, 0x41000000u, 0xc1000000u,
                                    0x40ffffffu, 0xc0ffffffu, 0x31000000u, 0x31800000u, 0xb1000000u,
                                    0x30ffffffu, 0x3f800000u};
  std::uint32_t mismatches_from = 0;
  std::uint32_t mismatches_to = 0;
  std::uint32_t mismatches_finite = 0;
  auto check_bits = [&](std::uint32_t u) {
    const float f = std::bit_cast<float>(u);
    const Q want = Q(static_cast<double>(f));  // the double path (NaN -> 0, saturating)
    const Q got = wire::detail::fixed_from_f32<28>(f);
    if (want.raw() != got.raw()) ++mismatches_from;
    if (wire::detail::f32_finite(f) != std::isfinite(f)) ++mismatches_finite;
  };
  for (std::uint32_t u : specials) check_bits(u);
  for (int k = 0; k < n; ++k) {
    const std::uint64_t r = rng.next_u64();
    std::uint32_t u = static_cast<std::uint32_t>(r);
    switch (r >> 61) {
      case 0: u = (u & 0x807fffffu) | 0u; break;                           // subnormals, +-0
      case 1: u = (u & 0x80ffffffu) | (static_cast<std::uint32_t>(97 + (r >> 32) % 34) << 23); break;  // 2^-30 .. 2^3
      case 2: u = (u & 0x807fffffu) | (static_cast<std::uint32_t>(125 + (r >> 32) % 6) << 23); break;  // near the range
      case 3: u = u | 0x7f800000u; break;                                  // Inf / NaN
      default: break;                                                      // any pattern
    }
    check_bits(u);
    // Fixed -> f32: random raw values, the extremes and small magnitudes.
    std::int32_t raw = static_cast<std::int32_t>(static_cast<std::uint32_t>(r >> 32));
    if ((r & 7u) == 0u) raw >>= (r >> 8) % 31;
    if ((r & 0xffu) == 1u) raw = INT32_MIN;
    if ((r & 0xffu) == 2u) raw = INT32_MAX;
    const Q x = Q::from_raw(raw);
    const float want = static_cast<float>(x.to_double());
    const float got = wire::detail::f32_from_fixed(x);
    if (std::bit_cast<std::uint32_t>(want) != std::bit_cast<std::uint32_t>(got)) ++mismatches_to;
  }
  lieact::test::print_u64("f32 -> Q28 mismatches", mismatches_from);
  lieact::test::print_u64("Q28 -> f32 mismatches", mismatches_to);
  LIEACT_CHECK(mismatches_from == 0u);
  LIEACT_CHECK(mismatches_to == 0u);
  LIEACT_CHECK(mismatches_finite == 0u);
  // Through the codec helpers: the fixed value of every finite field is the double path's.
  LIEACT_CHECK(wire::detail::from_f32<Q>(0.1f).raw() == Q(static_cast<double>(0.1f)).raw());
  LIEACT_CHECK(wire::detail::from_f32<Q>(1e30f) == Q::max());
  LIEACT_CHECK(wire::detail::from_f32<Q>(-1e30f) == Q::lowest());
  LIEACT_CHECK(wire::detail::to_f32(Q::lowest()) == -8.0f);
}

namespace {

/// True when raw is n 10^-k 2^F rounded to nearest (raw in range): |n 2^(F-k) - raw 5^k| <
/// 5^k / 2, in int64 for the magnitudes used here (an exact check, independent of double).
bool nearest(std::int64_t n, int k, std::int64_t raw, int frac) {
  std::int64_t five = 1;
  for (int i = 0; i < k; ++i) five *= 5;
  const std::int64_t res = n * (std::int64_t{1} << (frac - k)) - raw * five;
  return 2 * (res < 0 ? -res : res) < five;
}

}  // namespace

LIEACT_TEST(control_fixed_integer_time_and_length_conversions) {
  auto rng = rng_for(702);
  const int n = cases(200000, 5000);
  std::uint32_t bad = 0;
  std::uint32_t differs = 0;  // from Fixed(n / 1e9 in double): double rounding near half-LSBs
  for (int k = 0; k < n; ++k) {
    const std::uint64_t r = rng.next_u64();
    std::int64_t ns = static_cast<std::int64_t>(r % 7900000000ull);  // below 7.9 s (Q28: < 8)
    if ((r >> 60) == 0u) ns = static_cast<std::int64_t>((r >> 8) % 4096u);
    if ((r >> 60) == 1u) ns = -ns;
    const Q a = scalar_from_decimal<Q>(ns, 9);
    if (!nearest(ns, 9, a.raw(), 28)) ++bad;
    if (a.raw() != Q(static_cast<double>(ns) / 1e9).raw()) ++differs;
    const std::int64_t ns_p = static_cast<std::int64_t>(r % 1000000001ull);
    const PlanFixed b = scalar_from_decimal<PlanFixed>(ns_p, 9);
    if (!nearest(ns_p, 9, b.raw(), 40)) ++bad;
    if (b.raw() != PlanFixed(static_cast<double>(ns_p) / 1e9).raw()) ++differs;
    const std::int64_t um = static_cast<std::int64_t>((r >> 16) % 7900000u);
    const Q c = scalar_from_decimal<Q>(um, 6);
    if (!nearest(um, 6, c.raw(), 28)) ++bad;
    if (c.raw() != Q(static_cast<double>(um) / 1e6).raw()) ++differs;
  }
  lieact::test::print_u64("ns/um -> Q28/Q40 not nearest", bad);
  lieact::test::print_u64("  differing from the double path by 1 LSB", differs);
  LIEACT_CHECK(bad == 0u);
  LIEACT_CHECK(differs <= static_cast<std::uint32_t>(n / 1000 + 2));
  LIEACT_CHECK(scalar_from_decimal<Q>(4000000, 9).raw() == Q(0.004).raw());
  LIEACT_CHECK(scalar_from_decimal<Q>(100000000000, 9) == Q::max());
  LIEACT_CHECK(scalar_from_decimal<PlanFixed>(4000000, 9).raw() == PlanFixed(0.004).raw());
  // The integer table value of the plan scalar is WideFixed(double).
  const double xs[] = {0.0, -0.0, 1.0, 62.831853071795862, 6500.0, 1e-13, 3e-13, 8.4e6, 1e7, -1e7, 1e-320};
  for (double x : xs) LIEACT_CHECK(control::detail::plan_value(x).raw() == PlanFixed(x).raw());
  for (int k = 0; k < n / 10; ++k) {
    const double x = std::ldexp(rng.uniform(-1.0, 1.0), static_cast<int>(rng.below(70)) - 45);
    LIEACT_CHECK(control::detail::plan_value(x).raw() == PlanFixed(x).raw());
  }
}

LIEACT_TEST(control_fixed_codec_decodes_like_double) {
  // Feature frames with random twists and quaternions whose norm is near the NotUnit edges
  // (1 -+ 1e-3) or anywhere in [0.99, 1.01]: both decoders give the same error, the fixed
  // fields are the Q28 rounding of the double decoder's (bit for bit), and the decoded poses
  // agree within a few LSB. The NotUnit decision of the fixed decoder (integer, Q30 components)
  // may differ from double's within ~2e-9 of an edge only: such cases are counted, not failed.
  auto rng = rng_for(704);
  const int n = cases(20000, 500);
  std::uint32_t mismatches = 0;
  std::uint32_t edge = 0;
  std::uint32_t not_unit = 0;
  double worst_r = 0.0;
  for (int k = 0; k < n; ++k) {
    Vec3<double> axis(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    if (axis.norm() < 1e-3) axis = Vec3<double>(0.0, 0.0, 1.0);
    axis.normalize();
    const double ang = rng.uniform(0.0, 3.1);
    double scale = 1.0 + (rng.below(2) == 0 ? 1.0 : -1.0) * (1e-3 + rng.uniform(-1e-6, 1e-6));
    if (rng.below(3) == 0) scale = rng.uniform(0.99, 1.01);
    wire::FeatureMessage<double> m;
    m.source = 3;
    for (int i = 0; i < 6; ++i) m.feature.s(i) = rng.uniform(-7.9, 7.9) * std::ldexp(1.0, -static_cast<int>(rng.below(30)));
    m.feature.p = SE3<double>(SO3<double>::exp(Vec3<double>(ang * axis)), Vec3<double>(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
    m.feature.t = TimeSpan{1000, 2000};
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_feature(m, 1, buf, sizeof buf);
    LIEACT_CHECK(e.ok());
    // Scale the quaternion on the wire (payload offset 28..43) and re-seal.
    for (int i = 0; i < 4; ++i) {
      float f;
      std::memcpy(&f, buf + wire::kHeaderSize + 28 + 4 * i, 4);
      f = static_cast<float>(static_cast<double>(f) * scale);
      std::memcpy(buf + wire::kHeaderSize + 28 + 4 * i, &f, 4);
    }
    const std::uint32_t c = wire::crc32c(buf, e.size - 4);
    for (int i = 0; i < 4; ++i) buf[e.size - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c >> (8 * i));
    const wire::Decoded<wire::FeatureMessage<double>> a = wire::decode_feature<double>(buf, e.size);
    const wire::Decoded<wire::FeatureMessage<Q>> b = wire::decode_feature<Q>(buf, e.size);
    if (a.error != b.error) {
      if (std::fabs(std::fabs(scale - 1.0) - 1e-3) < 1e-8) ++edge;
      else ++mismatches;
      continue;
    }
    if (!a.ok()) {
      ++not_unit;
      continue;
    }
    for (int i = 0; i < 6; ++i)
      if (Q(a.value.feature.s(i)).raw() != b.value.feature.s(i).raw()) ++mismatches;
    for (int i = 0; i < 3; ++i)
      if (Q(a.value.feature.p.translation()(i)).raw() != b.value.feature.p.translation()(i).raw()) ++mismatches;
    const Mat3<double> rq = b.value.feature.p.rotation_matrix().template cast<double>();
    worst_r = std::fmax(worst_r, (rq - a.value.feature.p.rotation_matrix()).cwiseAbs().maxCoeff());
  }
  lieact::test::print_u64("codec: mismatches", mismatches);
  lieact::test::print_u64("codec: NotUnit decisions differing within 1e-8 of an edge", edge);
  lieact::test::print_u64("codec: NotUnit (both)", not_unit);
  lieact::test::print_value("codec: max |R fixed - R double| (LSB)", worst_r / kLsb);
  LIEACT_CHECK(mismatches == 0u);
  LIEACT_CHECK(not_unit > 0u);
  LIEACT_CHECK_LE(worst_r, 16.0 * kLsb);
}

LIEACT_TEST(control_fixed_codec_refuses_values_outside_q28) {
  // Values a double decoder takes but Q28 cannot hold (|x| >= 8) are refused with OutOfRange
  // by the fixed decoder, never saturated: a 20 N grip, a 9 m target, a feature twist of 8.
  std::uint8_t buf[wire::kMaxFrameSize];
  wire::Command<double> g = simple<double>(CommandKind::Gripper, 1000);
  g.gripper_width = 0.04;
  g.gripper_force = 20.0;
  wire::Encoded e = wire::encode_command(g, 1, buf, sizeof buf);
  LIEACT_CHECK(e.ok());
  LIEACT_CHECK(wire::decode_command<double>(buf, e.size).ok());
  LIEACT_CHECK(wire::decode_command<Q>(buf, e.size).error == wire::WireError::OutOfRange);
  g.gripper_force = 7.99;  // just inside
  e = wire::encode_command(g, 2, buf, sizeof buf);
  const wire::Decoded<wire::Command<Q>> in = wire::decode_command<Q>(buf, e.size);
  LIEACT_CHECK(in.ok());
  LIEACT_CHECK_NEAR(in.value.gripper_force.to_double(), 7.99, 1e-6);
  for (double x : {8.0, -8.0, 9.0, -1e30}) {
    wire::FeatureMessage<double> m;
    m.feature.p = SE3<double>(SO3<double>(), Vec3<double>(0.1, x, 0.2));
    m.feature.t = TimeSpan{1000, 2000};
    e = wire::encode_feature(m, 3, buf, sizeof buf);
    LIEACT_CHECK(e.ok());
    LIEACT_CHECK(wire::decode_feature<double>(buf, e.size).ok());
    LIEACT_CHECK(wire::decode_feature<Q>(buf, e.size).error == wire::WireError::OutOfRange);
    m.feature.p = SE3<double>();
    m.feature.s(2) = x;
    e = wire::encode_feature(m, 4, buf, sizeof buf);
    LIEACT_CHECK(wire::decode_feature<Q>(buf, e.size).error == wire::WireError::OutOfRange);
  }
  // The largest binary32 below 8 is taken (saturating only its last half LSB).
  wire::FeatureMessage<double> m;
  m.feature.p = SE3<double>(SO3<double>(), Vec3<double>(0.0, static_cast<double>(std::nextafter(8.0f, 0.0f)), 0.0));
  m.feature.t = TimeSpan{1000, 2000};
  e = wire::encode_feature(m, 5, buf, sizeof buf);
  LIEACT_CHECK(wire::decode_feature<Q>(buf, e.size).ok());
}

// Defect 5: a gripper value in (-2^-29, 0) rounds to 0 in Q28; the sign is judged on the wire
// value, so the fixed decoder refuses it as the double decoder does (and -0.0 passes both).
LIEACT_TEST(control_fixed_codec_gripper_sign_like_double) {
  std::uint8_t buf[wire::kMaxFrameSize];
  for (int field = 0; field < 3; ++field) {
    for (float x : {-std::ldexp(1.0f, -30), -std::ldexp(1.0f, -40), -1e-45f, -0.0f, std::ldexp(1.0f, -30)}) {
      wire::Command<double> g = simple<double>(CommandKind::Gripper, 1000);
      g.gripper_width = 0.04;
      const wire::Encoded e = wire::encode_command(g, 1, buf, sizeof buf);
      LIEACT_CHECK(e.ok());
      std::uint32_t bits = 0;
      std::memcpy(&bits, &x, 4);
      for (int k = 0; k < 4; ++k)
        buf[wire::kHeaderSize + 12 + 4 * static_cast<std::size_t>(field) + static_cast<std::size_t>(k)] =
            static_cast<std::uint8_t>(bits >> (8 * k));
      const std::uint32_t c = wire::crc32c(buf, e.size - 4);
      for (int k = 0; k < 4; ++k) buf[e.size - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
      const wire::WireError d = wire::decode_command<double>(buf, e.size).error;
      const wire::WireError q = wire::decode_command<Q>(buf, e.size).error;
      LIEACT_CHECK(d == q);
      LIEACT_CHECK((d == wire::WireError::OutOfRange) == (x < 0.0f));
    }
  }
  wire::Status<double> st;
  st.gripper_width = 0.01;
  const wire::Encoded e = wire::encode_status(st, 1, buf, sizeof buf);
  LIEACT_CHECK(e.ok());
  const float neg = -std::ldexp(1.0f, -31);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &neg, 4);
  for (int k = 0; k < 4; ++k) buf[wire::kHeaderSize + 108 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(bits >> (8 * k));
  const std::uint32_t c = wire::crc32c(buf, e.size - 4);
  for (int k = 0; k < 4; ++k) buf[e.size - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c >> (8 * k));
  LIEACT_CHECK(wire::decode_status<double>(buf, e.size).error == wire::WireError::OutOfRange);
  LIEACT_CHECK(wire::decode_status<Q>(buf, e.size).error == wire::WireError::OutOfRange);
}

// ------------------------------------------------------------------------------------------
// Configuration

LIEACT_TEST(control_fixed_config_validation_same_reasons) {
  const ControlConfig<double, 6> c = double_config();
  const FixedControlConfig<6> fb = fixed_config<6>(models::ur5_table, 4000000);
  LIEACT_CHECK(validate(fb) == ConfigError::None);
  const Result<FixedControlConfig<6>, ConfigError> conv = to_fixed_config(c);
  LIEACT_CHECK(conv.ok());
  // The joint filter: the default of the float / double task, off on fixed point (not compiled
  // for it, docs/control.md "The task with the filter").
  LIEACT_CHECK((default_config<double, 6>(models::ur5<double>(), 4000000).joint_filter));
  LIEACT_CHECK((default_config<float, 6>(models::ur5<float>(), 4000000).joint_filter));
  LIEACT_CHECK(!fb.joint_filter);
  LIEACT_CHECK(!conv.value.joint_filter);
  // The host conversion and the integer builder agree to the last bit on what both convert
  // from the same doubles (the chain is rebuilt from axes by Chain::cast: within a few LSB).
  for (int i = 0; i < 6; ++i) {
    LIEACT_CHECK(conv.value.rates.jerk(i).raw() == fb.rates.jerk(i).raw());
    LIEACT_CHECK(conv.value.model.limits.upper(i).raw() == fb.model.limits.upper(i).raw());
  }
  LIEACT_CHECK(conv.value.motion.j_lin.raw() == fb.motion.j_lin.raw());
  const JointVector<double, 6> q0 = c.model.ready;
  const JointVector<Q, 6> q0q = q0.cast<Q>();
  const SE3<Q> ta = conv.value.model.chain.forward_tool(q0q);
  const SE3<Q> tb = fb.model.chain.forward_tool(q0q);
  LIEACT_CHECK_LE((ta.translation() - tb.translation()).template cast<double>().norm(), 64.0 * kLsb);

  struct Case {
    void (*mutate)(ControlConfig<double, 6>&);
    ConfigError want;
  };
  const Case cs[] = {
      {[](ControlConfig<double, 6>& b) { b.period_ns = 0; }, ConfigError::BadPeriod},
      {[](ControlConfig<double, 6>& b) { b.period_ns = 2000000000; }, ConfigError::BadPeriod},
      {[](ControlConfig<double, 6>& b) { b.watchdog_ns = b.period_ns - 1; }, ConfigError::BadWatchdog},
      {[](ControlConfig<double, 6>& b) { b.max_feature_rotation = std::nan(""); }, ConfigError::BadMagnitude},
      {[](ControlConfig<double, 6>& b) { b.max_feature_translation = 0.0; }, ConfigError::BadMagnitude},
      {[](ControlConfig<double, 6>& b) { b.max_feature_translation = 20.0; }, ConfigError::BadMagnitude},
      {[](ControlConfig<double, 6>& b) { b.motion.j_lin = 0.0; }, ConfigError::BadMotionLimits},
      {[](ControlConfig<double, 6>& b) { b.motion.j_ang = std::nan(""); }, ConfigError::BadMotionLimits},
      {[](ControlConfig<double, 6>& b) { b.motion.j_lin = 1e9; }, ConfigError::BadMotionLimits},
      {[](ControlConfig<double, 6>& b) { b.model.limits.velocity(2) = -1.0; }, ConfigError::BadJointLimits},
      {[](ControlConfig<double, 6>& b) { b.model.limits.jerk(3) = 0.0; }, ConfigError::BadJointLimits},
      {[](ControlConfig<double, 6>& b) { b.model.limits.lower(1) = b.model.limits.upper(1); }, ConfigError::BadJointLimits},
      {[](ControlConfig<double, 6>& b) { b.model.limits.upper(0) = 9.0; }, ConfigError::BadJointLimits},
      {[](ControlConfig<double, 6>& b) { b.inverse.sigma_0 = 0.0; }, ConfigError::BadInverse},
      {[](ControlConfig<double, 6>& b) { b.inverse.sigma_iterations = 0; }, ConfigError::BadInverse},
      {[](ControlConfig<double, 6>& b) { b.max_items_per_cycle = 0; }, ConfigError::BadDrain},
      {[](ControlConfig<double, 6>& b) { b.gripper.max_width_um = b.gripper.min_width_um; }, ConfigError::BadGripper},
      {[](ControlConfig<double, 6>& b) { b.overrun_stop_count = 0; }, ConfigError::BadOverrun},
      {[](ControlConfig<double, 6>& b) { b.freshness.max_age = -1; }, ConfigError::BadWindow},
      {[](ControlConfig<double, 6>& b) { b.joint_margin = -0.01; }, ConfigError::BadMargin},
      {[](ControlConfig<double, 6>& b) { b.joint_margin = 7.0; }, ConfigError::BadMargin},
      {[](ControlConfig<double, 6>& b) { b.override_recovery_per_s = 0.0; }, ConfigError::BadRecovery},
      {[](ControlConfig<double, 6>& b) { b.model.workspace.r_max = 0.0; }, ConfigError::BadWorkspace},
      {[](ControlConfig<double, 6>& b) { b.model.workspace.z_max = 100.0; }, ConfigError::BadWorkspace},
      {[](ControlConfig<double, 6>& b) { b.max_jog_ns = 0; }, ConfigError::BadPeriod},
      {[](ControlConfig<double, 6>& b) { b.model.ready(2) = 7.0; }, ConfigError::BadReady},
  };
  for (const Case& k : cs) {
    ControlConfig<double, 6> b = c;
    k.mutate(b);
    const ConfigError ed = validate(b);
    const Result<FixedControlConfig<6>, ConfigError> r = to_fixed_config(b);
    // Inside the fixed envelope the double task refuses with the same reason; beyond it
    // (20 m, 1e9 m/s^3, 9 rad, 100 m, 7 rad) double may accept: the conversion refuses.
    if (ed != ConfigError::None) LIEACT_CHECK(ed == k.want);
    if (r.error != k.want) lieact::test::print(to_string(r.error));
    LIEACT_CHECK(r.error == k.want);
  }
  // The fixed validate itself, on the integer-built config (board path).
  {
    FixedControlConfig<6> b = fb;
    b.rates.jerk(4) = PlanFixed(0);
    LIEACT_CHECK(validate(b) == ConfigError::BadJointLimits);
    b = fb;
    b.motion.a_ang = PlanFixed(-1);
    LIEACT_CHECK(validate(b) == ConfigError::BadMotionLimits);
    b = fb;
    b.period_ns = -5;
    TQ& t = fresh<TQ>(b);
    LIEACT_CHECK(t.config_error() == ConfigError::BadPeriod);
    LIEACT_CHECK(t.push_command(simple<Q>(CommandKind::Reset, 0)));
    Arm<TQ, Q> arm(t);
    const CycleOutput<Q, 6>& o = arm.cycle();
    LIEACT_CHECK(!o.send_command);
    LIEACT_CHECK(o.status.state == wire::WireState::Fault);
    LIEACT_CHECK(t.counters().count(Reject::BadState) == 1u);
  }
}

// ------------------------------------------------------------------------------------------
// Scenarios against double

LIEACT_TEST(control_fixed_sync_move_reach_and_hold) {
  auto rng = rng_for(703);
  const int n = cases(6, 1);
  for (int k = 0; k < n; ++k) {
    Pair& p = fresh_pair();
    p.cycle();
    LIEACT_CHECK(p.tq.synced());
    LIEACT_CHECK(p.tq.state() == State::Idle && p.tq.reason() == Reason::FeedbackSynced);
    const SE3<double> home = tool_d(p);
    // Absolute target (k = 0: the documented 5 cm / -3 cm move) or a feature s applied to p.
    // Inside the feature bounds (|s.v| <= 0.2 m, |s.w| <= 0.5 rad) and the UR5 workspace.
    const double dx = k == 0 ? 0.05 : rng.uniform(-0.11, 0.11);
    const double dy = k == 0 ? 0.0 : rng.uniform(-0.11, 0.11);
    const double dz = k == 0 ? -0.03 : rng.uniform(-0.1, 0.1);
    if (k % 2 == 0) {
      LIEACT_CHECK(p.command(absolute(shifted(home, dx, dy, dz), p.d.now)));
    } else {
      Twist<double> s = Twist<double>::Zero();
      s(0) = rng.uniform(-0.3, 0.3);
      s(2) = rng.uniform(-0.3, 0.3);
      s(3) = dx;
      s(4) = dy;
      s(5) = dz;
      LIEACT_CHECK(p.feature(feature(s, home, p.d.now - 2000000, p.d.now)));
    }
    p.cycle();
    LIEACT_CHECK(p.tq.state() == State::Following && p.tq.reason() == Reason::NewTarget);
    p.run_while(State::Following, 1500);
    LIEACT_CHECK(p.td.state() == State::Holding);
    LIEACT_CHECK(p.tq.state() == State::Holding && p.tq.reason() == Reason::TargetReached);
    // Holds: the set-point stays put (the fixed solve of a zero increment from the rounded
    // forward kinematics may step a few LSB; bounded, no drift).
    const JointVector<Q, 6> held = p.q.q_arm;
    const JointVector<double, 6> held_d = p.d.q_arm;
    std::int32_t moved = 0;
    double moved_d = 0.0;
    for (int c = 0; c < cases(250, 25); ++c) {
      p.cycle();
      for (int i = 0; i < 6; ++i) {
        const std::int32_t dd = p.q.q_arm(i).raw() - held(i).raw();
        moved = dd > moved ? dd : (-dd > moved ? -dd : moved);
        moved_d = std::fmax(moved_d, std::fabs(p.d.q_arm(i) - held_d(i)));
      }
    }
    lieact::test::print_value("  at rest: |q fixed - q double| (LSB)", p.gap() / kLsb);
    LIEACT_CHECK_LE(p.gap(), kRestTol);
    lieact::test::print_value("  hold: max set-point motion fixed (LSB)", moved);
    lieact::test::print_value("  hold: max set-point motion double (rad)", moved_d);
    LIEACT_CHECK(moved <= 64);
    // Reached: the tool of the fixed arm at the (fixed) target.
    const SE3<Q> tool = p.tq.config().model.chain.forward_tool(p.q.q_arm);
    const double e = (tool.translation() - p.tq.target().translation()).template cast<double>().norm();
    lieact::test::print_value("  fixed tool - target (m)", e);
    LIEACT_CHECK_LE(e, 1e-6);
    LIEACT_CHECK(!p.rescaled);
    p.check_same(k % 2 == 0 ? "move to an absolute target" : "move to a feature target");
  }
}

LIEACT_TEST(control_fixed_target_changes_every_cycle) {
  Pair& p = fresh_pair();
  p.cycle();
  const SE3<double> c0 = tool_d(p);
  const int n = cases(400, 60);
  const double T = 0.004;
  for (int k = 0; k < n; ++k) {
    // A target on a circle of 6 cm at 1.5 rad/s (0.09 m/s), a new absolute target per cycle,
    // alternating with a relative target (tool frame) every 7th cycle.
    const double a = 1.5 * T * k;
    if (k % 7 == 6) {
      wire::Command<double> c = simple<double>(CommandKind::RelativeTarget, p.d.now);
      c.frame = wire::IncrementFrame::Tool;
      c.increment(2) = 0.002;
      LIEACT_CHECK(p.command(c));
    } else {
      LIEACT_CHECK(p.command(absolute(shifted(c0, 0.06 * std::sin(a), 0.06 * (std::cos(a) - 1.0), 0.0), p.d.now)));
    }
    p.cycle();
  }
  p.run_while(State::Following, 1500);
  LIEACT_CHECK(p.tq.state() == State::Holding);
  lieact::test::print_value("  at rest: |q fixed - q double| (LSB)", p.gap() / kLsb);
  LIEACT_CHECK_LE(p.gap(), kRestTol);
  LIEACT_CHECK(!p.rescaled);
  p.check_same("target changing every cycle");
}

LIEACT_TEST(control_fixed_slow_joints_rescale) {
  // Joint speeds at 10 %: the limits bind, the per-cycle rescaling slows the fixed arm, the
  // generator gets the injected state and a lower override (the paths the normal scenarios
  // never take) and still arrives: the same transitions, |dq_i| <= v_i dt (+ the Q28 rounding
  // of v dt, 1e-5 relative), the target reached, the set-points within kJointTol of double
  // (measured 1.2e-6 rad, 57 rescaled cycles in both runs).
  ControlConfig<double, 6> cd = double_config();
  FixedControlConfig<6> cq = fixed_config<6>(models::ur5_table, 4000000);
  for (int i = 0; i < 6; ++i) {
    cd.model.limits.velocity(i) *= 0.1;
    cq.model.limits.velocity(i) = Q(cd.model.limits.velocity(i));
    cq.rates.velocity(i) = PlanFixed(cd.model.limits.velocity(i));
  }
  TD& td = fresh<TD>(cd);
  TQ& tq = fresh<TQ>(cq);
  alignas(Pair) static unsigned char storage[sizeof(Pair)];
  Pair& p = *::new (static_cast<void*>(storage)) Pair(td, tq);
  p.cycle();
  LIEACT_CHECK(p.command(absolute(shifted(tool_d(p), 0.1, -0.06, 0.05), p.d.now)));
  double worst_v = 0.0;
  JointVector<Q, 6> prev = p.q.q_arm;
  for (int k = 0; k < 4000 && (p.td.state() != State::Holding || p.tq.state() != State::Holding); ++k) {
    p.cycle();
    for (int i = 0; i < 6; ++i)
      worst_v = std::fmax(worst_v, std::fabs((p.q.q_arm(i) - prev(i)).to_double()) / (cd.model.limits.velocity(i) * 0.004));
    prev = p.q.q_arm;
  }
  lieact::test::print_value("slow joints fixed: worst |dq|/(v_max T)", worst_v);
  lieact::test::print_u64("slow joints fixed: rescaled cycles", p.tq.counters().rescaled_cycles);
  lieact::test::print_u64("slow joints double: rescaled cycles", p.td.counters().rescaled_cycles);
  lieact::test::print_value("slow joints: max |dq| fixed - double (rad)", p.max_dq);
  LIEACT_CHECK(p.tq.counters().rescaled_cycles > 0u);
  LIEACT_CHECK_LE(worst_v, 1.0 + 1e-5);
  LIEACT_CHECK_LE(p.max_dq, kJointTol);
  LIEACT_CHECK(p.tq.state() == State::Holding && p.tq.reason() == Reason::TargetReached);
  LIEACT_CHECK(p.nd == p.nq);
  for (int i = 0; i < p.nd && i < p.nq; ++i) LIEACT_CHECK(p.log_d[i].reason == p.log_fx[i].reason);
  const SE3<Q> tool = p.tq.config().model.chain.forward_tool(p.q.q_arm);
  const double e = (tool.translation() - p.tq.target().translation()).template cast<double>().norm();
  lieact::test::print_value("slow joints fixed: tool - target (m)", e);
  LIEACT_CHECK_LE(e, 1e-6);
  LIEACT_CHECK(!p.saturated);
}

LIEACT_TEST(control_fixed_stop_command_latched_until_reset) {
  Pair& p = fresh_pair();
  p.cycle();
  const SE3<double> home = tool_d(p);
  LIEACT_CHECK(p.command(absolute(shifted(home, 0.12, -0.05, 0.04), p.d.now)));
  p.run(60);
  LIEACT_CHECK(p.tq.state() == State::Following);
  LIEACT_CHECK(p.command(simple<double>(CommandKind::Stop, 0)));  // any stamp
  p.cycle();
  LIEACT_CHECK(p.tq.state() == State::ProtectiveStop && p.tq.reason() == Reason::StopCommand);
  LIEACT_CHECK(p.tq.wire_state() == wire::WireState::Stopping);
  // Reset refused while stopping, targets refused during the stop.
  LIEACT_CHECK(p.command(simple<double>(CommandKind::Reset, p.d.now)));
  LIEACT_CHECK(p.command(absolute(home, p.d.now)));
  p.cycle();
  LIEACT_CHECK(p.tq.counters().count(Reject::BadState) == 2u);
  // Jerk-limited stop: the fixed run comes to rest (Stopped) and stays latched.
  for (int i = 0; i < 500 && (p.tq.wire_state() != wire::WireState::Stopped ||
                              p.td.wire_state() != wire::WireState::Stopped); ++i)
    p.cycle();
  LIEACT_CHECK(p.tq.wire_state() == wire::WireState::Stopped);
  LIEACT_CHECK(p.td.wire_state() == wire::WireState::Stopped);
  p.run(10);
  LIEACT_CHECK(p.tq.state() == State::ProtectiveStop);
  LIEACT_CHECK(p.command(simple<double>(CommandKind::Reset, p.d.now)));
  p.cycle();
  LIEACT_CHECK(p.tq.state() == State::Idle && p.tq.reason() == Reason::ResetCommand);
  LIEACT_CHECK(!p.rescaled);
  p.check_same("stop command");
}

/// The M3 image's task (RV-6S at the MXT period, the joint filter on): a stop that showed
/// Stopped stays Stopped until a reset, and a reset sent at the first Stopped status is taken.
/// The Q40 filter's settle test can pass for one cycle and fail the next (the joints still
/// approach their rest by a few LSB): in a HIL run the host's reset met such a Stopping cycle,
/// was refused, and the arm stayed stopped (the status had already said Stopped).
LIEACT_TEST(control_fixed_stopped_stays_stopped_with_the_joint_filter) {
  auto rng = rng_for(761);
  const int n = cases(24, 4);
  FixedControlConfig<6> cfg = fixed_config<6>(models::rv6s_table, 7110000);
  cfg.joint_filter = true;
  std::uint32_t sequence = 0;
  int worst_flips = 0, refused = 0;
  for (int k = 0; k < n; ++k) {
    TQ& t = fresh<TQ>(cfg);
    Arm<TQ, Q> a(t);
    auto push = [&](const wire::Command<double>& c) {
      std::uint8_t buf[wire::kMaxFrameSize];
      const wire::Encoded e = wire::encode_command(c, ++sequence, buf, sizeof buf);
      LIEACT_CHECK(e.ok());
      const wire::Decoded<wire::Command<Q>> d = wire::decode_command<Q>(buf, e.size);
      LIEACT_CHECK(d.ok());
      LIEACT_CHECK(t.push_command(d.value));
    };
    a.cycle();
    LIEACT_CHECK(t.synced());
    const SE3<double> home = models::rv6s<double>().chain.forward_tool(a.q_arm.template cast<double>());
    const double dir = rng.uniform(0.0, 6.283185307179586);
    const double dist = rng.uniform(0.03, 0.12);
    push(absolute(shifted(home, dist * std::cos(dir), dist * std::sin(dir), rng.uniform(-0.05, 0.05)), a.now));
    const int before_stop = static_cast<int>(rng.uniform(3.0, 80.0));
    for (int c = 0; c < before_stop; ++c) a.cycle();
    push(simple<double>(CommandKind::Stop, 0));
    a.cycle();
    LIEACT_CHECK(t.state() == State::ProtectiveStop);
    // Every cycle until 200 after the first Stopped: count Stopped -> Stopping flips.
    int flips = 0, first_stopped = -1;
    wire::WireState prev = t.wire_state();
    for (int c = 0; c < 3000 && (first_stopped < 0 || c < first_stopped + 200); ++c) {
      a.cycle();
      const wire::WireState w = t.wire_state();
      if (prev == wire::WireState::Stopped && w != wire::WireState::Stopped) ++flips;
      if (w == wire::WireState::Stopped && first_stopped < 0) first_stopped = c;
      prev = w;
    }
    LIEACT_CHECK(first_stopped >= 0);
    worst_flips = flips > worst_flips ? flips : worst_flips;
    LIEACT_CHECK(flips == 0);
    // The same stop again, the reset sent in the cycle the first Stopped status is read.
    TQ& t2 = fresh<TQ>(cfg);
    Arm<TQ, Q> b(t2);
    b.cycle();
    {
      auto push2 = [&](const wire::Command<double>& c) {
        std::uint8_t buf[wire::kMaxFrameSize];
        const wire::Encoded e = wire::encode_command(c, ++sequence, buf, sizeof buf);
        const wire::Decoded<wire::Command<Q>> d = wire::decode_command<Q>(buf, e.size);
        LIEACT_CHECK(d.ok() && t2.push_command(d.value));
      };
      push2(absolute(shifted(home, dist * std::cos(dir), dist * std::sin(dir), 0.0), b.now));
      for (int c = 0; c < before_stop; ++c) b.cycle();
      push2(simple<double>(CommandKind::Stop, 0));
      for (int c = 0; c < 3000 && t2.wire_state() != wire::WireState::Stopped; ++c) b.cycle();
      LIEACT_CHECK(t2.wire_state() == wire::WireState::Stopped);
      const std::uint32_t bad = t2.counters().count(Reject::BadState);
      push2(simple<double>(CommandKind::Reset, b.now));
      b.cycle();
      if (t2.state() != State::Idle) ++refused;
      LIEACT_CHECK(t2.state() == State::Idle && t2.reason() == Reason::ResetCommand);
      LIEACT_CHECK(t2.counters().count(Reject::BadState) == bad);
    }
  }
  lieact::test::print_u64("  stops (seed 761)", static_cast<std::uint64_t>(n));
  lieact::test::print_u64("  most Stopped -> Stopping flips in one stop", static_cast<std::uint64_t>(worst_flips));
  lieact::test::print_u64("  resets refused at the first Stopped", static_cast<std::uint64_t>(refused));
}

LIEACT_TEST(control_fixed_joint_jog) {
  Pair& p = fresh_pair();
  p.cycle();
  const JointVector<double, 6> q0 = p.d.q_arm;
  wire::Command<double> jog = simple<double>(CommandKind::JointJog, p.d.now);
  jog.joint_count = 6;
  jog.joint_velocity[4] = 0.5;
  jog.joint_velocity[1] = -0.2;
  jog.jog_duration = 400000000;  // 0.4 s -> +0.2 rad on joint 5
  LIEACT_CHECK(p.command(jog));
  p.cycle();
  LIEACT_CHECK(p.tq.jogging());
  LIEACT_CHECK(p.tq.state() == State::Following && p.tq.reason() == Reason::JointJog);
  p.run_while(State::Following, 1000);
  LIEACT_CHECK(p.tq.state() == State::Holding && p.tq.reason() == Reason::JogFinished);
  const double dq5 = p.q.q_arm(4).to_double() - q0(4);
  lieact::test::print_value("  fixed jog dq5 (rad)", dq5);
  LIEACT_CHECK_NEAR(dq5, 0.2, 1e-6);
  // Out of range / bad jogs refused with the same reasons.
  jog.stamp = p.d.now;
  jog.joint_velocity[4] = 7.5;  // above the joint's limit, inside Q28 (|x| >= 8: refused at decode)
  LIEACT_CHECK(p.command(jog));
  jog.joint_velocity[4] = 0.1;
  jog.jog_duration = 0;
  LIEACT_CHECK(p.command(jog));
  jog.jog_duration = 3000000000;
  LIEACT_CHECK(p.command(jog));
  p.cycle();
  LIEACT_CHECK(p.tq.counters().count(Reject::OutOfRange) == 3u);
  LIEACT_CHECK(!p.rescaled);
  p.check_same("joint jog");
}

namespace {

/// Re-seals a frame after a payload byte edit (CRC-32C over header and payload).
void reseal(std::uint8_t* buf, std::size_t n) {
  const std::uint32_t c = wire::crc32c(buf, n - 4);
  for (int i = 0; i < 4; ++i) buf[n - 4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c >> (8 * i));
}

}  // namespace

LIEACT_TEST(control_fixed_malformed_inputs_same_rejects) {
  Pair& p = fresh_pair();
  p.cycle();
  const SE3<double> home = tool_d(p);
  const TimeNs now = p.d.now;
  // Time: stale, future, invalid.
  LIEACT_CHECK(p.command(absolute(shifted(home, 0.01, 0.0, 0.0), now - 500000000)));
  LIEACT_CHECK(p.command(absolute(shifted(home, 0.01, 0.0, 0.0), now + 500000000)));
  LIEACT_CHECK(p.feature(feature(kZeroTwist, home, now - 200000000, now - 150000000)));
  // Too large features / relative targets, out of the workspace.
  Twist<double> big = Twist<double>::Zero();
  big(0) = 0.7;
  LIEACT_CHECK(p.feature(feature(big, home, now - 1000000, now)));
  big(0) = 0.0;
  big(4) = 0.3;
  LIEACT_CHECK(p.feature(feature(big, home, now - 1000000, now)));
  wire::Command<double> rel = simple<double>(CommandKind::RelativeTarget, now);
  rel.increment(3) = 0.25;
  LIEACT_CHECK(p.command(rel));
  LIEACT_CHECK(p.command(absolute(shifted(home, 2.0, 0.0, 0.0), now)));
  LIEACT_CHECK(p.command(absolute(shifted(home, 0.0, 0.0, -1.5), now)));
  p.cycle();  // drains 8 items
  p.cycle();
  // Gripper out of range: width, speed, force (in the fixed envelope), negative.
  wire::Command<double> g = simple<double>(CommandKind::Gripper, now);
  g.gripper_width = 0.2;
  LIEACT_CHECK(p.command(g));
  g.gripper_width = 0.04;
  g.gripper_speed = 0.5;
  LIEACT_CHECK(p.command(g));
  g.gripper_speed = 0.0;
  g.gripper_force = 0.05;  // a valid grip: 50 mN
  LIEACT_CHECK(p.command(g));
  p.cycle();
  LIEACT_CHECK(p.td.output().gripper.action == GripperAction::Grip);
  LIEACT_CHECK(p.tq.output().gripper.action == p.td.output().gripper.action);
  LIEACT_CHECK(p.tq.output().gripper.width_um == p.td.output().gripper.width_um);
  LIEACT_CHECK(p.tq.output().gripper.force_mN == p.td.output().gripper.force_mN);
  // A feature with a pose that is not rigid: a unit quaternion passes the codec (NotUnit
  // otherwise), so the rotation is skewed by hand after decoding, the same for both.
  {
    wire::FeatureMessage<double> m = feature(kZeroTwist, home, now - 1000000, now + 4000000);
    Mat3<double> r = home.rotation_matrix();
    r(0, 1) += 0.05;
    m.feature.p = SE3<double>::from_rotation_translation_unchecked(r, home.translation());
    wire::FeatureMessage<Q> mq;
    mq.source = m.source;
    mq.feature.s = Twist<Q>::Zero();
    mq.feature.p = SE3<Q>::from_rotation_translation_unchecked(r.cast<Q>(), home.translation().cast<Q>());
    mq.feature.t = m.feature.t;
    LIEACT_CHECK(p.td.push_feature(m));
    LIEACT_CHECK(p.tq.push_feature(mq));
  }
  // An unknown command kind: refused by both decoders alike (BadEnum), as is a NaN field.
  {
    std::uint8_t buf[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_command(simple<double>(CommandKind::Reset, now), 99, buf, sizeof buf);
    LIEACT_CHECK(e.ok());
    buf[wire::kHeaderSize] = 42;
    reseal(buf, e.size);
    LIEACT_CHECK(!p.command_bytes(buf, e.size));
    const wire::Encoded e2 = wire::encode_command(absolute(home, now), 100, buf, sizeof buf);
    LIEACT_CHECK(e2.ok());
    const std::uint32_t nan = 0x7fc00000u;
    std::memcpy(buf + wire::kHeaderSize + 28, &nan, 4);  // translation x
    reseal(buf, e2.size);
    const wire::Decoded<wire::Command<Q>> dq = wire::decode_command<Q>(buf, e2.size);
    LIEACT_CHECK(dq.error == wire::WireError::NonFinite);
    LIEACT_CHECK(!p.command_bytes(buf, e2.size));
    const std::uint32_t inf = 0xff800000u;
    std::memcpy(buf + wire::kHeaderSize + 12, &inf, 4);  // quaternion w
    reseal(buf, e2.size);
    LIEACT_CHECK(wire::decode_command<Q>(buf, e2.size).error == wire::WireError::NonFinite);
    LIEACT_CHECK(!p.command_bytes(buf, e2.size));
  }
  // A Stop, then a target during the stop: BadState.
  LIEACT_CHECK(p.command(simple<double>(CommandKind::Stop, 0)));
  LIEACT_CHECK(p.command(absolute(shifted(home, 0.01, 0.0, 0.0), now)));
  p.cycle();
  for (std::size_t r = 0; r < kRejectCount; ++r) {
    if (p.td.counters().rejected[r] != p.tq.counters().rejected[r]) {
      lieact::test::print(to_string(static_cast<Reject>(r)));
      lieact::test::print_u64("  double", p.td.counters().rejected[r]);
      lieact::test::print_u64("  fixed", p.tq.counters().rejected[r]);
    }
  }
  LIEACT_CHECK(p.tq.counters().count(Reject::Stale) == 2u);
  LIEACT_CHECK(p.tq.counters().count(Reject::Future) == 1u);
  LIEACT_CHECK(p.tq.counters().count(Reject::TooLarge) == 3u);
  LIEACT_CHECK(p.tq.counters().count(Reject::OutOfWorkspace) == 2u);
  LIEACT_CHECK(p.tq.counters().count(Reject::OutOfRange) == 2u);
  LIEACT_CHECK(p.tq.counters().count(Reject::NotRigid) == 1u);
  LIEACT_CHECK(p.tq.counters().count(Reject::BadState) == 1u);
  LIEACT_CHECK(p.tq.state() == State::ProtectiveStop);
  p.check_same("malformed inputs");
}

LIEACT_TEST(control_fixed_bad_feedback_faults) {
  // Outside the limits -> Fault(BadFeedback); reset refused until the cause is gone.
  {
    Pair& p = fresh_pair();
    p.cycle();
    p.run(3);
    p.d.override_q = p.q.override_q = true;
    p.d.q_bad = p.d.q_arm;
    p.q.q_bad = p.q.q_arm;
    p.d.q_bad(2) = 6.4;
    p.q.q_bad(2) = Q(6.4);
    p.cycle();
    LIEACT_CHECK(p.tq.state() == State::Fault && p.tq.reason() == Reason::BadFeedback);
    LIEACT_CHECK(p.command(simple<double>(CommandKind::Reset, p.d.now)));
    p.cycle();
    LIEACT_CHECK(p.tq.counters().count(Reject::BadState) == 1u);
    p.d.override_q = p.q.override_q = false;
    p.cycle();
    LIEACT_CHECK(p.command(simple<double>(CommandKind::Reset, p.d.now)));
    p.cycle();
    LIEACT_CHECK(p.tq.state() == State::Idle && p.tq.reason() == Reason::ResetCommand);
    p.check_same("bad feedback");
  }
  // Drive fault code -> Fault(DriveFault).
  {
    Pair& p = fresh_pair();
    p.cycle();
    p.d.fault_code = p.q.fault_code = 7;
    p.cycle();
    LIEACT_CHECK(p.tq.state() == State::Fault && p.tq.reason() == Reason::DriveFault);
    p.check_same("drive fault");
  }
  // No fresh feedback for longer than the watchdog -> Fault(LostFeedback), while moving.
  {
    Pair& p = fresh_pair();
    p.cycle();
    LIEACT_CHECK(p.command(absolute(shifted(tool_d(p), 0.05, 0.0, 0.0), p.d.now)));
    p.run(20);
    p.d.feedback = p.q.feedback = false;
    p.run(8);
    LIEACT_CHECK(p.tq.state() == State::Fault && p.tq.reason() == Reason::LostFeedback);
    LIEACT_CHECK((p.tq.faults() & wire::fault::kLinkLost) != 0u);
    p.run(cases(200, 100));  // the stop runs to rest
    LIEACT_CHECK(p.tq.wire_state() == wire::WireState::Fault);
    p.check_same("lost feedback");
  }
}

// ------------------------------------------------------------------------------------------
// Admission on fixed point

LIEACT_TEST(admission_zero_activation_target_is_the_context) {
  // admit_feature on fixed point takes the context p itself as the target of a feature with a
  // zero activation (a pose target), with p's own check: the same target as exp(0) p, which
  // is the exact identity times p, and so the same verdict. Checked on seeded contexts: unit
  // quaternions' rotations (rounded to Q28, so not exactly rigid), rotations scaled off the
  // rigidity tolerance, translations inside and outside the RV-6S workspace; each time the
  // general path (apply, check_target) against what admit_feature returns.
  auto rng = rng_for(4610);
  const FixedControlConfig<6> cfg = fixed_config<6>(models::rv6s_table, 7110000);
  const int n = cases(20000, 500);
  int bad_target = 0, bad_verdict = 0, accepted = 0;
  for (int i = 0; i < n; ++i) {
    double qv[4];
    double norm = 0.0;
    for (double& x : qv) {
      x = rng.uniform(-1.0, 1.0);
      norm += x * x;
    }
    norm = std::sqrt(norm);
    const double scale = rng.below(4) == 0 ? 1.0 + rng.uniform(-3e-4, 3e-4) : 1.0;
    const Mat3<double> rd = Quaternion<double>::from_coeffs_unchecked(qv[0] / norm, qv[1] / norm, qv[2] / norm,
                                                                       qv[3] / norm).rotation_matrix() * scale;
    Mat3<Q> rq;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rq(r, c) = Q(rd(r, c));
    const Vec3<Q> t(Q(rng.uniform(-1.2, 1.2)), Q(rng.uniform(-1.2, 1.2)), Q(rng.uniform(-0.5, 1.5)));
    FeatureSE3<Q> f;
    f.p = SE3<Q>::from_rotation_translation_unchecked(rq, t);
    f.t = TimeSpan::at(1'000'000);
    const SE3<Q> general = apply(f);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (general.rotation_matrix()(r, c).raw() != rq(r, c).raw()) ++bad_target;
    for (int k = 0; k < 3; ++k)
      if (general.translation()(k).raw() != t(k).raw()) ++bad_target;
    const Q tol = ::lieact::detail::lit<Q>(1e-4);
    const KinError e_p = cfg.model.check_target(f.p, tol);
    const KinError e_t = cfg.model.check_target(general, tol);
    const bool accept = e_p != KinError::NotRigid && e_t == KinError::None;
    const FeatureAdmission<Q> a = admit_feature(cfg, f, 1'000'000, nullptr);
    if (a.accepted != accept) ++bad_verdict;
    if (a.accepted) {
      ++accepted;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          if (a.target.rotation_matrix()(r, c).raw() != general.rotation_matrix()(r, c).raw()) ++bad_target;
    } else if (a.reason != (e_p == KinError::NotRigid || e_t == KinError::NotRigid ? Reject::NotRigid : Reject::OutOfWorkspace)) {
      ++bad_verdict;
    }
  }
  lieact::test::print_u64("cases", static_cast<std::uint64_t>(n));
  lieact::test::print_u64("accepted", static_cast<std::uint64_t>(accepted));
  lieact::test::print_u64("exp(0) p != p or target != exp(0) p (entries)", static_cast<std::uint64_t>(bad_target));
  lieact::test::print_u64("verdicts unlike the general path", static_cast<std::uint64_t>(bad_verdict));
  LIEACT_CHECK(bad_target == 0);
  LIEACT_CHECK(bad_verdict == 0);
  LIEACT_CHECK(accepted > n / 40 && accepted < n);  // (the box is wider than the RV-6S workspace)
}
