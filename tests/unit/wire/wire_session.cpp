/// Wire v2 session (firmware/include/lieact/wire/session.hpp) and its MAC backend.
/// References: the RFC 4231 HMAC-SHA256 vectors through the backend; on the host also
/// mbedTLS's own md-layer HMAC (an implementation independent of the composition) for seeded
/// random keys and messages, and for the tags of frames built here byte by byte from the
/// layout in docs/wire.md. Attacks: tampered (every bit), replayed, reordered, truncated (every
/// length), extended, wrong key, wrong key id, other session, reflected, counter at the end
/// of its range, forged and replayed status; each refusal has its reason and is counted.

#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact/wire/session.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <lieact/board/wire_key.hpp>  // generated from tests/unit/data/wire_test.key

#include <cstdint>
#include <cstring>

#if defined(LIEACT_SESSION_MD_REFERENCE)
#include <mbedtls/md.h>
#endif

using namespace lieact::wire;
using lieact::test::Rng;
using lieact::test::rng_for;
using Sess = Session<HmacSha256>;

namespace {

using lieact::test::cases;

std::size_t from_hex(const char* hex, std::uint8_t* out) {
  auto nib = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return c - 'A' + 10;
  };
  std::size_t n = 0;
  for (; hex[0] != 0 && hex[1] != 0; hex += 2) out[n++] = static_cast<std::uint8_t>(nib(hex[0]) * 16 + nib(hex[1]));
  return n;
}

bool hmac_once(const std::uint8_t* key, std::size_t kn, const std::uint8_t* m, std::size_t n, std::uint8_t* out) {
  HmacSha256 h;
  return h.set_key(key, kn) && h.update(m, n) && h.finish(out);
}

/// The reference tag of a frame: HMAC over the message m assembled by the caller. On the host
/// it is mbedTLS's md HMAC (independent of the backend under test), elsewhere the backend,
/// which the RFC vectors check on that target.
void ref_hmac(const std::uint8_t* key, std::size_t kn, const std::uint8_t* m, std::size_t n, std::uint8_t* out) {
#if defined(LIEACT_SESSION_MD_REFERENCE)
  LIEACT_CHECK(mbedtls_md_hmac(mbedtls_md_info_from_type(MBEDTLS_MD_SHA256), key, kn, m, n, out) == 0);
#else
  LIEACT_CHECK(hmac_once(key, kn, m, n, out));
#endif
}

const std::uint8_t kKey[32] = {0x4c, 0x69, 0x65, 0x61, 0x63, 0x74, 0x2d, 0x74, 0x65, 0x73, 0x74,
                               0x2d, 0x6b, 0x65, 0x79, 0x2d, 0x30, 0x31, 0x9a, 0x3b, 0x77, 0xe2,
                               0x10, 0x55, 0xc4, 0x8f, 0x02, 0xd1, 0x6e, 0xaa, 0x39, 0x5b};
const std::uint8_t kOtherKey[32] = {0x01, 0x23, 0x45, 0x67, 0x89, 0xab, 0xcd, 0xef, 0xfe, 0xdc, 0xba,
                                    0x98, 0x76, 0x54, 0x32, 0x10, 0x0f, 0x1e, 0x2d, 0x3c, 0x4b, 0x5a,
                                    0x69, 0x78, 0x87, 0x96, 0xa5, 0xb4, 0xc3, 0xd2, 0xe1, 0xf0};
constexpr std::uint32_t kKeyId = 0x0A0B0C0Du;

void fill_nonce(std::uint8_t* n, std::uint8_t base) {
  for (std::size_t i = 0; i < kNonceSize; ++i) n[i] = static_cast<std::uint8_t>(base + 7 * i);
}

/// Host and controller with a completed handshake (nonces from base values hb and cb).
struct Pair {
  Sess host{Role::Host};
  Sess ctrl{Role::Controller};
  std::uint8_t nh[kNonceSize] = {};
  std::uint8_t nc[kNonceSize] = {};

