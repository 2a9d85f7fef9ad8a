#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>
#include <lieact/scalar/fixed_traced.hpp>
#include <lieact/scalar/fixed_traits.hpp>
#include <lieact/scalar/traits.hpp>

/// Shared vocabulary of the Lie-group core: fixed-size aliases, twists in (w, v) order,
/// hat / vee for so(2), se(2), so(3), se(3) (thesis eq. 3.24, 3.28 as corrected in A.47).

namespace lieact {

/// The fixed-point scalar of the Lie core (the `q` aliases SO3fx, SE3fx, Twistfx, ...): Q28,
/// range +-8, 1 LSB = 3.7e-9, for rotation entries, angles (rad), translations (m) and twist
/// components alike. Numeric envelope and justification: docs/fixed_point.md.
using LieFixed = Fixed<28>;

template <typename S> using Vec2 = Eigen::Matrix<S, 2, 1>;
template <typename S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S> using Vec4 = Eigen::Matrix<S, 4, 1>;
template <typename S> using Mat2 = Eigen::Matrix<S, 2, 2>;
template <typename S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S> using Mat4 = Eigen::Matrix<S, 4, 4>;
template <typename S> using Mat6 = Eigen::Matrix<S, 6, 6>;

/// Element of se(3) ordered (w, v): rotation first, translation second (thesis s = (x, y)).
template <typename S> using Twist = Eigen::Matrix<S, 6, 1>;
/// Element of se(2) ordered (w, vx, vy).
template <typename S> using Twist2 = Eigen::Matrix<S, 3, 1>;

/// M::Zero() as a value, for default member initialisers (`Vec v = zero_of<Vec>();`): the
/// member is initialised from the prvalue in place (no copy), with the same values as
/// `M::Zero()` for every scalar. In an image built for size (LIEACT_SIZE_OUTLINE) it is one
/// out-of-line body per M, so each such member costs a call with its address instead of the
/// fill's inlined set-up (the production MXT image's construction).
template <typename M>
LIEACT_SIZE_OUTLINE M zero_of() noexcept {
  return M::Zero();
}

/// Fixed-point (LieFixed, Q28) aliases: suffix fx (SE3fx, SO3fx, ...; `q` is the joint vector).
using Twistfx = Twist<LieFixed>;
using Vec3fx = Vec3<LieFixed>;
using Mat3fx = Mat3<LieFixed>;
using Mat6fx = Mat6<LieFixed>;
/// The vocabulary's names (suffix q, ARCHITECTURE.md), kept for code written against them;
/// lieact's own code uses fx.
using Twistq = Twistfx;
using Vec3q = Vec3fx;
using Mat3q = Mat3fx;
using Mat6q = Mat6fx;

/// a x b (Eigen's cross lives in Eigen/Geometry, which the core does not include).
template <typename S>
Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  return Vec3<S>(a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0));
}

/// det of a 3x3 matrix (cofactor expansion; Eigen's determinant lives in Eigen/LU).
template <typename S>
S det3(const Mat3<S>& m) noexcept {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) -
         m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

/// hat(w) = [[0,-w3,w2],[w3,0,-w1],[-w2,w1,0]] (eq. 3.28, corrected, A.47); hat(w) p = w x p.
template <typename S>
Mat3<S> hat(const Vec3<S>& w) noexcept {
  Mat3<S> m;
  m << S(0), -w(2), w(1),  //
      w(2), S(0), -w(0),   //
      -w(1), w(0), S(0);
  return m;
}

/// Inverse of hat; reads the skew part (M - M^T)/2 so it is exact on skew input.
template <typename S>
Vec3<S> vee(const Mat3<S>& m) noexcept {
  return Vec3<S>(detail::lit<S>(0.5) * (m(2, 1) - m(1, 2)), detail::lit<S>(0.5) * (m(0, 2) - m(2, 0)),
                 detail::lit<S>(0.5) * (m(1, 0) - m(0, 1)));
}

/// se(3) hat (eq. 3.24): [[hat(w), v], [0, 0]].
template <typename S>
Mat4<S> hat(const Twist<S>& x) noexcept {
  Mat4<S> m = Mat4<S>::Zero();
  m.template topLeftCorner<3, 3>() = hat(Vec3<S>(x.template head<3>()));
  m.template topRightCorner<3, 1>() = x.template tail<3>();
  return m;
}

/// se(3) vee; the bottom row is ignored.
template <typename S>
Twist<S> vee(const Mat4<S>& m) noexcept {
  Twist<S> x;
  x.template head<3>() = vee(Mat3<S>(m.template topLeftCorner<3, 3>()));
  x.template tail<3>() = m.template topRightCorner<3, 1>();
  return x;
}

/// so(2) hat (counter-clockwise convention, eq. 2.22/3.26, corrected): [[0, -w], [w, 0]].
template <typename S>
Mat2<S> hat2(S w) noexcept {
  Mat2<S> m;
  m << S(0), -w, w, S(0);
  return m;
}

template <typename S>
S vee2(const Mat2<S>& m) noexcept {
  return detail::lit<S>(0.5) * (m(1, 0) - m(0, 1));
}

/// se(2) hat: [[0, -w, vx], [w, 0, vy], [0, 0, 0]] for x = (w, vx, vy).
template <typename S>
Mat3<S> hat2(const Twist2<S>& x) noexcept {
  Mat3<S> m = Mat3<S>::Zero();
  m.template topLeftCorner<2, 2>() = hat2(x(0));
  m(0, 2) = x(1);
  m(1, 2) = x(2);
  return m;
}

template <typename S>
Twist2<S> vee2(const Mat3<S>& m) noexcept {
  return Twist2<S>(vee2(Mat2<S>(m.template topLeftCorner<2, 2>())), m(0, 2), m(1, 2));
}

/// Lie bracket of so(3): [a, b] = a x b.
template <typename S>
Vec3<S> bracket(const Vec3<S>& a, const Vec3<S>& b) noexcept {
  return cross(a, b);
}

/// Lie bracket of se(3) in (w, v) order (replaces eq. 3.9/3.10: docs/thesis-corrections.md):
/// [(w1, v1), (w2, v2)] = (w1 x w2, w1 x v2 - w2 x v1) = vee(X Y - Y X).
template <typename S>
Twist<S> bracket(const Twist<S>& a, const Twist<S>& b) noexcept {
  const Vec3<S> w1 = a.template head<3>();
  const Vec3<S> v1 = a.template tail<3>();
  const Vec3<S> w2 = b.template head<3>();
  const Vec3<S> v2 = b.template tail<3>();
  Twist<S> r;
  r.template head<3>() = cross(w1, w2);
  r.template tail<3>() = cross(w1, v2) - cross(w2, v1);
  return r;
}

namespace detail {

/// R^T, element-wise (avoids Eigen's aliasing check on transposed temporaries).
template <typename S>
Mat3<S> transpose3(const Mat3<S>& m) noexcept {
  Mat3<S> t;
  t << m(0, 0), m(1, 0), m(2, 0),  //
      m(0, 1), m(1, 1), m(2, 1),   //
      m(0, 2), m(1, 2), m(2, 2);
  return t;
}

/// True iff every entry is finite.
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  using S = typename Derived::Scalar;
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!ScalarTraits<S>::isfinite(m.coeff(r, c))) return false;
    }
  }
  return true;
}

}  // namespace detail

}  // namespace lieact
