#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>

#include <lieact/kinematics/error.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>

#include <type_traits>

/// The Jacobian inverse: joint increments from pose increments (thesis eq. 4.3, 4.7) by the
/// transpose, the pseudo-inverse or damped least squares, with manipulability, the smallest
/// singular value and the classification of approaching singularities.
///
/// Frames (eq. 4.5, 4.21, corrected). The solvers take a SpatialIncrement: the spatial twist x with
/// exp(x) base_T_next = ... i.e. base_T_next = exp(x) base_T_now, x = log(T_next T_now^-1),
/// matching the spatial Jacobian (x = J dq to first order). A body-frame increment
/// log(T_now^-1 T_next) (thesis eq. 4.5 as printed) must be converted with to_spatial; a
/// decoupled increment (rotation w about the flange point p, translation dp of p, eq. 4.21)
/// becomes (w, dp - w x p) with spatial_from_decoupled.
///
/// Weighting and scaling. With the task scale L (metres; translation rows divided by L so all
/// rows are rad-like) and positive joint weights W (a larger weight makes a joint move less):
///   Js = diag(1, 1, 1, 1/L, 1/L, 1/L) J,  e = the same scaling of x,
///   A  = Js W^-1 Js^T (6 x 6, symmetric),
///   DLS:            dq = W^-1 Js^T (A + lambda^2 I)^-1 e   (minimises |Js dq - e|^2 + lambda^2 |dq|_W^2)
///   pseudo-inverse: lambda = 0; refused (KinError::Singular) when sigma_min is below
///                   sqrt(eps) |Js|, dq = 0 then
///   transpose:      dq = alpha W^-1 Js^T e, alpha = <e, A e> / |A e|^2 (Buss 2009).
/// One LDL^T factorisation of A gives the manipulability
/// sqrt(det A) = sqrt(prod d_i) exactly; sigma_min^2 = lambda_min(A) comes from a few inverse
/// iterations with the same factors (no SVD). Near a singularity lambda_min is well separated
/// and the estimate converges fast; far from it the estimate may exceed the true value, which
/// does not matter because damping is then off. Damping grows smoothly (C1) as sigma_min falls
/// below sigma_0: lambda^2 = lambda_max^2 (1 - (sigma_min / sigma_0)^2)^2, 0 above sigma_0.
///
/// Requires N >= 6 (A is rank deficient otherwise). For N > 6 the damped minimum-norm solution
/// can carry a null-space term: dq += z - W^-1 Js^T (A + lambda^2 I)^-1 Js z, which is the
/// projection (I - J^+ J) z for lambda = 0 and its damped counterpart otherwise.

namespace lieact {

/// A twist increment in the base (spatial) frame: base_T_next = exp(twist) base_T_now.
template <typename S>
struct SpatialIncrement {
  Twist<S> twist;
};

/// A twist increment in the moving frame: frame_T_next = frame_T_now exp(twist).
template <typename S>
struct BodyIncrement {
  Twist<S> twist;
};

/// log(base_T_next base_T_now^-1).
template <typename S>
SpatialIncrement<S> spatial_increment(const SE3<S>& base_T_now, const SE3<S>& base_T_next) noexcept {
  return {(base_T_next * base_T_now.inverse()).log()};
}

/// log(base_T_now^-1 base_T_next) (thesis eq. 4.5 as printed).
template <typename S>
BodyIncrement<S> body_increment(const SE3<S>& base_T_now, const SE3<S>& base_T_next) noexcept {
  return {(base_T_now.inverse() * base_T_next).log()};
}

/// A body increment of the frame at base_T_frame as a spatial one: Ad(base_T_frame) x.
template <typename S>
SpatialIncrement<S> to_spatial(const BodyIncrement<S>& b, const SE3<S>& base_T_frame) noexcept {
  return {base_T_frame.adjoint_times(b.twist)};
}

/// eq. 4.21, corrected: rotate by w_dt about the point p and move p by p_dt (both base frame):
/// the spatial twist is (w_dt, p_dt - w_dt x p).
template <typename S>
SpatialIncrement<S> spatial_from_decoupled(const Vec3<S>& p, const Vec3<S>& w_dt, const Vec3<S>& p_dt) noexcept {
  Twist<S> x;
  x.template head<3>() = w_dt;
  x.template tail<3>() = p_dt - cross(w_dt, p);
  return {x};
}

enum class InverseMethod : std::uint8_t { Transpose, PseudoInverse, DampedLeastSquares };

/// Bit flags of SingularityReport::kinds.
enum SingularityKind : std::uint8_t {
  kSingularityNone = 0,
  kSingularityWrist = 1,     ///< the three wrist axes become coplanar (|det[w4 w5 w6]| small)
  kSingularityElbow = 2,     ///< the arm stretches or folds (upper arm and forearm aligned)
  kSingularityShoulder = 4,  ///< the wrist point reaches the plane of axes 1 and 2
  kSingularityRankLoss = 8,  ///< sigma_min below its margin and none of the above explains it
};

/// Margins below which a measure is reported (so the report comes before the arm gets there).
template <typename S>
struct SingularityMargins {
  S sigma = detail::lit<S>(0.02);     ///< smallest singular value of the scaled, weighted Jacobian
  S wrist = detail::lit<S>(0.10);     ///< |det[w_a w_b w_c]| (unitless; = |sin q5| for the shipped 6R arms)
  S elbow = detail::lit<S>(0.10);     ///< |sin| of the elbow angle (unitless)
  S shoulder = detail::lit<S>(0.05);  ///< distance of the wrist point from the plane of axes 1, 2 (m)
};

template <typename S>
struct SingularityReport {
  std::uint8_t kinds = kSingularityNone;
  S sigma_min = S(0);       ///< estimate of the smallest singular value of Js W^-1/2
  S manipulability = S(0);  ///< sqrt(det(Js W^-1 Js^T)) (Yoshikawa)
  S wrist = S(-1);          ///< measures as in SingularityMargins; -1 = not classified
  S elbow = S(-1);
  S shoulder = S(-1);

