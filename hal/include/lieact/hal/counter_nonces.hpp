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
    std::uint8_t msg[sizeof kLabel + 16];
    std::memcpy(msg, kLabel, sizeof kLabel);
    for (int i = 0; i < 8; ++i) {
      msg[8 + i] = static_cast<std::uint8_t>(boot_ >> (8 * i));
      msg[16 + i] = static_cast<std::uint8_t>(drawn_ >> (8 * i));
    }
    Mac m = keyed_;
    std::uint8_t tag[Mac::kOutputSize];
    if (!m.update(msg, sizeof msg) || !m.finish(tag)) return false;
    ++drawn_;
    std::memcpy(out, tag, n);
    std::memset(tag, 0, sizeof tag);
    return true;
  }

  std::uint64_t boot() const noexcept { return boot_; }
  std::uint64_t drawn() const noexcept { return drawn_; }

 private:
  Mac keyed_{};
  std::uint64_t boot_ = 0, drawn_ = 0;
  bool ok_ = false;
};

}  // namespace lieact::hal
