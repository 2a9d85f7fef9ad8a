#pragma once
// SessionPort: wire v2 (wire/session.hpp) as a SerialPort adapter, so a controller's existing
// v1 communication side (WireLink, or anything that speaks COBS-framed v1 frames over a
// SerialPort) runs unchanged on an authenticated link:
//
//     raw UART/pty  <->  SessionPort (v2: handshake, tags, counters)  <->  WireLink (v1)
//
// Receive side (read): COBS frames from the raw port are checked by the session. A Hello is
// answered at once with an Accept (the controller's nonce from the NonceSource); an accepted
// Data frame's inner v1 frame is handed up, COBS-encoded between delimiters, to the caller of
// read(); every other frame is dropped and counted (the session counts its reasons; v1 frames
// arriving raw are counted as v1_refused). Transmit side (write): each complete COBS frame
// the layer above writes (status, clock-sync responses) is sealed and written to the raw
// port; without a session it is dropped and counted.
//
// Policy: v2 only. The explicit insecure mode (Policy::InsecureV1) passes bytes through
// unchanged in both directions, for benches and old hosts; it must be asked for by name.
//
// Contract: as SerialPort (never blocks; control task only); read() consumes at most
// max_raw_per_read raw bytes per call (constructor, default kMaxRawPerRead). A call that
// consumed only refused bytes returns WouldBlock, which ends the caller's poll: choose the
// bound at least the bytes the raw port can hold between two polls, so a stop behind a flood
// of noise or forged frames is still opened in the same poll. No allocation.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include <lieact/hal/serial_port.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact/wire/session.hpp>

namespace lieact::hal {

/// Fresh nonces for the controller's side of the handshake. A board implements it with a true
/// random source (or a persistent boot counter mixed into a keyed PRF): a nonce must never
/// repeat under one key, across resets too. false: no nonce now (the Hello goes unanswered).
class NonceSource {
 public:
  virtual bool fill(std::uint8_t* out, std::size_t n) noexcept = 0;

 protected:
  NonceSource() = default;
  NonceSource(const NonceSource&) = default;
  NonceSource& operator=(const NonceSource&) = default;
  ~NonceSource() = default;
};

struct SessionPortCounters {
  std::uint32_t frames_in = 0;       ///< complete COBS frames from the raw port
  std::uint32_t delivered = 0;       ///< inner v1 frames handed up
  std::uint32_t accepts_sent = 0;    ///< handshakes answered
  std::uint32_t v1_refused = 0;      ///< raw v1 frames (version byte 1) refused: not authenticated
  std::uint32_t refused = 0;         ///< other v2 refusals (reasons in the session's counters)
  std::uint32_t cobs_errors = 0;
  std::uint32_t no_nonce = 0;        ///< Hellos not answered: the NonceSource had none
  std::uint32_t up_full = 0;         ///< frames dropped: the caller did not read fast enough
  std::uint32_t sealed_out = 0;      ///< frames of the layer above sealed and written
  std::uint32_t tx_no_session = 0;   ///< frames of the layer above dropped: no session yet
  std::uint32_t tx_short = 0;        ///< sealed frames cut short by a full raw transmit buffer
};

/// UpFrames: the inner frames held for the layer above (4; at least 2, what one raw chunk can
/// complete). With 2 (a small image) raw bytes are pulled only while nothing waits above, so
/// each read() hands up the frames of one chunk and the caller reads again for the next.
template <wire::MacBackend Mac, std::size_t UpFrames = 4>
class SessionPort final : public SerialPort {
  static_assert(UpFrames >= 2, "SessionPort: room for the 2 frames one raw chunk can complete");
 public:
  enum class Policy : std::uint8_t { V2Only, InsecureV1 };
  static constexpr std::size_t kMaxRawPerRead = 512;
  static constexpr std::size_t kRawCapacity = wire::cobs_max_encoded_size(wire::kMaxSessionFrameSize) + 2;
  static constexpr std::size_t kInnerCapacity = wire::cobs_max_encoded_size(wire::kMaxFrameSize) + 2;
  /// Room for the frames one raw chunk can complete (at most 2: a v2 frame takes at least 41
  /// bytes on the wire) on top of what the caller has not read yet.
  static constexpr std::size_t kUpCapacity = UpFrames * kInnerCapacity;

  SessionPort(SerialPort& raw, wire::Session<Mac>& session, NonceSource& nonces,
              Policy policy = Policy::V2Only, std::size_t max_raw_per_read = kMaxRawPerRead) noexcept
      : raw_(raw), session_(session), nonces_(nonces), policy_(policy),
        max_raw_(max_raw_per_read > 0 ? max_raw_per_read : 1) {}

  HalStatus start(std::uint32_t baud) noexcept override { return raw_.start(baud); }
  void stop() noexcept override { raw_.stop(); }
  RunState run_state() const noexcept override { return raw_.run_state(); }
  /// The raw port's counters; rx_refused adds every frame this layer refused (v1_refused,
  /// refused, cobs_errors), so the WireLink above reports them in every status frame.
  SerialCounters counters() const noexcept override {
    SerialCounters s = raw_.counters();
    s.rx_refused += c_.v1_refused + c_.refused + c_.cobs_errors;
    return s;
  }
  /// Called when the session changes (the first authenticated frame of a new session), before
  /// that frame's bytes are handed up: the layer above restarts what belongs to a peer (the
  /// control task's sequence numbers). Null: none.
  void on_new_session(void (*fn)(void*), void* ctx) noexcept {
    hook_ = fn;
    hook_ctx_ = ctx;
  }
  const SessionPortCounters& session_counters() const noexcept { return c_; }
  Policy policy() const noexcept { return policy_; }

  HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override {
    got = 0;
    if (policy_ == Policy::InsecureV1) return raw_.read(buf, cap, got);
    if (raw_.run_state() != RunState::Started) return HalStatus::NotStarted;
    bool overflow = false;
    std::size_t consumed = 0;
    // Pull raw bytes while a chunk's frames are sure to fit above.
    while (consumed < max_raw_ && up_size_ + 2 * kInnerCapacity <= kUpCapacity) {
      std::uint8_t chunk[64];
      std::size_t n = 0;
      const std::size_t want = max_raw_ - consumed < sizeof chunk ? max_raw_ - consumed : sizeof chunk;
      const HalStatus s = raw_.read(chunk, want, n);
      if (s == HalStatus::Overflow) overflow = true;
      if (s != HalStatus::Ok && s != HalStatus::Overflow) break;
      if (n == 0) {
        if (s == HalStatus::Overflow) continue;
        break;
      }
      consumed += n;
      for (std::size_t i = 0; i < n; ++i) feed_raw(chunk[i]);
    }
    got = up_size_ < cap ? up_size_ : cap;
    if (got > 0) {
      std::memcpy(buf, up_, got);
      std::memmove(up_, up_ + got, up_size_ - got);
      up_size_ -= got;
    }
    if (overflow) return HalStatus::Overflow;
    return got > 0 ? HalStatus::Ok : HalStatus::WouldBlock;
  }

  HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept override {
    if (policy_ == Policy::InsecureV1) return raw_.write(data, n, written);
    written = 0;
    if (raw_.run_state() != RunState::Started) return HalStatus::NotStarted;
    bool dropped = false;
    using Ev = typename wire::CobsStreamDecoder<kInnerCapacity>::Event;
    for (std::size_t i = 0; i < n; ++i) {
      const Ev ev = tx_.feed(data[i]);
      if (ev == Ev::Frame && !seal_out(tx_.frame(), tx_.frame_size())) dropped = true;
      if (ev == Ev::Error) dropped = true;
    }
    if (dropped) return HalStatus::WouldBlock;
    written = n;
    return HalStatus::Ok;
  }

 private:
  void feed_raw(std::uint8_t b) noexcept {
    using Ev = typename wire::CobsStreamDecoder<kRawCapacity>::Event;
    const Ev ev = rx_.feed(b);
    if (ev == Ev::Error) {
      ++c_.cobs_errors;
      return;
    }
    if (ev != Ev::Frame) return;
    ++c_.frames_in;
    const std::uint8_t* f = rx_.frame();
    const std::size_t n = rx_.frame_size();
    if (n > 0 && f[0] == wire::kWireVersion) {
      ++c_.v1_refused;
      return;
    }
    const wire::Received r = session_.receive(f, n);
    if (!r.ok()) {
      ++c_.refused;
      return;
    }
    if (r.reply_needed) {
      answer_hello();
      return;
    }
    if (r.kind != wire::SessionKind::Data) return;
    if (session_.counters().sessions != sessions_seen_) {
      sessions_seen_ = session_.counters().sessions;
      if (hook_ != nullptr) hook_(hook_ctx_);
    }
    deliver(r.inner, r.inner_size);
  }

  void answer_hello() noexcept {
    std::uint8_t nc[wire::kNonceSize];
    if (!nonces_.fill(nc, sizeof nc)) {
      ++c_.no_nonce;
      return;
    }
    std::uint8_t frame[wire::kAcceptFrameSize];
    const wire::Sealed a = session_.accept(nc, frame, sizeof frame);
    std::memset(nc, 0, sizeof nc);
    if (a.ok() && send_raw(frame, a.size)) ++c_.accepts_sent;
  }

  void deliver(const std::uint8_t* inner, std::size_t n) noexcept {
    if (kUpCapacity - up_size_ < kInnerCapacity) {
      ++c_.up_full;
      return;
    }
    const wire::CobsResult e = wire::cobs_frame(inner, n, up_ + up_size_, kInnerCapacity);
    if (!e.ok()) return;
    up_size_ += e.size;
    ++c_.delivered;
  }

  bool seal_out(const std::uint8_t* inner, std::size_t n) noexcept {
    if (!session_.established()) {
      ++c_.tx_no_session;
      return false;
    }
    std::uint8_t frame[wire::kMaxSessionFrameSize];
    const wire::Sealed s = session_.seal(inner, n, frame, sizeof frame);
    if (!s.ok()) {
      ++c_.tx_no_session;
      return false;
    }
    if (!send_raw(frame, s.size)) return false;
    ++c_.sealed_out;
    return true;
  }

  /// COBS-encodes and writes a frame between delimiters (write_frame).
  bool send_raw(const std::uint8_t* frame, std::size_t n) noexcept {
    std::uint8_t enc[kRawCapacity];
    const wire::CobsResult r = wire::cobs_frame(frame, n, enc, sizeof enc);
    if (!r.ok()) return false;
    if (write_frame(raw_, enc, r.size)) return true;
    ++c_.tx_short;
    return false;
  }

  SerialPort& raw_;
  wire::Session<Mac>& session_;
  NonceSource& nonces_;
  Policy policy_;
  std::size_t max_raw_;
  wire::CobsStreamDecoder<kRawCapacity> rx_{};
  wire::CobsStreamDecoder<kInnerCapacity> tx_{};
  std::uint8_t up_[kUpCapacity] = {};
  std::size_t up_size_ = 0;
  SessionPortCounters c_{};
  void (*hook_)(void*) = nullptr;
  void* hook_ctx_ = nullptr;
  std::uint64_t sessions_seen_ = 0;
};

}  // namespace lieact::hal
