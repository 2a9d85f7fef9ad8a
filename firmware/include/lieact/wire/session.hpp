#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <lieact/wire/bytes.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact/wire/mac.hpp>

/// Wire protocol version 2: an authenticated session around version-1 frames
/// (docs/wire.md, "Wire v2: authenticated session", is the normative description).
///
/// Every v2 frame, little-endian:
///   offset 0   u8   version = kWireVersion2 (2)      (same offset as v1: "wrong version")
///   offset 1   u8   kind    SessionKind
///   offset 2   u16  length  body bytes L             (same offset as v1)
///   offset 4   u32  key_id  the pre-shared key this frame is under
///   offset 8   u32  counter Data: the sender's counter, 1..2^32-1, strictly increasing per
///                           direction and session; Hello/Accept: 0
///   offset 12  L    body    Hello: host nonce (16); Accept: host nonce echoed, controller
///                           nonce (16 + 16); Data: one complete v1 frame (12..124 bytes)
///   offset 12+L 16  tag     HMAC-SHA256(K, m) truncated to its first 16 bytes
/// with m = "lieactv2" || direction (0 host->controller, 1 controller->host)
///          || [Data only: host nonce || controller nonce] || bytes [0, 12 + L).
///
/// Handshake: the host sends Hello(Nh); the controller verifies its tag, draws Nc and answers
/// Accept(Nh, Nc). The host accepts an Accept only for the Nh it sent last; the controller
/// keeps its current session until the first Data frame valid under the new (Nh, Nc) arrives,
/// so a replayed Hello cannot break a running session. Both nonces enter every Data tag, so a
/// frame of one session is refused in every other; the counters refuse repeats and frames
/// that go back inside a session. Counters never wrap: after 2^32-1 the sender refuses to
/// seal (CounterExhausted) and a new handshake is needed.
///
/// Nc must not repeat under one key (a board needs a true random source or a persistent boot
/// counter mixed in; the session takes the nonce from its caller). No allocation.
namespace lieact::wire {

inline constexpr std::uint8_t kWireVersion2 = 2;
inline constexpr std::size_t kSessionHeaderSize = 12;
inline constexpr std::size_t kTagSize = 16;
inline constexpr std::size_t kNonceSize = 16;
inline constexpr std::size_t kMinKeySize = 16;  ///< pre-shared keys: 16..64 bytes (32 advised)
inline constexpr std::size_t kMaxKeySize = 64;
inline constexpr std::size_t kSessionOverhead = kSessionHeaderSize + kTagSize;
inline constexpr std::size_t kHelloBody = kNonceSize;
inline constexpr std::size_t kAcceptBody = 2 * kNonceSize;
inline constexpr std::size_t kHelloFrameSize = kSessionOverhead + kHelloBody;    // 44
inline constexpr std::size_t kAcceptFrameSize = kSessionOverhead + kAcceptBody;  // 60
inline constexpr std::size_t kMaxSessionFrameSize = kSessionOverhead + kMaxFrameSize;  // 172
inline constexpr std::uint8_t kSessionLabel[8] = {'l', 'i', 'e', 'a', 'c', 't', 'v', '2'};

enum class SessionKind : std::uint8_t { Hello = 1, Accept = 2, Data = 3 };
enum class Role : std::uint8_t { Host = 0, Controller = 1 };

/// Why a v2 frame was refused, or a seal/handshake call failed. Receive checks run in this
/// order: Truncated (< 28 bytes), WrongVersion, UnknownKind, BadLength (length not the
/// kind's), Truncated / Oversized (bytes beyond 28 + length), UnexpectedKind (a kind this
/// role does not receive), WrongKeyId, Malformed (handshake counter not 0), NoKey,
/// NoSession, StaleHandshake (Accept for another Hello), BadTag, Replayed (counter equal to
/// the last accepted), Reordered (counter below it, or 0).
enum class SessionError : std::uint8_t {
  None = 0,
  Truncated,
  Oversized,
  WrongVersion,
  UnknownKind,
  BadLength,
  UnexpectedKind,
  WrongKeyId,
  Malformed,
  NoKey,             ///< no key provisioned (set_key not called or refused)
  NoSession,         ///< Data before a completed handshake
  StaleHandshake,    ///< an Accept that does not answer the last Hello
  BadTag,            ///< tag mismatch: tampered, forged, wrong key, or another session
  Replayed,          ///< counter equals the last accepted one
  Reordered,         ///< counter below the last accepted one
  CounterExhausted,  ///< sender: the counter would wrap; a new handshake is needed
  BufferTooSmall,
  BackendFailure,    ///< the MAC primitive reported an error
};
inline constexpr std::size_t kSessionErrorCount = static_cast<std::size_t>(SessionError::BackendFailure) + 1;

constexpr const char* to_string(SessionError e) noexcept {
  switch (e) {
    case SessionError::None: return "none";
    case SessionError::Truncated: return "truncated";
    case SessionError::Oversized: return "oversized";
    case SessionError::WrongVersion: return "wrong version";
    case SessionError::UnknownKind: return "unknown kind";
    case SessionError::BadLength: return "bad length";
    case SessionError::UnexpectedKind: return "unexpected kind";
    case SessionError::WrongKeyId: return "wrong key id";
    case SessionError::Malformed: return "malformed";
    case SessionError::NoKey: return "no key";
    case SessionError::NoSession: return "no session";
    case SessionError::StaleHandshake: return "stale handshake";
    case SessionError::BadTag: return "bad tag";
    case SessionError::Replayed: return "replayed";
    case SessionError::Reordered: return "reordered";
    case SessionError::CounterExhausted: return "counter exhausted";
    case SessionError::BufferTooSmall: return "buffer too small";
    case SessionError::BackendFailure: return "backend failure";
  }
  return "unknown";
}

/// Result of Session::receive. For Data, inner/inner_size is the v1 frame inside the
/// caller's buffer (decode it with the v1 decoders); for a Hello received by the controller,
/// reply_needed says to call accept().
struct [[nodiscard]] Received {
  SessionError error = SessionError::None;
  SessionKind kind = SessionKind::Data;
  std::uint32_t counter = 0;
  const std::uint8_t* inner = nullptr;
  std::size_t inner_size = 0;
  bool reply_needed = false;
  bool session_changed = false;  ///< this frame completed a handshake (a new session is current)
  constexpr bool ok() const noexcept { return error == SessionError::None; }
};

/// Result of an encoding call: size bytes written, or 0 and the reason.
struct [[nodiscard]] Sealed {
  std::size_t size = 0;
  SessionError error = SessionError::None;
  constexpr bool ok() const noexcept { return error == SessionError::None; }
};

struct SessionCounters {
  std::uint64_t received = 0;  ///< frames given to receive()
  std::uint64_t opened = 0;    ///< Data frames accepted
  std::uint64_t sealed = 0;    ///< Data frames produced
  std::uint64_t hellos = 0;    ///< valid Hello frames (controller) / sent (host)
  std::uint64_t sessions = 0;  ///< handshakes completed
  std::uint32_t refused[kSessionErrorCount] = {};  ///< receive() refusals per reason
  std::uint32_t refused_total() const noexcept {
    std::uint32_t n = 0;
    for (std::uint32_t r : refused) n += r;
    return n;
  }
};

/// One end of a v2 session. Role::Host sends Hello and commands, receives Accept and status;
/// Role::Controller receives Hello and commands, sends Accept and status.
template <MacBackend Mac>
class Session {
  static_assert(Mac::kOutputSize >= kTagSize);

