/// Targets as sensors send them (issue 12): a target set every cycle that random-walks by a
/// small step per axis and cycle, and white-noise jitter around a fixed point. The generator
/// must follow such a target within a small multiple of what a time-optimal follower needs,
/// without drift, inside its limits (finite differences of the emitted poses).
///
/// Reference follower: the 1-D time-optimal law (sramp.hpp) run independently on each base
/// axis with the full limits (V, A, J) per axis. Its limit box contains the Euclidean balls
/// the generator must respect, so it can do everything a follower with the generator's limits
/// can and more: its error is a lower bound for theirs. Rotation is followed by the reference
/// on the rotation vector (the walks stay small enough for the vector to be the geodesic
/// offset to first order).
///
/// Bounds asserted (docs/motion.md "Sensor-driven targets"):
///  - walk: max |target - pose| <= kWalkFactor x the reference's max + kFloorJerk J T^3;
///  - no drift: the largest error in the second half <= max(kDriftSlack x the first half's,
///    kWalkFactor x the reference's second half) + the floor; the error of a random-walk
///    follower is stationary, so "second <= first" alone fails by chance for the ideal
///    follower too (the reference's own halves differ by up to 1.5x here);
///  - jitter uniform in a ball of radius r around c: max |pose - c| <= max(r (1 +
///    kJitterMargin), kWalkFactor x the reference's excursion) + the floor (the second term
///    where the 1-D law's own chatter under noise, some J T^3, exceeds the ball);
///  - the limits by finite differences (double) and on the float generator's own state.
/// Cases: cases(24, 2) walks and cases(12, 2) jitters (x scale: LIEACT_TEST_SCALE=N on the
/// host, scale=N on the boards); seed printed (LIEACT_SEED to override).

#include "motion_support.hpp"

#include <cmath>

using namespace lieact;
using namespace lieact::motion_test;
using lieact::test::rng_for;

