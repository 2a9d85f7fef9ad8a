#pragma once
#include <concepts>
#include <cstddef>
#include <cstdint>

/// The MAC backend interface of the wire v2 session (session.hpp).
///
/// A backend is a keyed, incremental message authentication code with value semantics: a
/// copy carries the keyed state and everything absorbed so far, so a session keys one backend
/// once and copies that state for each frame, which then absorbs the session's prefix and the
/// frame. The project composes a standard construction over an audited primitive; it never
/// implements a primitive itself (hmac_sha256.hpp: RFC 2104 HMAC over mbedTLS's SHA-256).
///
/// Contract (every call is allocation-free and bounded; any context):
///   set_key(key, n)   restarts the backend keyed with n bytes (false: key refused or the
///                     primitive failed; the backend is then unusable until the next set_key)
///   update(p, n)      absorbs n bytes (false: primitive failure)
///   finish(out)       writes kOutputSize bytes and leaves the backend consumed: copy first
///                     to reuse a state
///   wipe()            erases key material (also done by the destructor)
namespace lieact::wire {

template <class M>
concept MacBackend = std::copyable<M> && requires(M m, const std::uint8_t* p, std::size_t n,
                                                  std::uint8_t* out) {
  { M::kOutputSize } -> std::convertible_to<std::size_t>;
  { m.set_key(p, n) } -> std::same_as<bool>;
  { m.update(p, n) } -> std::same_as<bool>;
  { m.finish(out) } -> std::same_as<bool>;
  { m.wipe() };
};

/// Compares n bytes in time independent of where they differ (no early exit); true if equal.
inline bool equal_constant_time(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) noexcept {
  volatile std::uint8_t diff = 0;
  for (std::size_t i = 0; i < n; ++i) diff = static_cast<std::uint8_t>(diff | (a[i] ^ b[i]));
  return diff == 0;
}

}  // namespace lieact::wire