 public:
  static constexpr std::uint32_t kLastCounter = 0xFFFFFFFFu;

  explicit Session(Role role) noexcept : role_(role) {}
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session() { wipe(); }

  /// Provisions the pre-shared key and its identifier; drops every session and handshake.
  /// Refuses keys shorter than kMinKeySize (16 bytes) or longer than kMaxKeySize (64).
  [[nodiscard]] bool set_key(std::uint32_t key_id, const std::uint8_t* key, std::size_t n) noexcept {
    wipe();
    if (key == nullptr || n < kMinKeySize || n > kMaxKeySize) return false;
    if (!keyed_.set_key(key, n)) return false;
    key_id_ = key_id;
    has_key_ = true;
    return true;
  }

  /// The keyed MAC state of the pre-shared key, nothing absorbed (for a PRF of the same key
  /// under its own label: hal::SessionNonces, so a board keeps one keyed state, not two);
  /// nullptr while no key is provisioned (before set_key, after a refused one or wipe()).
  const Mac* key_state() const noexcept { return has_key_ ? &keyed_ : nullptr; }

  /// Erases the key and all session state (counters of refusals stay).
  void wipe() noexcept {
    keyed_.wipe();
    current_.wipe();
    pending_.wipe();
    has_key_ = false;
    hello_pending_ = false;
    std::memset(hello_nonce_, 0, sizeof hello_nonce_);
  }

