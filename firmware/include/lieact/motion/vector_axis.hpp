#pragma once
#include <lieact/config.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/motion/sramp.hpp>

/// A 3-D jerk-limited axis whose limits bound Euclidean norms: |v| <= V, |a| <= A, |j| <= J.
/// Used twice by the SE(3) generator: for the translation of the controlled frame's origin and
/// for its rotation (then "position" is the accumulated rotation vector, see generator.hpp).
///
/// The desired jerk comes from the 1-D law of sramp.hpp applied along the unit vector u toward
/// the goal (thesis 4.1.2: the distance to the moving target is re-planned every cycle from
/// the current state), plus a cross-track part that brings the velocity component normal to u
/// to rest with the 1-D stop law. The state vectors v and a are never reset, so velocity and
/// acceleration are continuous whatever the target does (the worst case of eq. 4.44, a
/// reversal, flips only the jerk).
///
/// The hard guarantee comes from a final projection onto the invariant envelope
///   E = { |v| <= V, |a| <= A, |v + a (|a|/(2J) + T/2)| <= V },
/// the 3-D form of the 1-D envelope: from any state in E the "ramp" jerk (-J a/|a| for full
/// periods, then -a/T) keeps the state in E, moves v monotonically along a segment inside the
/// ball, and so keeps the sampled and the mean velocity of every period inside the ball. The
/// projection clips |j| to J, projects a' onto the ball of radius A (non-expansive, so |j|
/// stays <= J), and if the next state would leave E, bisects between the desired jerk and the
/// ramp jerk (kNetIterations fixed steps, the ramp end always feasible).

namespace lieact::motion {

inline constexpr int kNetIterations = 8;
/// Root steps of the 1-D laws of the per-axis law (per_axis_jerk): two Illinois steps and
/// the final secant estimate. The jerk's residual error is corrected by the next cycle's
/// re-plan; the tracking of walks, jitter, circles and jumps is the same to three digits as
/// with kRootIterations (bench_motion_tracking), and rest-to-rest motions, whose optimality
/// depends on the root, stay on the line law with the full count.
inline constexpr int kAxisRootIterations = 2;

/// Every component exactly zero.
template <typename T>
bool all_zero(const Vec3<T>& x) noexcept {
  const T z(0);
  return x(0) == z && x(1) == z && x(2) == z;
}

/// The bounded-scalar (fixed-point) forms of the norms and of the steps below, in
/// detail/bounded_vector_axis.hpp (included at the end of this header): each dispatches to
/// its form once, at its top.
template <typename S>
struct LawCache;
namespace detail {
template <typename S>
S norm_of_bounded(const Vec3<S>& x) noexcept;
template <typename S>
bool norm_le_bounded(const Vec3<S>& x, S r) noexcept;
template <typename S>
Vec3<S> clip_norm_bounded(const Vec3<S>& x, S r) noexcept;
template <typename S>
LIEACT_HOT_INLINE S bound_left_bounded(S w, const Vec3<S>& x) noexcept;
template <typename S>
LIEACT_HOT_INLINE bool inside_velocity_ball_bounded(const Vec3<S>& v, S na, S na1, const AxisLimits<S>& h,
                                                                S T) noexcept;
template <typename S>
LIEACT_HOT_INLINE Vec3<S> static_goal_jerk_bounded(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a, const AxisLimits<S>& w, S T,
                                 const Vec3<S>* j_prev, LawCache<S>* cache) noexcept;
template <typename S>
bool next_in_envelope_bounded(const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& j, const Vec3<S>& a1, S na1,
                              const AxisLimits<S>& h, S T) noexcept;
}  // namespace detail

/// |x| (float and double: sqrt(squaredNorm); bounded scalars: an exact sum of squares and one
/// rounding, detail::norm_of_bounded).
template <typename S>
S norm_of(const Vec3<S>& x) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::norm_of_bounded(x);
  } else {
    return ScalarTraits<S>::sqrt(x.squaredNorm());
  }
}

/// |x| <= r (r >= 0), compared on squares (bounded scalars: on norms).
template <typename S>
bool norm_le(const Vec3<S>& x, S r) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::norm_le_bounded(x, r);
  } else {
    return x.squaredNorm() <= r * r;
  }
}

