#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/error.hpp>
#include <lieact/kinematics/detail/ldlt.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/types.hpp>

#include <array>
#include <cstddef>

/// The bounded (fixed-point, Q28) steps of lieact/kinematics/chain.hpp: the fused rotation
/// about z and link product of the sweep, the angle wrap, and the range check of
/// Chain::forward_checked. chain.hpp reaches each through one dispatch.

namespace lieact::detail {

constexpr std::size_t ix(int i) noexcept { return static_cast<std::size_t>(i); }

/// rotate_z_right for bounded scalars: each entry one fused sum (one rounding; |s|, |c| <= 1
/// so -s is exact).
template <typename S>
void rotate_z_right_bounded(Mat3<S>& r, S s, S c) noexcept {
  using T = ScalarTraits<S>;
  if constexpr (kRawFixed<S>) {
    // |s|, |c| <= 4 (|raw| <= 2^30; sine and cosine are <= 1): each entry's exact sum of two
    // products of 2^31 x 2^30 is below 2^62, the range-promised dot kernel's (the values of
    // sum_products_sat below, without its overflow bookkeeping).
    constexpr std::int32_t lim = std::int32_t{1} << 30;
    if (s.raw() <= lim && s.raw() >= -lim && c.raw() <= lim && c.raw() >= -lim) {
      std::uint8_t fl = 0;
      const std::int32_t cs[2] = {c.raw(), s.raw()};
      const std::int32_t nsc[2] = {c.raw(), -s.raw()};  // |s| <= 2^30: -s exact
      for (int k = 0; k < 3; ++k) {
        const std::int32_t xy[2] = {r(k, 0).raw(), r(k, 1).raw()};
        const std::int32_t yx[2] = {xy[1], xy[0]};
        r(k, 0) = S::from_raw(fixed::dot_promised<S::kFracBits, 2>(
            0, 2, [&](int i) { return cs[i]; }, [&](int i) { return xy[i]; }, fl));
        r(k, 1) = S::from_raw(fixed::dot_promised<S::kFracBits, 2>(
            0, 2, [&](int i) { return nsc[i]; }, [&](int i) { return yx[i]; }, fl));
      }
      return;
    }
  }
  for (int k = 0; k < 3; ++k) {
    const S x = r(k, 0);
    const S y = r(k, 1);
    if constexpr (kRawFixed<S>) {  // the same sums without dot3's zero third product
      std::uint8_t fl = 0;
      r(k, 0) = S::from_raw(fixed::sum_products_sat<S::kFracBits>(fl, std::int64_t{c.raw()} * x.raw(), std::int64_t{s.raw()} * y.raw()));
      r(k, 1) = S::from_raw(fixed::sum_products_sat<S::kFracBits>(fl, std::int64_t{c.raw()} * y.raw(), -(std::int64_t{s.raw()} * x.raw())));
    } else {
      r(k, 0) = T::dot3(c, x, s, y, S(0), S(0));
      r(k, 1) = T::dot3(c, y, -s, x, S(0), S(0));
    }
  }
}

/// (r, t) <- (r, t) a for bounded scalars: one rounding per entry (detail::fused_mat3_*).
/// Fixed<F>: the links of DH chains are sparse (the shipped arms' link rotations are signed
/// permutations, their translations one or two non-zero entries: a twist of +-90 degrees is
/// exactly 0 / +-1 in Q28), so the same exact sums are formed without their zero terms, and
/// a column of a that is +-e_k takes +-column k of r, which is what its fused sum rounds to.
/// The same values as the dense products (issue 16: the sweep's products were 40 % of the
/// FK + Jacobian phase on the M3).
template <typename S>
[[gnu::always_inline]] inline void compose_link_bounded(Mat3<S>& r, Vec3<S>& t, const SE3<S>& a) noexcept {
  if constexpr (kRawFixed<S>) {
    constexpr std::int32_t one = std::int32_t{1} << S::kFracBits;
    const Mat3<S>& b = a.rotation_matrix();
    const Vec3<S>& v = a.translation();
    std::uint8_t fl = 0;
    // r is a product of rotations: |r_ik| <= 2 (|raw| <= 2^29) up to rounding, checked. Then
    // every sum below (a value of 2^31 2^F and three products of 2^29 x 2^31) stays below
    // 2^62: the range-promised dot kernel, all three terms by multiply-accumulate (a zero
    // term adds nothing to the exact sum); ProductSum otherwise. The same values.
    std::uint32_t any = 0;
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < 3; ++i) {
        const std::int32_t x = r(i, c).raw();
        any |= static_cast<std::uint32_t>(x ^ (x >> 31));  // |x| or |x| - 1
      }
    const bool r_below_2 = any < (std::uint32_t{1} << 29);
    for (int i = 0; i < 3; ++i) {
      if (r_below_2) {
        t(i) = S::from_raw(fixed::dot_promised<S::kFracBits, 3>(
            t(i).raw(), 3, [&](int k) { return r(i, k).raw(); }, [&](int k) { return v(k).raw(); }, fl));
        continue;
      }
      fixed::ProductSum acc;
      acc.template add_value<S::kFracBits>(t(i).raw());
      for (int k = 0; k < 3; ++k)
        if (v(k).raw() != 0) acc.add(r(i, k).raw(), v(k).raw());
      t(i) = S::from_raw(acc.template result<S::kFracBits>(fl));
    }
    Mat3<S> m;
    for (int c = 0; c < 3; ++c) {
      int nonzero = 0, at = 0;
      for (int k = 0; k < 3; ++k)
        if (b(k, c).raw() != 0) {
          ++nonzero;
          at = k;
        }
      const std::int32_t e = b(at, c).raw();
      if (nonzero == 1 && (e == one || e == -one)) {
        for (int i = 0; i < 3; ++i) m(i, c) = e == one ? r(i, at) : S::from_raw(fixed::saturate(-std::int64_t{r(i, at).raw()}, fl));
      } else {
        for (int i = 0; i < 3; ++i) {
          if (r_below_2) {
            m(i, c) = S::from_raw(fixed::dot_promised<S::kFracBits, 3>(
                0, 3, [&](int k) { return r(i, k).raw(); }, [&](int k) { return b(k, c).raw(); }, fl));
            continue;
          }
          fixed::ProductSum acc;
          for (int k = 0; k < 3; ++k)
            if (b(k, c).raw() != 0) acc.add(r(i, k).raw(), b(k, c).raw());
          m(i, c) = S::from_raw(acc.template result<S::kFracBits>(fl));
        }
      }
    }
    r = m;
  } else {
    t = fused_mat3_vec_add(r, a.translation(), t);
    r = fused_mat3_mul(r, a.rotation_matrix());
  }
}