  /// Host: writes a Hello with the host's fresh nonce nh (16 bytes, never reused under this
  /// key). The current session (if any) keeps working until the Accept arrives.
  Sealed hello(const std::uint8_t* nh, std::uint8_t* out, std::size_t cap) noexcept {
    if (role_ != Role::Host) return fail(SessionError::UnexpectedKind);
    if (!has_key_) return fail(SessionError::NoKey);
    if (cap < kHelloFrameSize) return fail(SessionError::BufferTooSmall);
    write_header(out, SessionKind::Hello, kHelloBody, 0);
    std::memcpy(out + kSessionHeaderSize, nh, kNonceSize);
    if (!tag_handshake(out, kSessionHeaderSize + kHelloBody, Role::Host, out + kSessionHeaderSize + kHelloBody))
      return fail(SessionError::BackendFailure);
    std::memcpy(hello_nonce_, nh, kNonceSize);
    hello_pending_ = true;
    ++c_.hellos;
    return Sealed{kHelloFrameSize, SessionError::None};
  }

  /// Controller, after receive() reported reply_needed: writes the Accept for the last valid
  /// Hello with the controller's fresh nonce nc (16 bytes, never reused under this key) and
  /// makes (Nh, Nc) the pending session.
  Sealed accept(const std::uint8_t* nc, std::uint8_t* out, std::size_t cap) noexcept {
    if (role_ != Role::Controller) return fail(SessionError::UnexpectedKind);
    if (!has_key_) return fail(SessionError::NoKey);
    if (!hello_pending_) return fail(SessionError::NoSession);
    if (cap < kAcceptFrameSize) return fail(SessionError::BufferTooSmall);
    write_header(out, SessionKind::Accept, kAcceptBody, 0);
    std::memcpy(out + kSessionHeaderSize, hello_nonce_, kNonceSize);
    std::memcpy(out + kSessionHeaderSize + kNonceSize, nc, kNonceSize);
    if (!tag_handshake(out, kSessionHeaderSize + kAcceptBody, Role::Controller,
                       out + kSessionHeaderSize + kAcceptBody))
      return fail(SessionError::BackendFailure);
    pending_.start(hello_nonce_, nc);
    hello_pending_ = false;
    return Sealed{kAcceptFrameSize, SessionError::None};
  }

  /// Wraps one complete v1 frame (inner, n bytes: 12..124) in a Data frame of the current
  /// session with the next counter.
  Sealed seal(const std::uint8_t* inner, std::size_t n, std::uint8_t* out, std::size_t cap) noexcept {
    if (!has_key_) return fail(SessionError::NoKey);
    if (!current_.active) return fail(SessionError::NoSession);
    if (n < kFrameOverhead || n > kMaxFrameSize) return fail(SessionError::BadLength);
    if (cap < kSessionOverhead + n) return fail(SessionError::BufferTooSmall);
    if (current_.tx_exhausted) return fail(SessionError::CounterExhausted);
    const std::uint32_t counter = current_.tx_last + 1u;
    write_header(out, SessionKind::Data, static_cast<std::uint16_t>(n), counter);
    std::memmove(out + kSessionHeaderSize, inner, n);
    std::uint8_t mac[Mac::kOutputSize];
    if (!tag_data(current_, role_, out, kSessionHeaderSize + n, mac)) return fail(SessionError::BackendFailure);
    std::memcpy(out + kSessionHeaderSize + n, mac, kTagSize);
    current_.tx_last = counter;
    if (counter == kLastCounter) current_.tx_exhausted = true;
    ++c_.sealed;
    return Sealed{kSessionOverhead + n, SessionError::None};
  }

  /// Checks one received v2 frame (exactly n bytes) in the documented order and counts a
  /// refusal under its reason. Reads nothing beyond data + n; the Data view points into data.
  Received receive(const std::uint8_t* data, std::size_t n) noexcept {
    ++c_.received;
    Received r = check(data, n);
    if (!r.ok()) {
      ++c_.refused[static_cast<std::size_t>(r.error)];
    } else if (r.kind == SessionKind::Data) {
      ++c_.opened;
    }
    return r;
  }

