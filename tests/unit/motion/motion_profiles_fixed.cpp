/// The closed-form rest-to-rest profiles (profiles.hpp) on the planning scalar PlanFixed =
/// WideFixed<40> (Q40 in int64, 1 LSB = 2^-40 = 9.1e-13) against the same profiles in double,
/// fed the same inputs (limits and distances converted exactly from their fixed-point values).
///
/// Error model behind the tolerances (docs/motion.md, "Fixed point"): every phase duration of a
/// fixed profile is the double one rounded to a few LSB (the normalising roots of profiles.hpp
/// keep ~1 LSB also for tiny arguments), and a sample is the exact polynomial of those
/// durations evaluated with a rounding of a few LSB per product. A duration error dT moves a
/// sample by at most (peak rate of the next derivative) x dT: p by V dT, v by A dT, a by J dT.
/// So each tolerance is  64 LSB (1 + |x|max)  +  (rate) x dT_tol, with dT_tol the duration
/// tolerance 16 LSB (1 + T) (absolute for tiny moves, which last microseconds; relative for
/// long ones, where d / V rounds in both scalars) plus, for an S-ramp with a cruise, the
/// cruise error: its length is d / v_c with v_c the sampled plateau velocity, V within
/// 64 LSB (1 + tj + ta), so tv 64 LSB (1 + tj + ta) / V (1e-3 s for 1e6 s at V = 1e-3).
/// Quantities that jump at a phase boundary (a of the trapezoid, j of the S-ramp, v of the
/// constant-velocity profile) are compared only away from the double boundaries.
/// Seeded fuzz: d = 0, tiny d (1e-9 .. 1e-6), normal and large d (up to 1e3 m); V 0.001..10,
/// A 0.01..100, J 0.1..12500 (Franka's 6500 / 7500 / 12500 included) and the corners of that
/// box. Case counts: cases(host, board) x scale.

#include "motion_support.hpp"

#include <lieact/scalar/wide_fixed.hpp>

#include <cmath>
#include <cstdint>

using namespace lieact;
using namespace lieact::motion;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

using W = PlanFixed;
constexpr double kLsb = 0x1.0p-40;

double d_of(W x) { return x.to_double(); }
W w_of(double x) { return W(x); }
/// x rounded to the nearest Q40 value (the double run sees what the fixed run sees).
double q40(double x) { return d_of(w_of(x)); }
bool saturated(W x) { return x.raw() == INT64_MAX || x.raw() == INT64_MIN; }

struct Case {
  double d;
  AxisLimits<double> l;
};

constexpr double kVlo = 1e-3, kVhi = 10.0, kAlo = 1e-2, kAhi = 100.0, kJlo = 0.1, kJhi = 12500.0;

double random_distance(Rng& rng) {
  const std::uint32_t k = rng.below(8);
  if (k == 0) return 0.0;
  if (k == 1) return log_uniform(rng, 1e-9, 1e-6);
  if (k == 2) return log_uniform(rng, 10.0, 1e3);
  return log_uniform(rng, 1e-6, 10.0);
}

Case random_case(Rng& rng) {
  Case c{};
  c.d = q40(random_distance(rng));
  const std::uint32_t k = rng.below(8);
  const double franka[3] = {6500.0, 7500.0, 12500.0};
  c.l.v = q40(k == 0 ? (rng.below(2) ? kVlo : kVhi) : log_uniform(rng, kVlo, kVhi));
  c.l.a = q40(k == 1 ? (rng.below(2) ? kAlo : kAhi) : log_uniform(rng, kAlo, kAhi));
  c.l.j = q40(k == 2 ? franka[rng.below(3)] : (k == 3 ? (rng.below(2) ? kJlo : kJhi) : log_uniform(rng, kJlo, kJhi)));
  return c;
}

/// The corners of the limit box times the distance kinds: run first, host and board.
Case corner_case(int i) {
  const double ds[5] = {0.0, 1e-9, 1e-6, 1.0, 1e3};
  Case c{};
  c.d = q40(ds[i % 5]);
  c.l.v = q40((i / 5) % 2 ? kVhi : kVlo);
  c.l.a = q40((i / 10) % 2 ? kAhi : kAlo);
  c.l.j = q40((i / 20) % 2 ? kJhi : kJlo);
  return c;
}
constexpr int kCorners = 40;

