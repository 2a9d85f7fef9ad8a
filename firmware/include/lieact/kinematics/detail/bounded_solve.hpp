#pragma once
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/detail/ldlt.hpp>
#include <lieact/scalar/fixed.hpp>

/// The bounded (fixed-point, Q28) forms of lieact/kinematics/inverse.hpp: solve_increment and
/// joint_limit_avoidance reach these through one dispatch at their top.

namespace lieact::detail {

/// x 2^k for a Fixed<F> scalar, on the raw value (|k| <= 30): exact for k >= 0 unless it
/// saturates, rounded to nearest even for k < 0 (a constant halving is scaled_pow2<N>,
/// scalar/literal.hpp). Saturation is silent (no flag): solve_increment_bounded chooses its
/// exponents by pow2_exponent so that the scaled right-hand sides stay below 1 and the
/// scaled solutions below 7.5 before the last x 2^-k; only that last scale, for a request
/// far above the damped system's smallest eigenvalue (k < 0), can saturate a joint increment
/// (to +-8 rad, which the joint-limit rescale of the caller then bounds).
template <typename S>
S scale_pow2(S x, int k) noexcept {
  const std::int64_t r = x.raw();
  // k < 0: a rounded halving cannot leave the format (no range check needed)
  if (k < 0) return S::from_raw(static_cast<std::int32_t>(fixed::round_shift(r, -k)));
  const std::int64_t v = r * (std::int64_t{1} << k);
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

/// y^T (a y) with each entry of a y one fused sum. Fixed<F> with every |y_i| <= 2 (|raw| <=
/// 2^29; y is a unit vector here): each entry's exact sum of 6 products of |raw| < 2^31 x
/// 2^29 stays below 6 2^60, so it is the range-promised dot kernel (fixed::dot_promised,
/// multiply-accumulate, rounded once): the values of fused_mat6_vec.
template <typename S>
S rayleigh_bounded(const Mat6<S>& a, const Twist<S>& y) noexcept {
  if constexpr (kRawFixed<S>) {
    constexpr std::int32_t lim = std::int32_t{1} << 29;
    bool small = true;
    for (int i = 0; i < 6; ++i) small = small && y(i).raw() <= lim && y(i).raw() >= -lim;
    if (small) {
      Twist<S> ay;
      std::uint8_t fl = 0;
      for (int r = 0; r < 6; ++r)
        ay(r) = S::from_raw(fixed::dot_promised<S::kFracBits, 6>(
            0, 6, [&](int c) { return a(r, c).raw(); }, [&](int c) { return y(c).raw(); }, fl));
      return fused_dot<S>(y, ay);
    }
  }
  return fused_dot<S>(y, fused_mat6_vec<S>(a, y));
}

/// a . b of two vectors of at most 8 entries by the range-promised dot kernel (Fixed<F>
/// only; the caller promises sum |a_k b_k| <= 2^63 - 2^F): fused_dot's value (the same exact
/// sum, one rounding) by multiply-accumulate.
/// Whether solve_increment_bounded takes it (images built for size keep fused_dot: flash).
#if defined(LIEACT_SIZE_OVER_SPEED)
inline constexpr bool kSolveDotsPromised = false;
#else
inline constexpr bool kSolveDotsPromised = true;
#endif
template <typename S, typename A, typename B>
S dot_promised_of(const A& a, const B& b) noexcept {
  constexpr int n = static_cast<int>(A::SizeAtCompileTime);
  std::uint8_t fl = 0;
  return S::from_raw(fixed::dot_promised<S::kFracBits, n>(
      0, n, [&](int k) { return a(k).raw(); }, [&](int k) { return b(k).raw(); }, fl));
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
/// Powers of two of solve_increment_bounded, applied as shifts of the raw value (scale_pow2):
/// written as S(64) they saturated at 8 - 2^-28 in Q28 (issue 16), so the scale was divided
/// by about 8 and the thresholds were about 8 LSB instead of the documented values. The two
/// scales are tuned (tests/unit/kinematics/kinematics_fixed.cpp): a first scale of pivot / 64 leaves the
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
/// Results are the same as the double path up to rounding (tests/unit/kinematics/kinematics_fixed.cpp).
template <typename S, int N>
InverseResult<S, N> solve_increment_bounded(const Jacobian<S, N>& j, const SpatialIncrement<S>& dx,
                                            const InverseConfig<S, N>& cfg,
                                            const JointVector<S, N>* null_space,
                                            SigmaWarmStart<S>* warm, SolveNeeds needs) noexcept {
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
  // L = 1 and unit weights (the shipped configurations) skip their divisions and products:
  // x 1 and 1 / 1 are exact, so the values are the same; c = 1/2 is a rounded shift, the
  // value of the product by 0.5 (both round x / 2 to nearest even).
  const bool unit_l = cfg.length_scale == S(1);
  const S inv_l = unit_l ? S(1) : S(1) / cfg.length_scale;
  Jacobian<S, N> js;
  for (int i = 0; i < N; ++i)
    for (int r = 0; r < 6; ++r) js(r, i) = scaled_pow2<1>(r < 3 || unit_l ? j(r, i) : S(j(r, i) * inv_l));
  JointVector<S, N> w_inv;
  bool unit_w = true;
  for (int i = 0; i < N; ++i) {
    w_inv(i) = cfg.weights(i) == S(1) ? S(1) : S(1) / cfg.weights(i);
    unit_w = unit_w && w_inv(i) == S(1);
  }
  const Mat6<S> a = weighted_gram<S, N>(js, w_inv, /*js_below_4=*/true);  // js = J / 2: |raw| <= 2^30
  for (int r = 0; r < 6; ++r)
    if (!(a(r, r) < a_limit)) {
      out.error = KinError::OutOfRange;
      return out;
    }
  // e' = c e (dq = W^-1 Js'^T (A' + lambda'^2 I)^-1 c e equals the unscaled formula).
  Twist<S> e = dx.twist;
  if (!unit_l) e.template tail<3>() *= inv_l;
  const S trace = a.trace();
  SingularityReport<S> rep = singularity_geometry<S, N>(j, cfg.geometry, cfg.margins);
  Ldlt6Pivoted<S> f;
  S sigma = S(0);  // of Js (unscaled): 2 sigma'
  S sigma2s = S(0);  // sigma'^2 (scaled)
  Mat6<S> ar;                // A' regularised (formed only when the factorisation fails)
  const Mat6<S>* base = &a;  // A' or ar: what a damped factorisation adds lambda'^2 to
  const bool factored = f.factor(a);
  bool usable = false;  // factored and lambda_min resolved: the undamped factors may be used
  if (factored) {
    if (needs.manipulability) {
      S manip = S(1);  // sqrt(det A) = prod sqrt(d_k) / c
      for (int k = 0; k < 6; ++k) manip *= T::sqrt(f.d(k)) * S(2);  // / c, c = 1/2 (the same value)
      rep.manipulability = manip;
    }
    // Inverse iteration on unit vectors y with the right-hand side s y scaled so the solution
    // z = A'^-1 s y stays ~1 (the substitutions have room up to 8): s = smallest pivot / 8
    // first (lambda_min <= every pivot), repeated 2^-3 smaller while z could have saturated,
    // then s / |z|_inf. The estimate is the inverse Rayleigh quotient lambda ~ s / <y, z>
    // (>= lambda_min like the Rayleigh quotient, but its error is weighted by lambda_min /
    // lambda_i instead of lambda_i / lambda_min: the Q28 rounding of the iterates, ~LSB / s,
    // does not reach it).
    // Warm (SigmaWarmStart): last call's iterate, sigma_warm_iterations from there.
    const bool warm_start = warm != nullptr && warm->valid;
    // y . y of the iteration's vectors: |y_i| <= 1 + 2^-27 (the start's constants; z (1 / m)
    // or z / m with m = |z|_inf; the unit vectors scaled by 1 / |y| <= 1), so each product is
    // below 2^57 and Fixed<F> takes the range-promised kernel (fused_dot's value).
    const auto unit_dot = [](const Twist<S>& u, const Twist<S>& v) {
      if constexpr (kRawFixed<S> && kSolveDotsPromised) return dot_promised_of<S>(u, v);
      else return fused_dot<S>(u, v);
    };
    Twist<S> y;
    if (warm_start) {
      y = warm->y;
    } else {
      y << S(1), lit<S>(0.9), lit<S>(0.8), lit<S>(0.7), lit<S>(0.6), lit<S>(0.5);
      y /= T::sqrt(unit_dot(y, y));
    }
    S scale = scale_pow2(f.min_pivot(), -kSigmaScaleShift);
    bool iteration_ok = true;
    S lambda_est = S(0);
    const int iterations = warm_start ? cfg.sigma_warm_iterations : cfg.sigma_iterations;
    for (int it = 0; it < iterations; ++it) {
      Twist<S> z = f.solve(Twist<S>(scale * y));
      S m = max_abs_of<S, 6>(z);
      for (int retry = 0; retry < 3 && !(m < S(2)); ++retry) {
        scale = scale_pow2(scale, -kSigmaRetryShift);
        z = f.solve(Twist<S>(scale * y));
        m = max_abs_of<S, 6>(z);
      }
      // m < 2: |z_i raw| < 2^29, so each |y_i z_i| <= 2^60 and the six stay below 2^63 - 2^F
      // (the range-promised kernel, Fixed<F>: fused_dot's value); otherwise the iteration
      // stops below whatever y . z is.
      S yz = S(0);
      if constexpr (kRawFixed<S> && kSolveDotsPromised) {
        if (m < S(2)) yz = dot_promised_of<S>(y, z);
      } else {
        yz = fused_dot<S>(y, z);
      }
      if (!(m > S(0)) || !(m < S(2)) || !(yz > S(0))) {  // lambda_min below the resolution of A'
        iteration_ok = false;
        break;
      }
      lambda_est = scale / yz;
      // Normalised by reciprocals where they fit (m >= 1/4: 1 / m <= 4; 1 / |y| <= 1 since
      // |y|_inf = 1): 2 divisions instead of 12, entries within ~1 LSB of z / m / |z / m|.
      // Fixed<F>, m < 1/4: z is shifted by 2^p (exact on the raw values: |z_i| <= m, and m 2^p
      // lands in [1/4, 1/2)) and normalised at once, z' / |z'| with |z'|^2 in [1/16, 3/2]
      // (one root and one division instead of seven divisions; each entry within ~1 LSB of
      // z / |z|, as the other branch).
      if (m >= lit<S>(0.25)) {
        y = z * (S(1) / m);
        y *= S(1) / T::sqrt(unit_dot(y, y));
      } else if constexpr (kRawFixed<S>) {
        const auto mr = static_cast<std::uint32_t>(m.raw());  // > 0
        const int p = __builtin_clz(mr) - (31 - (S::kFracBits - 2));  // m 2^p in [2^(F-2), 2^(F-1))
        Twist<S> zs;
        for (int i = 0; i < 6; ++i) zs(i) = S::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(z(i).raw()) << p));
        y = zs * (S(1) / T::sqrt(unit_dot(zs, zs)));
      } else {
        y = z / m;
        y *= S(1) / T::sqrt(unit_dot(y, y));
      }
      const S next = scale / m;
      scale = next < S(1) ? next : S(1);
    }
    // Both the Rayleigh quotient of A' (as the float / double path) and the inverse one are
    // upper bounds of lambda_min: the smaller is kept. Far from singularities the Rayleigh
    // quotient is the better one, near them (lambda_min of a few thousand LSB, where the
    // rounding of the iterates enters the Rayleigh quotient times lambda_max) the inverse.
    const S rq = rayleigh_bounded<S>(a, y);
    sigma2s = S(0);
    if (iteration_ok) sigma2s = rq > S(0) && rq < lambda_est ? rq : lambda_est;
    sigma = T::sqrt(sigma2s) * S(2);  // / c (the same value)
    usable = iteration_ok;
    if (warm != nullptr) {
      warm->valid = iteration_ok;
      if (iteration_ok) warm->y = y;
    }
  } else {
    if (warm != nullptr) warm->valid = false;
    const S delta = scale_pow2(T::epsilon(), kRegulariseShift) * (trace > S(1) ? trace : S(1));
    ar = a;
    for (int k = 0; k < 6; ++k) ar(k, k) += delta;
    base = &ar;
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
    Mat6<S> ad = *base;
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
  // hint (may be null): the exponent of the last call to try first (SigmaWarmStart::rhs_k).
  auto solve_scaled = [&](const Twist<S>& b, int pre, JointVector<S, N>& x, SigmaWarmStart<S>* hint) {
    // First pass: |rhs| ~ mu / 4, safe for the worst direction; second pass: the rhs scaled up
    // (|y| ~ 1/2, |rhs| <= 1/4) so a solution that is not along the weakest direction keeps
    // its bits too (the first pass would lose up to a factor cond(A')).
    int k = pow2_exponent<S, 6>(b, target + target, 28);  // (b 2^-pre) 2^k ~ target
    Twist<S> y;
    bool have_y = false;
    if (hint != nullptr && hint->rhs_valid && hint->rhs_k > k && hint->rhs_k - k <= 24) {
      // Above the first pass's k the doublings below stop at the first k with |y| >= 1/4 or
      // |b 2^k| >= 1/8, so |y| < 1/2 and |b 2^k| < 1/4 there: the hinted k is kept where that
      // holds with a margin of 1/64 (1/128 for b) on both sides of the window, against the
      // doublings' rounding. (A hint equal to the first pass's k is that pass: not tried.)
      const int kh = hint->rhs_k;
      const Twist<S> bh = scale_pow2(b, kh - pre);
      const Twist<S> yh = f.solve(bh);
      const S ym = max_abs_of<S, 6>(yh);
      const S bb = max_abs_of<S, 6>(bh);
      constexpr S lo = lit<S>(0.25 + 1.0 / 64), hi = lit<S>(0.5 - 1.0 / 64);
      constexpr S b_lo = lit<S>(0.125 + 1.0 / 128), b_hi = lit<S>(0.25 - 1.0 / 128);
      if (ym < hi && bb < b_hi && (ym >= lo || (bb >= b_lo && ym > S(0) && ym < lit<S>(0.25) - lit<S>(1.0 / 64)))) {
        k = kh;
        y = yh;
        have_y = true;
      }
    }
    if (!have_y) {
      Twist<S> bk = scale_pow2(b, k - pre);  // the right-hand side at k (formed once per k)
      y = f.solve(bk);
      S ym = max_abs_of<S, 6>(y);
      for (int retry = 0; retry < 2 && !(ym < S(4)); ++retry) {  // mu overestimated: 2^-8 smaller
        k -= 8;
        bk = scale_pow2(b, k - pre);
        y = f.solve(bk);
        ym = max_abs_of<S, 6>(y);
      }
      if (!(ym < S(4))) return false;
      if (ym > S(0)) {
        int up = 0;
        S yy = ym;
        S bb = max_abs_of<S, 6>(bk);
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
    }
    if (hint != nullptr) {
      hint->rhs_k = k;
      hint->rhs_valid = true;
    }
    for (int i = 0; i < 6; ++i)
      if (!(T::abs(y(i)) < lit<S>(7.5))) return false;
    // Fixed<F> with |y_i| <= 2: js = J / 2 has |raw| <= 2^30, each product is below 2^59 and
    // the six below 2^62: the range-promised kernel (fused_dot's value).
    bool y_below_2 = false;
    if constexpr (kRawFixed<S> && kSolveDotsPromised) y_below_2 = !(max_abs_of<S, 6>(y) > lit<S>(2.0));
    for (int i = 0; i < N; ++i) {
      if constexpr (kRawFixed<S> && kSolveDotsPromised) x(i) = y_below_2 ? dot_promised_of<S>(js.col(i), y) : fused_dot<S>(js.col(i), y);
      else x(i) = fused_dot<S>(js.col(i), y);
      if (!unit_w) x(i) *= w_inv(i);
    }
    for (int i = 0; i < N; ++i)
      if (!(T::abs(x(i)) < lit<S>(7.5))) return false;
    x = scale_pow2(x, -k);
    return true;
  };
  JointVector<S, N> dq;
  if (!solve_scaled(e, 1, dq, warm)) {
    if (warm != nullptr) warm->rhs_valid = false;
    out.error = KinError::OutOfRange;
    return out;
  }
  if (null_space != nullptr) {
    const Twist<S> jz = js * *null_space;
    JointVector<S, N> pz;
    if (!solve_scaled(jz, 0, pz, nullptr)) {
      out.error = KinError::OutOfRange;
      return out;
    }
    dq += *null_space - pz;
  }
  out.dq = dq;
  return out;
}


/// joint_limit_avoidance for bounded scalars: range = 4 pi does not fit Q28, so with
/// h = range / 2, z_i = -(k dt / 2) ((q - mid) / h) / h.
template <typename S, int N>
JointVector<S, N> joint_limit_avoidance_bounded(const JointVector<S, N>& q, const JointLimits<S, N>& lim,
                                                S gain_dt) noexcept {
  JointVector<S, N> z;
  for (int i = 0; i < N; ++i) {
    constexpr S half = detail::lit<S>(0.5);
    const S mid = half * lim.lower(i) + half * lim.upper(i);
    const S h = half * lim.upper(i) - half * lim.lower(i);
    z(i) = -(half * gain_dt) * ((q(i) - mid) / h) / h;
  }
  return z;
}

}  // namespace lieact::detail
