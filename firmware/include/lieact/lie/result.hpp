#pragma once
#include <lieact/config.hpp>

/// Checked construction results for the Lie-group types (no exceptions in the core).

namespace lieact {

/// Why a checked constructor refused its input.
enum class LieError : std::uint8_t {
  None = 0,
  NonFinite,       ///< an input entry is NaN or infinite
  NotOrthonormal,  ///< |R^T R - I| above tolerance, or det R <= 0
  NotRigid,        ///< the bottom row of a homogeneous matrix is not (0, ..., 0, 1)
  NotUnit,         ///< a quaternion / complex number is not of unit norm within tolerance
  Zero,            ///< a direction or norm is zero where a unit value is required
  BadArgument,     ///< a scalar argument outside its documented range (tolerance, scale)
};

/// A value together with the reason it may be unusable. On error `value` holds a defined
/// fallback (the identity for group elements), never NaN.
template <class T>
struct [[nodiscard]] Checked {
  T value;
  LieError error;

  constexpr bool ok() const noexcept { return error == LieError::None; }
  constexpr explicit operator bool() const noexcept { return ok(); }
};

}  // namespace lieact