/// Largest error and largest error / tolerance of one quantity.
struct Worst {
  double err = 0;
  double ratio = 0;
  Case at{};  ///< the case of the largest ratio
  double t_at = 0;
  void add(double e, double tol, const Case& c, double t) {
    if (!(e <= err)) err = e;  // NaN sticks
    const double r = e / tol;
    if (!(r <= ratio)) {
      ratio = r;
      at = c;
      t_at = t;
    }
  }
  void print_at(const char* what) const {
    test::print(what);
    test::print("\n");
    test::print_u64("    d (raw Q40)", static_cast<std::uint64_t>(w_of(at.d).raw()));
    test::print_u64("    V (raw Q40)", static_cast<std::uint64_t>(w_of(at.l.v).raw()));
    test::print_u64("    A (raw Q40)", static_cast<std::uint64_t>(w_of(at.l.a).raw()));
    test::print_u64("    J (raw Q40)", static_cast<std::uint64_t>(w_of(at.l.j).raw()));
    test::print_u64("    t (raw Q40)", static_cast<std::uint64_t>(w_of(t_at).raw()));
  }
};

struct ProfileStats {
  explicit ProfileStats(const char* n) : name(n) {}
  const char* name;
  Worst dur, p, v, a, j, limit, end;
  int saturations = 0;
  int inexact_ends = 0;
  void print() const {
    test::print(name);
    test::print("\n");
    test::print_value("  max |T_q - T_d| (s)", dur.err);
    test::print_value("  max |p_q - p_d| (m)", p.err);
    test::print_value("  max |v_q - v_d| (m/s)", v.err);
    test::print_value("  max |a_q - a_d| (m/s^2)", a.err);
    test::print_value("  max |j_q - j_d| (m/s^3)", j.err);
    test::print_value("  max excess over a limit (|x| - L, in units of L)", limit.err);
    test::print_value("  max |p - d| one LSB before the end (m)", end.err);
    test::print_value("  max error / tolerance (T, p, v, a, j, limits, end)",
                      std::fmax(dur.ratio, std::fmax(p.ratio, std::fmax(v.ratio, std::fmax(a.ratio,
                                std::fmax(j.ratio, std::fmax(limit.ratio, end.ratio)))))));
    test::print_u64("  saturated values", static_cast<std::uint64_t>(saturations));
    test::print_u64("  samples at t >= T not exactly (d, 0, 0, 0)", static_cast<std::uint64_t>(inexact_ends));
  }
  void check() const {
    const Worst* all[7] = {&dur, &p, &v, &a, &j, &limit, &end};
    const char* names[7] = {"  worst case: duration", "  worst case: p", "  worst case: v", "  worst case: a",
                            "  worst case: j", "  worst case: limit", "  worst case: end"};
    for (int k = 0; k < 7; ++k)
      if (!(all[k]->ratio <= 1.0)) all[k]->print_at(names[k]);
    LIEACT_CHECK_LE(dur.ratio, 1.0);
    LIEACT_CHECK_LE(p.ratio, 1.0);
    LIEACT_CHECK_LE(v.ratio, 1.0);
    LIEACT_CHECK_LE(a.ratio, 1.0);
    LIEACT_CHECK_LE(j.ratio, 1.0);
    LIEACT_CHECK_LE(limit.ratio, 1.0);
    LIEACT_CHECK_LE(end.ratio, 1.0);
    LIEACT_CHECK(saturations == 0);
    LIEACT_CHECK(inexact_ends == 0);
  }
};

/// Tolerances (file comment). kTimeLsb: duration error in LSB; kRelT: relative part (S-ramp
/// cruise only); kEvalLsb: rounding of one sample's evaluation in LSB of (1 + |x|max).
constexpr double kTimeLsb = 16;
constexpr double kEvalLsb = 64;