  bool has_key() const noexcept { return has_key_; }
  bool established() const noexcept { return current_.active; }
  std::uint32_t key_id() const noexcept { return key_id_; }
  Role role() const noexcept { return role_; }
  std::uint32_t last_sent() const noexcept { return current_.tx_last; }
  std::uint32_t last_received() const noexcept { return current_.rx_last; }
  const SessionCounters& counters() const noexcept { return c_; }

  /// Test and benchmark hook, explicitly unchecked: moves the current session's counters
  /// (to reach the end of the counter space without 2^32 frames).
  void unchecked_set_counters(std::uint32_t tx_last, std::uint32_t rx_last) noexcept {
    current_.tx_last = tx_last;
    current_.rx_last = rx_last;
    current_.tx_exhausted = tx_last == kLastCounter;
  }

 private:
  /// One session: its nonces and counters. A Data tag is computed from the keyed backend
  /// (keyed_) with the session prefix ("lieactv2" || direction || Nh || Nc) absorbed per frame
  /// (tag_data): the same bytes as a per-direction state with the prefix absorbed once and
  /// copied per frame, at the same number of compressions (the 41-byte prefix stays in the
  /// first message block), and a session holds its 32 nonce bytes instead of two keyed states.
  struct Keys {
    std::uint8_t nonces[2 * kNonceSize] = {};  ///< Nh || Nc
    std::uint32_t tx_last = 0;
    std::uint32_t rx_last = 0;
    bool tx_exhausted = false;
    bool active = false;

    void start(const std::uint8_t* host_nonce, const std::uint8_t* controller_nonce) noexcept {
      std::memcpy(nonces, host_nonce, kNonceSize);
      std::memcpy(nonces + kNonceSize, controller_nonce, kNonceSize);
      tx_last = 0;
      rx_last = 0;
      tx_exhausted = false;
      active = true;
    }
    void wipe() noexcept {
      std::memset(nonces, 0, sizeof nonces);
      tx_last = 0;
      rx_last = 0;
      tx_exhausted = false;
      active = false;
    }
  };

  static Sealed fail(SessionError e) noexcept { return Sealed{0, e}; }

  void write_header(std::uint8_t* out, SessionKind kind, std::uint16_t length, std::uint32_t counter) const noexcept {
    ByteWriter w(out, kSessionHeaderSize);
    w.u8(kWireVersion2);
    w.u8(static_cast<std::uint8_t>(kind));
    w.u16(length);
    w.u32(key_id_);
    w.u32(counter);
  }

  /// Data tag of frame bytes m (n) sent by `sender` in session k, the whole MAC output into mac:
  /// HMAC(K, "lieactv2" || direction || Nh || Nc || m).
  bool tag_data(const Keys& k, Role sender, const std::uint8_t* m, std::size_t n, std::uint8_t* mac) const noexcept {
    Mac t = keyed_;
    std::uint8_t head[sizeof kSessionLabel + 1];
    std::memcpy(head, kSessionLabel, sizeof kSessionLabel);
    head[sizeof kSessionLabel] = static_cast<std::uint8_t>(sender);
    return t.update(head, sizeof head) && t.update(k.nonces, sizeof k.nonces) && t.update(m, n) && t.finish(mac);
  }

  /// Handshake tag into out (kTagSize bytes): no session prefix, only label and direction.
  bool tag_handshake(const std::uint8_t* m, std::size_t n, Role sender, std::uint8_t* out) const noexcept {
    Mac t = keyed_;
    const std::uint8_t dir = static_cast<std::uint8_t>(sender);
    std::uint8_t mac[Mac::kOutputSize];
    const bool good = t.update(kSessionLabel, sizeof kSessionLabel) && t.update(&dir, 1) &&
                      t.update(m, n) && t.finish(mac);
    if (good) std::memcpy(out, mac, kTagSize);
    return good;
  }

  static bool tag_matches(const std::uint8_t* mac, const std::uint8_t* tag) noexcept {
    return equal_constant_time(mac, tag, kTagSize);
  }

  static std::size_t body_min(SessionKind k) noexcept {
    return k == SessionKind::Hello ? kHelloBody : k == SessionKind::Accept ? kAcceptBody : kFrameOverhead;
  }
  static std::size_t body_max(SessionKind k) noexcept {
    return k == SessionKind::Hello ? kHelloBody : k == SessionKind::Accept ? kAcceptBody : kMaxFrameSize;
  }