  bool any() const noexcept { return kinds != kSingularityNone; }
  bool has(SingularityKind k) const noexcept { return (kinds & k) != 0; }
};

template <typename S, int N>
struct InverseConfig {
  InverseMethod method = InverseMethod::DampedLeastSquares;
  S length_scale = S(1);     ///< L in metres (> 0)
  S sigma_0 = detail::lit<S>(0.04);       ///< damping starts below this sigma_min (> 0)
  S lambda_max = detail::lit<S>(0.04);    ///< damping at sigma_min = 0 (>= 0)
  JointVector<S, N> weights = JointVector<S, N>::Ones();  ///< W diagonal (> 0)
  int sigma_iterations = 3;  ///< inverse iterations for sigma_min (1..8)
  SingularityMargins<S> margins{};
  SingularityGeometry geometry{};

  [[nodiscard]] KinError validate() const noexcept {
    if (!ScalarTraits<S>::isfinite(length_scale) || !ScalarTraits<S>::isfinite(sigma_0) ||
        !ScalarTraits<S>::isfinite(lambda_max) || !detail::all_finite(weights))
      return KinError::NonFinite;
    if (!(length_scale > S(0)) || !(sigma_0 > S(0)) || !(lambda_max >= S(0))) return KinError::BadArgument;
    if (sigma_iterations < 1 || sigma_iterations > 8) return KinError::BadArgument;
    for (int i = 0; i < N; ++i)
      if (!(weights(i) > S(0))) return KinError::BadArgument;
    return KinError::None;
  }
};

template <typename S, int N>
struct [[nodiscard]] InverseResult {
  JointVector<S, N> dq;  ///< joint increment (zero on error)
  S lambda;              ///< damping used
  SingularityReport<S> singularity;
  KinError error;

  bool ok() const noexcept { return error == KinError::None; }
};

namespace detail {

/// Fixed<F> itself (the raw-value kernels below); not TracedFixed, which keeps its status.
template <typename S>
inline constexpr bool kRawFixed = false;
template <int F>
inline constexpr bool kRawFixed<Fixed<F>> = true;

/// s = x0 +- a_1 b_1 +- ... (at most 7 products). Fixed<F>: the exact sum in a wide
/// accumulator, rounded and saturated once (detail::fixed::ProductSum), so a dot product costs
/// one rounding instead of one per product and no partial sum saturates; other scalars: the
/// same operations in order (float and double unchanged bit for bit).
template <typename S>
class FusedSum {
 public:
  explicit FusedSum(S x0) noexcept {
    if constexpr (kRawFixed<S>) acc_.template add_value<S::kFracBits>(x0.raw());
    else v_ = x0;
  }
  void add(S a, S b) noexcept {
    if constexpr (kRawFixed<S>) acc_.add(a.raw(), b.raw());
    else v_ += a * b;
  }
  void sub(S a, S b) noexcept {
    if constexpr (kRawFixed<S>) acc_.sub(a.raw(), b.raw());
    else v_ -= a * b;
  }
  S value() const noexcept {
    if constexpr (kRawFixed<S>) {
      std::uint8_t fl = 0;
      return S::from_raw(acc_.template result<S::kFracBits>(fl));
    } else {
      return v_;
    }
  }