/// One profile of one case: `fixed` and `ref` are the same profile type on W and double;
/// `bounds` lists the double phase boundaries (for jumping quantities), `jumps` which of
/// (v, a, j) jump there.
template <class PW, class PD>
void compare(ProfileStats& st, const PW& fw, const PD& fd, const Case& c, double dt_extra, const double* bounds,
             int nb, bool jump_v, bool jump_a, bool jump_j, double jscale, double tol_j_rel, Rng& rng) {
  const double Tq = d_of(fw.duration());
  const double Td = fd.duration();
  // Duration tolerance: kTimeLsb LSB (1 + T): quotients like d / V round in both scalars (one
  // ulp of double is 2.2e-16 T, above 1 LSB of Q40 for T > 4e3 s), constants like 60^(1/3)
  // are Q40 values (relative 2^-42).
  const double dt_tol = kTimeLsb * kLsb * (1 + Td) + dt_extra;
  st.dur.add(std::fabs(Tq - Td), dt_tol, c, Td);
  if (saturated(fw.duration())) ++st.saturations;
  const double V = c.l.v, A = c.l.a, J = jscale;
  const double e = kEvalLsb * kLsb;
  const double tol_p = e * (1 + c.d) + V * dt_tol;
  const double tol_v = e * (1 + V) + A * dt_tol;
  const double tol_a = e * (1 + A) + J * dt_tol;
  // j of the min-jerk profile scales as D^-3: 3 J dT / T (relative to its peak)
  const double tol_j = e * (1 + J) + J * tol_j_rel + (Td > 0 ? 3 * J * dt_tol / Td : 0.0);
  // A peak scales at most as D^-3 with the duration: relative 3 dT / T above its limit.
  const double lim_rel = Td > 0 ? 3 * dt_tol / Td : 0.0;
  const double guard = 2 * dt_tol + 1e3 * kLsb;
  auto near_bound = [&](double t) {
    for (int k = 0; k < nb; ++k)
      if (std::fabs(t - bounds[k]) <= guard) return true;
    return false;
  };
  for (int k = 0; k <= 10; ++k) {
    const double tr = k == 10 ? rng.uniform(0.0, Td) : Td * k / 9.0 * 0.999999;
    const W tw = w_of(tr);
    const double t = d_of(tw);
    const ProfileSample<W> xq = fw.sample(tw);
    const ProfileSample<double> xd = fd.sample(t);
    if (saturated(xq.p) || saturated(xq.v) || saturated(xq.a) || saturated(xq.j)) ++st.saturations;
    st.p.add(std::fabs(d_of(xq.p) - xd.p), tol_p, c, t);
    const bool nb_ = near_bound(t) || std::fabs(t - Tq) <= guard || std::fabs(t - Td) <= guard;
    if (!(jump_v && nb_)) st.v.add(std::fabs(d_of(xq.v) - xd.v), tol_v, c, t);
    if (!(jump_a && nb_)) st.a.add(std::fabs(d_of(xq.a) - xd.a), tol_a, c, t);
    if (!(jump_j && nb_)) st.j.add(std::fabs(d_of(xq.j) - xd.j), tol_j, c, t);
    // Limits on the fixed samples: the rounding allowance of one evaluation.
    st.limit.add(std::fmax(0.0, std::fabs(d_of(xq.v)) - V) / V, e * (1 + V) / V + lim_rel, c, t);
    st.limit.add(std::fmax(0.0, std::fabs(d_of(xq.a)) - A) / A, e * (1 + A) / A + lim_rel, c, t);
    st.limit.add(std::fmax(0.0, std::fabs(d_of(xq.j)) - c.l.j) / c.l.j, e * (1 + c.l.j) / c.l.j + lim_rel, c, t);
  }
  // The end: exactly (d, 0, 0, 0) from T on; continuous just before it.
  const W dq = w_of(c.d);
  const W zero{};
  for (const W t : {fw.duration(), fw.duration() + W::lsb(), fw.duration() + w_of(1.0)}) {
    const ProfileSample<W> x = fw.sample(t);
    if (!(x.p == dq && x.v == zero && x.a == zero && x.j == zero)) ++st.inexact_ends;
  }
  if (fw.duration() > zero) {
    const ProfileSample<W> x = fw.sample(fw.duration() - W::lsb());
    st.end.add(std::fabs(d_of(x.p) - c.d), e * (1 + c.d), c, Tq);
  }
}

/// Runs all four profiles on one case.
struct AllStats {
  ProfileStats cv = ProfileStats("constant velocity");
  ProfileStats tr = ProfileStats("trapezoidal");
  ProfileStats mj = ProfileStats("minimum jerk");
  ProfileStats sr = ProfileStats("S-ramp");
};

