#pragma once
/// Independent extended-precision reference for SO(3)/SE(3), host only.
///
/// Nothing here shares code or formulas with the core (`lieact/lie/`): the reference is built
/// from definitions, not from closed forms.
///   exp  : scaling and squaring of the Taylor series of the 4x4 matrix exponential,
///          exp(X) = (sum_k (X/2^s)^k / k!)^(2^s), with [X] = [[hat(w), v], [0, 0]].
///   log  : Newton's method on that exponential. The fixed point x solves exp_ref(x) = T with the
///          body residual r = log(exp_ref(x)^-1 T) taken from the Mercator series of the
///          matrix logarithm near the identity, log(I + E) = sum_k (-1)^(k+1) E^k / k; the
///          update is J_r(x)^-1 r with J_r^-1 = sum_n B_n (-ad_x)^n / n! (Bernoulli series,
///          truncated; it only sets the convergence rate, never the fixed point). A rough
///          quaternion-based guess only picks the branch (|w| <= pi), it does not set digits.
///   error: err(T_ref, T) = |log(T_ref^-1 T)|, split into rotation (rad) and translation (m);
///          T may be slightly non-orthogonal (a double matrix): the full non-skew part counts.
///
/// Scalar R is `long double` (x86-64: 64-bit mantissa, eps 1.1e-19; fast, used by the tests)
/// or `Quad` = `__float128` (eps 1.9e-34; used to generate the target tables). Only + - * /
/// and comparisons are used in R; the guess uses <cmath> long double functions.
/// Twist order is (w, v), rotation first, as everywhere in lieact.

#include <array>
#include <cmath>
#include <cstdint>

namespace lieact::test::ref {

__extension__ typedef __float128 Quad;
using Ext = long double;

template <class R>
struct Num;
template <>
struct Num<long double> {
  static constexpr long double eps = 1.0842021724855044340e-19L;  // 2^-63
};
template <>
struct Num<Quad> {
  static constexpr Quad eps = static_cast<Quad>(0x1p-112L);  // 2^-112
};
template <>
struct Num<double> {
  static constexpr double eps = 0x1p-52;
};

template <class R>
constexpr R abs_(R x) {
  return x < R(0) ? -x : x;
}
template <class R>
constexpr R max_(R a, R b) {
  return a < b ? b : a;
}

template <class R>
using V3 = std::array<R, 3>;
template <class R>
using V6 = std::array<R, 6>;  ///< (w, v)

/// 4x4 homogeneous matrix; a rigid motion has bottom row (0 0 0 1).
template <class R>
struct M4 {
  R m[4][4];
  R& operator()(int r, int c) { return m[r][c]; }
  const R& operator()(int r, int c) const { return m[r][c]; }
};

template <class R>
M4<R> zero4() {
  M4<R> a;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.m[r][c] = R(0);
  return a;
}
template <class R>
M4<R> eye4() {
  M4<R> a = zero4<R>();
  for (int i = 0; i < 4; ++i) a.m[i][i] = R(1);
  return a;
}
template <class R>
M4<R> operator*(const M4<R>& a, const M4<R>& b) {
  M4<R> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      R s = R(0);
      for (int k = 0; k < 4; ++k) s += a.m[r][k] * b.m[k][c];
      p.m[r][c] = s;
    }
  return p;
}
/// Product of two matrices whose bottom rows are (0, 0, 0, d) (se(3) elements, rigid motions
/// and their sums): 39 instead of 64 multiplications.
template <class R>
M4<R> mul_affine(const M4<R>& a, const M4<R>& b) {
  M4<R> p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      p.m[r][c] = a.m[r][0] * b.m[0][c] + a.m[r][1] * b.m[1][c] + a.m[r][2] * b.m[2][c] +
                  (c == 3 ? a.m[r][3] * b.m[3][3] : R(0));
  for (int c = 0; c < 3; ++c) p.m[3][c] = R(0);
  p.m[3][3] = a.m[3][3] * b.m[3][3];
  return p;
}
template <class R>
M4<R> operator+(const M4<R>& a, const M4<R>& b) {
  M4<R> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.m[r][c] = a.m[r][c] + b.m[r][c];
  return p;
}
template <class R>
M4<R> operator-(const M4<R>& a, const M4<R>& b) {
  M4<R> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.m[r][c] = a.m[r][c] - b.m[r][c];
  return p;
}
template <class R>
M4<R> scaled(const M4<R>& a, R s) {
  M4<R> p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) p.m[r][c] = a.m[r][c] * s;
  return p;
}
/// Max absolute row sum (infinity norm).
template <class R>
R norm_inf(const M4<R>& a) {
  R best = R(0);
  for (int r = 0; r < 4; ++r) {
    R s = R(0);
    for (int c = 0; c < 4; ++c) s += abs_(a.m[r][c]);
    best = max_(best, s);
  }
  return best;
}
template <class R>
R max_abs_diff(const M4<R>& a, const M4<R>& b) {
  R best = R(0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) best = max_(best, abs_(a.m[r][c] - b.m[r][c]));
  return best;
}

