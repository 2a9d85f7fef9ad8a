#pragma once
#include <lieact/config.hpp>

/// The one result type of the core's checked constructions and checked calls (no exceptions).

namespace lieact {

/// A value together with the reason it may be unusable, in the spirit of std::expected<T, E>
/// but always holding a value: on error `value` is a defined fallback documented by the
/// function that returned it (the identity for group elements, an inert task for
/// ControlTask::create), never NaN. E is a reason enum whose `None` means success:
/// LieError, KinError, MotionError, ConfigError.
template <class T, class E>
struct [[nodiscard]] Result {
  T value;
  E error;

  constexpr bool ok() const noexcept { return error == E::None; }
  constexpr explicit operator bool() const noexcept { return ok(); }
};

}  // namespace lieact
