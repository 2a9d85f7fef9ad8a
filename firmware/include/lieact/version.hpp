#pragma once
/// Library version (semantic versioning; the wire protocol carries its own version).
namespace lieact {
struct Version {
  int major;
  int minor;
  int patch;
};
/// The version of the lieact core this image was built from.
Version version() noexcept;
}  // namespace lieact