  bool connect(std::uint8_t hb = 0x11, std::uint8_t cb = 0x80) {
    fill_nonce(nh, hb);
    fill_nonce(nc, cb);
    std::uint8_t buf[kMaxSessionFrameSize];
    const Sealed h = host.hello(nh, buf, sizeof buf);
    if (!h.ok()) return false;
    const Received rh = ctrl.receive(buf, h.size);
    if (!rh.ok() || rh.kind != SessionKind::Hello || !rh.reply_needed) return false;
    const Sealed a = ctrl.accept(nc, buf, sizeof buf);
    if (!a.ok()) return false;
    const Received ra = host.receive(buf, a.size);
    if (!ra.ok() || ra.kind != SessionKind::Accept || !ra.session_changed || !host.established()) return false;
    // The host's first Data frame (here a clock-sync request, as a host starts with) makes
    // the session current on the controller, which then may send status.
    std::uint8_t inner[kMaxFrameSize];
    const Encoded q = encode_clock_request(ClockSyncRequest{}, 0, inner, sizeof inner);
    const Sealed s = host.seal(inner, q.size, buf, sizeof buf);
    if (!q.ok() || !s.ok()) return false;
    const Received rq = ctrl.receive(buf, s.size);
    return rq.ok() && rq.session_changed && ctrl.established();
  }
  bool keyed(const std::uint8_t* hk = kKey, std::uint32_t hid = kKeyId) {
    return host.set_key(hid, hk, 32) && ctrl.set_key(kKeyId, kKey, 32);
  }
};

/// A v1 command frame (stop, or a gripper command) with the given v1 sequence number.
std::size_t v1_command(std::uint8_t* out, std::uint32_t seq, CommandKind kind = CommandKind::Stop) {
  Command<double> c;
  c.kind = kind;
  c.stamp = 1000 + seq;
  c.gripper_width = 0.04;
  const Encoded e = encode_command(c, seq, out, kMaxFrameSize);
  LIEACT_CHECK(e.ok());
  return e.size;
}

std::size_t v1_status(std::uint8_t* out, std::uint32_t seq, WireState state) {
  Status<double> s;
  s.time = 5000 + seq;
  s.state = state;
  const Encoded e = encode_status(s, seq, out, kMaxFrameSize);
  LIEACT_CHECK(e.ok());
  return e.size;
}

/// Builds a Data frame byte by byte from the documented layout (independent of Session).
std::size_t ref_data_frame(const std::uint8_t* key, std::uint32_t key_id, std::uint8_t dir,
                           const std::uint8_t* nh, const std::uint8_t* nc, std::uint32_t counter,
                           const std::uint8_t* inner, std::size_t n, std::uint8_t* out) {
  out[0] = 2;
  out[1] = 3;
  out[2] = static_cast<std::uint8_t>(n);
  out[3] = static_cast<std::uint8_t>(n >> 8);
  for (int k = 0; k < 4; ++k) out[4 + k] = static_cast<std::uint8_t>(key_id >> (8 * k));
  for (int k = 0; k < 4; ++k) out[8 + k] = static_cast<std::uint8_t>(counter >> (8 * k));
  std::memcpy(out + 12, inner, n);
  std::uint8_t m[8 + 1 + 32 + kMaxSessionFrameSize];
  std::memcpy(m, "lieactv2", 8);
  m[8] = dir;
  std::memcpy(m + 9, nh, 16);
  std::memcpy(m + 25, nc, 16);
  std::memcpy(m + 41, out, 12 + n);
  std::uint8_t mac[32];
  ref_hmac(key, 32, m, 41 + 12 + n, mac);
  std::memcpy(out + 12 + n, mac, 16);
  return 12 + n + 16;
}

bool same(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

std::uint32_t refused(const Sess& s, SessionError e) { return s.counters().refused[static_cast<std::size_t>(e)]; }

}  // namespace

// ---------------------------------------------------------------------------------------
// MAC backend