/// x scaled down to the norm r if it is longer. (Always inlined: GCC's size heuristics
/// otherwise kept it out of line in safe_jerk, float.)
template <typename S>
LIEACT_HOT_INLINE Vec3<S> clip_norm(const Vec3<S>& x, S r) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::clip_norm_bounded(x, r);
  } else {
    const S n2 = x.squaredNorm();
    if (n2 <= r * r) return x;
    return x * (r / ScalarTraits<S>::sqrt(n2));
  }
}

/// sqrt(w^2 - |x|^2), or 0 when |x| >= w: the part of the bound w (> 0) that x leaves to
/// the orthogonal direction (bounded scalars: w sqrt((1 - r)(1 + r)), r = |x| / w, no squares).
/// (Always inlined: part of desired_jerk.)
template <typename S>
LIEACT_HOT_INLINE S bound_left(S w, const Vec3<S>& x) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::bound_left_bounded(w, x);
  } else {
    return ScalarTraits<S>::sqrt(max_of(w * w - x.squaredNorm(), lit<S>(0.0)));
  }
}

/// next_in_envelope with the next acceleration a1 = a + T j and its norm na1 already formed
/// (safe_jerk has them: one norm, a square root on fixed point, less per step).
template <typename S>
bool next_in_envelope(const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& j, const Vec3<S>& a1, S na1,
                      const AxisLimits<S>& h, S T) noexcept {
  if constexpr (ScalarTraits<S>::bounded) return detail::next_in_envelope_bounded(v, a, j, a1, na1, h, T);
  const S half = lit<S>(0.5);
  if (!(na1 <= h.a)) return false;
  const Vec3<S> v1 = v + T * (a + half * T * j);
  const Vec3<S> mean = v + T * (half * a + lit<S>(1.0 / 6.0) * T * j);
  const Vec3<S> rel = v1 + a1 * (na1 / (lit<S>(2.0) * h.j) + half * T);
  return norm_le(v1, h.v) && norm_le(mean, h.v) && norm_le(rel, h.v);
}

/// True if the next state (after jerk j for one period) is inside the envelope E of the
/// limits `h` and its mean velocity over the period is inside the velocity ball.
template <typename S>
bool next_in_envelope(const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& j,
                      const AxisLimits<S>& h, S T) noexcept {
  const Vec3<S> a1 = a + T * j;
  return next_in_envelope(v, a, j, a1, norm_of(a1), h, T);
}

/// The state itself inside E, with a relative slack for rounding.
template <typename S>
bool in_envelope(const Vec3<S>& v, const Vec3<S>& a, const AxisLimits<S>& h, S T,
                 S slack) noexcept {
  const S na = norm_of(a);
  const S vr = h.v * (lit<S>(1.0) + slack);
  const Vec3<S> rel = v + a * (na / (lit<S>(2.0) * h.j) + lit<S>(0.5) * T);
  return na <= h.a * (lit<S>(1.0) + slack) && norm_le(v, vr) && norm_le(rel, vr);
}

/// The next state of a jerk with |a| = na, |a'| = na1 well inside the velocity ball: |v'|,
/// |mean velocity| and |W(v', a')| are all <= |v| + T (|a| + J T/2) + |a'| (|a'|/(2J) + T/2)
/// <= V, so the jerk keeps the state in E and next_in_envelope need not run (safe_jerk's
/// shortcut; bounded scalars: detail::inside_velocity_ball_bounded).
template <typename S>
LIEACT_HOT_INLINE bool inside_velocity_ball(const Vec3<S>& v, S na, S na1, const AxisLimits<S>& h,
                                                        S T) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::inside_velocity_ball_bounded(v, na, na1, h, T);
  } else {
    const S hf = lit<S>(0.5);
    const S bound = norm_of(v) + T * (na + hf * h.j * T) + na1 * (hf * na1 / h.j + hf * T);
    return bound <= h.v;
  }
}

/// A vector and its norm_of (bounded scalars: safe_jerk's |a'| of one period is the |a| of the
/// next when the jerk it returned was the clipped desired one, a + T j formed the same way by
/// the generator: one norm, a Q40 root, less per moving part and step). Any pair kept is
/// exact, so norm() returns norm_of(x) bit for bit.
template <typename S>
struct NormMemo {
  Vec3<S> x{Vec3<S>::Zero()};
  S n{lit<S>(0.0)};  ///< norm_of(x) (norm_of(0) = 0)
  S norm(const Vec3<S>& y) noexcept {
    if (y(0) == x(0) && y(1) == x(1) && y(2) == x(2)) return n;
    return norm_of(y);
  }
  void keep(const Vec3<S>& y, S ny) noexcept {
    x = y;
    n = ny;
  }
};