namespace {

constexpr double kWalkFactor = 3.0;
constexpr double kDriftSlack = 1.5;
constexpr double kJitterMargin = 1.0;
constexpr double kFloorJerk = 64.0;

using Reference = AxisReference;

struct Walk {
  int dims;          // 1, 2 or 3 axes walk
  int kind;          // 0 translation, 1 rotation, 2 both
  double step;       // per axis and cycle: metres (translation), radians (rotation)
  MotionLimits<double> lim;
  double T;
  int cycles;
};

struct Errors {
  double first = 0, second = 0;  // max error in each half
  double max() const { return std::fmax(first, second); }
  void add(double e, bool late) { (late ? second : first) = std::fmax(late ? second : first, e); }
};

struct WalkResult {
  Errors lin, ang, ref_lin, ref_ang;
  double fd = 0;      // worst finite-difference ratio (double)
  double state = 0;   // worst own-state ratio (float)
};

/// A walk of the target's translation and/or rotation; the generator (scalar S) is set to the
/// target every cycle. Returns the errors of the generator and of the reference.
template <typename S>
WalkResult run_walk(const Walk& w, std::uint64_t seed) {
  Rng rng(seed);
  const MotionLimits<S> lim{static_cast<S>(w.lim.v_lin), static_cast<S>(w.lim.a_lin), static_cast<S>(w.lim.j_lin),
                            static_cast<S>(w.lim.v_ang), static_cast<S>(w.lim.a_ang), static_cast<S>(w.lim.j_ang)};
  MotionGenerator<S> g(lim, static_cast<S>(w.T), SE3<S>());
  FdChecker fd(w.lim, w.T, SE3<double>());
  Reference rl{{w.lim.v_lin, w.lim.a_lin, w.lim.j_lin}, w.T};
  Reference ra{{w.lim.v_ang, w.lim.a_ang, w.lim.j_ang}, w.T};
  Vec3<double> p = Vec3<double>::Zero(), r = Vec3<double>::Zero();
  // Random axis frame, so "1-D" and "2-D" walks are not along the base axes.
  const SO3<double> frame = SO3<double>::exp(Vec3<double>(rng.uniform(0, 3.1) * unit3(rng)));
  WalkResult out;
  Vec3<S> a_prev = Vec3<S>::Zero(), al_prev = Vec3<S>::Zero();
  for (int k = 0; k < w.cycles; ++k) {
    Vec3<double> d = Vec3<double>::Zero();
    for (int i = 0; i < w.dims; ++i) d(i) = w.step * rng.uniform(-1, 1);
    if (w.kind != 1) p += frame.act(d);
    if (w.kind != 0) r += frame.act(w.kind == 2 ? Vec3<double>(d.reverse()) : d);
    const SE3<double> target(SO3<double>::exp(r), p);
    g.set_target(target.cast<S>());
    const SE3<double> pose = g.step().pose.template cast<double>();
    rl.step(p);
    ra.step(r);
    const bool late = 2 * k >= w.cycles;
    out.lin.add((target.translation() - pose.translation()).norm(), late);
    out.ang.add((target.rotation() * pose.rotation().inverse()).log().norm(), late);
    out.ref_lin.add((p - rl.p).norm(), late);
    out.ref_ang.add((r - ra.p).norm(), late);
    if constexpr (std::is_same_v<S, double>) {
      fd.add(pose);
    } else {
      const Vec3<S> a = g.origin_acceleration(), al = g.angular_acceleration();
      const double e = 64 * 1.1920928955078125e-07;
      double q = g.origin_velocity().template cast<double>().norm() / w.lim.v_lin;
      q = std::fmax(q, a.template cast<double>().norm() / w.lim.a_lin);
      q = std::fmax(q, g.angular_velocity().template cast<double>().norm() / w.lim.v_ang);
      q = std::fmax(q, al.template cast<double>().norm() / w.lim.a_ang);
      q = std::fmax(q, ((a - a_prev).template cast<double>().norm() / w.T - e * (1 + p.cwiseAbs().maxCoeff()) / (w.T * w.T * w.T)) / w.lim.j_lin);
      q = std::fmax(q, ((al - al_prev).template cast<double>().norm() / w.T - e * 4 / (w.T * w.T * w.T)) / w.lim.j_ang);
      out.state = std::fmax(out.state, q);
      a_prev = a;
      al_prev = al;
    }
  }
  out.fd = fd.worst();
  return out;
}

Walk random_walk(Rng& rng, bool fixed_limits, int cycles) {
  Walk w;
  w.dims = 1 + static_cast<int>(rng.below(3));
  w.kind = static_cast<int>(rng.below(3));
  w.step = log_uniform(rng, 1e-6, 1e-3);
  w.T = fixed_limits ? 1e-3 : log_uniform(rng, 5e-4, 4e-3);
  w.lim = fixed_limits ? MotionLimits<double>{1, 4, 40, 2, 8, 80} : random_limits(rng, false);
  if (w.lim.v_ang * w.T > 0.5) w.lim.v_ang = 0.5 / w.T;
  w.cycles = cycles;
  return w;
}

double floor_lin(const Walk& w) { return kFloorJerk * w.lim.j_lin * w.T * w.T * w.T + 1e-12; }
double floor_ang(const Walk& w) { return kFloorJerk * w.lim.j_ang * w.T * w.T * w.T + 1e-12; }

struct Worst {
  double walk_ratio = 0, drift_ratio = 0, fd = 0, state = 0;
  void print(const char* what) const {
    lieact::test::print(what);
    lieact::test::print("\n");
    lieact::test::print_value("  worst error / reference", walk_ratio);
    lieact::test::print_value("  worst second / first half", drift_ratio);
    lieact::test::print_value("  finite-difference limit ratio (double)", fd);
    lieact::test::print_value("  own-state limit ratio (float)", state);
  }
};

template <typename S>
void check_walk(const Walk& w, std::uint64_t seed, Worst& worst) {
  const WalkResult r = run_walk<S>(w, seed);
  const Errors* errs[2] = {&r.lin, &r.ang};
  const Errors* refs[2] = {&r.ref_lin, &r.ref_ang};
  const double floors[2] = {floor_lin(w), floor_ang(w)};
  for (int part = 0; part < 2; ++part) {
    if ((part == 0 && w.kind == 1) || (part == 1 && w.kind == 0)) continue;
    const Errors& e = *errs[part];
    const double bound = kWalkFactor * refs[part]->max() + floors[part];
    // No drift: the second half is bounded like the first (or by the reference's own second half).
    const double drift_bound = std::fmax(kDriftSlack * e.first, kWalkFactor * refs[part]->second) + floors[part];
    if (!(e.max() <= bound) || !(e.second <= drift_bound)) {
      lieact::test::print_u64("walk out of bound: seed", seed);
      lieact::test::print_value("  dims", w.dims);
      lieact::test::print_value("  kind", w.kind);
      lieact::test::print_value("  step", w.step);
      lieact::test::print_value("  T", w.T);
      lieact::test::print_value("  part", part);
      lieact::test::print_value("  reference max", refs[part]->max());
    }
    LIEACT_CHECK_LE(e.max(), bound);
    LIEACT_CHECK_LE(e.second, drift_bound);
    worst.walk_ratio = std::fmax(worst.walk_ratio, (e.max() - floors[part]) / refs[part]->max());
    worst.drift_ratio = std::fmax(worst.drift_ratio, e.second / std::fmax(e.first, floors[part]));
  }
  if constexpr (std::is_same_v<S, double>) {
    LIEACT_CHECK_LE(r.fd, 1.0 + 1e-9);
    worst.fd = std::fmax(worst.fd, r.fd);
  } else {
    LIEACT_CHECK_LE(r.state, 1.0 + 1e-4);
    worst.state = std::fmax(worst.state, r.state);
  }
}

/// Jitter: the target is c + x, x uniform in the ball of radius `rad` (translation) and the
/// rotation exp(y) C, y uniform in the ball of radius `rad_ang`, new every cycle.
template <typename S>
void check_jitter(Rng& rng, bool fixed_limits, int cycles, double& worst_margin) {
  Walk w = random_walk(rng, fixed_limits, cycles);
  const double rad = log_uniform(rng, 1e-6, 1e-2);
  const double rad_ang = log_uniform(rng, 1e-6, 1e-2);
  const SE3<double> centre(SO3<double>::exp(Vec3<double>(0.3, -0.2, 0.5)), Vec3<double>(0.4, -0.1, 0.6));
  const MotionLimits<S> lim{static_cast<S>(w.lim.v_lin), static_cast<S>(w.lim.a_lin), static_cast<S>(w.lim.j_lin),
                            static_cast<S>(w.lim.v_ang), static_cast<S>(w.lim.a_ang), static_cast<S>(w.lim.j_ang)};
  MotionGenerator<S> g(lim, static_cast<S>(w.T), centre.cast<S>());
  FdChecker fd(w.lim, w.T, centre);
  double far_lin = 0, far_ang = 0, ref_lin = 0, ref_ang = 0;
  Reference rl{{w.lim.v_lin, w.lim.a_lin, w.lim.j_lin}, w.T};
  Reference ra{{w.lim.v_ang, w.lim.a_ang, w.lim.j_ang}, w.T};
  for (int k = 0; k < cycles; ++k) {
    Vec3<double> x, y;
    do x = Vec3<double>(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); while (x.norm() > 1);
    do y = Vec3<double>(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)); while (y.norm() > 1);
    const SE3<double> target(SO3<double>::exp(Vec3<double>(rad_ang * y)) * centre.rotation(),
                             Vec3<double>(centre.translation() + rad * x));
    g.set_target(target.cast<S>());
    const SE3<double> pose = g.step().pose.template cast<double>();
    if constexpr (std::is_same_v<S, double>) fd.add(pose);
    far_lin = std::fmax(far_lin, (pose.translation() - centre.translation()).norm());
    far_ang = std::fmax(far_ang, (pose.rotation() * centre.rotation().inverse()).log().norm());
    rl.step(Vec3<double>(rad * x));
    ra.step(Vec3<double>(rad_ang * y));
    ref_lin = std::fmax(ref_lin, rl.p.norm());
    ref_ang = std::fmax(ref_ang, ra.p.norm());
  }
  // The ball plus the margin, or (where the law's own chatter under noise, a few J T^3, is
  // larger than the ball) a multiple of the reference follower's excursion.
  const double bound_lin = std::fmax(rad * (1 + kJitterMargin), kWalkFactor * ref_lin);
  const double bound_ang = std::fmax(rad_ang * (1 + kJitterMargin), kWalkFactor * ref_ang);
  const double fl = floor_lin(w) + (std::is_same_v<S, float> ? 1e-6 : 0.0);
  const double fa = floor_ang(w) + (std::is_same_v<S, float> ? 1e-6 : 0.0);
  if (!(far_lin <= bound_lin + fl) || !(far_ang <= bound_ang + fa)) {
    lieact::test::print_value("jitter out of bound: T", w.T);
    lieact::test::print_value("  radius", rad);
    lieact::test::print_value("  radius (rotation)", rad_ang);
    lieact::test::print_value("  j_lin", w.lim.j_lin);
    lieact::test::print_value("  j_ang", w.lim.j_ang);
  }
  LIEACT_CHECK_LE(far_lin, bound_lin + fl);
  LIEACT_CHECK_LE(far_ang, bound_ang + fa);
  worst_margin = std::fmax(worst_margin, std::fmax(far_lin / bound_lin, far_ang / bound_ang));
  if constexpr (std::is_same_v<S, double>) LIEACT_CHECK_LE(fd.worst(), 1.0 + 1e-9);
}