LIEACT_TEST(hmac_sha256_rfc4231_vectors) {
  struct V {
    const char* key;
    const char* data;
    const char* mac;
  };
  // RFC 4231 section 4, test cases 1-4, 6, 7 (keys and data in hex).
  static const V v[] = {
      {"0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b0b", "4869205468657265",
       "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7"},
      {"4a656665", "7768617420646f2079612077616e7420666f72206e6f7468696e673f",
       "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"},
      {"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
       "dddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddddd",
       "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe"},
      {"0102030405060708090a0b0c0d0e0f10111213141516171819",
       "cdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcdcd",
       "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b"},
      {"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
       "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
       "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
       "54657374205573696e67204c6172676572205468616e20426c6f636b2d53697a65204b6579202d2048617368204b6579"
       "204669727374",
       "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54"},
      {"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
       "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa"
       "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa",
       "5468697320697320612074657374207573696e672061206c6172676572207468616e20626c6f636b2d73697a65206b65"
       "7920616e642061206c6172676572207468616e20626c6f636b2d73697a6520646174612e20546865206b6579206e6565"
       "647320746f20626520686173686564206265666f7265206265696e6720757365642062792074686520484d414320616c"
       "676f726974686d2e",
       "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2"},
  };
  for (const V& t : v) {
    std::uint8_t key[160], data[200], want[32], got[32];
    const std::size_t kn = from_hex(t.key, key);
    const std::size_t dn = from_hex(t.data, data);
    LIEACT_CHECK(from_hex(t.mac, want) == 32);
    LIEACT_CHECK(hmac_once(key, kn, data, dn, got));
    LIEACT_CHECK(same(got, want, 32));
    // Byte-by-byte feeding and a copy of the keyed state give the same tag.
    HmacSha256 keyed;
    LIEACT_CHECK(keyed.set_key(key, kn));
    HmacSha256 a = keyed;
    for (std::size_t i = 0; i < dn; ++i) LIEACT_CHECK(a.update(data + i, 1));
    LIEACT_CHECK(a.finish(got));
    LIEACT_CHECK(same(got, want, 32));
    HmacSha256 b = keyed;
    LIEACT_CHECK(b.update(data, dn) && b.finish(got));
    LIEACT_CHECK(same(got, want, 32));
  }
  // Test case 5: output truncated to 128 bits.
  std::uint8_t key[20], data[40], want[16], got[32];
  std::memset(key, 0x0c, sizeof key);
  const std::size_t dn = from_hex("546573742057697468205472756e636174696f6e", data);
  LIEACT_CHECK(from_hex("a3b6167473100ee06e0c796c2955552b", want) == 16);
  LIEACT_CHECK(hmac_once(key, sizeof key, data, dn, got));
  LIEACT_CHECK(same(got, want, 16));
  // A consumed or wiped backend refuses to produce a tag.
  HmacSha256 h;
  LIEACT_CHECK(!h.update(data, 1));
  LIEACT_CHECK(h.set_key(key, sizeof key) && h.finish(got));
  LIEACT_CHECK(!h.finish(got));
}

#if defined(LIEACT_SESSION_MD_REFERENCE)
LIEACT_TEST(hmac_sha256_matches_mbedtls_md_hmac) {
  Rng rng = rng_for(0x5e55);
  std::uint8_t key[200], msg[400], want[32], got[32];
  for (int c = 0; c < cases(2000, 0); ++c) {
    const std::size_t kn = rng.below(sizeof key + 1);
    const std::size_t mn = rng.below(sizeof msg + 1);
    for (std::size_t i = 0; i < kn; ++i) key[i] = static_cast<std::uint8_t>(rng.next_u64());
    for (std::size_t i = 0; i < mn; ++i) msg[i] = static_cast<std::uint8_t>(rng.next_u64());
    LIEACT_CHECK(mbedtls_md_hmac(mbedtls_md_info_from_type(MBEDTLS_MD_SHA256), key, kn, msg, mn, want) == 0);
    HmacSha256 h;
    LIEACT_CHECK(h.set_key(key, kn));
    const std::size_t cut = mn == 0 ? 0 : rng.below(static_cast<std::uint32_t>(mn));
    LIEACT_CHECK(h.update(msg, cut) && h.update(msg + cut, mn - cut) && h.finish(got));
    LIEACT_CHECK(same(got, want, 32));
  }
}
#endif

// ---------------------------------------------------------------------------------------
// Layout and handshake

