#pragma once
#include <lieact/config.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/lie/distance.hpp>

/// Spatio-temporal correspondence of activation features (thesis section 3.2.1).
///
/// Two features, both already projected into the common reference space, correspond when
///   (1) their time spans overlap by at least min_overlap (overlap() in time.hpp; a negative
///       threshold accepts a gap of up to -min_overlap between them), and
///   (2) their spatial contexts are close: the rotation angle of p_y p_x^-1 is at most
///       max_rotation (rad) and the distance of the two context origins in the common frame,
///       |t_y - t_x|, is at most max_translation (m).
/// These two criteria are the "spatio-temporal patch" of the thesis; both are task parameters.
/// The order of evaluation does not matter (the result is the conjunction).

namespace lieact {

/// The spatio-temporal patch. Valid when max_rotation and max_translation are finite and
/// >= 0 and |min_overlap| <= kTimeMax.
template <typename S>
struct CorrespondenceThresholds {
  TimeNs min_overlap = 0;  ///< ns; >0 demands common time, <0 tolerates a gap
  S max_rotation = S(0);   ///< rad, in [0, pi] to be meaningful
  S max_translation = S(0);  ///< m

  bool valid() const noexcept {
    using T = ScalarTraits<S>;
    return min_overlap >= -kTimeMax && min_overlap <= kTimeMax && T::isfinite(max_rotation) &&
           T::isfinite(max_translation) && max_rotation >= S(0) && max_translation >= S(0);
  }
};

/// Outcome of the test, with the measured quantities so callers can log or rank.
template <typename S>
struct Correspondence {
  bool corresponds = false;
  TimeNs overlap = 0;   ///< ns, signed (see overlap())
  S rotation = S(0);    ///< rad, angle of p_y p_x^-1
  S translation = S(0); ///< m, |t_y - t_x|
  /// Spatio-temporal correlation w_xy in [0, 1] for eq. 3.23: 0 when not corresponding, else
  /// (1 - rotation / max_rotation)(1 - translation / max_translation), a factor being 1 when
  /// its threshold is 0 (then only exact coincidence passes).
  S weight = S(0);
};

namespace detail {

template <typename S>
void context_difference(const SE3<S>& a, const SE3<S>& b, S& rot, S& lin) noexcept {
  rot = rotation_distance(a.rotation(), b.rotation());
  lin = ScalarTraits<S>::sqrt((b.translation() - a.translation()).squaredNorm());
}

template <typename S>
void context_difference(const SO3<S>& a, const SO3<S>& b, S& rot, S& lin) noexcept {
  rot = rotation_distance(a, b);
  lin = S(0);
}

template <typename S>
S closeness(S value, S limit) noexcept {
  if (!(limit > S(0))) return S(1);
  const S f = S(1) - value / limit;
  return f > S(0) ? f : S(0);
}

}  // namespace detail

/// Evaluates both criteria. Preconditions: th.valid(), both spans valid (TimeSpan::valid()).
/// Non-finite contexts never correspond.
template <typename S, typename A>
Correspondence<S> correspondence(const Feature<S, A>& fx, const Feature<S, A>& fy,
                                 const CorrespondenceThresholds<S>& th) noexcept {
  LIEACT_ASSERT(th.valid());
  Correspondence<S> c;
  c.overlap = overlap(fx.t, fy.t);
  detail::context_difference(fx.p, fy.p, c.rotation, c.translation);
  c.corresponds = c.overlap >= th.min_overlap && c.rotation <= th.max_rotation &&
                  c.translation <= th.max_translation;
  c.weight = c.corresponds ? detail::closeness(c.rotation, th.max_rotation) *
                                 detail::closeness(c.translation, th.max_translation)
                           : S(0);
  return c;
}

/// Shorthand for correspondence(fx, fy, th).corresponds.
template <typename S, typename A>
bool corresponds(const Feature<S, A>& fx, const Feature<S, A>& fy,
                 const CorrespondenceThresholds<S>& th) noexcept {
  return correspondence(fx, fy, th).corresponds;
}

}  // namespace lieact
