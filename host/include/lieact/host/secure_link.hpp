#pragma once
/// Host side of a wire v2 link (docs/wire.md, "Wire v2: authenticated session"): wraps a
/// stream::Link so host tools send and receive the same v1 frames as before, sealed and
/// opened by a wire::Session under the controller's pre-shared key. Host code (heap,
/// exceptions).
///
/// Use: SecureLink s(link, key); s.start_handshake(); poll until established() (the
/// controller answers with an Accept); then send_frame(v1 frame) and poll(on_frame). The
/// controller switches to the new session on the host's first frame, and only then sends
/// status: send a frame (e.g. a clock-offset request) right after the handshake.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <ostream>

#include <lieact/host/session_key.hpp>
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact/wire/session.hpp>

namespace lieact::host {

class SecureLink {
 public:
  using FrameFn = std::function<void(const std::uint8_t*, std::size_t)>;
  using RefusedFn = std::function<void(wire::SessionError)>;

  SecureLink(stream::Link& link, const SessionKey& key);

  /// Sends a Hello with a fresh nonce from getrandom(2). Throws stream::LinkError.
  void start_handshake();
  /// Starts a handshake and polls until it completes; false after timeout_ns.
  bool handshake(std::int64_t timeout_ns);
  /// Seals one v1 frame (12..124 bytes) and sends it. Throws stream::LinkError (also when no
  /// session is established or the counter is exhausted).
  void send_frame(const std::uint8_t* frame, std::size_t n);
  /// As stream::Link::poll; on_frame gets the authenticated inner v1 frames, on_refused the
  /// reason of every refused frame. False once the peer closed the link.
  bool poll(std::int64_t timeout_ns, const FrameFn& on_frame, const RefusedFn& on_refused = {});

  /// Routes the session's frames through this link (sealed out, opened in); refusals are
  /// counted in counters() and cobs_errors(). The SecureLink must outlive the session's use.
  void attach(stream::StreamSession& s);
  /// Prints the session's counters and refusals (one "v2_..." line each) for the tools.
  void print_counters(std::ostream& os) const;

  /// Attack modes for the refusal tests (tests/hil/run-v2-refused.sh): the next sealed frame is
  /// sent forged (its last tag bit flipped), twice (a replay), or held back and sent after
  /// the frame that follows it (reordered: its counter is then below the accepted one).
  enum class Tamper { None, Forge, Replay, Reorder };
  void tamper_next(Tamper t) { tamper_ = t; }

  bool established() const { return session_.established(); }
  const wire::SessionCounters& counters() const { return session_.counters(); }

 private:
  stream::Link& link_;
  wire::Session<wire::HmacSha256> session_{wire::Role::Host};
  Tamper tamper_ = Tamper::None;
  std::uint8_t held_[wire::kMaxSessionFrameSize] = {};
  std::size_t held_size_ = 0;
};

/// A host tool's v2 start in one call: loads key_file, handshakes within timeout_ns and
/// attaches `session`. `failure`: 0 ok (`link` set), 2 the key file (unreadable, mode,
/// format), 1 the controller did not accept the handshake; `error` says why (with the
/// session's counters on a refused handshake).
struct SecureStart {
  std::unique_ptr<SecureLink> link;
  std::uint32_t key_id = 0;
  int failure = 0;
  std::string error;
};
SecureStart start_secure_link(stream::Link& link, stream::StreamSession& session, const std::string& key_file,
                              std::int64_t timeout_ns);

}  // namespace lieact::host