 private:
  struct Empty {};
  [[no_unique_address]] std::conditional_t<kRawFixed<S>, fixed::ProductSum, Empty> acc_{};
  S v_{};
};

/// A = Js W^-1 Js^T (6 x 6, symmetric): the lower triangle summed term by term in joint
/// order, then mirrored. Shared by the floating-point and the bounded solve. Fixed: the
/// rows of Js W^-1 formed once (exact for unit weights), each entry one fused dot product.
template <typename S, int N>
Mat6<S> weighted_gram(const Jacobian<S, N>& js, const JointVector<S, N>& w_inv) noexcept {
  Mat6<S> a;
  if constexpr (kRawFixed<S>) {
    Jacobian<S, N> jw;
    for (int i = 0; i < N; ++i)
      for (int r = 0; r < 6; ++r) jw(r, i) = js(r, i) * w_inv(i);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c <= r; ++c) {
        FusedSum<S> v(S(0));
        for (int i = 0; i < N; ++i) v.add(jw(r, i), js(c, i));
        a(r, c) = v.value();
        a(c, r) = a(r, c);
      }
  } else {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c <= r; ++c) {
        S v = S(0);
        for (int i = 0; i < N; ++i) v += js(r, i) * w_inv(i) * js(c, i);
        a(r, c) = v;
        a(c, r) = v;
      }
  }
  return a;
}

/// a . b of two vectors of at most 7 entries as one FusedSum.
template <typename S, typename A, typename B>
S fused_dot(const A& a, const B& b) noexcept {
  FusedSum<S> v(S(0));
  for (int i = 0; i < a.size(); ++i) v.add(a(i), b(i));
  return v.value();
}
/// m v for a 6 x 6 m, each entry one FusedSum.
template <typename S>
Twist<S> fused_mat6_vec(const Mat6<S>& m, const Twist<S>& v) noexcept {
  Twist<S> r;
  for (int i = 0; i < 6; ++i) r(i) = fused_dot<S>(m.row(i).transpose(), v);
  return r;
}

/// LDL^T of a symmetric positive definite 6 x 6 matrix (lower triangle read).
template <typename S>
struct Ldlt6 {
  Mat6<S> l;
  Twist<S> d;
  Twist<S> d_inv;

  /// False if a pivot is not positive (then the matrix is not numerically SPD).
  bool factor(const Mat6<S>& a) noexcept {
    for (int j = 0; j < 6; ++j) {
      S dj = a(j, j);
      for (int k = 0; k < j; ++k) dj -= l(j, k) * l(j, k) * d(k);
      if (!(dj > S(0))) return false;
      d(j) = dj;
      d_inv(j) = S(1) / dj;
      for (int i = j + 1; i < 6; ++i) {
        S v = a(i, j);
        for (int k = 0; k < j; ++k) v -= l(i, k) * l(j, k) * d(k);
        l(i, j) = v * d_inv(j);
      }
    }
    return true;
  }

  Twist<S> solve(const Twist<S>& b) const noexcept {
    Twist<S> y;
    for (int i = 0; i < 6; ++i) {
      S v = b(i);
      for (int k = 0; k < i; ++k) v -= l(i, k) * y(k);
      y(i) = v;
    }
    for (int i = 0; i < 6; ++i) y(i) *= d_inv(i);
    for (int i = 5; i >= 0; --i) {
      S v = y(i);
      for (int k = i + 1; k < 6; ++k) v -= l(k, i) * y(k);
      y(i) = v;
    }
    return y;
  }
};

/// LDL^T with diagonal pivoting, P A P^T = L D L^T, for bounded (fixed-point) scalars: the
/// largest remaining diagonal is the next pivot, so |l_ij| <= 1, every Schur complement entry
/// stays below the largest diagonal of A, and the small pivots come last. No reciprocal of a
/// pivot is formed (1/d leaves Q28 for d < 1/8); the solve divides.
template <typename S>
struct Ldlt6Pivoted {
  Mat6<S> l;
  Twist<S> d;
  int perm[6] = {0, 1, 2, 3, 4, 5};

  bool factor(const Mat6<S>& a) noexcept {
    Mat6<S> m = a;
    for (int k = 0; k < 6; ++k) perm[k] = k;
    l.setIdentity();
    for (int j = 0; j < 6; ++j) {
      int p = j;
      for (int i = j + 1; i < 6; ++i)
        if (m(i, i) > m(p, p)) p = i;
      if (p != j) {
        m.row(j).swap(m.row(p));
        m.col(j).swap(m.col(p));
        for (int k = 0; k < j; ++k) {
          const S t = l(j, k);
          l(j, k) = l(p, k);
          l(p, k) = t;
        }
        const int t = perm[j];
        perm[j] = perm[p];
        perm[p] = t;
      }
      const S dj = m(j, j);
      if (!(dj > S(0))) return false;
      d(j) = dj;
      for (int i = j + 1; i < 6; ++i) l(i, j) = m(i, j) / dj;
      // The Schur complement is symmetric: its lower triangle updated, then mirrored (half
      // the products, and the complement stays exactly symmetric).
      for (int i = j + 1; i < 6; ++i)
        for (int c = j + 1; c <= i; ++c) {
          m(i, c) -= l(i, j) * m(c, j);
          m(c, i) = m(i, c);
        }
    }
    return true;
  }

