/// The Lie core on the fixed-point scalar (SO3fx, SE3fx = SO3/SE3<Fixed<28>>): accuracy of
/// exp / log against double over the full angle range (0, 1e-8, series threshold, random,
/// pi - 1e-6, pi; conjugated pi rotations in lie_so3_scalars.cpp), the saturation status of the checked members, and
/// 10^4 composed increments against the same composition in double with periodic
/// re-orthonormalisation. Round trips, inverse, composition, action and adjoint in LSBs: the
/// generic SE3 set of lie_se3_scalars.cpp (same suite), run for double, float and Q28.
/// Targets (issue 3): rotation entries within 2e-6, translation within 5 um for |t| <= 2 m,
/// composition within 1e-5 / 10 um. The asserted bounds are in LSBs of Q28 (3.73e-9) and are
/// far below the targets; the measured maxima are printed.

#include <lieact/lie/bch.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact_test/test.hpp>

#include "fixed_lie_support.hpp"

#include <cmath>
#include <cstdint>

namespace {

using lieact::fixed_lie_test::count;
using lieact::fixed_lie_test::kLsb;
using lieact::fixed_lie_test::kPi;
using lieact::fixed_lie_test::to_d;
using lieact::fixed_lie_test::to_fx;
using lieact::fixed_lie_test::unit;
using lieact::FixedStatus;
using lieact::SE3d;
using lieact::SE3fx;
using lieact::SO3d;
using lieact::SO3fx;
using Q = lieact::LieFixed;
using Td = lieact::Twist<double>;
using Tq = lieact::Twistfx;
using V3d = lieact::Vec3<double>;
using V3q = lieact::Vec3fx;
using M3d = lieact::Mat3<double>;


/// Angles over the whole range with the edge points first.
double angle_at(std::uint32_t i, lieact::test::Rng& rng) {
  constexpr double kEdges[] = {0.0,        1e-8,        1e-6,        1e-4, 0.16,
                               0.17,       1.0,         2.83,        2.9,  kPi - 1e-3,
                               kPi - 1e-6, kPi - 1e-8,  kPi};
  constexpr std::uint32_t kN = sizeof kEdges / sizeof kEdges[0];
  if (i < kN) return kEdges[i];
  return rng.uniform(0.0, kPi);
}


struct Err {
  double rot = 0;
  double trans = 0;
  void add(const SE3d& a, const SE3d& b) {
    rot = std::fmax(rot, (a.rotation_matrix() - b.rotation_matrix()).cwiseAbs().maxCoeff());
    trans = std::fmax(trans, (a.translation() - b.translation()).cwiseAbs().maxCoeff());
  }
};

void report(const char* what, const Err& e) {
  lieact::test::print(what);
  lieact::test::print_value("  max rotation entry error", e.rot);
  lieact::test::print_value("  max translation error (m)", e.trans);
}

/// A pose with rotation angle `angle` and |t| <= 2 m.
SE3d random_pose(double angle, lieact::test::Rng& rng) {
  const V3d t = unit(rng) * rng.uniform(0.0, 2.0);
  return SE3d(SO3d::exp(unit(rng) * angle), t);
}

LIEACT_TEST(se3q_exp_matches_double_over_full_angle_range) {
  auto rng = lieact::test::rng_for(301);
  const std::uint32_t n = count(20000, 2000);
  Err e;
  double worst_status = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = angle_at(i % 64, rng);
    const Td xd = random_pose(angle, rng).log();
    const Tq xq = xd.cast<Q>();
    FixedStatus st;
    const SE3fx tq = SE3fx::exp(xq, st);
    if (!st.ok()) worst_status = 1;
    e.add(to_d(tq), SE3d::exp(xq.cast<double>()));
  }
  report("SE3fx::exp vs SE3d::exp of the same twist, |t| <= 2 m, angle in [0, pi]:", e);
  LIEACT_CHECK(worst_status == 0);
  LIEACT_CHECK_LE(e.rot, 16 * kLsb);
  LIEACT_CHECK_LE(e.trans, 32 * kLsb);
}

LIEACT_TEST(se3q_log_matches_double_over_full_angle_range) {
  // log accuracy on the group: exp in double of the fixed-point log against the pose
  // (the log branch at angle pi is ambiguous, the group element is not).
  auto rng = lieact::test::rng_for(302);
  const std::uint32_t n = count(20000, 2000);
  Err e;
  Err tw;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = angle_at(i % 64, rng);
    const SE3fx tq = to_fx(random_pose(angle, rng));
    const SE3d td = to_d(tq);  // the exact pose the fixed-point code sees
    FixedStatus st;
    const Tq xq = tq.log(st);
    LIEACT_CHECK(st.ok());
    e.add(SE3d::exp(xq.cast<double>()), td);
    if (angle < kPi - 1e-3) {
      const Td d = xq.cast<double>() - td.log();
      tw.rot = std::fmax(tw.rot, d.head<3>().cwiseAbs().maxCoeff());
      tw.trans = std::fmax(tw.trans, d.tail<3>().cwiseAbs().maxCoeff());
    }
  }
  report("SE3d::exp(SE3fx::log(T)) vs T, |t| <= 2 m, angle in [0, pi]:", e);
  report("SE3fx::log(T) vs SE3d::log(T) (twist entries), angle < pi - 1e-3:", tw);
  // Near pi the log's own conditioning (d theta / d R ~ 1 / sin theta) enters the twist, not
  // the group element: the on-group error is the target metric.
  LIEACT_CHECK_LE(e.rot, 16 * kLsb);
  LIEACT_CHECK_LE(e.trans, 32 * kLsb);
}

