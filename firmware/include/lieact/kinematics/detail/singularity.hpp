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
template <typename S>
S sg_dot(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  if constexpr (kRawFixed<S>) return fused_dot<S>(a, b);
  else return a.dot(b);
}
template <typename S>
Vec3<S> sg_cross(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  if constexpr (kRawFixed<S>) {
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
template <typename S>
S sg_norm2(const Vec3<S>& a) noexcept {
  if constexpr (kRawFixed<S>) return fused_dot<S>(a, a);
  else return a.squaredNorm();
}
/// v - (w . v) w for a unit w.
template <typename S>
Vec3<S> sg_reject(const Vec3<S>& v, const Vec3<S>& w) noexcept {
  Vec3<S> u = v;
  u -= sg_dot(w, v) * w;
  return u;
}

/// Point on the line (pa, wa) closest to the line (pb, wb); pa if they are parallel.
template <typename S>
Vec3<S> closest_point(const Vec3<S>& pa, const Vec3<S>& wa, const Vec3<S>& pb, const Vec3<S>& wb) noexcept {
  const Vec3<S> d = pb - pa;
  const S c = sg_dot(wa, wb);
  const S denom = S(1) - c * c;
  // Bounded scalars: the quotient below must stay in range (|d| < 8 m): lines closer than
  // ~7 deg to parallel count as parallel (the shipped wrists have perpendicular axes).
  const S min_denom = ScalarTraits<S>::bounded ? lit<S>(1.0 / 64) : ScalarTraits<S>::sqrt_epsilon();
  if (!(denom > min_denom)) return pa;
  return pa + ((sg_dot(wa, d) - c * sg_dot(wb, d)) / denom) * wa;
}

}  // namespace detail

/// See the declaration in lieact/kinematics/inverse.hpp.
template <typename S, int N>
SingularityReport<S> singularity_geometry(const Jacobian<S, N>& j, const SingularityGeometry& g,
                                          const SingularityMargins<S>& m) noexcept {
  using T = ScalarTraits<S>;
  SingularityReport<S> r;
  auto axis = [&](int i) { return Vec3<S>(j.template block<3, 1>(0, i)); };
  auto foot = [&](int i) { return detail::sg_cross(axis(i), Vec3<S>(j.template block<3, 1>(3, i))); };
  const bool wrist_ok = g.wrist[0] >= 0 && g.wrist[1] >= 0 && g.wrist[2] >= 0;
  if (wrist_ok) {
    Mat3<S> w;
    w.col(0) = axis(g.wrist[0]);
    w.col(1) = axis(g.wrist[1]);
    w.col(2) = axis(g.wrist[2]);
    if constexpr (detail::kRawFixed<S>) r.wrist = T::abs(detail::sg_dot(Vec3<S>(w.col(0)), detail::sg_cross(Vec3<S>(w.col(1)), Vec3<S>(w.col(2)))));
    else r.wrist = T::abs(det3(w));
    if (r.wrist < m.wrist) r.kinds |= kSingularityWrist;
  }
  if (wrist_ok && g.upper_arm >= 0 && g.elbow >= 0) {
    const Vec3<S> wu = axis(g.upper_arm);
    const Vec3<S> we = axis(g.elbow);
    const Vec3<S> pu = foot(g.upper_arm);
    const Vec3<S> pe = foot(g.elbow);
    const Vec3<S> p45 = detail::closest_point(foot(g.wrist[1]), axis(g.wrist[1]), foot(g.wrist[0]), axis(g.wrist[0]));
    const Vec3<S> u = detail::sg_reject(Vec3<S>(pe - pu), wu);
    const Vec3<S> f = detail::sg_reject(Vec3<S>(p45 - pe), we);
    const S nn = T::sqrt(detail::sg_norm2(u) * detail::sg_norm2(f));
    r.elbow = nn > S(0) ? T::abs(detail::sg_dot(wu, detail::sg_cross(u, f))) / nn : S(0);
    if (r.elbow < m.elbow) r.kinds |= kSingularityElbow;
  }
  if (wrist_ok && g.shoulder >= 0 && g.upper_arm >= 0) {
    const Vec3<S> p56 = detail::closest_point(foot(g.wrist[2]), axis(g.wrist[2]), foot(g.wrist[1]), axis(g.wrist[1]));
    r.shoulder = T::abs(detail::sg_dot(detail::sg_cross(axis(g.shoulder), Vec3<S>(p56 - foot(g.shoulder))), axis(g.upper_arm)));
    if (r.shoulder < m.shoulder) r.kinds |= kSingularityShoulder;
  }
  return r;
}

}  // namespace lieact