/// Bounded scalars (Fixed<28>, range +-8): positions of joint frames and of the flange must
/// stay below this many metres per coordinate (|v| = |o x w| <= |o| of a joint screw, and
/// a Jacobian's linear rows, then stay below it too). 6 m leaves room for the arm's own reach
/// (<= 1.3 m for the shipped models) on top of a base frame "within a few metres".
template <typename S>
constexpr S kTranslationEnvelope = S(6);

template <typename S>
bool within_envelope(const Vec3<S>& p) noexcept {
  for (int k = 0; k < 3; ++k)
    if (!(ScalarTraits<S>::abs(p(k)) < kTranslationEnvelope<S>)) return false;
  return true;
}

/// Wraps an angle into (-pi, pi] for bounded scalars (so that products like |q| |v| of a joint
/// twist x_i q_i stay in range); the identity for float / double. Inputs |q| < 8 (Q28).
template <typename S>
S wrap_angle(S q) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    using T = ScalarTraits<S>;
    const S two_pi = T::pi() + T::pi();
    if (q > T::pi()) q -= two_pi;
    if (q > T::pi()) q -= two_pi;
    if (!(q > -T::pi())) q += two_pi;
    if (!(q > -T::pi())) q += two_pi;
  }
  return q;
}

/// Chain::forward_checked for bounded scalars (q already checked finite): OutOfRange (value:
/// identity) if a joint frame origin or the flange position reaches kTranslationEnvelope.
template <typename C>
[[gnu::always_inline]] inline Result<SE3<typename C::Scalar>, KinError> forward_checked_bounded(const C& chain,
                                                                 const typename C::JointVec& q) noexcept {
  using S = typename C::Scalar;
  std::array<SE3<S>, ix(C::Joints)> frames;
  chain.joint_frames(q, frames);
  for (int i = 0; i < C::Joints; ++i)
    if (!within_envelope(frames[ix(i)].translation())) return {SE3<S>(), KinError::OutOfRange};
  const SE3<S> t = chain.forward(q);
  if (!within_envelope(t.translation())) return {SE3<S>(), KinError::OutOfRange};
  return {t, KinError::None};
}

}  // namespace lieact::detail