LIEACT_TEST(session_handshake_layout_and_tags) {
  Sess host(Role::Host);
  Sess ctrl(Role::Controller);
  LIEACT_CHECK(host.set_key(kKeyId, kKey, sizeof kKey));
  LIEACT_CHECK(ctrl.set_key(kKeyId, kKey, sizeof kKey));
  std::uint8_t nh[16], nc[16], hello[kMaxSessionFrameSize], acc[kMaxSessionFrameSize];
  fill_nonce(nh, 0x21);
  fill_nonce(nc, 0x9c);
  const Sealed h = host.hello(nh, hello, sizeof hello);
  LIEACT_CHECK(h.ok() && h.size == 44 && h.size == kHelloFrameSize);
  const std::uint8_t head[12] = {2, 1, 16, 0, 0x0D, 0x0C, 0x0B, 0x0A, 0, 0, 0, 0};
  LIEACT_CHECK(same(hello, head, 12));
  LIEACT_CHECK(same(hello + 12, nh, 16));
  std::uint8_t m[200], mac[32];
  std::memcpy(m, "lieactv2", 8);
  m[8] = 0;
  std::memcpy(m + 9, hello, 28);
  ref_hmac(kKey, 32, m, 37, mac);
  LIEACT_CHECK(same(hello + 28, mac, 16));

  LIEACT_CHECK(!ctrl.established());
  const Received rh = ctrl.receive(hello, h.size);
  LIEACT_CHECK(rh.ok() && rh.kind == SessionKind::Hello && rh.reply_needed);
  const Sealed a = ctrl.accept(nc, acc, sizeof acc);
  LIEACT_CHECK(a.ok() && a.size == 60 && a.size == kAcceptFrameSize);
  const std::uint8_t ahead[12] = {2, 2, 32, 0, 0x0D, 0x0C, 0x0B, 0x0A, 0, 0, 0, 0};
  LIEACT_CHECK(same(acc, ahead, 12));
  LIEACT_CHECK(same(acc + 12, nh, 16) && same(acc + 28, nc, 16));
  m[8] = 1;
  std::memcpy(m + 9, acc, 44);
  ref_hmac(kKey, 32, m, 53, mac);
  LIEACT_CHECK(same(acc + 44, mac, 16));
  // The controller has only a pending session until the first host Data frame.
  LIEACT_CHECK(!ctrl.established());
  const Received ra = host.receive(acc, a.size);
  LIEACT_CHECK(ra.ok() && ra.kind == SessionKind::Accept && ra.session_changed && host.established());
  // A replayed Accept no longer answers a Hello.
  LIEACT_CHECK(host.receive(acc, a.size).error == SessionError::StaleHandshake);

  // A command: Session's Data frame equals the byte-by-byte reference.
  std::uint8_t inner[kMaxFrameSize], out[kMaxSessionFrameSize], ref[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 7, CommandKind::Gripper);
  const Sealed s = host.seal(inner, n, out, sizeof out);
  LIEACT_CHECK(s.ok() && s.size == n + 28);
  const std::size_t rn = ref_data_frame(kKey, kKeyId, 0, nh, nc, 1, inner, n, ref);
  LIEACT_CHECK(rn == s.size && same(out, ref, rn));
  const Received rc = ctrl.receive(out, s.size);
  LIEACT_CHECK(rc.ok() && rc.kind == SessionKind::Data && rc.session_changed && rc.counter == 1);
  LIEACT_CHECK(ctrl.established());
  LIEACT_CHECK(rc.inner_size == n && same(rc.inner, inner, n));
  const Decoded<Command<double>> dc = decode_command<double>(rc.inner, rc.inner_size);
  LIEACT_CHECK(dc.ok() && dc.value.kind == CommandKind::Gripper && dc.sequence == 7);

  // Status back, direction 1.
  const std::size_t sn = v1_status(inner, 3, WireState::Moving);
  const Sealed st = ctrl.seal(inner, sn, out, sizeof out);
  LIEACT_CHECK(st.ok());
  const std::size_t srn = ref_data_frame(kKey, kKeyId, 1, nh, nc, 1, inner, sn, ref);
  LIEACT_CHECK(srn == st.size && same(out, ref, srn));
  const Received rs = host.receive(out, st.size);
  LIEACT_CHECK(rs.ok() && !rs.session_changed);
  const Decoded<Status<double>> ds = decode_status<double>(rs.inner, rs.inner_size);
  LIEACT_CHECK(ds.ok() && ds.value.state == WireState::Moving);
  LIEACT_CHECK(host.counters().sessions == 1 && ctrl.counters().sessions == 1);
  LIEACT_CHECK(host.counters().refused_total() == 1 && ctrl.counters().refused_total() == 0);
}

