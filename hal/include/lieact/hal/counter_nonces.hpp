#pragma once
// CounterNonces: the controller's handshake nonces on a board without an entropy source
// (docs/wire.md, "Nonces without an entropy source"). Nc = the first 16 bytes of
//     HMAC-SHA256(K, "lieactnc" || boot (u64 LE) || n (u64 LE))
// with K the wire v2 key, `boot` a counter that is persisted and incremented before every start
// (flash on a real board; a host file over semihosting on QEMU) and n the nonces drawn since
// this start. A nonce repeats under K only if (boot, n) repeats, i.e. only if the persistent
// counter is rolled back; without K the nonces are unpredictable (HMAC is a PRF). The
// 8-byte prefix differs from the session's "lieactv2", so no nonce is a tag of a frame and
// no tag a nonce. Allocation-free; one MAC of one block (3 SHA-256 compressions) per nonce.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <lieact/hal/session_port.hpp>
#include <lieact/wire/mac.hpp>

namespace lieact::hal {

namespace detail {
/// The first n bytes of HMAC(K, "lieactnc" || boot || drawn) from `keyed` (K's keyed state,
/// nothing absorbed); false (out untouched) if the backend fails.
template <wire::MacBackend Mac>
bool counter_nonce(const Mac& keyed, const std::uint8_t (&label)[8], std::uint64_t boot, std::uint64_t drawn,
                   std::uint8_t* out, std::size_t n) noexcept {
  std::uint8_t msg[8 + 16];
  std::memcpy(msg, label, 8);
  for (int i = 0; i < 8; ++i) {
    msg[8 + i] = static_cast<std::uint8_t>(boot >> (8 * i));
    msg[16 + i] = static_cast<std::uint8_t>(drawn >> (8 * i));
  }
  Mac m = keyed;
  std::uint8_t tag[Mac::kOutputSize];
  if (!m.update(msg, sizeof msg) || !m.finish(tag)) return false;
  std::memcpy(out, tag, n);
  std::memset(tag, 0, sizeof tag);
  return true;
}
}  // namespace detail

template <wire::MacBackend Mac>
class CounterNonces final : public NonceSource {
 public:
  static constexpr std::uint8_t kLabel[8] = {'l', 'i', 'e', 'a', 'c', 't', 'n', 'c'};

  /// false: the key was refused (fill() then always fails).
  [[nodiscard]] bool start(const std::uint8_t* key, std::size_t n, std::uint64_t boot) noexcept {
    boot_ = boot;
    drawn_ = 0;
    ok_ = keyed_.set_key(key, n);
    return ok_;
  }

  bool fill(std::uint8_t* out, std::size_t n) noexcept override {
    if (!ok_ || n > Mac::kOutputSize || drawn_ == ~std::uint64_t{0}) return false;
    if (!detail::counter_nonce(keyed_, kLabel, boot_, drawn_, out, n)) return false;
    ++drawn_;
    return true;
  }

  std::uint64_t boot() const noexcept { return boot_; }
  std::uint64_t drawn() const noexcept { return drawn_; }

 private:
  Mac keyed_{};
  std::uint64_t boot_ = 0, drawn_ = 0;
  bool ok_ = false;
};

/// CounterNonces from the wire v2 session's own keyed state (wire::Session::key_state()), so a
/// board holds one keyed MAC state of K, not two (144 B for HmacSha256): the same nonces, byte
/// for byte. It refers to the session, which must outlive it (app::BasicWireV2Mps2 holds both
/// and is neither copied nor moved); fill() fails while the session has no key. Not copyable:
/// a copy would draw the same (boot, n) again.
template <wire::MacBackend Mac>
class SessionNonces final : public NonceSource {
 public:
  SessionNonces() = default;
  SessionNonces(const SessionNonces&) = delete;
  SessionNonces& operator=(const SessionNonces&) = delete;

  void start(const wire::Session<Mac>& session, std::uint64_t boot) noexcept {
    session_ = &session;
    boot_ = boot;
    drawn_ = 0;
  }

  bool fill(std::uint8_t* out, std::size_t n) noexcept override {
    const Mac* keyed = session_ != nullptr ? session_->key_state() : nullptr;
    if (keyed == nullptr || n > Mac::kOutputSize || drawn_ == ~std::uint64_t{0}) return false;
    if (!detail::counter_nonce(*keyed, CounterNonces<Mac>::kLabel, boot_, drawn_, out, n)) return false;
    ++drawn_;
    return true;
  }

  std::uint64_t boot() const noexcept { return boot_; }
  std::uint64_t drawn() const noexcept { return drawn_; }

 private:
  const wire::Session<Mac>* session_ = nullptr;
  std::uint64_t boot_ = 0, drawn_ = 0;
};

}  // namespace lieact::hal