int walk_cycles() { return lieact::test::on_target() ? 2000 : 10000; }

}  // namespace

LIEACT_TEST(motion_jitter_walks_issue_limits) {
  // The issue's limits {1, 4, 40, 2, 8, 80} at 1 kHz, the step log-uniform in [1e-6, 1e-3].
  Rng rng = rng_for(1201);
  Worst worst;
  const int n = cases(24, 2);
  for (int c = 0; c < n; ++c) {
    const Walk w = random_walk(rng, true, walk_cycles());
    check_walk<double>(w, rng.next_u64(), worst);
  }
  worst.print("motion walks (issue limits, double):");
}

LIEACT_TEST(motion_jitter_walks_random_limits) {
  Rng rng = rng_for(1202);
  Worst worst;
  const int n = cases(24, 2);
  for (int c = 0; c < n; ++c) {
    const Walk w = random_walk(rng, false, walk_cycles());
    check_walk<double>(w, rng.next_u64(), worst);
  }
  worst.print("motion walks (random limits, double):");
}

LIEACT_TEST(motion_jitter_walks_float) {
  Rng rng = rng_for(1203);
  Worst worst;
  const int n = cases(12, 2);
  for (int c = 0; c < n; ++c) {
    Walk w = random_walk(rng, c % 2 == 0, walk_cycles());
    w.step = std::fmax(w.step, 1e-5);  // float: the walk well above the format's rounding of poses
    check_walk<float>(w, rng.next_u64(), worst);
  }
  worst.print("motion walks (float):");
}

LIEACT_TEST(motion_jitter_white_noise) {
  Rng rng = rng_for(1204);
  double worst_d = 0, worst_f = 0;
  const int n = cases(12, 2);
  for (int c = 0; c < n; ++c) check_jitter<double>(rng, c % 2 == 0, walk_cycles() / 2, worst_d);
  for (int c = 0; c < n / 2 + 1; ++c) check_jitter<float>(rng, c % 2 == 0, walk_cycles() / 2, worst_f);
  lieact::test::print_value("motion jitter: worst excursion / its bound (without the floor), double", worst_d);
  lieact::test::print_value("motion jitter: worst excursion / its bound (without the floor), float", worst_f);
}