/// Projection of a desired jerk onto the jerks that keep the state in E (file comment).
/// Outside E (injected state), |a| > A is reduced at full jerk, otherwise the acceleration is
/// driven toward -A v/|v| at full jerk, so jerk and acceleration stay bounded and |v| falls.
/// (Always inlined, as per_axis_jerk and desired_jerk: called once or twice per step, and
/// the calls with their vector copies were a tenth of a cycle of two per-axis parts.)
template <typename S>
LIEACT_HOT_INLINE Vec3<S> safe_jerk(const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& j_des,
                  const AxisLimits<S>& h, S T, NormMemo<S>* memo = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  // At rest with nothing asked (a part at its goal): rest is inside E.
  if (all_zero(j_des) && all_zero(a) && all_zero(v)) return j_des;
  S na;
  if constexpr (ST::bounded) {  // (memo: float and double do not take it)
    na = memo != nullptr ? memo->norm(a) : norm_of(a);
  } else {
    (void)memo;
    na = norm_of(a);
  }
  S slack;
  S one_slack;
  if constexpr (ST::bounded) {  // (the constants' product and sum at compile time: the same values)
    constexpr S k = lit<S>(64.0) * ST::epsilon();
    constexpr S k1 = lit<S>(1.0) + k;
    slack = k;
    one_slack = k1;
  } else {
    slack = lit<S>(64.0) * ST::epsilon();
    one_slack = lit<S>(1.0) + slack;
  }
  if (na > h.a * one_slack) return a * (-h.j / na);
  Vec3<S> j1 = clip_norm(j_des, h.j);
#if defined(LIEACT_SIZE_OVER_SPEED)
  Vec3<S> a1 = a + T * j1;
#else
  Vec3<S> a1;
  if constexpr (ST::bounded) {  // (the same values: a(i) + T j1(i))
    for (int i = 0; i < 3; ++i) a1(i) = a(i) + detail::mul_period(T, j1(i));
  } else {
    a1 = a + T * j1;
  }
#endif
  const S na1 = norm_of(a1);
  if constexpr (ST::bounded) {
    if (memo != nullptr) memo->keep(a1, na1);
  }
  bool checked = false;  // next_in_envelope(j1) already false
  if (na1 > h.a) {
    a1 = a1 * (h.a / na1);
    j1 = clip_norm(Vec3<S>((a1 - a) / T), h.j);
  } else if (inside_velocity_ball(v, na, na1, h, T)) {
    return j1;
  } else if constexpr (ST::bounded) {  // a1 and its norm handed over: one Q40 root less
    if (next_in_envelope(v, a, j1, a1, na1, h, T)) return j1;
    checked = true;
  }
  // (float and double: formed anew, as the code they were measured with; a + T j1 after the
  // clip above is not a1 to the bit)
  if (!checked && next_in_envelope(v, a, j1, h, T)) return j1;
  if (!in_envelope(v, a, h, T, slack)) {
    const S nv = norm_of(v);
    const Vec3<S> a_goal = nv > lit<S>(0.0) ? Vec3<S>(v * (-h.a / nv)) : Vec3<S>::Zero();
    return clip_norm(Vec3<S>((a_goal - a) / T), h.j);
  }
  const Vec3<S> jr = na >= h.j * T ? Vec3<S>(a * (-h.j / na)) : Vec3<S>(-a / T);
  S lo = lit<S>(0.0);
  S hi = lit<S>(1.0);
  for (int it = 0; it < kNetIterations; ++it) {
    const S m = lit<S>(0.5) * (lo + hi);
    if (next_in_envelope(v, a, Vec3<S>(jr + m * (j1 - jr)), h, T)) {
      lo = m;
    } else {
      hi = m;
    }
  }
  return jr + lo * (j1 - jr);
}

/// |x| > 0 as norm_of decides it. Bounded scalars: x != 0, no square root (the same decision:
/// hypot3 of a nonzero raw vector is at least 1 LSB); float and double: the norm (a tiny x
/// underflows its square to 0).
template <typename S>
bool norm_positive(const Vec3<S>& x) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return !all_zero(x);
  } else {
    return norm_of(x) > lit<S>(0.0);
  }
}