LIEACT_TEST(session_refuses_before_keys_and_handshake) {
  Sess host(Role::Host);
  Sess ctrl(Role::Controller);
  std::uint8_t nh[16], buf[kMaxSessionFrameSize], inner[kMaxFrameSize];
  fill_nonce(nh, 1);
  LIEACT_CHECK(host.hello(nh, buf, sizeof buf).error == SessionError::NoKey);
  LIEACT_CHECK(!host.set_key(kKeyId, kKey, 15));  // shorter than 128 bits
  LIEACT_CHECK(!host.set_key(kKeyId, kKey, 65));
  LIEACT_CHECK(!host.set_key(kKeyId, nullptr, 32));
  LIEACT_CHECK(host.set_key(kKeyId, kKey, 32) && ctrl.set_key(kKeyId, kKey, 32));
  const std::size_t n = v1_command(inner, 1);
  LIEACT_CHECK(host.seal(inner, n, buf, sizeof buf).error == SessionError::NoSession);
  LIEACT_CHECK(host.accept(nh, buf, sizeof buf).error == SessionError::UnexpectedKind);
  LIEACT_CHECK(ctrl.hello(nh, buf, sizeof buf).error == SessionError::UnexpectedKind);
  LIEACT_CHECK(ctrl.accept(nh, buf, sizeof buf).error == SessionError::NoSession);  // no Hello yet
  // A Data frame with a valid tag for some (Nh, Nc) the controller never agreed to.
  std::uint8_t nc[16], frame[kMaxSessionFrameSize];
  fill_nonce(nc, 2);
  const std::size_t fn = ref_data_frame(kKey, kKeyId, 0, nh, nc, 1, inner, n, frame);
  LIEACT_CHECK(ctrl.receive(frame, fn).error == SessionError::NoSession);
  // The controller does not take an Accept, the host does not take a Hello.
  LIEACT_CHECK(host.hello(nh, buf, sizeof buf).ok());
  LIEACT_CHECK(host.receive(buf, kHelloFrameSize).error == SessionError::UnexpectedKind);
  LIEACT_CHECK(refused(ctrl, SessionError::NoSession) == 1);
  LIEACT_CHECK(host.seal(inner, n, buf, 20).error == SessionError::NoSession);
  // Buffer too small and a non-frame inner length.
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  LIEACT_CHECK(p.host.seal(inner, n, buf, n + 27).error == SessionError::BufferTooSmall);
  LIEACT_CHECK(p.host.seal(inner, 11, buf, sizeof buf).error == SessionError::BadLength);
  LIEACT_CHECK(p.host.seal(inner, kMaxFrameSize + 1, buf, sizeof buf).error == SessionError::BadLength);
}

// ---------------------------------------------------------------------------------------
// Attacks

LIEACT_TEST(session_refuses_every_tampered_bit) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  std::uint8_t inner[kMaxFrameSize], frame[kMaxSessionFrameSize], bad[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 1, CommandKind::Gripper);
  Sealed s = p.host.seal(inner, n, frame, sizeof frame);
  LIEACT_CHECK(s.ok());
  std::uint32_t refusals = 0;
  for (std::size_t byte = 0; byte < s.size; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::memcpy(bad, frame, s.size);
      bad[byte] = static_cast<std::uint8_t>(bad[byte] ^ (1u << bit));
      const Received r = p.ctrl.receive(bad, s.size);
      LIEACT_CHECK(!r.ok());
      if (!r.ok()) ++refusals;
      // A flip in the authenticated part or the tag is a tag failure; flips in the version,
      // kind, length or key id are caught by the structure checks first.
      if (byte >= 8) LIEACT_CHECK(r.error == SessionError::BadTag);
    }
  }
  LIEACT_CHECK(p.ctrl.counters().refused_total() == refusals);
  LIEACT_CHECK(refusals == 8 * s.size);
  // Nothing advanced: the genuine frame is still accepted.
  LIEACT_CHECK(p.ctrl.receive(frame, s.size).ok());
  LIEACT_CHECK(p.ctrl.counters().opened == 2);
}

