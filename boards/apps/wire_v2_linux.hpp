#pragma once
// Wire v2 on the Linux controller's host link (docs/wire.md, "Wire v2: authenticated session"):
//   --key <file>    the link is v2 only: the port is wrapped in hal::SessionPort under the key
//                   of the file (lieact_keygen; mode 0600), nonces from getrandom(2);
//   --insecure-v1   the old unauthenticated v1 stream, asked for by name;
//   neither         the controller refuses to start (exit 64) on a host link. Links that carry
//                   no host (--link none) or are internal (--dds, its own security) need neither.
// A new session (a host's first authenticated frame after its handshake) restarts the task's
// sequence numbers before that frame is decoded. Setup allocates nothing after start; the
// cycle path (read/write) is SessionPort's, allocation-free.
#include <lieact/hal/serial_port.hpp>

#include <cstdio>
#include <cstring>

#ifdef LIEACT_CONTROLLER_V2
#include <lieact/hal/session_port.hpp>
#include "wire_v2_report.hpp"
#include <lieact/host/session_key.hpp>
#include <lieact/wire/hmac_sha256.hpp>

#include <sys/random.h>

#include <cerrno>
#include <optional>
#include <string>
#endif

namespace lieact::app {

#ifdef LIEACT_CONTROLLER_V2
/// Controller nonces from the kernel's random source (getrandom(2), blocking only before the
/// pool is initialised at boot). false when the call fails: the Hello then goes unanswered.
class GetrandomNonces final : public hal::NonceSource {
 public:
  bool fill(std::uint8_t* out, std::size_t n) noexcept override {
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::getrandom(out + got, n - got, 0);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      got += static_cast<std::size_t>(r);
    }
    return true;
  }
};

#endif

class WireV2Linux {
 public:
  /// Sets the link up from --key (`key`, nullptr: none) / --insecure-v1 (`insecure`; the
  /// command line refuses both at once); on a key replaces `port` by the authenticated one.
  /// Returns 0 to go on, else the exit code (64: refused start, 3: the key file).
  int setup(const char* key, bool insecure, hal::SerialPort*& port, bool no_host_link) {
    insecure_ = insecure;
    if (key == nullptr) {
      if (insecure_ || no_host_link) return 0;
      std::fprintf(stderr, "controller: refusing to start: no --key <file> for wire v2 (anyone on the link could command "
                           "the arm); --insecure-v1 runs the unauthenticated v1 link\n");
      return 64;
    }
#ifdef LIEACT_CONTROLLER_V2
    host::SessionKey k;
    std::string error;
    if (!host::load_session_key(key, k, error)) {
      std::fprintf(stderr, "controller: --key %s: %s\n", key, error.c_str());
      return 3;
    }
    if (!session_.set_key(k.key_id, k.bytes, k.size)) {
      std::fprintf(stderr, "controller: --key %s: key refused\n", key);
      return 3;
    }
    std::memset(k.bytes, 0, sizeof k.bytes);
    // A v2 frame is at most 172 bytes: the bound covers the socket buffer's worth per cycle,
    // as the v1 link does (a stop behind a flood is opened in the same poll).
    watch_.emplace(*port, session_, nonces_, Port::Policy::V2Only, 256u * 1024u);
    port = &*watch_;
    std::printf("controller: wire v2, key id 0x%08x\n", static_cast<unsigned>(k.key_id));
    std::fflush(stdout);
    return 0;
#else
    static_cast<void>(port);
    std::fprintf(stderr, "controller: --key: this build has no wire v2 (mbedTLS not found)\n");
    return 2;  // usage, as cli::WireVersion says it
#endif
  }

  void on_new_session(void (*fn)()) noexcept {
#ifdef LIEACT_CONTROLLER_V2
    hook_ = fn;
    if (watch_) watch_->on_new_session([](void* self) { static_cast<WireV2Linux*>(self)->hook_(); }, this);
#else
    static_cast<void>(fn);
#endif
  }

  /// The session's counters at the end of the run (nothing on a v1 link).
  void report() const {
    if (insecure_) std::printf("wire: v1 (insecure)\n");
#ifdef LIEACT_CONTROLLER_V2
    if (!watch_) return;
    std::fflush(stdout);
    report_wire_v2(session_.counters(), watch_->session_counters());
    std::fflush(stdout);
#endif
  }

 private:
  bool insecure_ = false;
#ifdef LIEACT_CONTROLLER_V2
  wire::Session<wire::HmacSha256> session_{wire::Role::Controller};
  using Port = hal::SessionPort<wire::HmacSha256>;
  GetrandomNonces nonces_;
  std::optional<Port> watch_;
  void (*hook_)() = nullptr;
#endif
};

}  // namespace lieact::app