/// A unit vector along x, else along y, else along z-fallback (exact zero tests only).
template <typename S>
Vec3<S> direction_or(const Vec3<S>& x, const Vec3<S>& y, bool& found) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {  // |x| > 0 as norm_positive decides it: no norm of a zero vector
    found = true;
    if (!all_zero(x)) return x / norm_of(x);
    if (!all_zero(y)) return y / norm_of(y);
    found = false;
    return Vec3<S>(lit<S>(1.0), lit<S>(0.0), lit<S>(0.0));
  }
  const S nx = norm_of(x);
  found = true;
  if (nx > lit<S>(0.0)) return x / nx;
  const S ny = norm_of(y);
  if (ny > lit<S>(0.0)) return y / ny;
  found = false;
  return Vec3<S>(lit<S>(1.0), lit<S>(0.0), lit<S>(0.0));
}

/// Cross-track part: the velocity component normal to the track, relative to the goal's
/// velocity (vc = (v - u) normal to the track), is brought to rest with the 1-D stop law along
/// its own direction c (absolute velocity bounds through uc = u . c); acceleration normal to
/// both is released.
template <typename S>
Vec3<S> cross_stop_jerk(const Vec3<S>& vc, const Vec3<S>& ac, const Vec3<S>& u,
                        const AxisLimits<S>& w, S T) noexcept {
  bool found = false;
  const Vec3<S> c = direction_or(vc, ac, found);
  if (!found) return Vec3<S>::Zero();
  const S acc = ac.dot(c);
  const S uc = u.dot(c);
  const AxisState<S> x{lit<S>(0.0), vc.dot(c) + uc, acc};
  const S jc = choose_jerk(x, lit<S>(0.0), w, T, AxisMode::Stop, uc);
  const Vec3<S> rest = ac - acc * c;
  return jc * c - clip_norm(Vec3<S>(rest / T), w.j);
}

template <typename S>
Vec3<S> cross_stop_jerk(const Vec3<S>& vc, const Vec3<S>& ac, const AxisLimits<S>& w,
                        S T) noexcept {
  return cross_stop_jerk(vc, ac, Vec3<S>(Vec3<S>::Zero()), w, T);
}

/// Tolerances of the law choice: kLineStay for a part on its line (the rounding of a long
/// straight motion, up to about 1e-5 relative on fixed point where the rotation error comes
/// from Q28 poses, must not push it off; a target that jitters makes the cross parts of the
/// order of the along parts and does), line_enter for "at rest" when coming back.
inline constexpr double kLineStay = 1e-3;
template <typename S>
constexpr double line_enter() noexcept {
  const double e1024 = 1024.0 * static_cast<double>(ScalarTraits<S>::epsilon());
  return e1024 > 1e-6 ? e1024 : 1e-6;
}

/// True if the relative velocity vr = v - u, the acceleration a and the goal's velocity u
/// all lie on the line of the unit error direction t: each component normal to t within
/// tol x its along-track size + rel x the (hard) limit w, tol = rel + e_noise / |e|
/// (the direction's own uncertainty from the rounding of e). The states of a rest-to-rest
/// motion, of a straight approach and of a target moving along the error are on their line;
/// the along/cross-track law is time-optimal there, anywhere else the per-axis law runs.
template <typename S>
bool on_line(const Vec3<S>& e, const Vec3<S>& t, const Vec3<S>& vr, const Vec3<S>& a, const Vec3<S>& u,
             const AxisLimits<S>& w, S e_noise, S rel) noexcept {
  using ST = ScalarTraits<S>;
  const S ne = norm_of(e);
  const S floor = rel;
  const S tol = rel + (ne > e_noise ? e_noise / ne : lit<S>(1.0));
  const S vp = vr.dot(t);
  const S ap = a.dot(t);
  const S up = u.dot(t);
  return norm_le(Vec3<S>(vr - vp * t), tol * ST::abs(vp) + floor * w.v) &&
         norm_le(Vec3<S>(a - ap * t), tol * ST::abs(ap) + floor * w.a) &&
         norm_le(Vec3<S>(u - up * t), tol * ST::abs(up) + floor * w.v);
}

/// The law choice of a part with error e, state (v, a) and goal velocity u, with
/// hysteresis on `was`, the part's previous verdict: a part on its line stays there while
/// on_line holds with kLineStay; a part off its line comes back only at rest relative to the
/// goal (|v - u| and |a| within line_enter of the limits), where any error is a line. So the
/// per-axis law, once it runs, runs until the part is at rest (or tracking its moving goal):
/// no switching back on a chance alignment, which rounding would decide differently for
/// each scalar.
template <typename S>
bool on_line(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& u, const AxisLimits<S>& w,
             S e_noise, bool was) noexcept {
  const Vec3<S> vr = v - u;
  const S floor = lit<S>(line_enter<S>());
  if (!was) return norm_le(vr, floor * w.v) && norm_le(a, floor * w.a);
  bool found = false;
  const Vec3<S> t = direction_or(e, vr, found);
  if (!found) return true;
  return on_line(e, t, vr, a, u, w, e_noise, lit<S>(kLineStay));
}