  S min_pivot() const noexcept { return d.minCoeff(); }

  /// A^-1 b.
  Twist<S> solve(const Twist<S>& b) const noexcept {
    Twist<S> y;
    for (int i = 0; i < 6; ++i) {  // each row one fused sum (one rounding)
      FusedSum<S> v(b(perm[i]));
      for (int k = 0; k < i; ++k) v.sub(l(i, k), y(k));
      y(i) = v.value();
    }
    for (int i = 0; i < 6; ++i) y(i) /= d(i);
    for (int i = 5; i >= 0; --i) {
      FusedSum<S> v(y(i));
      for (int k = i + 1; k < 6; ++k) v.sub(l(k, i), y(k));
      y(i) = v.value();
    }
    Twist<S> x;
    for (int i = 0; i < 6; ++i) x(perm[i]) = y(i);
    return x;
  }
};

/// x 2^k for a Fixed<F> scalar, on the raw value (|k| <= 30): exact for k >= 0 unless it
/// saturates, rounded to nearest even for k < 0.
template <typename S>
S scale_pow2(S x, int k) noexcept {
  const std::int64_t r = x.raw();
  const std::int64_t v = k >= 0 ? r * (std::int64_t{1} << k) : (k == 0 ? r : fixed::round_shift(r, -k));
  if (v > fixed::kRawMax) return S::max();
  if (v < fixed::kRawMin) return S::lowest();
  return S::from_raw(static_cast<std::int32_t>(v));
}
template <typename S, int R, int C>
Eigen::Matrix<S, R, C> scale_pow2(const Eigen::Matrix<S, R, C>& m, int k) noexcept {
  Eigen::Matrix<S, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) out(r, c) = scale_pow2(m(r, c), k);
  return out;
}

template <typename S, int R>
S max_abs_of(const Eigen::Matrix<S, R, 1>& v) noexcept {
  S m = S(0);
  for (int i = 0; i < R; ++i)
    if (ScalarTraits<S>::abs(v(i)) > m) m = ScalarTraits<S>::abs(v(i));
  return m;
}

/// The k with |v|_inf 2^k in (target / 2, target] (k in [-kmax, kmax]); 0 for v = 0.
template <typename S, int R>
int pow2_exponent(const Eigen::Matrix<S, R, 1>& v, S target, int kmax) noexcept {
  S m = S(0);
  for (int i = 0; i < R; ++i) {
    const S a = ScalarTraits<S>::abs(v(i));
    if (a > m) m = a;
  }
  if (!(m > S(0))) return 0;
  // Halving by scale_pow2 (a shift, rounded to nearest even: the value x / 2 gives).
  const S half_target = scale_pow2(target, -1);
  int k = 0;
  while (k < kmax && !(m > half_target) && m < S(2)) {
    m += m;
    ++k;
  }
  while (k > -kmax && m > target) {
    m = scale_pow2(m, -1);
    --k;
  }
  return k;
}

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

/// Geometric singularity measures of a 6R arm from its spatial Jacobian alone: axis i has
/// direction w_i (top of column i) and foot point p_i = w_i x v_i. With the indices of
/// `g` (see SingularityGeometry):
///   wrist    = |det[w_a, w_b, w_c]| of the three wrist axes
///   elbow    = |w_u . (u x f)| / (|u| |f|), u = (p_e - p_u) and f = (p_45 - p_e) projected
///              perpendicular to the (parallel) upper-arm and elbow axes, p_45 the point of the
///              second wrist axis nearest the first (the wrist centre of a spherical wrist)
///   shoulder = |(w_s x (p_56 - p_s)) . w_u|, p_56 the point of the third wrist axis nearest the
///              second: the distance of that point from the plane of axes 1 and 2 (metres).
/// These are the factors of det J of the RV-6S/RV-6SL/UR5 type arms (for the UR5,
/// det J = s3 s5 a2 a3 (a2 c2 + a3 c23 + d5 s234)). kinds is filled from `m`; sigma is left.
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