LIEACT_TEST(session_refuses_replayed_and_reordered) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  std::uint8_t inner[kMaxFrameSize];
  std::uint8_t f[4][kMaxSessionFrameSize];
  std::size_t fn[4];
  for (int i = 0; i < 4; ++i) {
    const std::size_t n = v1_command(inner, static_cast<std::uint32_t>(10 + i));
    const Sealed s = p.host.seal(inner, n, f[i], sizeof f[i]);
    LIEACT_CHECK(s.ok());
    fn[i] = s.size;
  }
  LIEACT_CHECK(p.ctrl.receive(f[0], fn[0]).ok());
  LIEACT_CHECK(p.ctrl.receive(f[0], fn[0]).error == SessionError::Replayed);
  LIEACT_CHECK(p.ctrl.receive(f[2], fn[2]).ok());  // a gap is allowed (frame 1 lost)
  LIEACT_CHECK(p.ctrl.receive(f[1], fn[1]).error == SessionError::Reordered);  // went back
  LIEACT_CHECK(p.ctrl.receive(f[2], fn[2]).error == SessionError::Replayed);
  LIEACT_CHECK(p.ctrl.receive(f[0], fn[0]).error == SessionError::Reordered);
  LIEACT_CHECK(p.ctrl.receive(f[3], fn[3]).ok());
  LIEACT_CHECK(p.ctrl.last_received() == 5);  // 1 was the handshake's first frame
  LIEACT_CHECK(refused(p.ctrl, SessionError::Replayed) == 2);
  LIEACT_CHECK(refused(p.ctrl, SessionError::Reordered) == 2);
  LIEACT_CHECK(p.ctrl.counters().opened == 4);
  // Counter 0 is never valid, even with a correct tag.
  std::uint8_t z[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 99);
  const std::size_t zn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 0, inner, n, z);
  LIEACT_CHECK(p.ctrl.receive(z, zn).error == SessionError::Reordered);
}

LIEACT_TEST(session_refuses_truncated_and_extended) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  std::uint8_t inner[kMaxFrameSize], frame[kMaxSessionFrameSize + 1];
  Status<double> st;
  const Encoded e = encode_status(st, 1, inner, sizeof inner);  // the longest v1 frame
  LIEACT_CHECK(e.ok() && e.size == kMaxFrameSize);
  const Sealed s = p.ctrl.seal(inner, e.size, frame, sizeof frame);
  LIEACT_CHECK(s.ok() && s.size == kMaxSessionFrameSize);
  for (std::size_t len = 0; len < s.size; ++len) {
    const Received r = p.host.receive(frame, len);
    LIEACT_CHECK(r.error == SessionError::Truncated);
  }
  frame[s.size] = 0;
  LIEACT_CHECK(p.host.receive(frame, s.size + 1).error == SessionError::Oversized);
  // A shortened length field (the body then ends early): the tag no longer matches.
  std::uint8_t cut[kMaxSessionFrameSize];
  std::memcpy(cut, frame, s.size);
  cut[2] = static_cast<std::uint8_t>(cut[2] - 4);
  LIEACT_CHECK(p.host.receive(cut, s.size - 4).error == SessionError::BadTag);
  cut[2] = 200;  // beyond a v1 frame
  LIEACT_CHECK(p.host.receive(cut, s.size).error == SessionError::BadLength);
  LIEACT_CHECK(refused(p.host, SessionError::Truncated) == s.size);
  LIEACT_CHECK(p.host.receive(frame, s.size).ok());
}

LIEACT_TEST(session_refuses_wrong_key_and_key_id) {
  {  // Same key id, other key: the Hello's tag fails.
    Pair p;
    LIEACT_CHECK(p.keyed(kOtherKey, kKeyId));
    LIEACT_CHECK(!p.connect());
    LIEACT_CHECK(refused(p.ctrl, SessionError::BadTag) == 1);
  }
  {  // Other key id: refused before any MAC is computed.
    Pair p;
    LIEACT_CHECK(p.keyed(kKey, kKeyId + 1));
    LIEACT_CHECK(!p.connect());
    LIEACT_CHECK(refused(p.ctrl, SessionError::WrongKeyId) == 1);
  }
  {  // A session under the right key; Data frames made with the other key are refused.
    Pair p;
    LIEACT_CHECK(p.keyed() && p.connect());
    std::uint8_t inner[kMaxFrameSize], f[kMaxSessionFrameSize];
    const std::size_t n = v1_command(inner, 1);
    std::size_t fn = ref_data_frame(kOtherKey, kKeyId, 0, p.nh, p.nc, 2, inner, n, f);
    LIEACT_CHECK(p.ctrl.receive(f, fn).error == SessionError::BadTag);
    fn = ref_data_frame(kKey, kKeyId + 1, 0, p.nh, p.nc, 2, inner, n, f);
    LIEACT_CHECK(p.ctrl.receive(f, fn).error == SessionError::WrongKeyId);
    fn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 2, inner, n, f);
    LIEACT_CHECK(p.ctrl.receive(f, fn).ok());
  }
}