/// The law constants of the per-axis law's static goal (law_constants; bounded scalars: with
/// the reciprocals, law_constants_reciprocal, so the three axes' law multiplies instead of
/// dividing), kept while its limits stay the same: the generator holds one per part (its
/// period never changes), so they are computed when the working limits change, not every cycle.
template <typename S>
struct LawCache {
  AxisLimits<S> lim{lit<S>(0.0), lit<S>(0.0), lit<S>(0.0)};  ///< limits of k (zero: none yet)
  LawConstants<S> k{};
  const LawConstants<S>& get(const AxisLimits<S>& li, S T) noexcept {
    if (!(li.v == lim.v && li.a == lim.a && li.j == lim.j)) {
      lim = li;
      k = law_constants_reciprocal(li, T);
    }
    return k;
  }
};

/// Float and double: the static-goal law on the three axes of the per-axis law with the same
/// limits and constants, one call with the law inlined in its loop (the jerks of three
/// choose_jerk calls, without two calls' argument passing, prologues and epilogues).
template <typename S>
[[gnu::noinline]] Vec3<S> choose_jerk_axes(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a,
                                           const AxisLimits<S>& li, S T, const LawConstants<S>* k,
                                           const Vec3<S>* j_prev) noexcept {
  const S z = lit<S>(0.0);
  Vec3<S> j;
  for (int i = 0; i < 3; ++i) {
    j(i) = choose_jerk_inline(AxisState<S>{z, v(i), a(i)}, e(i), li, T, AxisMode::Track, z, kAxisRootIterations,
                              k, j_prev != nullptr ? &(*j_prev)(i) : nullptr);
  }
  return j;
}

/// per_axis_jerk for a static goal: equal shares 1/sqrt(3) (c_i of per_axis_jerk with u = 0),
/// one set of limits for the three axes, the three laws in one call (choose_jerk_axes), with
/// the cached constants when a cache is given (bounded scalars: with their reciprocals, and
/// 1/sqrt(3) a correctly rounded constant).
template <typename S>
LIEACT_HOT_INLINE Vec3<S> static_goal_jerk(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a,
                                                       const AxisLimits<S>& w, S T, const Vec3<S>* j_prev,
                                                       LawCache<S>* cache) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::static_goal_jerk_bounded(e, v, a, w, T, j_prev, cache);
  } else {
    const S c = ScalarTraits<S>::sqrt(lit<S>(1.0 / 3.0));
    const AxisLimits<S> li{w.v * c, w.a * c, w.j * c};
    if (cache != nullptr) return choose_jerk_axes(e, v, a, li, T, &cache->get(li, T), j_prev);
    const LawConstants<S> own = law_constants(li, T);
    return choose_jerk_axes(e, v, a, li, T, &own, j_prev);
  }
}

/// Per-axis law (the fallback of desired_jerk for states that are not on one line with the
/// error): the 1-D law on each base axis with the limits c_i (V, A, J), |c| = 1, so the
/// Euclidean norms of the three axes' velocity, acceleration and jerk bounds are (V, A, J).
/// The shares come from the goal's velocity u only (piecewise constant: c_i^2 = u_i^2/V^2 +
/// (1 - |u|^2/V^2)/3), never from the direction of the error or from the state (shares that
/// follow the state feed it back into the limits and oscillate): a target that jitters every
/// cycle changes only the goals e_i, each axis keeps a consistent 1-D problem, and the 1-D
/// law's behaviour under a jittering goal is what every axis inherits.
/// j_prev (optional): the axes' jerks of the last period (only orders the law's evaluations);
/// cache (optional): the static goal's law constants across cycles.
template <typename S>
LIEACT_HOT_INLINE Vec3<S> per_axis_jerk(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& u,
                      const AxisLimits<S>& w, S T, const Vec3<S>* j_prev = nullptr,
                      LawCache<S>* cache = nullptr) noexcept {
  using ST = ScalarTraits<S>;
  const S one = lit<S>(1.0);
  if (all_zero(u)) return static_goal_jerk(e, v, a, w, T, j_prev, cache);
  const auto prev = [&](int i) { return j_prev != nullptr ? &(*j_prev)(i) : nullptr; };
  Vec3<S> m;
  for (int i = 0; i < 3; ++i) {
    m(i) = min_of(ST::abs(u(i)) / w.v, one);
  }
  const S q = m.squaredNorm();
  Vec3<S> c;
  if (q < one) {  // the needs first, the rest of the budget shared equally: |c| = 1
    const S rest = (one - q) * lit<S>(1.0 / 3.0);
    for (int i = 0; i < 3; ++i) c(i) = ST::sqrt(m(i) * m(i) + rest);
  } else {
    c = m / ST::sqrt(q);
  }
  for (int i = 0; i < 3; ++i) c(i) = max_of(c(i), lit<S>(1.0 / 64.0));  // (safe_jerk keeps |j| <= J)
  Vec3<S> j;
  for (int i = 0; i < 3; ++i) {
    const AxisLimits<S> li{w.v * c(i), w.a * c(i), w.j * c(i)};
    j(i) = choose_jerk(AxisState<S>{lit<S>(0.0), v(i), a(i)}, e(i), li, T, AxisMode::Track, u(i),
                       kAxisRootIterations, prev(i));
  }
  return j;
}

