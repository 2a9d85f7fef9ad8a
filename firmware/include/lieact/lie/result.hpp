#pragma once
#include <lieact/config.hpp>
#include <lieact/result.hpp>

/// Why a checked construction or call of the Lie-group types refused its input (the result
/// type is lieact::Result, lieact/result.hpp).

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

}  // namespace lieact