// Round trip, inverse, composition, action and adjoint of SE3fx in LSB (and the checked
// members compose / act / adjoint_times / inverse): the generic SE3 set,
// tests/unit/lie/lie_se3_scalars.cpp, run for double, float and Q28.

// Conjugated pi rotations (pi, pi - 1e-6, pi - 1e-4): the SO3 set over double, float and
// Q28, tests/unit/lie/lie_so3_scalars.cpp (same suite).

LIEACT_TEST(se3q_near_zero_twists) {
  // Twists of a few LSB up to the series threshold: no loss of the small components (the
  // norm is exact on the raw values, not a vanishing sum of squares).
  auto rng = lieact::test::rng_for(306);
  const std::uint32_t n = count(5000, 500);
  Err e;
  Err rt;
  for (std::uint32_t i = 0; i < n; ++i) {
    const double angle = std::ldexp(1.0, -static_cast<int>(rng.below(27))) * rng.uniform(0.5, 1.0);
    Td x;
    x.head<3>() = unit(rng) * angle;
    x.tail<3>() = unit(rng) * rng.uniform(0.0, 2.0);
    const Tq xq = x.cast<Q>();
    const SE3fx t = SE3fx::exp(xq);
    e.add(to_d(t), SE3d::exp(xq.cast<double>()));
    const Td back = t.log().cast<double>();
    rt.rot = std::fmax(rt.rot, (back.head<3>() - xq.head<3>().cast<double>()).cwiseAbs().maxCoeff());
    rt.trans = std::fmax(rt.trans, (back.tail<3>() - xq.tail<3>().cast<double>()).cwiseAbs().maxCoeff());
  }
  report("near 0: SE3fx::exp vs double:", e);
  report("near 0: log(exp(x)) - x (twist entries):", rt);
  LIEACT_CHECK_LE(e.rot, 6 * kLsb);
  LIEACT_CHECK_LE(e.trans, 16 * kLsb);
  LIEACT_CHECK_LE(rt.rot, 8 * kLsb);
  LIEACT_CHECK_LE(rt.trans, 16 * kLsb);
  // Identity and exact zero.
  LIEACT_CHECK(SE3fx::exp(Tq::Zero()).rotation_matrix() == lieact::Mat3fx::Identity());
  LIEACT_CHECK(SE3fx().log() == Tq::Zero());
}