  Received check(const std::uint8_t* data, std::size_t n) noexcept {
    Received r;
    auto refuse = [&r](SessionError e) {
      r.error = e;
      return r;
    };
    if (n < kSessionOverhead) return refuse(SessionError::Truncated);
    ByteReader h(data, kSessionHeaderSize);
    const std::uint8_t version = h.u8();
    const std::uint8_t kind = h.u8();
    const std::uint16_t length = h.u16();
    const std::uint32_t key_id = h.u32();
    r.counter = h.u32();
    if (version != kWireVersion2) return refuse(SessionError::WrongVersion);
    if (kind < 1 || kind > 3) return refuse(SessionError::UnknownKind);
    r.kind = static_cast<SessionKind>(kind);
    if (length < body_min(r.kind) || length > body_max(r.kind)) return refuse(SessionError::BadLength);
    const std::size_t body_end = kSessionHeaderSize + length;
    if (n < body_end + kTagSize) return refuse(SessionError::Truncated);
    if (n > body_end + kTagSize) return refuse(SessionError::Oversized);
    const bool expected = r.kind == SessionKind::Data ||
                          (r.kind == SessionKind::Hello && role_ == Role::Controller) ||
                          (r.kind == SessionKind::Accept && role_ == Role::Host);
    if (!expected) return refuse(SessionError::UnexpectedKind);
    if (!has_key_) return refuse(SessionError::NoKey);
    if (key_id != key_id_) return refuse(SessionError::WrongKeyId);
    if (r.kind != SessionKind::Data && r.counter != 0) return refuse(SessionError::Malformed);
    const std::uint8_t* body = data + kSessionHeaderSize;
    const std::uint8_t* tag = data + body_end;
    const Role sender = role_ == Role::Host ? Role::Controller : Role::Host;

    if (r.kind == SessionKind::Hello) {
      std::uint8_t want[kTagSize];
      if (!tag_handshake(data, body_end, sender, want)) return refuse(SessionError::BackendFailure);
      if (!tag_matches(want, tag)) return refuse(SessionError::BadTag);
      std::memcpy(hello_nonce_, body, kNonceSize);
      hello_pending_ = true;
      r.reply_needed = true;
      ++c_.hellos;
      return r;
    }
    if (r.kind == SessionKind::Accept) {
      if (!hello_pending_ || !equal_constant_time(body, hello_nonce_, kNonceSize))
        return refuse(SessionError::StaleHandshake);
      std::uint8_t want[kTagSize];
      if (!tag_handshake(data, body_end, sender, want)) return refuse(SessionError::BackendFailure);
      if (!tag_matches(want, tag)) return refuse(SessionError::BadTag);
      current_.start(body, body + kNonceSize);
      hello_pending_ = false;
      r.session_changed = true;
      ++c_.sessions;
      return r;
    }
    // Data: the current session, else (controller) the pending one a Hello opened.
    if (!current_.active && !pending_.active) return refuse(SessionError::NoSession);
    std::uint8_t mac[Mac::kOutputSize];
    bool from_pending = false;
    bool matched = false;
    if (current_.active) {
      if (!tag_data(current_, sender, data, body_end, mac)) return refuse(SessionError::BackendFailure);
      matched = tag_matches(mac, tag);
    }
    if (!matched && pending_.active) {
      if (!tag_data(pending_, Role::Host, data, body_end, mac)) return refuse(SessionError::BackendFailure);
      matched = tag_matches(mac, tag);
      from_pending = matched;
    }
    if (!matched) return refuse(SessionError::BadTag);
    Keys& k = from_pending ? pending_ : current_;
    if (r.counter == 0 || r.counter < k.rx_last) return refuse(SessionError::Reordered);
    if (r.counter == k.rx_last) return refuse(SessionError::Replayed);
    k.rx_last = r.counter;
    if (from_pending) {
      current_ = pending_;
      pending_.wipe();
      r.session_changed = true;
      ++c_.sessions;
    }
    r.inner = body;
    r.inner_size = length;
    return r;
  }

  Role role_;
  Mac keyed_{};  ///< keyed with the pre-shared key, nothing absorbed
  Keys current_{};
  Keys pending_{};
  std::uint32_t key_id_ = 0;
  bool has_key_ = false;
  bool hello_pending_ = false;  ///< host: Hello sent; controller: valid Hello to answer
  std::uint8_t hello_nonce_[kNonceSize] = {};
  SessionCounters c_{};
};

}  // namespace lieact::wire