/// Desired jerk for error vector e = goal - position under the working limits `w`, for a goal
/// moving at velocity u (zero for a static goal; feed-forward, see choose_jerk). The track is
/// the direction u_e of e (or of the relative velocity v - u when e = 0). Along it the 1-D law
/// runs in the goal's frame with the absolute speed bound sqrt(V^2 - |u_perp|^2), the speed
/// left once the cross-track relative velocity is at rest (absolute cross velocity u_perp);
/// across it the relative velocity is stopped. In Stop mode the velocity relative to u is
/// brought to rest (pass u = 0 for a protective stop).
template <typename S>
LIEACT_HOT_INLINE Vec3<S> desired_jerk(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& u,
                     const AxisLimits<S>& w, S T, AxisMode mode, bool line = true,
                     const Vec3<S>* j_prev = nullptr, LawCache<S>* cache = nullptr) noexcept {
  bool found = false;
  const Vec3<S> vr = v - u;
  if (mode == AxisMode::Stop) {
    const Vec3<S> d = direction_or(vr, a, found);
    if (!found) return Vec3<S>::Zero();
    const S ap = a.dot(d);
    const S ud = u.dot(d);
    const S jp = choose_jerk(AxisState<S>{lit<S>(0.0), vr.dot(d) + ud, ap}, lit<S>(0.0), w, T,
                             mode, ud);
    return jp * d - clip_norm(Vec3<S>((a - ap * d) / T), w.j);
  }
  if (!line) {  // (the test of direction_or below, without the division)
    if (norm_positive(e) || norm_positive(vr)) return per_axis_jerk(e, v, a, u, w, T, j_prev, cache);
    return clip_norm(Vec3<S>(-a / T), w.j);
  }
  const Vec3<S> t = direction_or(e, vr, found);
  if (!found) {  // at the goal with the goal's velocity: release a
    return clip_norm(Vec3<S>(-a / T), w.j);
  }
  const S d = e.dot(t);
  const S vp = vr.dot(t);
  const S ap = a.dot(t);
  const S up = u.dot(t);
  AxisLimits<S> wp = w;
  const Vec3<S> u_perp = u - up * t;
  if (!all_zero(u_perp)) wp.v = bound_left(w.v, u_perp);
  const S jp = choose_jerk(AxisState<S>{lit<S>(0.0), vp + up, ap}, d, wp, T, AxisMode::Track, up);
  // The cross-track part has priority on the jerk budget: otherwise the along-track pull can
  // balance it and hold the frame on an orbit around a target it never reaches.
  const Vec3<S> jc = cross_stop_jerk(Vec3<S>(vr - vp * t), Vec3<S>(a - ap * t), u, w, T);
  const S budget = bound_left(w.j, jc);
  return clamp_to(jp, -budget, budget) * t + jc;
}

/// Static goal (u = 0).
template <typename S>
Vec3<S> desired_jerk(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a,
                     const AxisLimits<S>& w, S T, AxisMode mode) noexcept {
  return desired_jerk(e, v, a, Vec3<S>(Vec3<S>::Zero()), w, T, mode);
}

}  // namespace lieact::motion

#include <lieact/motion/detail/bounded_vector_axis.hpp>
