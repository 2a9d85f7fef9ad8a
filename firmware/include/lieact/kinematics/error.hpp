#pragma once
#include <lieact/config.hpp>
#include <lieact/result.hpp>

#include <lieact/lie/types.hpp>

/// Reasons and result type of the kinematics room (no exceptions in the core), plus the
/// fixed-size aliases every kinematics header shares.

namespace lieact {

/// Why a kinematics call refused its input or could not produce a full answer.
enum class KinError : std::uint8_t {
  None = 0,
  NonFinite,      ///< an input entry (joint, axis, pose, target, limit) is NaN or infinite
  ZeroAxis,       ///< a joint axis has (numerically) zero length
  NotUnitAxis,    ///< a joint axis is not of unit length within the tolerance
  NotRigid,       ///< a pose's rotation is not orthonormal with det +1 within the tolerance
  OutsideLimits,  ///< a joint position lies outside [lower, upper]
  BadLimits,      ///< lower >= upper, or a velocity / acceleration / jerk limit <= 0
  BadArgument,    ///< a scalar argument outside its documented range (period, tolerance, weight)
  Singular,       ///< the (weighted) Jacobian has lost rank and the method cannot damp it
  OutsideWorkspace,  ///< a Cartesian target lies outside the model's workspace
  OutOfRange,     ///< a bounded (fixed-point) scalar would saturate: input outside its envelope
};

/// Short stable name of a reason, for logs and test output.
constexpr const char* to_string(KinError e) noexcept {
  switch (e) {
    case KinError::None: return "none";
    case KinError::NonFinite: return "non-finite input";
    case KinError::ZeroAxis: return "zero joint axis";
    case KinError::NotUnitAxis: return "joint axis not unit";
    case KinError::NotRigid: return "pose not rigid";
    case KinError::OutsideLimits: return "joint outside limits";
    case KinError::BadLimits: return "bad limits";
    case KinError::BadArgument: return "bad argument";
    case KinError::Singular: return "singular";
    case KinError::OutsideWorkspace: return "outside workspace";
    case KinError::OutOfRange: return "outside the fixed-point range";
  }
  return "?";
}

template <typename S, int N> using JointVector = Eigen::Matrix<S, N, 1>;
/// 6 x N Jacobian with rows in lieact's (w, v) order.
template <typename S, int N> using Jacobian = Eigen::Matrix<S, 6, N>;

}  // namespace lieact