LIEACT_TEST(fixed_lie_saturation_is_reported) {
  FixedStatus st;
  // Beyond the old theta^2 limit (|w| > 2.83) and at pi: in range, no saturation.
  Tq x;
  x << Q(0), Q(0), Q(3.1), Q(1.5), Q(-2.0), Q(0.5);
  const SE3fx a = SE3fx::exp(x, st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK(a.rotation_matrix() == SE3fx::exp(x).rotation_matrix());
  LIEACT_CHECK(a.translation() == SE3fx::exp(x).translation());
  // |w| = 12 is not representable as an angle: reported.
  x << Q(7), Q(7), Q(7), Q(0), Q(0), Q(0);
  (void)SE3fx::exp(x, st);
  LIEACT_CHECK(st.overflow());
  // |t| = 6 m at angle pi: |v| = (pi/2) 6 > 8 saturates: reported by log.
  st.clear();
  const SE3fx far(SO3fx::exp(V3q(Q(0), Q(3.14159), Q(0))), V3q(Q(6.0), Q(0), Q(0)));
  (void)far.log(st);
  LIEACT_CHECK(st.overflow());
  // The same pose at |t| = 4.5 m is inside the envelope.
  st.clear();
  const SE3fx near(SO3fx::exp(V3q(Q(0), Q(3.14159), Q(0))), V3q(Q(4.5), Q(0), Q(0)));
  const Tq xl = near.log(st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK_NEAR(xl.cast<double>().tail<3>().norm(), 4.5 * 3.14159 / 2, 1e-4);
  // Composition whose translation leaves the range.
  st.clear();
  const SE3fx big(SO3fx(), V3q(Q(7.5), Q(0), Q(0)));
  (void)big.compose(big, st);
  LIEACT_CHECK(st.overflow());
  st.clear();
  (void)big.act(V3q(Q(1), Q(0), Q(0)), st);
  LIEACT_CHECK(st.overflow());
  // bch with status.
  st.clear();
  Tq p;
  p << Q(0.1), Q(-0.2), Q(0.3), Q(0.5), Q(0.1), Q(-0.4);
  const Tq z = lieact::bch(p, p, st);
  LIEACT_CHECK(st.ok());
  LIEACT_CHECK_NEAR(z.cast<double>()(2), 0.6, 8 * kLsb);
  LIEACT_CHECK_NEAR(z.cast<double>()(5), -0.8, 16 * kLsb);
}

LIEACT_TEST(fixed_lie_bch_matches_double) {
  auto rng = lieact::test::rng_for(307);
  const std::uint32_t n = count(5000, 500);
  double err = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    Td a;
    Td b;
    a.head<3>() = unit(rng) * rng.uniform(0.0, 1.5);
    b.head<3>() = unit(rng) * rng.uniform(0.0, 1.5);
    a.tail<3>() = unit(rng) * rng.uniform(0.0, 1.0);
    b.tail<3>() = unit(rng) * rng.uniform(0.0, 1.0);
    const Tq aq = a.cast<Q>();
    const Tq bq = b.cast<Q>();
    const Td ref = lieact::bch(Td(aq.cast<double>()), Td(bq.cast<double>()));
    err = std::fmax(err, (lieact::bch(aq, bq).cast<double>() - ref).cwiseAbs().maxCoeff());
  }
  lieact::test::print_value("bch(a, b) vs double, |w| <= 1.5 each", err);
  LIEACT_CHECK_LE(err, 64 * kLsb);
}

LIEACT_TEST(so3q_reorthonormalized_removes_drift) {
  auto rng = lieact::test::rng_for(308);
  M3d m = SO3d::exp(unit(rng) * 2.0).matrix();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) += rng.uniform(-1e-4, 1e-4);
  const SO3fx a = SO3fx::from_matrix_unchecked(m.cast<Q>());
  const auto orth_err = [](const SO3fx& r) {
    const M3d d = r.matrix().cast<double>();
    return (d.transpose() * d - M3d::Identity()).cwiseAbs().maxCoeff();
  };
  const SO3fx b = a.reorthonormalized();
  const SO3fx c = b.reorthonormalized();
  lieact::test::print_value("|R^T R - I| before", orth_err(a));
  lieact::test::print_value("after one step", orth_err(b));
  lieact::test::print_value("after two steps", orth_err(c));
  LIEACT_CHECK_LE(orth_err(b), 1e-7);
  LIEACT_CHECK_LE(orth_err(c), 8 * kLsb);
  // The step agrees with the exact projection (normalized()) to first order.
  LIEACT_CHECK_LE((c.matrix().cast<double>() - a.normalized().matrix().cast<double>()).cwiseAbs().maxCoeff(),
                  16 * kLsb);
}

/// 10^4 increments (1 kHz for 10 s), re-orthonormalised every 100 cycles in both scalars.
/// `same_elements`: the double loop composes the fixed-point increments themselves (what the
/// composition and re-orthonormalisation add); otherwise each side takes exp of the same
/// twist in its own scalar (adds the increments' own rounding, coherent when they repeat).
Err compose_stream(std::uint64_t salt, bool varying, bool same_elements, std::uint32_t steps,
                   double w_rate = 1e-3) {
  auto rng = lieact::test::rng_for(salt);
  Td base;
  base.head<3>() = unit(rng) * w_rate;  // 1 rad/s by default
  base.tail<3>() = unit(rng) * 2e-4;    // 0.2 m/s
  SE3fx tq;
  SE3d td;
  Err worst;
  for (std::uint32_t k = 1; k <= steps; ++k) {
    Td dx = base;
    if (varying) {
      dx.head<3>() += unit(rng) * 5e-4;
      dx.tail<3>() += unit(rng) * 1e-4;
    }
    const Tq dq = dx.cast<Q>();
    const SE3fx inc = SE3fx::exp(dq);
    tq = tq * inc;
    td = td * (same_elements ? to_d(inc) : SE3d::exp(dq.cast<double>()));
    if (k % 100 == 0) {
      tq = tq.reorthonormalized();
      td = td.normalized();
    }
    worst.add(to_d(tq), td);
  }
  return worst;
}

LIEACT_TEST(se3q_composes_ten_thousand_increments) {
  const std::uint32_t steps = 10000u * lieact::test::scale();
  lieact::test::print_u64("increments", steps);
  const Err a = compose_stream(309, true, true, steps);
  report("varying increments, the same elements composed in double:", a);
  const Err b = compose_stream(310, true, false, steps);
  report("varying increments, each side its own exp:", b);
  const Err c = compose_stream(311, false, true, steps);
  report("one repeated increment, the same elements composed in double:", c);
  for (const Err& e : {a, b, c}) {
    LIEACT_CHECK_LE(e.rot, 1e-5);
    LIEACT_CHECK_LE(e.trans, 10e-6);
  }
  // Reported, not asserted: one repeated increment whose Q28 rounding (<= 0.5 LSB per entry,
  // the same every cycle) adds up coherently, N * 0.5 LSB = 1.9e-5 at N = 10^4 in the worst
  // case; slow rotations average it out least (docs/fixed_point.md, "Composition").
  const Err d = compose_stream(312, false, false, steps);
  report("one repeated increment, each side its own exp (coherent rounding):", d);
  const Err e = compose_stream(313, false, false, steps, 1e-5);
  report("one repeated increment at 0.01 rad/s, each side its own exp:", e);
}

}  // namespace