template <class R>
R norm3(const V3<R>& a) {
  const R s = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  if (s == R(0)) return R(0);
  // Newton on a long double seed: exact to R's precision.
  R y = static_cast<R>(std::sqrt(static_cast<long double>(s)));
  y = (y + s / y) / R(2);
  y = (y + s / y) / R(2);
  return y;
}
template <class R>
V3<R> cross(const V3<R>& a, const V3<R>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
template <class R>
V3<R> rot_part(const V6<R>& x) {
  return {x[0], x[1], x[2]};
}
template <class R>
V3<R> trans_part(const V6<R>& x) {
  return {x[3], x[4], x[5]};
}
template <class R>
V3<R> translation(const M4<R>& t) {
  return {t.m[0][3], t.m[1][3], t.m[2][3]};
}

/// [x] in se(3): [[hat(w), v], [0, 0]].
template <class R>
M4<R> hat(const V6<R>& x) {
  M4<R> a = zero4<R>();
  a.m[0][1] = -x[2];
  a.m[0][2] = x[1];
  a.m[1][0] = x[2];
  a.m[1][2] = -x[0];
  a.m[2][0] = -x[1];
  a.m[2][1] = x[0];
  a.m[0][3] = x[3];
  a.m[1][3] = x[4];
  a.m[2][3] = x[5];
  return a;
}
/// Inverse of hat on the skew-symmetric part of the rotation block plus the last column.
template <class R>
V6<R> vee(const M4<R>& a) {
  return {(a.m[2][1] - a.m[1][2]) / R(2), (a.m[0][2] - a.m[2][0]) / R(2),
          (a.m[1][0] - a.m[0][1]) / R(2), a.m[0][3], a.m[1][3], a.m[2][3]};
}

/// exp of a 4x4 matrix by scaling and squaring of the Taylor series (no closed form).
template <class R>
M4<R> expm(const M4<R>& a) {
  int s = 0;
  R scale = R(1);
  const R n = norm_inf(a);
  while (n * scale > R(0.5)) {
    scale = scale / R(2);
    ++s;
  }
  const M4<R> b = scaled(a, scale);
  M4<R> sum = eye4<R>();
  M4<R> term = eye4<R>();
  for (int k = 1; k < 60; ++k) {
    term = scaled(mul_affine(term, b), R(1) / R(k));
    sum = sum + term;
    if (norm_inf(term) <= Num<R>::eps * R(1e-3)) break;
  }
  for (int i = 0; i < s; ++i) sum = mul_affine(sum, sum);
  return sum;
}

template <class R>
M4<R> exp_se3(const V6<R>& x) {
  M4<R> t = expm(hat(x));
  for (int c = 0; c < 3; ++c) t.m[3][c] = R(0);
  t.m[3][3] = R(1);
  return t;
}
template <class R>
M4<R> exp_so3(const V3<R>& w) {
  M4<R> t = exp_se3<R>({w[0], w[1], w[2], R(0), R(0), R(0)});
  for (int r = 0; r < 3; ++r) t.m[r][3] = R(0);
  return t;
}

/// Rigid inverse [[R^T, -R^T t], [0, 1]] (exact for a rigid motion).
template <class R>
M4<R> inverse(const M4<R>& t) {
  M4<R> i = eye4<R>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) i.m[r][c] = t.m[c][r];
  for (int r = 0; r < 3; ++r)
    i.m[r][3] = -(i.m[r][0] * t.m[0][3] + i.m[r][1] * t.m[1][3] + i.m[r][2] * t.m[2][3]);
  return i;
}
template <class R>
M4<R> compose(const M4<R>& a, const M4<R>& b) {
  return mul_affine(a, b);
}