LIEACT_TEST(session_frames_of_another_session_and_reflections_are_refused) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect(0x11, 0x80));
  std::uint8_t inner[kMaxFrameSize], old_cmd[kMaxSessionFrameSize], refl[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 1, CommandKind::Reset);
  const Sealed s1 = p.host.seal(inner, n, old_cmd, sizeof old_cmd);
  LIEACT_CHECK(s1.ok() && p.ctrl.receive(old_cmd, s1.size).ok());
  // The host's own frame sent back to it (direction 0 under a direction-1 check).
  std::memcpy(refl, old_cmd, s1.size);
  LIEACT_CHECK(p.host.receive(refl, s1.size).error == SessionError::BadTag);

  // A replayed Hello of the running session opens a pending one but breaks nothing.
  std::uint8_t hello[kMaxSessionFrameSize], acc[kMaxSessionFrameSize], nh2[16], nc2[16];
  fill_nonce(nh2, 0x44);
  fill_nonce(nc2, 0xC3);
  const Sealed h = p.host.hello(nh2, hello, sizeof hello);
  LIEACT_CHECK(h.ok());
  LIEACT_CHECK(p.ctrl.receive(hello, h.size).reply_needed);
  LIEACT_CHECK(p.ctrl.receive(hello, h.size).reply_needed);  // replayed: answered again
  const Sealed a = p.ctrl.accept(nc2, acc, sizeof acc);
  LIEACT_CHECK(a.ok());
  // Until the host uses the new session, the old one still commands the controller.
  std::uint8_t f[kMaxSessionFrameSize];
  std::size_t fn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 3, inner, n, f);
  Received r = p.ctrl.receive(f, fn);
  LIEACT_CHECK(r.ok() && !r.session_changed);
  // The host switches; its first frame (counter 1) moves the controller to the new session.
  LIEACT_CHECK(p.host.receive(acc, a.size).session_changed);
  const Sealed s2 = p.host.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(s2.ok());
  r = p.ctrl.receive(f, s2.size);
  LIEACT_CHECK(r.ok() && r.session_changed && r.counter == 1);
  // Frames of the old session, new counters or not, are now refused.
  fn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 4, inner, n, f);
  LIEACT_CHECK(p.ctrl.receive(f, fn).error == SessionError::BadTag);
  LIEACT_CHECK(p.ctrl.receive(old_cmd, s1.size).error == SessionError::BadTag);
  LIEACT_CHECK(p.ctrl.counters().sessions == 2);
}

LIEACT_TEST(session_counter_never_wraps) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  std::uint8_t inner[kMaxFrameSize], f[kMaxSessionFrameSize], g[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 1);
  p.host.unchecked_set_counters(Sess::kLastCounter - 1u, 0);
  const Sealed a = p.host.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(a.ok());
  LIEACT_CHECK(p.host.last_sent() == 0xFFFFFFFFu);
  const Received r = p.ctrl.receive(f, a.size);
  LIEACT_CHECK(r.ok() && r.counter == 0xFFFFFFFFu);
  // The sender refuses to go on; the receiver refuses the wrapped counter and a repeat.
  LIEACT_CHECK(p.host.seal(inner, n, g, sizeof g).error == SessionError::CounterExhausted);
  LIEACT_CHECK(p.host.seal(inner, n, g, sizeof g).error == SessionError::CounterExhausted);
  std::size_t gn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 0, inner, n, g);
  LIEACT_CHECK(p.ctrl.receive(g, gn).error == SessionError::Reordered);
  gn = ref_data_frame(kKey, kKeyId, 0, p.nh, p.nc, 1, inner, n, g);
  LIEACT_CHECK(p.ctrl.receive(g, gn).error == SessionError::Reordered);
  LIEACT_CHECK(p.ctrl.receive(f, a.size).error == SessionError::Replayed);
  // A new handshake gives fresh counters.
  LIEACT_CHECK(p.connect(0x51, 0x61));
  const Sealed b = p.host.seal(inner, n, g, sizeof g);
  LIEACT_CHECK(b.ok());
  const Received rb = p.ctrl.receive(g, b.size);
  LIEACT_CHECK(rb.ok() && rb.counter == 2 && !rb.session_changed);
}

