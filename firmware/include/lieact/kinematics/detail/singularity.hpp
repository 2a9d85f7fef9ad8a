#pragma once
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/detail/ldlt.hpp>

/// The singularity classification of lieact/kinematics/inverse.hpp (declared and documented
/// there): the wrist, elbow and shoulder measures from the spatial Jacobian alone.

namespace lieact {

namespace detail {

/// The products of the measures below. Fixed<F>: each entry one fused sum (FusedSum: the
/// exact sum of its products, rounded once), about half the instructions of the chain of
/// rounded products and closer to the exact value; other scalars: the plain expressions.
/// P (Fixed<F> only, a promise of the caller): every |raw| of the first operand a <= 2^30
/// (a unit axis, or a vector checked). Then each product a_k b_k is at most 2^30 x 2^31 =
/// 2^61, a dot's three or a cross entry's two stay below 2^63 - 2^F, and the entry is the
/// range-promised dot kernel (fixed::dot_promised: multiply-accumulate, rounded once): the
/// value of the FusedSum (the same exact sum, the same rounding and saturation; -a_k is
/// exact for |a_k| <= 2^30).
template <typename S, bool P = false>
S sg_dot(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  if constexpr (kRawFixed<S> && P) {
    std::uint8_t fl = 0;
    return S::from_raw(fixed::dot_promised<S::kFracBits, 3>(
        0, 3, [&](int k) { return a(k).raw(); }, [&](int k) { return b(k).raw(); }, fl));
  } else if constexpr (kRawFixed<S>) {
    return fused_dot<S>(a, b);
  } else {
    return a.dot(b);
  }
}
template <typename S, bool P = false>
Vec3<S> sg_cross(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  if constexpr (kRawFixed<S> && P) {
    std::uint8_t fl = 0;
    const auto two = [&fl](std::int32_t x0, std::int32_t y0, std::int32_t nx1, std::int32_t y1) {
      const std::int32_t u[2] = {x0, nx1};
      const std::int32_t v[2] = {y0, y1};
      return S::from_raw(fixed::dot_promised<S::kFracBits, 2>(
          0, 2, [&](int k) { return u[k]; }, [&](int k) { return v[k]; }, fl));
    };
    const std::int32_t a0 = a(0).raw(), a1 = a(1).raw(), a2 = a(2).raw();
    const std::int32_t b0 = b(0).raw(), b1 = b(1).raw(), b2 = b(2).raw();
    return Vec3<S>(two(a1, b2, -a2, b1), two(a2, b0, -a0, b2), two(a0, b1, -a1, b0));
  } else if constexpr (kRawFixed<S>) {
    const auto two = [](S x0, S y0, S x1, S y1) {
      FusedSum<S> v(S(0));
      v.add(x0, y0);
      v.sub(x1, y1);
      return v.value();
    };
    return Vec3<S>(two(a(1), b(2), a(2), b(1)), two(a(2), b(0), a(0), b(2)), two(a(0), b(1), a(1), b(0)));
  } else {
    return cross(a, b);
  }
}
template <typename S, bool P = false>
S sg_norm2(const Vec3<S>& a) noexcept {
  if constexpr (kRawFixed<S>) return sg_dot<S, P>(a, a);
  else return a.squaredNorm();
}
/// v - (w . v) w for a unit w.
template <typename S, bool P = false>
Vec3<S> sg_reject(const Vec3<S>& v, const Vec3<S>& w) noexcept {
  Vec3<S> u = v;
  u -= sg_dot<S, P>(w, v) * w;
  return u;
}

/// Point on the line (pa, wa) closest to the line (pb, wb); pa if they are parallel.
template <typename S, bool P = false>
Vec3<S> closest_point(const Vec3<S>& pa, const Vec3<S>& wa, const Vec3<S>& pb, const Vec3<S>& wb) noexcept {
  const Vec3<S> d = pb - pa;
  const S c = sg_dot<S, P>(wa, wb);
  const S denom = S(1) - c * c;
  // Bounded scalars: the quotient below must stay in range (|d| < 8 m): lines closer than
  // ~7 deg to parallel count as parallel (the shipped wrists have perpendicular axes).
  const S min_denom = ScalarTraits<S>::bounded ? lit<S>(1.0 / 64) : ScalarTraits<S>::sqrt_epsilon();
  if (!(denom > min_denom)) return pa;
  const S num = sg_dot<S, P>(wa, d) - c * sg_dot<S, P>(wb, d);
  if constexpr (kRawFixed<S>) {
    // Perpendicular axes (the shipped wrists: c of a few LSB, c c rounds to 0): denom is 1
    // exactly and num / 1 is num exactly in Fixed<F> (|num| < 8), so no division (the same value).
    if (denom == S(1)) return pa + num * wa;
  }
  return pa + (num / denom) * wa;
}

/// Fixed<F>: every |raw| of v <= 2^30.
template <typename S>
bool sg_below_4(const Vec3<S>& v) noexcept {
  std::uint32_t any = 0;
  for (int k = 0; k < 3; ++k) {
    const std::int32_t x = v(k).raw();
    any |= static_cast<std::uint32_t>(x ^ (x >> 31));  // |x| or |x| - 1
  }
  return any < (std::uint32_t{1} << 30);
}

/// singularity_geometry's measures; P (Fixed<F> only): every axis of j (its rows 0-2) has
/// |raw| <= 2^30, the promise of sg_dot / sg_cross for a product with an axis first.
template <typename S, int N, bool P>
SingularityReport<S> singularity_geometry_with(const Jacobian<S, N>& j, const SingularityGeometry& g,
                                               const SingularityMargins<S>& m) noexcept {
  using T = ScalarTraits<S>;
  SingularityReport<S> r;
  auto axis = [&](int i) { return Vec3<S>(j.template block<3, 1>(0, i)); };
  auto foot = [&](int i) { return sg_cross<S, P>(axis(i), Vec3<S>(j.template block<3, 1>(3, i))); };
  const bool wrist_ok = g.wrist[0] >= 0 && g.wrist[1] >= 0 && g.wrist[2] >= 0;
  if (wrist_ok) {
    if constexpr (kRawFixed<S>) {
      r.wrist = T::abs(sg_dot<S, P>(axis(g.wrist[0]), sg_cross<S, P>(axis(g.wrist[1]), axis(g.wrist[2]))));
    } else {
      Mat3<S> w;
      w.col(0) = axis(g.wrist[0]);
      w.col(1) = axis(g.wrist[1]);
      w.col(2) = axis(g.wrist[2]);
      r.wrist = T::abs(det3(w));
    }
    if (r.wrist < m.wrist) r.kinds |= kSingularityWrist;
  }
  const bool elbow = wrist_ok && g.upper_arm >= 0 && g.elbow >= 0;
  const bool shoulder = wrist_ok && g.shoulder >= 0 && g.upper_arm >= 0;
  Vec3<S> p1;  // the foot of the second wrist axis, used by both (formed once: the same value)
  if (elbow || shoulder) p1 = foot(g.wrist[1]);
  if (elbow) {
    const Vec3<S> wu = axis(g.upper_arm);
    const Vec3<S> we = axis(g.elbow);
    const Vec3<S> pu = foot(g.upper_arm);
    const Vec3<S> pe = foot(g.elbow);
    const Vec3<S> p45 = closest_point<S, P>(p1, axis(g.wrist[1]), foot(g.wrist[0]), axis(g.wrist[0]));
    const Vec3<S> u = sg_reject<S, P>(Vec3<S>(pe - pu), wu);
    const Vec3<S> f = sg_reject<S, P>(Vec3<S>(p45 - pe), we);
    S nn, uf;
    if constexpr (kRawFixed<S> && P) {
      if (sg_below_4(u) && sg_below_4(f)) {  // u . u, f . f and u x f by the promised kernel too
        nn = T::sqrt(sg_norm2<S, true>(u) * sg_norm2<S, true>(f));
        uf = sg_dot<S, true>(wu, sg_cross<S, true>(u, f));
      } else {
        nn = T::sqrt(sg_norm2<S>(u) * sg_norm2<S>(f));
        uf = sg_dot<S, true>(wu, sg_cross<S>(u, f));
      }
    } else {
      nn = T::sqrt(sg_norm2<S>(u) * sg_norm2<S>(f));
      uf = sg_dot<S>(wu, sg_cross<S>(u, f));
    }
    r.elbow = nn > S(0) ? T::abs(uf) / nn : S(0);
    if (r.elbow < m.elbow) r.kinds |= kSingularityElbow;
  }
  if (shoulder) {
    const Vec3<S> p56 = closest_point<S, P>(foot(g.wrist[2]), axis(g.wrist[2]), p1, axis(g.wrist[1]));
    // (the dot with the axis first: the same products, the same exact sum)
    r.shoulder = T::abs(sg_dot<S, P>(axis(g.upper_arm), sg_cross<S, P>(axis(g.shoulder), Vec3<S>(p56 - foot(g.shoulder)))));
    if (r.shoulder < m.shoulder) r.kinds |= kSingularityShoulder;
  }
  return r;
}

}  // namespace detail

/// See the declaration in lieact/kinematics/inverse.hpp.
template <typename S, int N>
SingularityReport<S> singularity_geometry(const Jacobian<S, N>& j, const SingularityGeometry& g,
                                          const SingularityMargins<S>& m) noexcept {
#if !defined(LIEACT_SIZE_OVER_SPEED)
  if constexpr (detail::kRawFixed<S>) {
    // Unit axes (a Jacobian's rotation rows; checked): the products with an axis first by the
    // range-promised kernel (the same values; issue 16).
    bool small = true;
    for (int i = 0; i < N; ++i) small = small && detail::sg_below_4<S>(Vec3<S>(j.template block<3, 1>(0, i)));
    if (small) return detail::singularity_geometry_with<S, N, true>(j, g, m);
  }
#endif
  return detail::singularity_geometry_with<S, N, false>(j, g, m);
}

}  // namespace lieact