void run_case(AllStats& s, const Case& c, Rng& rng) {
  const AxisLimits<W> lw{w_of(c.l.v), w_of(c.l.a), w_of(c.l.j)};
  const W dw = w_of(c.d);
  const double t_lsb = 0.0;  // extra duration tolerance (S-ramp cruise)
  {
    const ConstantVelocityProfile<W> fw{dw, lw.v};
    const ConstantVelocityProfile<double> fd{c.d, c.l.v};
    compare(s.cv, fw, fd, c, t_lsb, nullptr, 0, true, false, false, c.l.j, 0.0, rng);
  }
  {
    const TrapezoidalProfile<W> fw = TrapezoidalProfile<W>::plan(dw, lw.v, lw.a);
    const TrapezoidalProfile<double> fd = TrapezoidalProfile<double>::plan(c.d, c.l.v, c.l.a);
    const double b[2] = {fd.ta, fd.ta + fd.tv};
    compare(s.tr, fw, fd, c, t_lsb, b, 2, false, true, false, c.l.j, 0.0, rng);
  }
  {
    const MinimumJerkProfile<W> fw = MinimumJerkProfile<W>::plan(dw, lw);
    const MinimumJerkProfile<double> fd = MinimumJerkProfile<double>::plan(c.d, c.l);
    // The peak jerk 60 d / D^3 can be far below J: the rate of a is that peak.
    const double jpk = fd.dur > 0 ? 60 * c.d / (fd.dur * fd.dur * fd.dur) : 0.0;
    compare(s.mj, fw, fd, c, t_lsb, nullptr, 0, false, false, false, jpk, 0.0, rng);
  }
  {
    const SRampProfile<W> fw = SRampProfile<W>::plan(dw, lw);
    const SRampProfile<double> fd = SRampProfile<double>::plan(c.d, c.l);
    double b[7];
    const double dt[7] = {fd.tj, fd.ta, fd.tj, fd.tv, fd.tj, fd.ta, fd.tj};
    double acc = 0;
    for (int k = 0; k < 7; ++k) b[k] = (acc += dt[k]);
    // Cruise length d / v_c from the sampled plateau velocity v_c (profiles.hpp), which is V
    // up to 64 LSB (1 + tj + ta) (a rounding per product over the three phases, the rounding
    // of a integrated over them): the cruise differs by tv (v_c - V) / V.
    const double t_cruise = fd.tv * kEvalLsb * kLsb * (1 + fd.tj + fd.ta) / c.l.v;
    // jmax = A / tj (or V / t^2) with tj rounded up: J (1 - up to 2 LSB / tj).
    const double jrel = fd.tj > 0 ? 2 * kLsb / fd.tj : 0.0;
    compare(s.sr, fw, fd, c, t_cruise, b, 7, false, false, true, c.l.j, jrel, rng);
  }
}

}  // namespace

LIEACT_TEST(motion_profiles_fixed_match_double) {
  Rng rng = rng_for(701);
  const int n = cases(20000, 300);
  AllStats s;
  for (int i = 0; i < kCorners; ++i) run_case(s, corner_case(i), rng);
  for (int i = 0; i < n; ++i) run_case(s, random_case(rng), rng);
  test::print_u64("profile cases (random + corners)", static_cast<std::uint64_t>(n + kCorners));
  for (const ProfileStats* p : {&s.cv, &s.tr, &s.mj, &s.sr}) p->print();
  for (const ProfileStats* p : {&s.cv, &s.tr, &s.mj, &s.sr}) p->check();
}

LIEACT_TEST(motion_profiles_fixed_zero_distance) {
  const AxisLimits<W> l{w_of(1.0), w_of(10.0), w_of(12500.0)};
  const W zero{};
  const SRampProfile<W> s = SRampProfile<W>::plan(zero, l);
  const TrapezoidalProfile<W> tr = TrapezoidalProfile<W>::plan(zero, l.v, l.a);
  const MinimumJerkProfile<W> mj = MinimumJerkProfile<W>::plan(zero, l);
  const ConstantVelocityProfile<W> cv{zero, l.v};
  LIEACT_CHECK(s.duration() == zero && tr.duration() == zero && mj.duration() == zero && cv.duration() == zero);
  for (const W t : {zero, W::lsb(), w_of(1.0)}) {
    for (const ProfileSample<W> x : {s.sample(t), tr.sample(t), mj.sample(t), cv.sample(t)}) {
      LIEACT_CHECK(x.p == zero && x.v == zero && x.a == zero && x.j == zero);
    }
  }
  LIEACT_CHECK(mj.infer_time(zero, zero) == zero);
}

