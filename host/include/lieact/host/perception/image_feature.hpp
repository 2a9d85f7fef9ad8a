#pragma once
/// Activation features of the image plane (thesis 4.2.2, eq. 4.45-4.47), host only.
///
/// The image plane is the transformation space of the perception layer. Its algebra is se(2)
/// (rotation w about the optical axis, translation (vx, vy) in pixels; x right, y down), or its
/// translation subalgebra t(2) when no rotation is estimated (w = 0). So that every image
/// feature is an ordinary lieact Feature that the association layer and the wire codec carry,
/// se(2) is embedded in se(3) as the motions of the z = 0 plane:
///   s = (w, vx, vy)  ->  Twist (w, v) = ((0, 0, w), (vx, vy, 0)),
///   p = SE2(R(theta), (x, y))  ->  SE3(Rz(theta), (x, y, 0)).
/// The embedding is a Lie-algebra homomorphism (brackets of se(2) map to brackets of se(3)),
/// so BCH combination and correspondence computed on the embedded features agree with the
/// planar ones. Units of image features are pixels (positions, displacements) and rad; t is
/// the frame interval in stream time (ns). Faces are different: their context is a pose in the
/// camera frame in metres (faces.hpp).
#include <lieact/activation/feature.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>

#include <cmath>
#include <cstdint>

namespace lieact::perception {

using ImageFeature = FeatureSE3<double>;

/// Module ids of the image features on the wire (FeatureMessage::source).
enum class FeatureSource : std::uint16_t {
  Flow = 0x0101,       ///< one tracked corner's displacement (ego-motion removed)
  EgoMotion = 0x0102,  ///< the global flow of the frame
  Region = 0x0103,     ///< a uniform-motion region (mean motion, centroid)
  Attention = 0x0201,  ///< a region of attention (s = accumulated motion, level separate)
  Inhibition = 0x0202, ///< inhibition of return fed back by an analysis unit
  Face = 0x0301,       ///< a face: pose in the camera frame (m), s = its increment
  Object = 0x0401,     ///< a workspace object found by template matching
};

inline Twist<double> embed(const Twist2<double>& s) noexcept {
  Twist<double> x;
  x << 0.0, 0.0, s(0), s(1), s(2), 0.0;
  return x;
}

inline SE3<double> embed(const SE2<double>& p) noexcept {
  const double th = p.rotation().log()(0);
  return SE3<double>(SO3<double>::exp(Vec3<double>(0.0, 0.0, th)),
                     Vec3<double>(p.translation()(0), p.translation()(1), 0.0));
}

/// The planar part of an embedded twist (the out-of-plane components are dropped).
inline Twist2<double> planar(const Twist<double>& x) noexcept { return Twist2<double>(x(2), x(3), x(4)); }

/// The planar part of an embedded pose: rotation about z, translation (x, y).
inline SE2<double> planar(const SE3<double>& p) noexcept {
  const Vec3<double> w = p.rotation().log();
  return SE2<double>(SO2<double>::exp(w(2)), Vec2<double>(p.translation()(0), p.translation()(1)));
}

/// A translation feature of t(2) (eq. 4.47): displacement (dx, dy) at the point (x, y).
inline ImageFeature translation_feature(double x, double y, double dx, double dy, TimeSpan t) noexcept {
  ImageFeature f;
  f.s = embed(Twist2<double>(0.0, dx, dy));
  f.p = embed(SE2<double>(SO2<double>(), Vec2<double>(x, y)));
  f.t = t;
  return f;
}

/// An se(2) feature: twist s = (w, vx, vy) acting on the context p.
inline ImageFeature se2_feature(const Twist2<double>& s, const SE2<double>& p, TimeSpan t) noexcept {
  ImageFeature f;
  f.s = embed(s);
  f.p = embed(p);
  f.t = t;
  return f;
}

/// The twist of a planar rigid motion x' = R(theta) x + d (the group element), as se(2).
inline Twist2<double> twist_of(double theta, double dx, double dy) noexcept {
  return SE2<double>(SO2<double>::exp(theta), Vec2<double>(dx, dy)).log();
}

/// Stream time of frame k at a frame interval of dt_ns (frames numbered from 0).
inline TimeSpan frame_span(std::int64_t frame, std::int64_t dt_ns) noexcept {
  const std::int64_t end = frame * dt_ns;
  return TimeSpan{frame > 0 ? end - dt_ns : 0, end};
}

}  // namespace lieact::perception