/// Mercator series log(I + E) for ||E|| < 1/2; T's bottom row must be (0, 0, 0, 1).
template <class R>
M4<R> log_near_identity(const M4<R>& t) {
  const M4<R> e = t - eye4<R>();
  M4<R> sum = e;
  M4<R> pw = e;
  for (int k = 2; k < 400; ++k) {
    pw = mul_affine(pw, e);
    const R c = (k % 2 == 0 ? R(-1) : R(1)) / R(k);
    sum = sum + scaled(pw, c);
    if (norm_inf(pw) <= Num<R>::eps * R(1e-3)) break;
  }
  return sum;
}

/// Lie bracket [x, y] = (w1 x w2, w1 x v2 - w2 x v1).
template <class R>
V6<R> bracket(const V6<R>& x, const V6<R>& y) {
  const V3<R> w = cross(rot_part(x), rot_part(y));
  const V3<R> a = cross(rot_part(x), trans_part(y));
  const V3<R> b = cross(rot_part(y), trans_part(x));
  return {w[0], w[1], w[2], a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

/// J_r(x)^-1 r by the Bernoulli series (Newton preconditioner only).
template <class R>
V6<R> jr_inv_apply(const V6<R>& x, const V6<R>& r) {
  // B_n / n! for n = 2, 4, ..., 16.
  static const long double c_even[] = {1.0L / 12.0L,
                                       -1.0L / 720.0L,
                                       1.0L / 30240.0L,
                                       -1.0L / 1209600.0L,
                                       1.0L / 47900160.0L,
                                       -691.0L / 1307674368000.0L,
                                       1.0L / 74724249600.0L,
                                       -3617.0L / 10670622842880000.0L};
  V6<R> out = r;
  V6<R> p = bracket(x, r);  // ad_x r
  for (int i = 0; i < 6; ++i) out[i] += p[i] / R(2);
  for (int k = 0; k < 8; ++k) {
    p = bracket(x, p);
    for (int i = 0; i < 6; ++i) out[i] += static_cast<R>(c_even[k]) * p[i];
    p = bracket(x, p);
  }
  return out;
}

/// A rough principal log in long double (quaternion angle + V^-1), used only as Newton's
/// starting point, i.e. to choose the branch.
template <class R>
V6<R> rough_log(const M4<R>& t) {
  long double m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = static_cast<long double>(t.m[r][c]);
  const long double tr = m[0][0] + m[1][1] + m[2][2];
  long double q[4];  // w x y z
  if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
    const long double s = 2.0L * std::sqrt(std::fmax(1.0L + tr, 0.0L));
    q[0] = s / 4.0L;
    q[1] = (m[2][1] - m[1][2]) / s;
    q[2] = (m[0][2] - m[2][0]) / s;
    q[3] = (m[1][0] - m[0][1]) / s;
  } else {
    int i = 0;
    if (m[1][1] > m[i][i]) i = 1;
    if (m[2][2] > m[i][i]) i = 2;
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const long double s = 2.0L * std::sqrt(std::fmax(1.0L + m[i][i] - m[j][j] - m[k][k], 0.0L));
    q[1 + i] = s / 4.0L;
    q[1 + j] = (m[j][i] + m[i][j]) / s;
    q[1 + k] = (m[k][i] + m[i][k]) / s;
    q[0] = (m[k][j] - m[j][k]) / s;
  }
  if (q[0] < 0.0L)
    for (long double& e : q) e = -e;
  const long double qv = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const long double th = 2.0L * std::atan2(qv, q[0]);
  long double w[3] = {0.0L, 0.0L, 0.0L};
  if (qv > 0.0L)
    for (int i = 0; i < 3; ++i) w[i] = th * q[1 + i] / qv;
  // V^-1 = I - hat(w)/2 + c hat(w)^2, c = (1 - th sin th / (2 (1 - cos th))) / th^2.
  const long double c =
      th < 1e-4L ? 1.0L / 12.0L
                 : (1.0L - th * std::sin(th) / (2.0L * (1.0L - std::cos(th)))) / (th * th);
  const long double tv[3] = {static_cast<long double>(t.m[0][3]),
                             static_cast<long double>(t.m[1][3]),
                             static_cast<long double>(t.m[2][3])};
  const long double wt[3] = {w[1] * tv[2] - w[2] * tv[1], w[2] * tv[0] - w[0] * tv[2],
                             w[0] * tv[1] - w[1] * tv[0]};
  const long double wwt[3] = {w[1] * wt[2] - w[2] * wt[1], w[2] * wt[0] - w[0] * wt[2],
                              w[0] * wt[1] - w[1] * wt[0]};
  V6<R> x;
  for (int i = 0; i < 3; ++i) {
    x[i] = static_cast<R>(w[i]);
    x[3 + i] = static_cast<R>(tv[i] - wt[i] / 2.0L + c * wwt[i]);
  }
  return x;
}

/// Principal log of a rigid motion (|w| <= pi up to R's precision): Newton on exp_ref.
/// `guess` (if given) must be within ~0.1 of the answer; it picks the branch at pi.
template <class R>
V6<R> log_se3(const M4<R>& t, const V6<R>* guess = nullptr) {
  V6<R> x = guess ? *guess : rough_log(t);
  for (int it = 0; it < 30; ++it) {
    const V6<R> r = vee(log_near_identity(compose(inverse(exp_se3(x)), t)));
    const V6<R> dx = jr_inv_apply(x, r);
    R n = R(0), size = R(1);
    for (int i = 0; i < 6; ++i) {
      x[i] += dx[i];
      n = max_(n, abs_(dx[i]));
      size = max_(size, abs_(x[i]));
    }
    // Quadratic convergence: a step at rounding level means the previous one already was.
    if (n <= R(16) * Num<R>::eps * size) break;
  }
  return x;
}
template <class R>
V3<R> log_so3(const M4<R>& t) {
  M4<R> r = t;
  for (int i = 0; i < 3; ++i) r.m[i][3] = R(0);
  const V6<R> x = log_se3(r);
  return {x[0], x[1], x[2]};
}

/// 3x3 inverse by cofactors (rotation block of a 4x4); determinant returned through `det`.
template <class R>
void inv3(const R a[3][3], R out[3][3], R* det) {
  const R c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  const R c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  const R c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  const R d = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
  out[0][0] = c00 / d;
  out[1][0] = c01 / d;
  out[2][0] = c02 / d;
  out[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / d;
  out[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / d;
  out[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / d;
  out[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / d;
  out[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / d;
  out[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / d;
  if (det) *det = d;
}

/// The rigid motion `from_matrix` defines: rotation = orthogonal polar factor of the 3x3 block
/// (Newton X <- (X + X^-T)/2; precondition det > 0, block near a rotation), translation = last
/// column, bottom row ignored.
template <class R>
M4<R> project(const M4<R>& m) {
  R x[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) x[r][c] = m.m[r][c];
  for (int it = 0; it < 60; ++it) {
    R inv[3][3];
    inv3(x, inv, static_cast<R*>(nullptr));
    R d = R(0);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const R nx = (x[r][c] + inv[c][r]) / R(2);
        d = max_(d, abs_(nx - x[r][c]));
        x[r][c] = nx;
      }
    if (d <= R(16) * Num<R>::eps) break;
  }
  M4<R> t = eye4<R>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.m[r][c] = x[r][c];
    t.m[r][3] = m.m[r][3];
  }
  return t;
}

/// Rotation angle in [0, pi] of a rigid motion (norm of the principal log's rotation part).
template <class R>
R angle(const M4<R>& t) {
  const V6<R> x = log_se3(t);
  return norm3(rot_part(x));
}

/// err(T_ref, T) = |log(T_ref^-1 T)|: rotation part = ||L_rot||_F / sqrt 2 (= |w| for a skew
/// L, and counts any non-orthogonality of T), translation part = |L_t| (m).
template <class R>
struct PoseError {
  R rot;
  R trans;
};
template <class R>
PoseError<R> group_error(const M4<R>& t_ref, const M4<R>& t) {
  M4<R> tt = t;
  for (int c = 0; c < 3; ++c) tt.m[3][c] = R(0);
  tt.m[3][3] = R(1);
  const M4<R> d = mul_affine(inverse(t_ref), tt);
  M4<R> l;
  if (norm_inf(d - eye4<R>()) < R(0.25)) {
    l = log_near_identity(d);
  } else {  // grossly wrong T: measure its projection on the group
    l = hat(log_se3(project(d)));
  }
  R f = R(0);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) f += l.m[r][c] * l.m[r][c];
  const V3<R> lt = translation(l);
  const R half_f = f / R(2);
  R rot = R(0);
  if (half_f > R(0)) {
    rot = static_cast<R>(std::sqrt(static_cast<long double>(half_f)));
    rot = (rot + half_f / rot) / R(2);
  }
  return {rot, norm3(lt)};
}

/// Conversions from any matrix with operator()(int, int) (Eigen or plain) of 3x3, 3x4 or 4x4.
template <class R, class Mat>
M4<R> from_rows(const Mat& a, bool has_translation) {
  M4<R> t = eye4<R>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.m[r][c] = static_cast<R>(a(r, c));
    if (has_translation) t.m[r][3] = static_cast<R>(a(r, 3));
  }
  return t;
}

}  // namespace lieact::test::ref

/// Accuracy harness: measures the core against the reference above, zone by zone.
/// Declared here (core-free), implemented in tests/support/src/reference.cpp, which links
/// against lieact::core. Shared by tests/unit/lie/lie_accuracy.cpp and tests/bench/accuracy_table.cpp.
namespace lieact::test::accuracy {

enum class Op : int { so3_exp, so3_log, se3_exp, se3_log, compose, bch, exp_log_round_trip, count };
enum class Zone : int { zero, small, generic, near_pi, pi, count };
enum class Scalar : int { f64, f32, count };

const char* name(Op op) noexcept;
const char* name(Zone z) noexcept;
const char* name(Scalar s) noexcept;
/// Zone as a Markdown column heading, e.g. "[1e-9, 1e-3]".
const char* heading(Zone z) noexcept;

/// Required tolerance in the units of `Cell::max_err`: 1e-13 (double, absolute, rad and m for
/// |t| <= 2 m) and 2e-6 (float: rotation in rad, translation relative to max(1, |t|)).
double tolerance(Scalar s) noexcept;

/// Maximum over the cases of a zone. Per case the error is
///   e = max(e_rot, e_trans / scale), scale = 1 (double) or max(1, |t|) (float),
/// with e_rot in rad and e_trans in m measured
///   - directly (|x_core - x_ref| of the rotation / translation parts) for twists (log, bch)
///     whose reference rotation angle is below pi - 1e-9 (double) or pi - 1e-4 (float; nearer
///     to pi float cannot tell the two sides apart),
///   - on the group, |log_ref(T_ref^-1 exp_ref(x_core))|, for twists near and at pi (where the
///     branch is ambiguous) and for every pose result (exp, compose, round trip).
/// Logs whose rotation angle exceeds pi (1 + 8 eps_S) count as branch violations.
struct Cell {
  int cases = 0;
  double max_err = 0.0;    ///< as above (NaN-safe: a NaN result sets +inf)
  double max_rot = 0.0;    ///< rad
  double max_trans = 0.0;  ///< m, absolute
  int branch_violations = 0;
  int worst_case = -1;     ///< index of the case giving max_err
  int n_inputs = 0;        ///< used entries of worst_input
  double worst_input[24] = {};  ///< the worst case's inputs, exactly as passed to the core
  bool pass = true;
};

/// Runs `n` seeded cases; case i of a cell depends only on (seed, op, scalar, zone, i).
Cell measure(Op op, Scalar s, Zone z, int n, std::uint64_t seed) noexcept;

/// What the worst-case inputs mean, e.g. "x = (w, v) twist" or "M1 (3x4 rows), M2 (3x4 rows)".
const char* input_layout(Op op) noexcept;

}  // namespace lieact::test::accuracy
