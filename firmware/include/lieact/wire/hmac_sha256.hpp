#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <mbedtls/platform_util.h>
#include <mbedtls/sha256.h>
#include <mbedtls/version.h>

#include <lieact/wire/mac.hpp>

/// HMAC-SHA256 (RFC 2104, FIPS 198-1) composed over mbedTLS's SHA-256 (FIPS 180-4): the
/// wire v2 MAC backend on every build. mbedTLS's own HMAC (the md layer) allocates its
/// contexts, so the boards use the primitive and this composition, which the host tests check
/// against the RFC 4231 vectors and against mbedTLS's md HMAC (tests/unit/wire/wire_session.cpp).
///
///   HMAC(K, m) = H((K0 ^ opad) || H((K0 ^ ipad) || m)),  K0 = K padded with zeros to the
///   64-byte block (keys longer than a block are first hashed), ipad = 0x36.., opad = 0x5c..
///
/// The keyed inner state is kept after set_key, and of the outer state only its midstate (the
/// eight chaining words after the one block K0 ^ opad; nothing is buffered there): a copy costs
/// no key schedule, a message of n bytes costs ceil((n + 9) / 64) inner compressions plus one
/// outer, and a keyed backend is 144 bytes instead of two contexts' 220. The outer context is
/// rebuilt from its midstate in finish (mbedTLS 2.x's documented context fields `state` and
/// `total`: a context after 64 bytes). Link with lieact::mbedcrypto. No allocation.
namespace lieact::wire {

#if MBEDTLS_VERSION_NUMBER >= 0x03000000
#error "hmac_sha256.hpp restores the outer midstate through mbedTLS 2.x's public context fields"
#endif

class HmacSha256 {
 public:
  static constexpr std::size_t kOutputSize = 32;
  static constexpr std::size_t kBlockSize = 64;

  HmacSha256() noexcept { mbedtls_sha256_init(&inner_); }
  HmacSha256(const HmacSha256& o) noexcept : ok_(o.ok_) {
    mbedtls_sha256_init(&inner_);
    mbedtls_sha256_clone(&inner_, &o.inner_);
    std::memcpy(outer_, o.outer_, sizeof outer_);
  }
  HmacSha256& operator=(const HmacSha256& o) noexcept {
    if (this != &o) {
      mbedtls_sha256_clone(&inner_, &o.inner_);
      std::memcpy(outer_, o.outer_, sizeof outer_);
      ok_ = o.ok_;
    }
    return *this;
  }
  ~HmacSha256() { wipe(); }

  /// Keys of any length; a key longer than the block is replaced by its SHA-256.
  bool set_key(const std::uint8_t* key, std::size_t n) noexcept {
    ok_ = false;
    if (n > 0 && key == nullptr) return false;
    std::uint8_t pad[kBlockSize];
    std::memset(pad, 0, sizeof pad);
    if (n > kBlockSize) {
      if (mbedtls_sha256_ret(key, n, pad, 0) != 0) return false;
    } else if (n > 0) {
      std::memcpy(pad, key, n);
    }
    for (std::uint8_t& b : pad) b = static_cast<std::uint8_t>(b ^ 0x36u);
    bool good = mbedtls_sha256_starts_ret(&inner_, 0) == 0 &&
                mbedtls_sha256_update_ret(&inner_, pad, sizeof pad) == 0;
    for (std::uint8_t& b : pad) b = static_cast<std::uint8_t>(b ^ (0x36u ^ 0x5Cu));
    mbedtls_sha256_context outer;
    mbedtls_sha256_init(&outer);
    good = good && mbedtls_sha256_starts_ret(&outer, 0) == 0 &&
           mbedtls_sha256_update_ret(&outer, pad, sizeof pad) == 0 && outer.total[0] == kBlockSize &&
           outer.total[1] == 0;
    if (good) std::memcpy(outer_, outer.state, sizeof outer_);
    mbedtls_sha256_free(&outer);  // zeroizes the context
    mbedtls_platform_zeroize(pad, sizeof pad);
    ok_ = good;
    return ok_;
  }

  bool update(const std::uint8_t* p, std::size_t n) noexcept {
    if (!ok_) return false;
    if (n == 0) return true;
    ok_ = mbedtls_sha256_update_ret(&inner_, p, n) == 0;
    return ok_;
  }

  bool finish(std::uint8_t* out) noexcept {
    if (!ok_) return false;
    std::uint8_t h[kOutputSize];
    mbedtls_sha256_context outer;
    mbedtls_sha256_init(&outer);
    bool good = mbedtls_sha256_finish_ret(&inner_, h) == 0 && mbedtls_sha256_starts_ret(&outer, 0) == 0;
    if (good) {
      std::memcpy(outer.state, outer_, sizeof outer_);
      outer.total[0] = kBlockSize;
      outer.total[1] = 0;
      good = mbedtls_sha256_update_ret(&outer, h, sizeof h) == 0 && mbedtls_sha256_finish_ret(&outer, out) == 0;
    }
    mbedtls_sha256_free(&outer);
    mbedtls_platform_zeroize(h, sizeof h);
    ok_ = false;
    return good;
  }

  void wipe() noexcept {
    mbedtls_sha256_free(&inner_);  // zeroizes the context
    mbedtls_platform_zeroize(outer_, sizeof outer_);
    ok_ = false;
  }

 private:
  mbedtls_sha256_context inner_;
  std::uint32_t outer_[8] = {};  ///< SHA-256 chaining words after K0 ^ opad
  bool ok_ = false;
};

static_assert(MacBackend<HmacSha256>);

}  // namespace lieact::wire