namespace detail {

/// Powers of two of solve_increment_bounded, applied as shifts of the raw value (scale_pow2):
/// written as S(64) they saturated at 8 - 2^-28 in Q28 (issue 16), so the scale was divided
/// by about 8 and the thresholds were about 8 LSB instead of the documented values. The two
/// scales are tuned (tests/unit/kinematics_fixed.cpp): a first scale of pivot / 64 leaves the
/// iterates of a regular configuration at ~1/64 and the estimate coarser (RV-6S sigma_min above
/// double by 8.4e-5 against 1.5e-6 with / 8), retries by 2^-8 leave too few bits in the
/// right-hand side near a singularity (UR5: 20.9 sigma_0 off the eigenvalue); / 8 for both,
/// as the suites were measured with. The thresholds are the documented ones now.
inline constexpr int kSigmaScaleShift = 3;   ///< inverse iteration's first scale: smallest pivot / 8 (see above)
inline constexpr int kSigmaRetryShift = 3;   ///< a retry while z could saturate: 2^-3 smaller (see above)
inline constexpr int kRegulariseShift = 6;   ///< no factorisation: 64 LSB trace(A') on the diagonal
inline constexpr int kPinvShift = 12;        ///< pseudo-inverse refused below sigma'^2 = 4096 LSB trace(A')

/// solve_increment for bounded (fixed-point) scalars, Q28 range +-8. The same mathematics as
/// the float / double path, reordered so that no intermediate leaves the range:
/// - Js' = c Js with c = 1/2 and A' = Js' W^-1 Js'^T = c^2 A: the diagonal of A is a sum of N
///   terms w_i^-1 |row entry|^2 (<= N w^-1 for the rotation rows, <= N w^-1 |o_i / L|^2 for the
///   translation rows, o_i the joint screw points), up to ~10 for N = 7 with unit weights and
///   L = 1 m; c^2 = 1/4 brings that bound to <= 2.5 (measured over 1e5 random configurations
///   within limits of each shipped robot: max diagonal of A' = 0.75 RV-6S/RV-6SL, 1.0 UR5 and
///   Panda, so <= 2.0 with the smallest accepted weights 1/2).
///   Every entry and every Schur complement of A' is bounded by its largest diagonal, which
///   is checked: >= 6 gives OutOfRange (choose a larger L, weights >= 1/2, keep the base frame
///   near the robot). Weights below 1/2 are refused (BadArgument).
/// - the LDL^T is pivoted (Ldlt6Pivoted) and divides by the pivots instead of multiplying by
///   their reciprocals, so |l_ij| <= 1.
/// - right-hand sides are scaled by a power of two 2^k so |b|_inf ~ mu / 4, mu = the estimate
///   of lambda_min(A' + lambda'^2 I): then |(A' + lambda'^2 I)^-1 b| stays ~<= 1, however small
///   or large the requested increment; the solution is scaled back by 2^-k at the end.
/// - inverse iteration multiplies by the smallest pivot before each solve (lambda_min <= every
///   pivot) and normalises by the largest entry before the 2-norm.
/// - the pseudo-inverse refusal threshold is in LSBs: sigma'^2 > 4096 LSB trace(A').
/// Results are the same as the double path up to rounding (tests/unit/kinematics_fixed.cpp).
template <typename S, int N>
InverseResult<S, N> solve_increment_bounded(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx,
                                            const InverseConfig<S, N>& cfg,
                                            const JointVector<S, N>* null_space) noexcept {
  using T = ScalarTraits<S>;
  InverseResult<S, N> out{JointVector<S, N>::Zero(), S(0), SingularityReport<S>{}, KinError::None};
  const KinError bad = cfg.validate();
  if (bad != KinError::None) {
    out.error = bad;
    return out;
  }
  constexpr S c = lit<S>(0.5);
  constexpr S a_limit = lit<S>(6.0);
  for (int i = 0; i < N; ++i)
    if (cfg.weights(i) < c) {
      out.error = KinError::BadArgument;
      return out;
    }
  const S inv_l = S(1) / cfg.length_scale;
  Jacobian<S, N> js = j;
  js.template bottomRows<3>() *= inv_l;
  js *= c;
  JointVector<S, N> w_inv;
  for (int i = 0; i < N; ++i) w_inv(i) = S(1) / cfg.weights(i);
  const Mat6<S> a = weighted_gram<S, N>(js, w_inv);
  for (int r = 0; r < 6; ++r)
    if (!(a(r, r) < a_limit)) {
      out.error = KinError::OutOfRange;
      return out;
    }
  // e' = c e (dq = W^-1 Js'^T (A' + lambda'^2 I)^-1 c e equals the unscaled formula).
  Twist<S> e = dx.twist;
  e.template tail<3>() *= inv_l;
  const S trace = a.trace();
  SingularityReport<S> rep = singularity_geometry<S, N>(j, cfg.geometry, cfg.margins);
  Ldlt6Pivoted<S> f;
  S sigma = S(0);  // of Js (unscaled): 2 sigma'
  S sigma2s = S(0);  // sigma'^2 (scaled)
  Mat6<S> ar = a;
  const bool factored = f.factor(a);
  bool usable = false;  // factored and lambda_min resolved: the undamped factors may be used
  if (factored) {
    S manip = S(1);  // sqrt(det A) = prod sqrt(d_k) / c
    for (int k = 0; k < 6; ++k) manip *= T::sqrt(f.d(k)) * S(2);  // / c, c = 1/2 (the same value)
    rep.manipulability = manip;
    // Inverse iteration on unit vectors y with the right-hand side s y scaled so the solution
    // z = A'^-1 s y stays ~1 (the substitutions have room up to 8): s = smallest pivot / 8
    // first (lambda_min <= every pivot), repeated 2^-3 smaller while z could have saturated,
    // then s / |z|_inf. The estimate is the inverse Rayleigh quotient lambda ~ s / <y, z>
    // (>= lambda_min like the Rayleigh quotient, but its error is weighted by lambda_min /
    // lambda_i instead of lambda_i / lambda_min: the Q28 rounding of the iterates, ~LSB / s,
    // does not reach it).
    Twist<S> y;
    y << S(1), lit<S>(0.9), lit<S>(0.8), lit<S>(0.7), lit<S>(0.6), lit<S>(0.5);
    y /= T::sqrt(fused_dot<S>(y, y));
    S scale = scale_pow2(f.min_pivot(), -kSigmaScaleShift);
    bool iteration_ok = true;
    S lambda_est = S(0);
    for (int it = 0; it < cfg.sigma_iterations; ++it) {
      Twist<S> z = f.solve(Twist<S>(scale * y));
      S m = max_abs_of<S, 6>(z);
      for (int retry = 0; retry < 3 && !(m < S(2)); ++retry) {
        scale = scale_pow2(scale, -kSigmaRetryShift);
        z = f.solve(Twist<S>(scale * y));
        m = max_abs_of<S, 6>(z);
      }
      const S yz = fused_dot<S>(y, z);
      if (!(m > S(0)) || !(m < S(2)) || !(yz > S(0))) {  // lambda_min below the resolution of A'
        iteration_ok = false;
        break;
      }
      lambda_est = scale / yz;
      // Normalised by reciprocals where they fit (m >= 1/4: 1 / m <= 4; 1 / |y| <= 1 since
      // |y|_inf = 1): 2 divisions instead of 12, entries within ~1 LSB of z / m / |z / m|.
      if (m >= lit<S>(0.25)) y = z * (S(1) / m);
      else y = z / m;
      y *= S(1) / T::sqrt(fused_dot<S>(y, y));
      const S next = scale / m;
      scale = next < S(1) ? next : S(1);
    }
    // Both the Rayleigh quotient of A' (as the float / double path) and the inverse one are
    // upper bounds of lambda_min: the smaller is kept. Far from singularities the Rayleigh
    // quotient is the better one, near them (lambda_min of a few thousand LSB, where the
    // rounding of the iterates enters the Rayleigh quotient times lambda_max) the inverse.
    const S rq = fused_dot<S>(y, fused_mat6_vec<S>(a, y));
    sigma2s = S(0);
    if (iteration_ok) sigma2s = rq > S(0) && rq < lambda_est ? rq : lambda_est;
    sigma = T::sqrt(sigma2s) * S(2);  // / c (the same value)
    usable = iteration_ok;
  } else {
    const S delta = scale_pow2(T::epsilon(), kRegulariseShift) * (trace > S(1) ? trace : S(1));
    for (int k = 0; k < 6; ++k) ar(k, k) += delta;
  }
  rep.sigma_min = sigma;
  if (sigma < cfg.margins.sigma && !rep.any()) rep.kinds |= kSingularityRankLoss;
  out.singularity = rep;

  if (cfg.method == InverseMethod::Transpose) {
    // dq = alpha g; alpha' = <e', je'> / |je'|^2 is ~1 / (an eigenvalue of A'), up to 1 / mu:
    // it is formed as (num / (den 2^m)) 2^m so that the quotient stays below 4.
    const int k = pow2_exponent<S, 6>(e, lit<S>(0.125), 28);
    const Twist<S> en = scale_pow2(e, k);
    const JointVector<S, N> g = w_inv.cwiseProduct(Jacobian<S, N>(js).transpose() * en);
    Twist<S> je = js * g;
    if (!(max_abs_of<S, 6>(je) > S(0))) {
      out.error = KinError::Singular;
      return out;
    }
    const int p = pow2_exponent<S, 6>(je, lit<S>(0.5), 28);  // |je 2^p| in (1/4, 1/2]
    je = scale_pow2(je, p);
    const S den = je.squaredNorm();
    const S num = en.dot(je);  // alpha = 2^p num / den
    int m = 0;
    S d2 = den;
    while (m < 24 && !(T::abs(num) < S(4) * d2) && d2 < S(2)) {
      d2 += d2;
      ++m;
    }
    if (!(T::abs(num) < S(4) * d2)) {
      out.error = KinError::OutOfRange;
      return out;
    }
    const S alpha = num / d2;
    out.dq = scale_pow2(JointVector<S, N>(alpha * g), p + m - k - 1);  // 2^(p+m) c 2^-k, c = 1/2
    return out;
  }
  S lambda2 = S(0);  // unscaled lambda^2
  if (cfg.method == InverseMethod::DampedLeastSquares && sigma < cfg.sigma_0) {
    const S r = sigma / cfg.sigma_0;
    const S s1 = S(1) - r * r;
    lambda2 = cfg.lambda_max * cfg.lambda_max * s1 * s1;
  }
  if (cfg.method == InverseMethod::PseudoInverse &&
      (!usable || !(sigma2s > scale_pow2(T::epsilon(), kPinvShift) * (trace > S(0) ? trace : S(0))))) {
    out.error = KinError::Singular;
    return out;
  }
  const S lambda2s = c * c * lambda2;
  S mu = sigma2s + lambda2s;  // ~ lambda_min(A' + lambda'^2 I)
  if (lambda2 > S(0) || !usable) {
    Mat6<S> ad = ar;
    for (int k = 0; k < 6; ++k) ad(k, k) += lambda2s;
    if (!f.factor(ad)) {
      out.error = KinError::Singular;
      return out;
    }
    if (!usable && !(lambda2s > S(0))) mu = scale_pow2(f.min_pivot(), -kSigmaScaleShift);
  }
  if (!(mu > S(0))) mu = T::epsilon();
  out.lambda = T::sqrt(lambda2);
  const S target = scale_pow2(mu, -2);
  // b is the right-hand side times 2^-pre (pre = 1: c e formed by the same shift, so a small
  // e keeps its bits).
  auto solve_scaled = [&](const Twist<S>& b, int pre, JointVector<S, N>& x) {
    // First pass: |rhs| ~ mu / 4, safe for the worst direction; second pass: the rhs scaled up
    // (|y| ~ 1/2, |rhs| <= 1/4) so a solution that is not along the weakest direction keeps
    // its bits too (the first pass would lose up to a factor cond(A')).
    int k = pow2_exponent<S, 6>(b, target + target, 28);  // (b 2^-pre) 2^k ~ target
    Twist<S> y = f.solve(scale_pow2(b, k - pre));
    S ym = max_abs_of<S, 6>(y);
    for (int retry = 0; retry < 2 && !(ym < S(4)); ++retry) {  // mu overestimated: 2^-8 smaller
      k -= 8;
      y = f.solve(scale_pow2(b, k - pre));
      ym = max_abs_of<S, 6>(y);
    }
    if (!(ym < S(4))) return false;
    if (ym > S(0)) {
      int up = 0;
      S yy = ym;
      S bb = max_abs_of<S, 6>(scale_pow2(b, k - pre));
      while (up < 24 && yy < lit<S>(0.25) && bb < lit<S>(0.125)) {
        yy += yy;
        bb += bb;
        ++up;
      }
      if (up > 0) {
        k += up;
        y = f.solve(scale_pow2(b, k - pre));
      }
    }
    for (int i = 0; i < 6; ++i)
      if (!(T::abs(y(i)) < lit<S>(7.5))) return false;
    for (int i = 0; i < N; ++i) x(i) = w_inv(i) * fused_dot<S>(js.col(i), y);
    for (int i = 0; i < N; ++i)
      if (!(T::abs(x(i)) < lit<S>(7.5))) return false;
    x = scale_pow2(x, -k);
    return true;
  };
  JointVector<S, N> dq;
  if (!solve_scaled(e, 1, dq)) {
    out.error = KinError::OutOfRange;
    return out;
  }
  if (null_space != nullptr) {
    const Twist<S> jz = js * *null_space;
    JointVector<S, N> pz;
    if (!solve_scaled(jz, 0, pz)) {
      out.error = KinError::OutOfRange;
      return out;
    }
    dq += *null_space - pz;
  }
  out.dq = dq;
  return out;
}

}  // namespace detail

