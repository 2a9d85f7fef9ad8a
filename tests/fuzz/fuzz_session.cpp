/// libFuzzer target: the wire v2 session (firmware/include/lieact/wire/session.hpp) under an
/// attacker who can record, replay, reorder, tamper with, truncate and inject frames in both
/// directions, but does not hold the key. The input is a script: each step's first byte picks
/// an operation, the following bytes its arguments.
///
/// Invariants: a frame is accepted only if it was sealed by the genuine peer, is delivered
/// unchanged, and its counter is above every counter accepted before in that direction (a
/// model of the receiver checks it); the accepted inner bytes are exactly the sealed ones;
/// injected and tampered frames are never accepted; every received frame is either accepted
/// or refused with one counted reason.
#include "fuzz_common.hpp"

#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact/wire/session.hpp>

#include <cstring>

namespace {

using namespace lieact::wire;
using Sess = Session<HmacSha256>;

constexpr std::uint8_t kKey[32] = {0x6c, 0x69, 0x65, 0x61, 0x63, 0x74, 0x2d, 0x66, 0x75, 0x7a, 0x7a,
                                   0x2d, 0x6b, 0x65, 0x79, 0x00, 0x13, 0x37, 0xc0, 0xde, 0x42, 0x99,
                                   0x10, 0x20, 0x30, 0x40, 0x50, 0x60, 0x70, 0x80, 0x90, 0xa0};
constexpr std::uint32_t kKeyId = 7;

struct Recorded {
  std::uint8_t bytes[kMaxSessionFrameSize];
  std::size_t size = 0;
  std::uint32_t counter = 0;
  std::uint32_t epoch = 0;  ///< handshake number the frame was sealed in
  std::size_t inner_size = 0;
};

/// One direction: its recorder and the model of its receiver.
struct Direction {
  Recorded rec[8];
  std::uint32_t next = 0;
  std::uint32_t model_last = 0;  ///< last counter the receiver accepted in the current epoch
};

class Script {
 public:
  Script(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  bool more() const { return at_ < n_; }
  std::uint8_t u8() { return at_ < n_ ? d_[at_++] : 0; }
  std::size_t rest(const std::uint8_t*& p) {
    p = d_ + at_;
    const std::size_t r = n_ - at_;
    at_ = n_;
    return r;
  }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t at_ = 0;
};

std::uint32_t total(const Sess& s) {
  const SessionCounters& c = s.counters();
  return static_cast<std::uint32_t>(c.opened) + c.refused_total();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Sess host(Role::Host);
  Sess ctrl(Role::Controller);
  LIEACT_FUZZ_REQUIRE(host.set_key(kKeyId, kKey, sizeof kKey) && ctrl.set_key(kKeyId, kKey, sizeof kKey));
  Direction h2c, c2h;
  std::uint32_t epoch = 0;       // handshakes the host completed
  std::uint32_t ctrl_epoch = 0;  // the epoch the controller's current session belongs to
  std::uint8_t nonce[kNonceSize];
  std::uint8_t buf[kMaxSessionFrameSize + 8];
  std::uint8_t inner[kMaxFrameSize];
  std::uint64_t handshake_frames_to_host = 0;
  std::uint64_t hellos_to_ctrl = 0;

  // The nonces depend on the whole input (its CRC), as real ones are unpredictable: otherwise
  // the fuzzer learns a frame sealed in one execution (the same deterministic session) and
  // injects it into the next, a "forgery" only a fixed nonce makes possible.
  const std::uint32_t mix = lieact::wire::crc32c(data, size);
  auto handshake = [&](std::uint8_t salt) {
    // Bytes 0..3 are the handshake number: nonces never repeat within an execution (a
    // repeated pair of nonces would, as documented, make an old session's frames valid again;
    // 8-bit nonce arithmetic let the fuzzer find that after 128 handshakes).
    for (std::size_t i = 0; i < kNonceSize; ++i)
      nonce[i] = i < 4 ? static_cast<std::uint8_t>(epoch >> (8 * i))
                       : static_cast<std::uint8_t>(salt + 3 * i + (mix >> (8 * (i % 4))));
    const Sealed h = host.hello(nonce, buf, sizeof buf);
    LIEACT_FUZZ_REQUIRE(h.ok());
    const Received rh = ctrl.receive(buf, h.size);
    ++hellos_to_ctrl;
    LIEACT_FUZZ_REQUIRE(rh.ok() && rh.reply_needed);
    for (std::size_t i = 0; i < kNonceSize; ++i)
      nonce[i] = i < 4 ? static_cast<std::uint8_t>(epoch >> (8 * i))
                       : static_cast<std::uint8_t>(~salt + 5 * i + (mix >> (8 * ((i + 1) % 4))));
    const Sealed a = ctrl.accept(nonce, buf, sizeof buf);
    LIEACT_FUZZ_REQUIRE(a.ok());
    const Received ra = host.receive(buf, a.size);
    ++handshake_frames_to_host;
    LIEACT_FUZZ_REQUIRE(ra.ok() && ra.session_changed);
    ++epoch;
    c2h.model_last = 0;  // the host is on the new session at once; the controller on its first frame
  };

  // Delivers frame f (as recorded, or changed) from one side to the other and checks the
  // outcome against the model. genuine: the bytes are exactly what the sender sealed.
  auto deliver = [&](Direction& dir, Sess& to, const std::uint8_t* f, std::size_t n, const Recorded* genuine) {
    const std::uint32_t before = total(to);
    const Received r = to.receive(f, n);
    LIEACT_FUZZ_REQUIRE(total(to) == before + 1 || (r.ok() && r.kind != SessionKind::Data));
    if (!r.ok()) {
      LIEACT_FUZZ_REQUIRE(r.inner == nullptr);
      return;
    }
    // Only genuine Data frames may pass (a handshake frame fed here is a recorded Hello).
    LIEACT_FUZZ_REQUIRE(r.kind == SessionKind::Data);
    LIEACT_FUZZ_REQUIRE(genuine != nullptr);
    LIEACT_FUZZ_REQUIRE(r.inner == f + kSessionHeaderSize && r.inner_size == genuine->inner_size);
    LIEACT_FUZZ_REQUIRE(r.counter == genuine->counter);
    const bool to_ctrl = &to == &ctrl;
    const std::uint32_t cur = to_ctrl ? ctrl_epoch : epoch;
    if (to_ctrl && genuine->epoch != ctrl_epoch) {
      // The controller switches to the host's newest session on its first valid frame.
      LIEACT_FUZZ_REQUIRE(r.session_changed && genuine->epoch == epoch);
      ctrl_epoch = epoch;
      dir.model_last = 0;
    } else {
      LIEACT_FUZZ_REQUIRE(genuine->epoch == cur);
    }
    LIEACT_FUZZ_REQUIRE(r.counter > dir.model_last);
    dir.model_last = r.counter;
  };

  handshake(0x11);
  ctrl_epoch = 0;  // pending until the first host frame
  Script s(data, size);
  while (s.more()) {
    const std::uint8_t op = s.u8();
    const bool from_host = (op & 0x80u) == 0;
    Direction& dir = from_host ? h2c : c2h;
    Sess& sender = from_host ? host : ctrl;
    Sess& receiver = from_host ? ctrl : host;
    Recorded& slot = dir.rec[s.u8() % 8];
    switch (op & 0x07u) {
      case 0: {  // seal a frame and record it (it may never be delivered: lost)
        ClockSyncRequest q;
        q.t1 = s.u8();
        const Encoded e = encode_clock_request(q, s.u8(), inner, sizeof inner);
        LIEACT_FUZZ_REQUIRE(e.ok());
        const Sealed sl = sender.seal(inner, e.size, slot.bytes, sizeof slot.bytes);
        if (!sender.established()) {
          LIEACT_FUZZ_REQUIRE(!sl.ok());
          break;
        }
        LIEACT_FUZZ_REQUIRE(sl.ok());
        slot.size = sl.size;
        slot.counter = sender.last_sent();
        slot.epoch = from_host ? epoch : ctrl_epoch;
        slot.inner_size = e.size;
        break;
      }
      case 1:  // deliver a recorded frame unchanged (first delivery, replay or reorder)
        if (slot.size != 0) deliver(dir, receiver, slot.bytes, slot.size, &slot);
        break;
      case 2: {  // tamper: xor a byte at a chosen position, then deliver
        if (slot.size == 0) break;
        std::memcpy(buf, slot.bytes, slot.size);
        const std::size_t at = s.u8() % slot.size;
        const std::uint8_t x = s.u8();
        buf[at] = static_cast<std::uint8_t>(buf[at] ^ (x == 0 ? 1 : x));
        deliver(dir, receiver, buf, slot.size, nullptr);
        break;
      }
      case 3: {  // truncate or extend
        if (slot.size == 0) break;
        std::memcpy(buf, slot.bytes, slot.size);
        const std::size_t n = s.u8() % (slot.size + 8);
        if (n == slot.size) break;
        for (std::size_t i = slot.size; i < n; ++i) buf[i] = s.u8();
        deliver(dir, receiver, buf, n, nullptr);
        break;
      }
      case 4: {  // inject attacker bytes (a length byte, then the bytes)
        const std::size_t n = s.u8() % (kMaxSessionFrameSize + 8);
        for (std::size_t i = 0; i < n; ++i) buf[i] = s.u8();
        deliver(dir, receiver, buf, n, nullptr);
        break;
      }
      case 5:  // a new handshake
        handshake(s.u8());
        break;
      case 6: {  // splice: the header of one recorded frame, the body and tag of another
        const Recorded& other = dir.rec[s.u8() % 8];
        if (slot.size == 0 || other.size != slot.size || std::memcmp(slot.bytes, other.bytes, slot.size) == 0) break;
        std::memcpy(buf, slot.bytes, kSessionHeaderSize);
        std::memcpy(buf + kSessionHeaderSize, other.bytes + kSessionHeaderSize, slot.size - kSessionHeaderSize);
        if (std::memcmp(buf, other.bytes, slot.size) == 0 || std::memcmp(buf, slot.bytes, slot.size) == 0) break;
        deliver(dir, receiver, buf, slot.size, nullptr);
        break;
      }
      default: {  // the rest of the input as one frame, to either side
        const std::uint8_t* p = nullptr;
        const std::size_t n = s.rest(p);
        deliver(dir, receiver, p, n, nullptr);
        break;
      }
    }
  }
  // Every frame received is accepted (Data), a completed handshake step, or refused.
  LIEACT_FUZZ_REQUIRE(ctrl.counters().received == total(ctrl) + ctrl.counters().hellos);
  LIEACT_FUZZ_REQUIRE(ctrl.counters().hellos == hellos_to_ctrl);
  LIEACT_FUZZ_REQUIRE(host.counters().received == total(host) + host.counters().sessions);
  LIEACT_FUZZ_REQUIRE(host.counters().sessions == handshake_frames_to_host);
  return 0;
}
