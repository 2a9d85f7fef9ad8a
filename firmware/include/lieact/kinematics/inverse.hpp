#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/literal.hpp>

#include <lieact/kinematics/error.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/types.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/kinematics/detail/ldlt.hpp>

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
  /// Inverse iterations when the call is given a valid SigmaWarmStart (1..8; bounded
  /// scalars only, see SigmaWarmStart).
  int sigma_warm_iterations = 1;
  SingularityMargins<S> margins{};
  SingularityGeometry geometry{};

  [[nodiscard]] KinError validate() const noexcept {
    if (!ScalarTraits<S>::isfinite(length_scale) || !ScalarTraits<S>::isfinite(sigma_0) ||
        !ScalarTraits<S>::isfinite(lambda_max) || !detail::all_finite(weights))
      return KinError::NonFinite;
    if (!(length_scale > S(0)) || !(sigma_0 > S(0)) || !(lambda_max >= S(0))) return KinError::BadArgument;
    if (sigma_iterations < 1 || sigma_iterations > 8) return KinError::BadArgument;
    if (sigma_warm_iterations < 1 || sigma_warm_iterations > 8) return KinError::BadArgument;
    for (int i = 0; i < N; ++i)
      if (!(weights(i) > S(0))) return KinError::BadArgument;
    return KinError::None;
  }
};

/// The inverse iteration's vector carried from one call to the next (a servo's cycles move
/// the Jacobian a little per period, so last cycle's estimate of the weakest direction is a
/// far better start than a fixed vector). Bounded (fixed-point) scalars: a call given a valid
/// one starts there and runs InverseConfig::sigma_warm_iterations (1 by default) instead of
/// sigma_iterations from the fixed start, and leaves its last iterate (valid = false when the
/// matrix did not factor or the iteration failed: the next call starts cold). The estimate
/// stays an upper bound of sigma_min either way (a Rayleigh quotient). The floating-point
/// path ignores it and starts every call from the fixed vector, as it always did.
///
/// The same object carries the increment solve's power of two (bounded scalars): the solve
/// scales its right-hand side by 2^k so that the solution's largest entry lands in
/// [1/4, 1/2) (solve_increment_bounded's solve_scaled: a first pass at the k of mu / 4, then
/// doublings). A servo's k rarely changes from one cycle to the next, so a call given a valid
/// rhs_k first solves at that k alone and keeps it when the solution is strictly inside the
/// window the doublings stop in (|y| in [1/4 + 1/64, 1/2 - 1/64), or the right-hand side at
/// its own cap, and k not below the first pass's): one substitution instead of two, the same
/// solve of the same scaled system whenever the two procedures choose the same k (the
/// window's margin of 1/64 of the doubling test keeps them apart from its rounding); any
/// other outcome runs the full procedure. rhs_valid = false starts it cold.
template <typename S>
struct SigmaWarmStart {
  Twist<S> y = Twist<S>::Zero();  ///< unit 2-norm when valid
  bool valid = false;
  int rhs_k = 0;           ///< the last increment solve's exponent (bounded scalars)
  bool rhs_valid = false;  ///< rhs_k may be tried
};

/// What a caller of solve_increment reads of the result beyond dq, lambda, the singularity
/// kinds and the measures the look-ahead compares (bounded scalars: a value not asked for is
/// left at its default, SingularityReport's 0; float and double compute everything). The
/// servo reads no manipulability (CartesianServo::step): on fixed point that is six Q28 square
/// roots and six products a cycle it does not pay for.
struct SolveNeeds {
  bool manipulability = true;  ///< SingularityReport::manipulability
};

template <typename S, int N>
struct [[nodiscard]] InverseResult {
  JointVector<S, N> dq;  ///< joint increment (zero on error)
  S lambda;              ///< damping used
  SingularityReport<S> singularity;
  KinError error;

  bool ok() const noexcept { return error == KinError::None; }
};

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
                                          const SingularityMargins<S>& m) noexcept;

namespace detail {
/// solve_increment for bounded (fixed-point) scalars (detail/bounded_solve.hpp).
template <typename S, int N>
InverseResult<S, N> solve_increment_bounded(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx,
                                            const InverseConfig<S, N>& cfg,
                                            const JointVector<S, N>* null_space,
                                            SigmaWarmStart<S>* warm, SolveNeeds needs) noexcept;
/// joint_limit_avoidance for bounded (fixed-point) scalars (detail/bounded_solve.hpp).
template <typename S, int N>
JointVector<S, N> joint_limit_avoidance_bounded(const JointVector<S, N>& q, const JointLimits<S, N>& lim,
                                                S gain_dt) noexcept;
}  // namespace detail

/// Joint increment for the spatial increment dx at the configuration whose spatial Jacobian is
/// j (see the file comment). `null_space` (N > 6 only, may be null) is a desired joint increment
/// projected onto the null space. Errors: NonFinite (j, dx or null_space), BadArgument (cfg),
/// Singular (pseudo-inverse or transpose with no usable direction); dq = 0 then, never NaN.
/// `warm` (may be null): the sigma_min iteration's vector kept between calls (SigmaWarmStart).
/// `needs` (the overload below): what the caller reads (SolveNeeds; bounded scalars skip the rest).
template <typename S, int N>
LIEACT_OWN_FRAME InverseResult<S, N> solve_increment(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx,
                                    const InverseConfig<S, N>& cfg,
                                    const JointVector<S, N>* null_space, SigmaWarmStart<S>* warm,
                                    SolveNeeds needs) noexcept {
  static_assert(N >= 6, "solve_increment needs at least 6 joints");
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::solve_increment_bounded<S, N>(j, dx, cfg, null_space, warm, needs);
  } else {
  (void)warm;
  (void)needs;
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
  // regularisation (delta on the diagonal) keeps the damped factorisation below defined.
  S delta = S(0);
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
    delta = S(16) * T::epsilon() * (trace > S(0) ? trace : S(1));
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
    Mat6<S> ad = a;  // (a + delta I) + lambda2 I, in that order
    if (!factored)
      for (int k = 0; k < 6; ++k) ad(k, k) += delta;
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

/// solve_increment of everything (SolveNeeds{}).
template <typename S, int N>
InverseResult<S, N> solve_increment(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx, const InverseConfig<S, N>& cfg,
                                    const JointVector<S, N>* null_space = nullptr,
                                    SigmaWarmStart<S>* warm = nullptr) noexcept {
  return solve_increment<S, N>(j, dx, cfg, null_space, warm, SolveNeeds{});
}

/// Null-space increment for joint-limit avoidance: z = -k dt grad H with
/// H = sum ((q_i - mid_i) / range_i)^2, so z_i = -2 k dt (q_i - mid_i) / range_i^2.
template <typename S, int N>
JointVector<S, N> joint_limit_avoidance(const JointVector<S, N>& q, const JointLimits<S, N>& lim, S gain_dt) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return detail::joint_limit_avoidance_bounded<S, N>(q, lim, gain_dt);
  } else {
    JointVector<S, N> z;
    for (int i = 0; i < N; ++i) {
      const S mid = S(0.5) * (lim.lower(i) + lim.upper(i));
      const S range = lim.upper(i) - lim.lower(i);
      z(i) = -S(2) * gain_dt * (q(i) - mid) / (range * range);
    }
    return z;
  }
}

}  // namespace lieact

// The bodies declared above: the singularity classification and the bounded (fixed-point) forms.
#include <lieact/kinematics/detail/singularity.hpp>
#include <lieact/kinematics/detail/bounded_solve.hpp>