LIEACT_TEST(session_status_is_authenticated) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  std::uint8_t inner[kMaxFrameSize], f[kMaxSessionFrameSize], stopped[kMaxSessionFrameSize];
  // A genuine "stopped" status, recorded by an attacker.
  std::size_t n = v1_status(inner, 1, WireState::Stopped);
  const Sealed s0 = p.ctrl.seal(inner, n, stopped, sizeof stopped);
  LIEACT_CHECK(s0.ok() && p.host.receive(stopped, s0.size).ok());
  n = v1_status(inner, 2, WireState::Moving);
  const Sealed s1 = p.ctrl.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(s1.ok() && p.host.receive(f, s1.size).ok());
  // Replaying the recorded "stopped" does not fool the host.
  LIEACT_CHECK(p.host.receive(stopped, s0.size).error == SessionError::Reordered);
  // A forged "stopped": a v1 status wrapped without the key, with a guessed tag.
  n = v1_status(inner, 3, WireState::Stopped);
  std::size_t fn = ref_data_frame(kOtherKey, kKeyId, 1, p.nh, p.nc, 100, inner, n, f);
  LIEACT_CHECK(p.host.receive(f, fn).error == SessionError::BadTag);
  // Swapping the state byte of a genuine frame (and fixing the inner CRC) is detected.
  n = v1_status(inner, 4, WireState::Moving);
  const Sealed s2 = p.ctrl.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(s2.ok());
  std::uint8_t bad[kMaxSessionFrameSize];
  std::memcpy(bad, f, s2.size);
  bad[12 + 8 + 8] = static_cast<std::uint8_t>(WireState::Stopped);
  const std::uint32_t crc = crc32c(bad + 12, 8 + kStatusPayload);
  for (int k = 0; k < 4; ++k) bad[12 + 8 + kStatusPayload + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(crc >> (8 * k));
  LIEACT_CHECK(decode_status<double>(bad + 12, n).ok());  // a valid v1 frame ...
  LIEACT_CHECK(p.host.receive(bad, s2.size).error == SessionError::BadTag);  // ... not authentic
  // A status of the previous session after a re-handshake.
  LIEACT_CHECK(p.connect(0x31, 0x71));
  LIEACT_CHECK(p.host.receive(f, s2.size).error == SessionError::BadTag);
  LIEACT_CHECK(refused(p.host, SessionError::BadTag) == 3);
}

LIEACT_TEST(session_random_garbage_is_never_accepted) {
  Pair p;
  LIEACT_CHECK(p.keyed() && p.connect());
  Rng rng = rng_for(0xB00F);
  std::uint8_t inner[kMaxFrameSize], f[kMaxSessionFrameSize];
  const std::size_t n = v1_command(inner, 1, CommandKind::Gripper);
  const Sealed s = p.host.seal(inner, n, f, sizeof f);
  LIEACT_CHECK(s.ok());
  std::uint8_t g[kMaxSessionFrameSize];
  int accepted = 0;
  for (int c = 0; c < cases(20000, 2000); ++c) {
    std::size_t len = rng.below(kMaxSessionFrameSize + 1);
    if (c % 2 == 0) {  // a plausible header, random everything else
      std::memcpy(g, f, s.size);
      len = s.size;
      for (int k = 0; k < 1 + static_cast<int>(rng.below(6)); ++k) g[12 + rng.below(static_cast<std::uint32_t>(len - 12))] ^= static_cast<std::uint8_t>(1 + rng.below(255));
    } else {
      for (std::size_t i = 0; i < len; ++i) g[i] = static_cast<std::uint8_t>(rng.next_u64());
    }
    if (p.ctrl.receive(g, len).ok()) ++accepted;
  }
  LIEACT_CHECK(accepted == 0);
  LIEACT_CHECK(p.ctrl.counters().opened == 1);
  LIEACT_CHECK(p.ctrl.receive(f, s.size).ok());
}

LIEACT_TEST(session_key_embedded_at_build_time) {
  namespace wk = lieact::board::wire_key;
  LIEACT_CHECK(wk::kKeyId == 0x2Au);
  LIEACT_CHECK(wk::kKeySize == 32);
  for (std::size_t i = 0; i < wk::kKeySize; ++i) LIEACT_CHECK(wk::kKey[i] == i);
  Sess host(Role::Host);
  Sess ctrl(Role::Controller);
  LIEACT_CHECK(host.set_key(wk::kKeyId, wk::kKey, wk::kKeySize));
  LIEACT_CHECK(ctrl.set_key(wk::kKeyId, wk::kKey, wk::kKeySize));
  std::uint8_t nh[16], buf[kMaxSessionFrameSize];
  fill_nonce(nh, 3);
  const Sealed h = host.hello(nh, buf, sizeof buf);
  LIEACT_CHECK(h.ok() && ctrl.receive(buf, h.size).reply_needed);
}
