#pragma once
#include <lieact/kinematics/inverse.hpp>

/// The singularity classification of lieact/kinematics/inverse.hpp (declared and documented
/// there): the wrist, elbow and shoulder measures from the spatial Jacobian alone.

namespace lieact {

namespace detail {

/// Point on the line (pa, wa) closest to the line (pb, wb); pa if they are parallel.
template <typename S>
Vec3<S> closest_point(const Vec3<S>& pa, const Vec3<S>& wa, const Vec3<S>& pb, const Vec3<S>& wb) noexcept {
  const Vec3<S> d = pb - pa;
  const S c = wa.dot(wb);
  const S denom = S(1) - c * c;
  // Bounded scalars: the quotient below must stay in range (|d| < 8 m): lines closer than
  // ~7 deg to parallel count as parallel (the shipped wrists have perpendicular axes).
  const S min_denom = ScalarTraits<S>::bounded ? lit<S>(1.0 / 64) : ScalarTraits<S>::sqrt_epsilon();
  if (!(denom > min_denom)) return pa;
  return pa + ((wa.dot(d) - c * wb.dot(d)) / denom) * wa;
}

}  // namespace detail

/// See the declaration in lieact/kinematics/inverse.hpp.
template <typename S, int N>
SingularityReport<S> singularity_geometry(const Jacobian<S, N>& j, const SingularityGeometry& g,
                                          const SingularityMargins<S>& m) noexcept {
  using T = ScalarTraits<S>;
  SingularityReport<S> r;
  auto axis = [&](int i) { return Vec3<S>(j.template block<3, 1>(0, i)); };
  auto foot = [&](int i) { return cross(axis(i), Vec3<S>(j.template block<3, 1>(3, i))); };
  const bool wrist_ok = g.wrist[0] >= 0 && g.wrist[1] >= 0 && g.wrist[2] >= 0;
  if (wrist_ok) {
    Mat3<S> w;
    w.col(0) = axis(g.wrist[0]);
    w.col(1) = axis(g.wrist[1]);
    w.col(2) = axis(g.wrist[2]);
    r.wrist = T::abs(det3(w));
    if (r.wrist < m.wrist) r.kinds |= kSingularityWrist;
  }
  if (wrist_ok && g.upper_arm >= 0 && g.elbow >= 0) {
    const Vec3<S> wu = axis(g.upper_arm);
    const Vec3<S> we = axis(g.elbow);
    const Vec3<S> pu = foot(g.upper_arm);
    const Vec3<S> pe = foot(g.elbow);
    const Vec3<S> p45 = detail::closest_point(foot(g.wrist[1]), axis(g.wrist[1]), foot(g.wrist[0]), axis(g.wrist[0]));
    Vec3<S> u = pe - pu;
    u -= wu.dot(u) * wu;
    Vec3<S> f = p45 - pe;
    f -= we.dot(f) * we;
    const S nn = T::sqrt(u.squaredNorm() * f.squaredNorm());
    r.elbow = nn > S(0) ? T::abs(wu.dot(cross(u, f))) / nn : S(0);
    if (r.elbow < m.elbow) r.kinds |= kSingularityElbow;
  }
  if (wrist_ok && g.shoulder >= 0 && g.upper_arm >= 0) {
    const Vec3<S> p56 = detail::closest_point(foot(g.wrist[2]), axis(g.wrist[2]), foot(g.wrist[1]), axis(g.wrist[1]));
    r.shoulder = T::abs(cross(axis(g.shoulder), Vec3<S>(p56 - foot(g.shoulder))).dot(axis(g.upper_arm)));
    if (r.shoulder < m.shoulder) r.kinds |= kSingularityShoulder;
  }
  return r;
}

}  // namespace lieact