/// Joint increment for the spatial increment dx at the configuration whose spatial Jacobian is
/// j (see the file comment). `null_space` (N > 6 only, may be null) is a desired joint increment
/// projected onto the null space. Errors: NonFinite (j, dx or null_space), BadArgument (cfg),
/// Singular (pseudo-inverse or transpose with no usable direction); dq = 0 then, never NaN.
template <typename S, int N>
InverseResult<S, N> solve_increment(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx,
                                    const InverseConfig<S, N>& cfg,
                                    const JointVector<S, N>* null_space = nullptr) noexcept {
  static_assert(N >= 6, "solve_increment needs at least 6 joints");
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::solve_increment_bounded<S, N>(j, dx, cfg, null_space);
  } else {
  using T = ScalarTraits<S>;
  InverseResult<S, N> out{JointVector<S, N>::Zero(), S(0), SingularityReport<S>{}, KinError::None};
  const KinError bad = cfg.validate();
  if (bad != KinError::None) {
    out.error = bad;
    return out;
  }
  if (!detail::all_finite(j) || !detail::all_finite(dx.twist) || (null_space != nullptr && !detail::all_finite(*null_space))) {
    out.error = KinError::NonFinite;
    return out;
  }
  const S inv_l = S(1) / cfg.length_scale;
  Jacobian<S, N> js = j;
  js.template bottomRows<3>() *= inv_l;
  Twist<S> e = dx.twist;
  e.template tail<3>() *= inv_l;
  JointVector<S, N> w_inv;
  for (int i = 0; i < N; ++i) w_inv(i) = S(1) / cfg.weights(i);
  const Mat6<S> a = detail::weighted_gram<S, N>(js, w_inv);
  const S trace = a.trace();
  detail::Ldlt6<S> f;
  SingularityReport<S> rep = singularity_geometry<S, N>(j, cfg.geometry, cfg.margins);
  S sigma = S(0);
  // A is factored as it is; only if that fails (rank lost to rounding) an eps-sized
  // regularisation keeps the damped factorisation below defined.
  Mat6<S> ar = a;
  const bool factored = f.factor(a);
  if (factored) {
    S det = S(1);
    for (int k = 0; k < 6; ++k) det *= f.d(k);
    rep.manipulability = T::sqrt(det);
    Twist<S> y;
    y << S(1), detail::lit<S>(0.9), detail::lit<S>(0.8), detail::lit<S>(0.7),
        detail::lit<S>(0.6), detail::lit<S>(0.5);
    for (int it = 0; it < cfg.sigma_iterations; ++it) {
      y = f.solve(y);
      y /= T::sqrt(y.squaredNorm());
    }
    const S rq = y.dot(Twist<S>(a * y));  // Rayleigh quotient of A, |y| = 1
    sigma = rq > S(0) ? T::sqrt(rq) : S(0);
  } else {
    const S delta = S(16) * T::epsilon() * (trace > S(0) ? trace : S(1));
    for (int k = 0; k < 6; ++k) ar(k, k) += delta;
  }
  rep.sigma_min = sigma;
  if (sigma < cfg.margins.sigma && !rep.any()) rep.kinds |= kSingularityRankLoss;
  out.singularity = rep;

  if (cfg.method == InverseMethod::Transpose) {
    JointVector<S, N> g = w_inv.cwiseProduct(Jacobian<S, N>(js).transpose() * e);
    const Twist<S> je = js * g;
    const S den = je.squaredNorm();
    if (!(den > S(0))) {
      out.error = KinError::Singular;
      return out;
    }
    out.dq = (e.dot(je) / den) * g;
    return out;
  }
  S lambda2 = S(0);
  if (cfg.method == InverseMethod::DampedLeastSquares && sigma < cfg.sigma_0) {
    const S r = sigma / cfg.sigma_0;
    const S s = S(1) - r * r;
    lambda2 = cfg.lambda_max * cfg.lambda_max * s * s;
  }
  if (cfg.method == InverseMethod::PseudoInverse &&
      (!factored || !(sigma > T::sqrt_epsilon() * T::sqrt(trace > S(0) ? trace : S(0))))) {
    out.error = KinError::Singular;
    return out;
  }
  if (lambda2 > S(0) || !factored) {
    Mat6<S> ad = ar;
    for (int k = 0; k < 6; ++k) ad(k, k) += lambda2;
    if (!f.factor(ad)) {  // only when J is zero and lambda_max = 0
      out.error = KinError::Singular;
      return out;
    }
  }
  out.lambda = T::sqrt(lambda2);
  const Twist<S> y = f.solve(e);
  JointVector<S, N> dq;
  for (int i = 0; i < N; ++i) dq(i) = w_inv(i) * js.col(i).dot(y);
  if (null_space != nullptr) {
    const Twist<S> jz = js * *null_space;
    const Twist<S> yz = f.solve(jz);
    for (int i = 0; i < N; ++i) dq(i) += (*null_space)(i) - w_inv(i) * js.col(i).dot(yz);
  }
  out.dq = dq;
  return out;
  }
}

/// Null-space increment for joint-limit avoidance: z = -k dt grad H with
/// H = sum ((q_i - mid_i) / range_i)^2, so z_i = -2 k dt (q_i - mid_i) / range_i^2.
template <typename S, int N>
JointVector<S, N> joint_limit_avoidance(const JointVector<S, N>& q, const JointLimits<S, N>& lim, S gain_dt) noexcept {
  JointVector<S, N> z;
  for (int i = 0; i < N; ++i) {
    if constexpr (ScalarTraits<S>::bounded) {
      // range = 4 pi does not fit Q28: with h = range / 2, z_i = -(k dt / 2) ((q - mid) / h) / h.
      constexpr S half = detail::lit<S>(0.5);
      const S mid = half * lim.lower(i) + half * lim.upper(i);
      const S h = half * lim.upper(i) - half * lim.lower(i);
      z(i) = -(half * gain_dt) * ((q(i) - mid) / h) / h;
    } else {
      const S mid = S(0.5) * (lim.lower(i) + lim.upper(i));
      const S range = lim.upper(i) - lim.lower(i);
      z(i) = -S(2) * gain_dt * (q(i) - mid) / (range * range);
    }
  }
  return z;
}

}  // namespace lieact