/// The normalising roots: cube_root, cube_root_ratio and sqrt_ratio on W against double, over
/// arguments from 1 LSB to the range (cube_root) and tiny quotients (d / 2J of 1e-9 m at
/// J = 1.25e4 is 0.04 LSB). Asserted: 2 LSB + 2^-40 relative (Newton ends within 1 LSB of
/// the root of the rounded argument; the final scaling by 2^-k rounds once).
LIEACT_TEST(motion_profiles_fixed_roots) {
  Rng rng = rng_for(702);
  const int n = cases(20000, 300);
  double wc = 0, wcr = 0, wsr = 0;
  for (int i = 0; i < n; ++i) {
    const W x = W::from_raw(static_cast<std::int64_t>(log_uniform(rng, 1.0, 9.2e18)));
    const double xd = d_of(x);
    const double rc = std::cbrt(xd);
    wc = std::fmax(wc, std::fabs(d_of(cube_root(x)) - rc) / (2 * kLsb + 0x1.0p-40 * rc));
    const W nw = w_of(log_uniform(rng, 1e-9, 1e3));
    const W mw = w_of(log_uniform(rng, 0.1, 25000.0));
    const double qd = d_of(nw) / d_of(mw);
    const double rq = std::cbrt(qd);
    wcr = std::fmax(wcr, std::fabs(d_of(cube_root_ratio(nw, mw)) - rq) / (2 * kLsb + 0x1.0p-40 * rq));
    const double rs = std::sqrt(qd);
    wsr = std::fmax(wsr, std::fabs(d_of(sqrt_ratio(nw, mw)) - rs) / (2 * kLsb + 0x1.0p-40 * rs));
  }
  test::print_value("cube_root: max error / (2 LSB + 2^-40 rel)", wc);
  test::print_value("cube_root_ratio: max error / (2 LSB + 2^-40 rel)", wcr);
  test::print_value("sqrt_ratio: max error / (2 LSB + 2^-40 rel)", wsr);
  LIEACT_CHECK_LE(wc, 1.0);
  LIEACT_CHECK_LE(wcr, 1.0);
  LIEACT_CHECK_LE(wsr, 1.0);
}

/// Min-jerk phase inference round trip on W: infer_time(v(t), d - p(t)) = t up to the
/// velocity error of the sample divided by |a(t)| (file comment: the inference only sees v),
/// compared for s = t / D in [0.05, 0.45] and [0.55, 0.95] (|1 - 2 s| >= 0.1 away from the
/// peak, |a| > 0 away from the ends). Also the increment of eq. 4.37 against double.
LIEACT_TEST(motion_profiles_fixed_min_jerk_inference) {
  Rng rng = rng_for(703);
  const int n = cases(20000, 300);
  double worst = 0, worst_dt = 0, worst_inc = 0;
  for (int i = 0; i < n; ++i) {
    Case c = random_case(rng);
    if (!(c.d > 0)) c.d = q40(1e-3);
    const AxisLimits<W> lw{w_of(c.l.v), w_of(c.l.a), w_of(c.l.j)};
    const W dw = w_of(c.d);
    const MinimumJerkProfile<W> fw = MinimumJerkProfile<W>::plan(dw, lw);
    const MinimumJerkProfile<double> fd{c.d, d_of(fw.dur)};  // the same D: compares inference only
    const double D = d_of(fw.dur);
    for (int k = 0; k < 4; ++k) {
      double s = rng.uniform(0.05, 0.45);
      if (k >= 2) s = 1.0 - s;
      const W tw = w_of(s * D);
      const double t = d_of(tw);
      const ProfileSample<W> x = fw.sample(tw);
      const double ti = d_of(fw.infer_time(x.v, dw - x.p));
      const double a = std::fabs(fd.sample(t).a);
      // velocity error of the sample and of v_av = d / D: 64 LSB (1 + v); time LSBs: 16 (1 + D / 1e6)
      const double tol = kEvalLsb * kLsb * (1 + c.l.v) / a + kTimeLsb * kLsb * (1 + D);
      worst = std::fmax(worst, std::fabs(ti - t) / tol);
      worst_dt = std::fmax(worst_dt, std::fabs(ti - t) / D);
      const double u = 1e-3;
      const double inc_fx = d_of(fw.next_increment(x.v, dw - x.p, w_of(u)));
      const double inc_d = fd.next_increment(d_of(x.v), c.d - d_of(x.p), u);
      // the inferred times differ by up to tol: v(t_i + u) by |a(t + u)| tol, plus one evaluation
      const double tol_inc = (std::fabs(fd.sample(t + u).a) * tol + kEvalLsb * kLsb * (1 + c.l.v)) * u + kEvalLsb * kLsb;
      worst_inc = std::fmax(worst_inc, std::fabs(inc_fx - inc_d) / tol_inc);
    }
  }
  test::print_value("min-jerk infer_time round trip: max |t_i - t| / tolerance", worst);
  test::print_value("min-jerk infer_time round trip: max |t_i - t| / D", worst_dt);
  test::print_value("min-jerk next_increment vs double: max error / tolerance", worst_inc);
  LIEACT_CHECK_LE(worst, 1.0);
  LIEACT_CHECK_LE(worst_inc, 1.0);
}
