#pragma once
// (included by lieact/motion/vector_axis.hpp at its end: the declarations, types and float
// forms come from there)

/// The bounded-scalar (fixed-point) forms of the norms and steps of the 3-D axis of
/// vector_axis.hpp. |x|^2 of a small vector vanishes in the format (|x| = 1e-5 has |x|^2 =
/// 0.4 LSB of Q32) and the square of a limit leaves it (J^2 = 1e8), so these forms compare
/// and combine norms (ScalarTraits::hypot3: an exact sum of squares and one rounding), never
/// squares.

namespace lieact::motion::detail {

template <typename S>
S norm_of_bounded(const Vec3<S>& x) noexcept {
  return ScalarTraits<S>::hypot3(x(0), x(1), x(2));
}

/// Exact, without a square root, where the scalar offers hypot3_le (WideFixed).
template <typename S>
bool norm_le_bounded(const Vec3<S>& x, S r) noexcept {
  using ST = ScalarTraits<S>;
  if constexpr (requires { ST::hypot3_le(x(0), x(1), x(2), r); }) {
    return ST::hypot3_le(x(0), x(1), x(2), r);
  } else {
    return norm_of_bounded(x) <= r;
  }
}

/// x unchanged when the exact |x| <= r (norm_le_bounded, no square root on WideFixed): the
/// root only for a clipped x. The same result as testing the rounded norm n <= r: the two
/// tests differ only when |x| > r rounds to n = r, where x (r / n) = x exactly.
template <typename S>
Vec3<S> clip_norm_bounded(const Vec3<S>& x, S r) noexcept {
  if (norm_le_bounded(x, r)) return x;
  const S n = norm_of_bounded(x);
  if (n <= r) return x;
  return x * (r / n);
}

/// bound_left: w sqrt((1 - r)(1 + r)), r = min(|x| / w, 1).
template <typename S>
LIEACT_HOT_INLINE S bound_left_bounded(S w, const Vec3<S>& x) noexcept {
  const S r = min_of(norm_of_bounded(x) / w, lit<S>(1.0));
  return w * ScalarTraits<S>::sqrt((lit<S>(1.0) - r) * (lit<S>(1.0) + r));
}

/// next_in_envelope: the same tests of the same values, each vector formed only when the tests
/// before it passed, T/2 and 2J as a shift and a sum, the halvings of a as shifts, T/6 once,
/// and no products for an axis whose terms are all 0 (their value is 0).
template <typename S>
bool next_in_envelope_bounded(const Vec3<S>& v, const Vec3<S>& a, const Vec3<S>& j, const Vec3<S>& a1, S na1,
                              const AxisLimits<S>& h, S T) noexcept {
  if (!(na1 <= h.a)) return false;
  const S z = lit<S>(0.0);
  bool rest[3];  // an axis at rest with no jerk: its v1 and mean are 0 (every product 0)
  for (int i = 0; i < 3; ++i) rest[i] = v(i) == z && a(i) == z && j(i) == z;
  const S ht = half_of(T);
  Vec3<S> v1;
  for (int i = 0; i < 3; ++i) v1(i) = rest[i] ? z : v(i) + mul_period(T, a(i) + mul_period(ht, j(i)));
  if (!norm_le_bounded(v1, h.v)) return false;
  const S st = lit<S>(1.0 / 6.0) * T;
  Vec3<S> mean;
  for (int i = 0; i < 3; ++i) mean(i) = rest[i] ? z : v(i) + mul_period(T, half_of(a(i)) + mul_period(st, j(i)));
  if (!norm_le_bounded(mean, h.v)) return false;
  const S c = na1 / twice_of(h.j) + ht;
  Vec3<S> rel;
  for (int i = 0; i < 3; ++i) rel(i) = a1(i) == z ? v1(i) : v1(i) + a1(i) * c;  // (v1 + 0 c = v1)
  return norm_le_bounded(rel, h.v);
}

/// inside_velocity_ball: never (safe_jerk's shortcut is a float/double speed-up; on bounded
/// scalars next_in_envelope decides every jerk).
template <typename S>
LIEACT_HOT_INLINE bool inside_velocity_ball_bounded(const Vec3<S>&, S, S, const AxisLimits<S>&, S) noexcept {
  return false;
}

/// static_goal_jerk: 1/sqrt(3) as a constant, correctly rounded, instead of a square root per
/// cycle, and the three laws as three calls of the law, with the cached constants and their
/// reciprocals when a cache is given (no Q40 division per law). An axis at rest on its goal
/// (e = v = a = 0 exactly, e.g. the third axis of a planar motion) takes 0 without the law:
/// the law's value there for any limits >= 0 (its interval holds 0, as every bound it takes
/// is >= 0 above and <= 0 below for a zero state and a goal at rest; the dead-beat jerks and
/// every state of their steps are 0, inside the envelope).
template <typename S>
LIEACT_HOT_INLINE Vec3<S> static_goal_jerk_bounded(const Vec3<S>& e, const Vec3<S>& v, const Vec3<S>& a, const AxisLimits<S>& w, S T,
                                 const Vec3<S>* j_prev, LawCache<S>* cache) noexcept {
  const S c = lit<S>(0.57735026918962576451);
  const AxisLimits<S> li{w.v * c, w.a * c, w.j * c};
  const auto axes = [&](const LawConstants<S>* k) {
    const S z = lit<S>(0.0);
    Vec3<S> j;
    for (int i = 0; i < 3; ++i) {
      if (e(i) == z && v(i) == z && a(i) == z) {
        j(i) = z;
        continue;
      }
      j(i) = choose_jerk(AxisState<S>{z, v(i), a(i)}, e(i), li, T, AxisMode::Track, z, kAxisRootIterations, k,
                         j_prev != nullptr ? &(*j_prev)(i) : nullptr);
    }
    return j;
  };
  if (cache != nullptr) return axes(&cache->get(li, T));
  const LawConstants<S> own = law_constants(li, T);
  return axes(&own);
}

}  // namespace lieact::motion::detail
