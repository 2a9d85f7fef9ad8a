/// hal/ipv4 (lieact/hal/ipv4/stack.hpp) against frames built here, independently of the stack:
/// Ethernet II, ARP (RFC 826), IPv4 (RFC 791), ICMP (RFC 792) and UDP (RFC 768) written out
/// from the public layouts by this file's own builders, checksums by this file's own RFC 1071
/// sum (32-bit words into a 64-bit accumulator, folded at the end; the stack sums 16-bit
/// words), a known answer (RFC 1071 section 3) and literal frames as Linux sends them. A fake
/// FrameDevice (queue of received frames, log of sent ones) and a clock advanced by hand; two
/// stacks back to back through an in-memory wire; a seeded flood of mutated frames; the
/// DatagramSocket contract over two stacks.
#include <lieact/hal/ipv4/stack.hpp>
#include <lieact_test/test.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>

#include "hal_contract/datagram.hpp"

namespace {

using namespace lieact::hal;
using namespace lieact::hal::ipv4;
using lieact::TimeNs;

constexpr std::size_t kMaxFrame = 1514;
using Mac = std::array<std::uint8_t, 6>;

constexpr Mac kOurMac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x02};
constexpr Mac kPeerMac = {0x52, 0x54, 0x00, 0x12, 0x34, 0x56};
constexpr Mac kPeer2Mac = {0x52, 0x54, 0x00, 0xAB, 0xCD, 0xEF};
constexpr Mac kGwMac = {0x00, 0x1B, 0x21, 0x0A, 0x0B, 0x0C};
constexpr Mac kOtherMac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x99};
constexpr Mac kAllMac = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
constexpr Mac kZeroMac = {0, 0, 0, 0, 0, 0};
constexpr std::uint32_t kOurIp = 0x0A000002u;   // 10.0.0.2
constexpr std::uint32_t kPeerIp = 0x0A000001u;  // 10.0.0.1
constexpr std::uint32_t kPeer2Ip = 0x0A000003u;
constexpr std::uint32_t kGwIp = 0x0A0000FEu;
constexpr std::uint32_t kFarIp = 0xC0A80107u;   // 192.168.1.7
constexpr std::uint32_t kSubnetBcast = 0x0A0000FFu;
constexpr std::uint16_t kPort = 10000, kPeerPort = 10001;
constexpr TimeNs kMs = 1'000'000;

// ---------------------------------------------------------------------------------------------
// Frames and the test's own byte helpers, checksum, builders and parser.

struct Frame {
  std::array<std::uint8_t, kMaxFrame + 64> b{};
  std::size_t n = 0;
};

void w16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}
void w32(std::uint8_t* p, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) p[k] = static_cast<std::uint8_t>((v >> (24 - 8 * k)) & 0xFF);
}
std::uint32_t r16(const std::uint8_t* p) { return (static_cast<std::uint32_t>(p[0]) << 8) | p[1]; }
std::uint32_t r32(const std::uint8_t* p) { return (r16(p) << 16) | r16(p + 2); }
void wmac(std::uint8_t* p, const Mac& m) {
  for (std::size_t k = 0; k < 6; ++k) p[k] = m[k];
}
bool same(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k)
    if (a[k] != b[k]) return false;
  return true;
}

/// RFC 1071 ones' complement sum (folded, not complemented) of p[0..n): big-endian 32-bit
/// words (the tail zero-padded) into 64 bits, folded 64 -> 32 -> 16 with end-around carries.
std::uint16_t oc_sum(const std::uint8_t* p, std::size_t n) {
  std::uint64_t acc = 0;
  for (std::size_t k = 0; k < n; k += 4) {
    std::uint32_t w = 0;
    for (std::size_t j = 0; j < 4; ++j) w = (w << 8) | (k + j < n ? p[k + j] : 0u);
    acc += w;
  }
  while ((acc >> 32) != 0) acc = (acc & 0xFFFFFFFFull) + (acc >> 32);
  while ((acc >> 16) != 0) acc = (acc & 0xFFFFull) + (acc >> 16);
  return static_cast<std::uint16_t>(acc);
}
std::uint16_t oc_checksum(const std::uint8_t* p, std::size_t n) { return static_cast<std::uint16_t>(~oc_sum(p, n)); }

/// The UDP checksum over a pseudo header built out in bytes (RFC 768), then the segment.
std::uint16_t udp_checksum(std::uint32_t src, std::uint32_t dst, const std::uint8_t* seg, std::size_t n) {
  static std::uint8_t buf[12 + kMaxFrame];
  w32(buf, src);
  w32(buf + 4, dst);
  buf[8] = 0;
  buf[9] = 17;
  w16(buf + 10, static_cast<std::uint32_t>(n));
  for (std::size_t k = 0; k < n; ++k) buf[12 + k] = seg[k];
  return oc_checksum(buf, 12 + n);
}

void eth(Frame& f, const Mac& dst, const Mac& src, std::uint32_t type) {
  wmac(f.b.data(), dst);
  wmac(f.b.data() + 6, src);
  w16(f.b.data() + 12, type);
}

Frame arp(std::uint32_t op, const Mac& sha, std::uint32_t spa, const Mac& tha, std::uint32_t tpa, const Mac& dst) {
  Frame f;
  eth(f, dst, sha, 0x0806);
  std::uint8_t* a = f.b.data() + 14;
  w16(a, 1);
  w16(a + 2, 0x0800);
  a[4] = 6;
  a[5] = 4;
  w16(a + 6, op);
  wmac(a + 8, sha);
  w32(a + 14, spa);
  wmac(a + 18, tha);
  w32(a + 24, tpa);
  f.n = 42;
  return f;
}

struct IpOpts {
  std::uint32_t id = 0x1234;
  std::uint32_t flags = 0x4000;  // flags and fragment offset
  std::uint8_t ttl = 64;
  std::size_t options = 0;  // bytes of options (multiple of 4): NOPs then EOL
};

/// Ethernet + IPv4 header (with a valid checksum) + payload.
Frame ip(const Mac& dst_mac, const Mac& src_mac, std::uint32_t src, std::uint32_t dst, std::uint8_t proto,
         const std::uint8_t* payload, std::size_t n, const IpOpts& o = {}) {
  Frame f;
  eth(f, dst_mac, src_mac, 0x0800);
  std::uint8_t* h = f.b.data() + 14;
  const std::size_t hl = 20 + o.options;
  h[0] = static_cast<std::uint8_t>(0x40 | (hl / 4));
  h[1] = 0;
  w16(h + 2, static_cast<std::uint32_t>(hl + n));
  w16(h + 4, o.id);
  w16(h + 6, o.flags);
  h[8] = o.ttl;
  h[9] = proto;
  w16(h + 10, 0);
  w32(h + 12, src);
  w32(h + 16, dst);
  for (std::size_t k = 0; k < o.options; ++k) h[20 + k] = k + 1 < o.options ? 1 : 0;
  w16(h + 10, oc_checksum(h, hl));
  for (std::size_t k = 0; k < n; ++k) h[hl + k] = payload[k];
  f.n = 14 + hl + n;
  return f;
}

/// An ICMP message (type, code, 4 bytes rest of header, data) with its checksum.
std::size_t icmp(std::uint8_t* out, std::uint8_t type, std::uint8_t code, std::uint32_t rest, const std::uint8_t* data,
                 std::size_t n) {
  out[0] = type;
  out[1] = code;
  w16(out + 2, 0);
  w32(out + 4, rest);
  for (std::size_t k = 0; k < n; ++k) out[8 + k] = data[k];
  w16(out + 2, oc_checksum(out, 8 + n));
  return 8 + n;
}

Frame echo_request(const Mac& dst_mac, const Mac& src_mac, std::uint32_t src, std::uint32_t dst, std::uint32_t id_seq,
                   const std::uint8_t* data, std::size_t n, const IpOpts& o = {}) {
  static std::uint8_t m[kMaxFrame];
  const std::size_t len = icmp(m, 8, 0, id_seq, data, n);
  return ip(dst_mac, src_mac, src, dst, 1, m, len, o);
}

enum class Sum { Valid, Zero, Bad };

std::size_t udp_segment(std::uint8_t* u, std::uint32_t src, std::uint16_t sport, std::uint32_t dst, std::uint16_t dport,
                        const std::uint8_t* data, std::size_t n, Sum s = Sum::Valid) {
  w16(u, sport);
  w16(u + 2, dport);
  w16(u + 4, static_cast<std::uint32_t>(8 + n));
  w16(u + 6, 0);
  for (std::size_t k = 0; k < n; ++k) u[8 + k] = data[k];
  if (s != Sum::Zero) {
    std::uint16_t c = udp_checksum(src, dst, u, 8 + n);
    if (c == 0) c = 0xFFFF;
    if (s == Sum::Bad) c = static_cast<std::uint16_t>(c ^ 0x0101);
    w16(u + 6, c);
  }
  return 8 + n;
}

Frame udp(const Mac& dst_mac, const Mac& src_mac, std::uint32_t src, std::uint16_t sport, std::uint32_t dst,
          std::uint16_t dport, const std::uint8_t* data, std::size_t n, Sum s = Sum::Valid, const IpOpts& o = {}) {
  static std::uint8_t u[kMaxFrame];
  const std::size_t len = udp_segment(u, src, sport, dst, dport, data, n, s);
  return ip(dst_mac, src_mac, src, dst, 17, u, len, o);
}

/// What the test's parser makes of a frame the stack sent (every check the test applies to
/// every sent frame: sizes, header fields this stack always writes, checksums).
struct Parsed {
  bool ok = false;
  const char* why = "";
  std::uint32_t type = 0;  // EtherType
  Mac dst{}, src{};
  // ARP
  std::uint32_t op = 0, spa = 0, tpa = 0;
  Mac sha{}, tha{};
  // IPv4
  std::uint32_t ip_src = 0, ip_dst = 0, ip_id = 0;
  std::uint8_t proto = 0;
  const std::uint8_t* payload = nullptr;  // after the IP header
  std::size_t payload_n = 0;
  // UDP
  std::uint32_t sport = 0, dport = 0, udp_sum = 0;
  const std::uint8_t* data = nullptr;
  std::size_t data_n = 0;
};

Parsed parse(const Frame& f, std::size_t frame_bytes) {
  Parsed p;
  const std::uint8_t* b = f.b.data();
  auto fail = [&p](const char* why) {
    p.ok = false;
    p.why = why;
    return p;
  };
  if (f.n < 14 || f.n > frame_bytes) return fail("frame size");
  for (std::size_t k = 0; k < 6; ++k) {
    p.dst[k] = b[k];
    p.src[k] = b[6 + k];
  }
  if (p.src != kOurMac && p.src != kPeerMac) return fail("source MAC");
  p.type = r16(b + 12);
  if (p.type == 0x0806) {
    const std::uint8_t* a = b + 14;
    if (f.n != 42 || r16(a) != 1 || r16(a + 2) != 0x0800 || a[4] != 6 || a[5] != 4) return fail("ARP layout");
    p.op = r16(a + 6);
    if (p.op != 1 && p.op != 2) return fail("ARP op");
    for (std::size_t k = 0; k < 6; ++k) {
      p.sha[k] = a[8 + k];
      p.tha[k] = a[18 + k];
    }
    p.spa = r32(a + 14);
    p.tpa = r32(a + 24);
    if (p.sha != p.src) return fail("ARP sender MAC");
    if (p.op == 1 && (p.dst != kAllMac || p.tha != kZeroMac)) return fail("ARP request addresses");
    if (p.op == 2 && p.dst != p.tha) return fail("ARP reply addresses");
    p.ok = true;
    return p;
  }
  if (p.type != 0x0800) return fail("EtherType");
  const std::uint8_t* h = b + 14;
  if (f.n < 34 || h[0] != 0x45 || h[1] != 0) return fail("IP version/IHL");
  if (r16(h + 2) != f.n - 14) return fail("IP total length");
  if (r16(h + 6) != 0x4000 || h[8] != 64) return fail("IP DF/TTL");
  if (oc_sum(h, 20) != 0xFFFF) return fail("IP checksum");
  p.ip_id = r16(h + 4);
  p.proto = h[9];
  p.ip_src = r32(h + 12);
  p.ip_dst = r32(h + 16);
  p.payload = h + 20;
  p.payload_n = f.n - 34;
  if (p.proto == 1) {
    if (p.payload_n < 8 || oc_sum(p.payload, p.payload_n) != 0xFFFF) return fail("ICMP checksum");
    if (p.ip_dst == 0 || (p.ip_dst >> 24) == 127 || p.ip_dst >= 0xE0000000u || p.ip_dst == kSubnetBcast)
      return fail("ICMP to no single host");
    p.ok = true;
    return p;
  }
  if (p.proto != 17) return fail("IP protocol");
  const std::uint8_t* u = p.payload;
  if (p.payload_n < 8 || r16(u + 4) != p.payload_n) return fail("UDP length");
  p.sport = r16(u);
  p.dport = r16(u + 2);
  p.udp_sum = r16(u + 6);
  if (p.udp_sum == 0) return fail("UDP checksum 0 (this stack always sends one)");
  if (udp_checksum(p.ip_src, p.ip_dst, u, p.payload_n) != 0) return fail("UDP checksum");
  p.data = u + 8;
  p.data_n = p.payload_n - 8;
  p.ok = true;
  return p;
}

// ---------------------------------------------------------------------------------------------
// The fake device, the hand-advanced clock and the rigs.

class FakeDevice final : public FrameDevice {
 public:
  static constexpr std::size_t kRx = 24, kTx = 40;

  HalStatus send_frame(const std::uint8_t* f, std::size_t n) noexcept override {
    if (busy) return HalStatus::WouldBlock;
    ++sent_total;
    largest_sent = n > largest_sent ? n : largest_sent;
    if (n > kMaxFrame) {
      oversized = true;
      return HalStatus::Ok;
    }
    Frame& s = tx_[tx_n_ % kTx];
    for (std::size_t k = 0; k < n; ++k) s.b[k] = f[k];
    s.n = n;
    ++tx_n_;
    if (peer != nullptr) peer->push(f, n);
    return HalStatus::Ok;
  }
  HalStatus receive_frame(std::uint8_t* buf, std::size_t cap, std::size_t& n) noexcept override {
    n = 0;
    if (rx_size_ == 0) return HalStatus::WouldBlock;
    const Frame& f = rx_[rx_head_];
    rx_head_ = (rx_head_ + 1) % kRx;
    --rx_size_;
    if (f.n > cap) return HalStatus::Overflow;
    for (std::size_t k = 0; k < f.n; ++k) buf[k] = f.b[k];
    n = f.n;
    return HalStatus::Ok;
  }

  bool push(const std::uint8_t* f, std::size_t n) {
    if (rx_size_ == kRx || n > kMaxFrame + 64) return false;
    Frame& d = rx_[(rx_head_ + rx_size_) % kRx];
    for (std::size_t k = 0; k < n; ++k) d.b[k] = f[k];
    d.n = n;
    ++rx_size_;
    return true;
  }
  bool push(const Frame& f) { return push(f.b.data(), f.n); }
  /// Frames sent since the last clear_sent() (at most kTx kept).
  std::size_t sent() const { return tx_n_; }
  const Frame& sent_frame(std::size_t k) const { return tx_[k % kTx]; }
  void clear_sent() { tx_n_ = 0; }
  std::size_t rx_waiting() const { return rx_size_; }

  bool busy = false;
  bool oversized = false;
  std::size_t sent_total = 0, largest_sent = 0;
  FakeDevice* peer = nullptr;  ///< the other end of a wire: gets every sent frame

 private:
  std::array<Frame, kRx> rx_{};
  std::size_t rx_head_ = 0, rx_size_ = 0;
  std::array<Frame, kTx> tx_{};
  std::size_t tx_n_ = 0;
};

class HandClock final : public Clock {
 public:
  TimeNs now() const noexcept override { return t; }
  HalStatus wait_until(TimeNs d) noexcept override {
    if (d > t) t = d;
    return HalStatus::Ok;
  }
  void advance(TimeNs d) { t += d; }
  TimeNs t = 5'000 * kMs;
};

NetConfig our_config(std::uint32_t gateway = 0) {
  NetConfig c;
  c.address = kOurIp;
  c.netmask = 0xFFFFFF00u;
  c.gateway = gateway;
  c.mac = kOurMac;
  return c;
}

using Stack = BasicStack<kMaxFrame>;
using Socket = BasicUdpSocket<4, 256>;

/// A value built afresh in static storage (the boards' stacks are small; nothing allocates).
template <class T, int Tag = 0>
T& fresh() {
  alignas(T) static unsigned char mem[sizeof(T)];
  static T* p = nullptr;
  if (p != nullptr) p->~T();
  p = new (mem) T();
  return *p;
}

/// One stack on a fake device, started as 10.0.0.2/24 (optionally with a gateway), a socket on
/// kPort.
struct Rig {
  FakeDevice dev;
  HandClock clock;
  Stack stack;
  Socket sock{stack};
  Socket sock2{stack};

  void start(std::uint32_t gateway = 0, bool open = true) {
    LIEACT_CHECK(stack.start(our_config(gateway), dev, clock) == HalStatus::Ok);
    if (open) LIEACT_CHECK(sock.open(Endpoint{0, kPort}) == HalStatus::Ok);
  }
  /// Delivers frames and runs the stack once.
  void feed(const Frame& f) {
    LIEACT_CHECK(dev.push(f));
    stack.poll();
  }
  /// Makes the peer known: its ARP request for us, our reply dropped from the log.
  void learn_peer(std::uint32_t ip = kPeerIp, const Mac& mac = kPeerMac) {
    feed(arp(1, mac, ip, kZeroMac, kOurIp, kAllMac));
    dev.clear_sent();
  }
};

Rig& rig(std::uint32_t gateway = 0, bool open = true) {
  Rig& r = fresh<Rig>();
  r.start(gateway, open);
  return r;
}

std::uint32_t total_in(const StackCounters& c) {
  return c.in_dropped + c.in_malformed + c.in_fragments + c.arp_replies + c.echo_replies + c.udp_no_socket;
}

// ---------------------------------------------------------------------------------------------
// Checksums.

LIEACT_TEST(ipv4_checksum_known_answer) {
  // RFC 1071 section 3: the sum of 00 01 f2 03 f4 f5 f6 f7 is ddf2, its checksum 220d.
  const std::uint8_t b[] = {0x00, 0x01, 0xf2, 0x03, 0xf4, 0xf5, 0xf6, 0xf7};
  LIEACT_CHECK(oc_sum(b, sizeof b) == 0xddf2);
  LIEACT_CHECK(oc_checksum(b, sizeof b) == 0x220d);
  LIEACT_CHECK(lieact::hal::ipv4::detail::fold(lieact::hal::ipv4::detail::sum16(b, sizeof b)) == 0x220d);
  // An odd length: the last byte is the high byte of a zero-padded word.
  const std::uint8_t o[] = {0x12, 0x34, 0x56};
  LIEACT_CHECK(oc_sum(o, 3) == 0x6834);
  LIEACT_CHECK(lieact::hal::ipv4::detail::fold(lieact::hal::ipv4::detail::sum16(o, 3)) == 0x97CB);
  // A real IPv4 header (the widely quoted example: 45 00 00 73 00 00 40 00 40 11 .. c0 a8 00 01
  // c0 a8 00 c7 has the checksum b861).
  const std::uint8_t h[] = {0x45, 0x00, 0x00, 0x73, 0x00, 0x00, 0x40, 0x00, 0x40, 0x11,
                            0x00, 0x00, 0xc0, 0xa8, 0x00, 0x01, 0xc0, 0xa8, 0x00, 0xc7};
  LIEACT_CHECK(oc_checksum(h, sizeof h) == 0xb861);
  // Random buffers: the stack's sum and the test's agree.
  auto rng = lieact::test::rng_for(0x1071);
  std::uint8_t r[300];
  for (int t = 0; t < 200; ++t) {
    const std::size_t n = rng.below(300);
    for (std::size_t k = 0; k < n; ++k) r[k] = static_cast<std::uint8_t>(rng.next_u64() >> 56);
    if ((t & 3) == 0)
      for (std::size_t k = 0; k < n; ++k) r[k] = 0xFF;
    LIEACT_CHECK(lieact::hal::ipv4::detail::fold(lieact::hal::ipv4::detail::sum16(r, n)) == oc_checksum(r, n));
  }
}

// ---------------------------------------------------------------------------------------------
// start()

LIEACT_TEST(ipv4_start_arguments) {
  FakeDevice& dev = fresh<FakeDevice>();
  HandClock clock;
  {
    Stack& s = fresh<Stack>();
    NetConfig c = our_config();
    c.address = 0;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c = our_config();
    c.netmask = 0xFFFF00FFu;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c.netmask = 0;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c.netmask = 0xFFFFFF01u;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c = our_config(kFarIp);  // gateway outside 10.0.0.0/24
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c = our_config();
    c.mac = {0x01, 0x00, 0x5E, 0x00, 0x00, 0x01};  // multicast
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c.mac = kAllMac;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    c.mac = kZeroMac;
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::BadArgument);
    LIEACT_CHECK(!s.started());
    // Not started: nothing happens, sends say so.
    s.poll();
    const std::uint8_t d[4] = {1, 2, 3, 4};
    LIEACT_CHECK(s.send_udp(kPort, Endpoint{kPeerIp, kPeerPort}, d, 4) == HalStatus::NotStarted);
    Socket sock(s);
    LIEACT_CHECK(sock.open(Endpoint{0, kPort}) == HalStatus::IoError);
    LIEACT_CHECK(dev.sent() == 0);
    // Prefixes from /1 to /32 are taken, with a gateway on the subnet.
    LIEACT_CHECK(s.start(our_config(kGwIp), dev, clock) == HalStatus::Ok);
    LIEACT_CHECK(s.started());
    LIEACT_CHECK(s.start(our_config(), dev, clock) == HalStatus::AlreadyStarted);
    LIEACT_CHECK(s.config().gateway == kGwIp);
  }
  for (int bits = 1; bits <= 32; ++bits) {
    Stack& s = fresh<Stack>();
    NetConfig c = our_config();
    c.netmask = bits == 32 ? 0xFFFFFFFFu : ~(0xFFFFFFFFu >> bits);
    LIEACT_CHECK(s.start(c, dev, clock) == HalStatus::Ok);
  }
  LIEACT_CHECK(dev.sent() == 0);
}

// ---------------------------------------------------------------------------------------------
// ARP

LIEACT_TEST(ipv4_arp_request_as_linux_sends_it) {
  Rig& r = rig();
  // Who has 10.0.0.2? Tell 10.0.0.1 — from 52:54:00:12:34:56, padded to 60 bytes by the NIC.
  const std::uint8_t request[60] = {
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x52, 0x54, 0x00, 0x12, 0x34, 0x56, 0x08, 0x06,  // Ethernet
      0x00, 0x01, 0x08, 0x00, 0x06, 0x04, 0x00, 0x01,                                      // htype ptype hlen plen op
      0x52, 0x54, 0x00, 0x12, 0x34, 0x56, 0x0a, 0x00, 0x00, 0x01,                          // sender
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x0a, 0x00, 0x00, 0x02,                          // target
  };
  const std::uint8_t reply[42] = {
      0x52, 0x54, 0x00, 0x12, 0x34, 0x56, 0x02, 0x00, 0x00, 0x00, 0x00, 0x02, 0x08, 0x06,
      0x00, 0x01, 0x08, 0x00, 0x06, 0x04, 0x00, 0x02,
      0x02, 0x00, 0x00, 0x00, 0x00, 0x02, 0x0a, 0x00, 0x00, 0x02,
      0x52, 0x54, 0x00, 0x12, 0x34, 0x56, 0x0a, 0x00, 0x00, 0x01,
  };
  LIEACT_CHECK(r.dev.push(request, sizeof request));
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 1);
  LIEACT_CHECK(r.dev.sent_frame(0).n == sizeof reply);
  LIEACT_CHECK(same(r.dev.sent_frame(0).b.data(), reply, sizeof reply));
  // The test's builder gives the same bytes.
  const Frame built = arp(2, kOurMac, kOurIp, kPeerMac, kPeerIp, kPeerMac);
  LIEACT_CHECK(built.n == 42 && same(built.b.data(), reply, 42));
  const StackCounters& c = r.stack.counters();
  LIEACT_CHECK(c.frames_in == 1 && c.arp_replies == 1 && c.frames_out == 1 && total_in(c) == 1);
  // The sender was learned (RFC 826: a request for us adds it): a datagram goes straight out.
  r.dev.clear_sent();
  const std::uint8_t d[3] = {7, 8, 9};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 3) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kPeerMac && p.proto == 17);
}

LIEACT_TEST(ipv4_arp_for_another_address_not_answered_not_learned) {
  Rig& r = rig();
  r.feed(arp(1, kPeerMac, kPeerIp, kZeroMac, kPeer2Ip, kAllMac));
  LIEACT_CHECK(r.dev.sent() == 0);
  LIEACT_CHECK(r.stack.counters().in_dropped == 1 && r.stack.counters().arp_replies == 0);
  // Not added: sending to the peer asks for its MAC.
  const std::uint8_t d[1] = {1};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 1) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0806 && p.op == 1 && p.tpa == kPeerIp && p.spa == kOurIp);
  // A request to another MAC is not for us either (unicast to someone else).
  r.dev.clear_sent();
  r.feed(arp(1, kPeer2Mac, kPeer2Ip, kZeroMac, kOurIp, kOtherMac));
  LIEACT_CHECK(r.dev.sent() == 0 && r.stack.counters().in_dropped == 2);
}

LIEACT_TEST(ipv4_arp_learning_rfc826) {
  Rig& r = rig();
  const std::uint8_t d[2] = {1, 2};
  const Endpoint peer{kPeerIp, kPeerPort}, peer2{kPeer2Ip, kPeerPort};
  auto last_dst = [&r]() { return parse(r.dev.sent_frame(r.dev.sent() - 1), kMaxFrame); };
  // Added from a reply to us (the answer to nothing we asked: RFC 826 merges it anyway).
  r.feed(arp(2, kPeerMac, kPeerIp, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == 0);
  LIEACT_CHECK(r.sock.send_to(peer, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1 && last_dst().type == 0x0800 && last_dst().dst == kPeerMac);
  // Updated by any ARP from its address, even one for someone else (the merge flag).
  r.feed(arp(1, kPeer2Mac, kPeerIp, kZeroMac, 0x0A000077u, kAllMac));
  LIEACT_CHECK(r.sock.send_to(peer, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 2 && last_dst().type == 0x0800 && last_dst().dst == kPeer2Mac);
  // Not added by an ARP for someone else.
  r.feed(arp(2, kPeerMac, kPeer2Ip, kOtherMac, 0x0A000077u, kAllMac));
  LIEACT_CHECK(r.sock.send_to(peer2, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 3 && last_dst().type == 0x0806 && last_dst().tpa == kPeer2Ip);
  // Never learned: a multicast sender MAC, our own address, a broadcast address.
  r.feed(arp(1, Mac{0x01, 0, 0x5E, 0, 0, 9}, kPeer2Ip, kZeroMac, kOurIp, kAllMac));  // answered, not learned
  LIEACT_CHECK(r.dev.sent() == 4 && last_dst().type == 0x0806 && last_dst().op == 2);
  r.dev.clear_sent();
  r.feed(arp(1, kOtherMac, kOurIp, kZeroMac, kOurIp, kAllMac));  // someone else claims our address
  LIEACT_CHECK(r.dev.sent() == 1);  // answered (the address is taken), not learned
  const std::uint8_t one[1] = {1};
  LIEACT_CHECK(r.stack.send_udp(kPort, Endpoint{kSubnetBcast, kPeerPort}, one, 1) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 2 && last_dst().dst == kAllMac && last_dst().type == 0x0800);
}

LIEACT_TEST(ipv4_arp_malformed) {
  Rig& r = rig();
  Frame f = arp(1, kPeerMac, kPeerIp, kZeroMac, kOurIp, kAllMac);
  Frame bad = f;
  bad.n = 41;  // short
  r.feed(bad);
  bad = f;
  w16(bad.b.data() + 14, 6);  // htype IEEE 802
  r.feed(bad);
  bad = f;
  w16(bad.b.data() + 16, 0x86DD);  // ptype IPv6
  r.feed(bad);
  bad = f;
  bad.b[18] = 8;  // hlen
  r.feed(bad);
  bad = f;
  bad.b[19] = 16;  // plen
  r.feed(bad);
  bad = f;
  w16(bad.b.data() + 20, 3);  // op RARP request
  r.feed(bad);
  bad = f;
  w16(bad.b.data() + 20, 0);
  r.feed(bad);
  const StackCounters& c = r.stack.counters();
  LIEACT_CHECK(c.in_malformed == 7 && c.frames_in == 7 && c.arp_replies == 0);
  LIEACT_CHECK(r.dev.sent() == 0);
  // None taught the peer's MAC.
  const std::uint8_t d[1] = {1};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 1) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1 && parse(r.dev.sent_frame(0), kMaxFrame).type == 0x0806);
  // The good one after them is answered.
  r.dev.clear_sent();
  r.feed(f);
  LIEACT_CHECK(c.arp_replies == 1);
}

// ---------------------------------------------------------------------------------------------
// ICMP

void fill_pattern(std::uint8_t* d, std::size_t n, std::uint8_t start) {
  for (std::size_t k = 0; k < n; ++k) d[k] = static_cast<std::uint8_t>(start + k);
}

/// The reply the test expects for an echo request from the peer: type 0, same id, seq and
/// data, addresses and MACs swapped, our header without options, with the stack's IP id.
Frame expected_echo_reply(std::uint32_t id_seq, const std::uint8_t* data, std::size_t n, std::uint32_t ip_id) {
  static std::uint8_t m[kMaxFrame];
  const std::size_t len = icmp(m, 0, 0, id_seq, data, n);
  IpOpts o;
  o.id = ip_id;
  return ip(kPeerMac, kOurMac, kOurIp, kPeerIp, 1, m, len, o);
}

LIEACT_TEST(ipv4_echo_reply_exact) {
  Rig& r = rig();
  std::uint8_t data[56];
  fill_pattern(data, sizeof data, 0x10);
  for (std::size_t n : {std::size_t{56}, std::size_t{0}, std::size_t{1}, std::size_t{55}, std::size_t{2}}) {
    r.dev.clear_sent();
    const std::uint32_t id_seq = 0x4D2A0000u + static_cast<std::uint32_t>(n);
    IpOpts o;
    o.id = 0xBEEF;
    o.ttl = 64;
    r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, id_seq, data, n, o));
    LIEACT_CHECK(r.dev.sent() == 1);
    const Frame& s = r.dev.sent_frame(0);
    const Parsed p = parse(s, kMaxFrame);
    LIEACT_CHECK(p.ok && p.proto == 1);
    const Frame e = expected_echo_reply(id_seq, data, n, p.ip_id);
    LIEACT_CHECK(s.n == e.n && same(s.b.data(), e.b.data(), e.n));
    LIEACT_CHECK(oc_sum(s.b.data() + 14, 20) == 0xFFFF && oc_sum(s.b.data() + 34, s.n - 34) == 0xFFFF);
  }
  LIEACT_CHECK(r.stack.counters().echo_replies == 5);
  // The largest (a 1514-byte frame) and an odd length below it.
  static std::uint8_t big[1472];
  fill_pattern(big, sizeof big, 3);
  for (std::size_t n : {std::size_t{1472}, std::size_t{1471}}) {
    r.dev.clear_sent();
    r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 0x00010203u, big, n));
    LIEACT_CHECK(r.dev.sent() == 1);
    const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
    const Frame e = expected_echo_reply(0x00010203u, big, n, p.ip_id);
    LIEACT_CHECK(p.ok && r.dev.sent_frame(0).n == e.n && same(r.dev.sent_frame(0).b.data(), e.b.data(), e.n));
    LIEACT_CHECK(e.n == 14 + 20 + 8 + n);
  }
  // An echo request to broadcast MAC (and our address) is answered to the sender's MAC.
  r.dev.clear_sent();
  r.feed(echo_request(kAllMac, kPeerMac, kPeerIp, kOurIp, 0x1u, data, 8));
  LIEACT_CHECK(r.dev.sent() == 1 && parse(r.dev.sent_frame(0), kMaxFrame).dst == kPeerMac);
}

LIEACT_TEST(ipv4_echo_with_options_replied_without) {
  Rig& r = rig();
  std::uint8_t data[32];
  fill_pattern(data, sizeof data, 0x61);
  for (std::size_t opts : {std::size_t{4}, std::size_t{40}}) {
    r.dev.clear_sent();
    IpOpts o;
    o.options = opts;  // IHL 6, then 15
    const Frame req = echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 0x77770001u, data, sizeof data, o);
    LIEACT_CHECK((req.b[14] & 0x0F) == 5 + opts / 4);
    r.feed(req);
    LIEACT_CHECK(r.dev.sent() == 1);
    const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
    LIEACT_CHECK(p.ok && p.proto == 1);
    const Frame e = expected_echo_reply(0x77770001u, data, sizeof data, p.ip_id);
    LIEACT_CHECK(r.dev.sent_frame(0).n == e.n && same(r.dev.sent_frame(0).b.data(), e.b.data(), e.n));
  }
}

LIEACT_TEST(ipv4_bad_ip_and_icmp_dropped) {
  Rig& r = rig();
  std::uint8_t data[16];
  fill_pattern(data, sizeof data, 1);
  const Frame good = echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 0x00050006u, data, sizeof data);
  const StackCounters& c = r.stack.counters();
  auto fix_ip_sum = [](Frame& f) {
    w16(f.b.data() + 24, 0);
    w16(f.b.data() + 24, oc_checksum(f.b.data() + 14, static_cast<std::size_t>(f.b[14] & 0x0F) * 4));
  };
  Frame f = good;
  f.b[40] ^= 0x01;  // ICMP checksum no longer matches
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 1);
  f = good;
  f.b[22] ^= 0x01;  // TTL changed, IP checksum not
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 2);
  f = good;
  f.n -= 1;  // truncated: total length > frame
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 3);
  f = good;
  w16(f.b.data() + 16, static_cast<std::uint32_t>(good.n - 14 + 1));  // total length > frame
  fix_ip_sum(f);
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 4);
  f = good;
  w16(f.b.data() + 16, 19);  // total length < header
  fix_ip_sum(f);
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 5);
  f = good;
  f.b[14] = 0x44;  // IHL 4
  fix_ip_sum(f);
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 6);
  f = good;
  f.b[14] = 0x65;  // version 6
  fix_ip_sum(f);
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 7);
  f = good;
  f.n = 14 + 19;  // shorter than an IPv4 header
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 8);
  f = good;
  f.n = 13;  // shorter than an Ethernet header
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 9);
  {  // ICMP shorter than its header: total length 20 + 4
    const std::uint8_t m[4] = {8, 0, 0xF7, 0xFF};
    r.feed(ip(kOurMac, kPeerMac, kPeerIp, kOurIp, 1, m, 4));
    LIEACT_CHECK(c.in_malformed == 10);
  }
  f = good;
  f.b[14] = 0x4F;  // IHL 15 (60 bytes) beyond the total length
  fix_ip_sum(f);
  r.feed(f);
  LIEACT_CHECK(c.in_malformed == 11);
  LIEACT_CHECK(r.dev.sent() == 0 && c.echo_replies == 0);
  // Not for us: dropped.
  r.feed(echo_request(kAllMac, kPeerMac, kPeerIp, kSubnetBcast, 1, data, 8));
  r.feed(echo_request(kAllMac, kPeerMac, kPeerIp, 0xFFFFFFFFu, 1, data, 8));
  r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kPeer2Ip, 1, data, 8));
  r.feed(echo_request(kOtherMac, kPeerMac, kPeerIp, kOurIp, 1, data, 8));
  {
    std::uint8_t m[16];
    const std::size_t n = icmp(m, 0, 0, 1, data, 8);  // an echo reply: not answered
    r.feed(ip(kOurMac, kPeerMac, kPeerIp, kOurIp, 1, m, n));
    f = ip(kOurMac, kPeerMac, kPeerIp, kOurIp, 6, data, 16);  // TCP
    r.feed(f);
    f = good;
    w16(f.b.data() + 12, 0x86DD);  // IPv6 EtherType
    r.feed(f);
  }
  LIEACT_CHECK(c.in_dropped == 7);
  // Fragments: MF set, or an offset.
  IpOpts o;
  o.flags = 0x2000;
  r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 1, data, 8, o));
  o.flags = 0x0001;
  r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 1, data, 8, o));
  o.flags = 0x4000 | 0x0100;
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 8, Sum::Valid, o));
  LIEACT_CHECK(c.in_fragments == 3);
  LIEACT_CHECK(r.dev.sent() == 0 && c.echo_replies == 0);
  std::size_t got = 0;
  Endpoint from;
  std::uint8_t buf[256];
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::WouldBlock);
  LIEACT_CHECK(c.frames_in == total_in(c) && c.frames_in == 21);
  // The good one is still answered; the reserved flag bit and DF are not fragments.
  f = good;
  w16(f.b.data() + 20, 0x8000);
  fix_ip_sum(f);
  r.feed(f);
  r.feed(good);
  LIEACT_CHECK(r.dev.sent() == 2 && c.echo_replies == 2);
}

// ---------------------------------------------------------------------------------------------
// UDP receive

LIEACT_TEST(ipv4_udp_receive) {
  Rig& r = rig();
  std::uint8_t data[200], buf[256];
  fill_pattern(data, sizeof data, 0x20);
  std::size_t got = 0;
  Endpoint from;
  const StackCounters& c = r.stack.counters();
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 196));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok);
  LIEACT_CHECK(got == 196 && same(buf, data, 196) && from == (Endpoint{kPeerIp, kPeerPort}));
  // Checksum 0: none, accepted.
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data + 1, 17, Sum::Zero));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 17 && same(buf, data + 1, 17));
  // To broadcast, and to the subnet's broadcast, through the broadcast MAC.
  r.feed(udp(kAllMac, kPeerMac, kPeerIp, kPeerPort, 0xFFFFFFFFu, kPort, data, 5));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 5);
  r.feed(udp(kAllMac, kPeerMac, kPeerIp, kPeerPort, kSubnetBcast, kPort, data, 6));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 6);
  // Empty datagram.
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 0));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 0);
  // Bad checksum: malformed.
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 10, Sum::Bad));
  LIEACT_CHECK(c.in_malformed == 1);
  // UDP length larger than the IP payload.
  {
    Frame f = udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 10);
    w16(f.b.data() + 38, 19);
    r.feed(f);
    LIEACT_CHECK(c.in_malformed == 2);
    w16(f.b.data() + 38, 7);  // shorter than its header
    r.feed(f);
    LIEACT_CHECK(c.in_malformed == 3);
    // IP payload shorter than a UDP header.
    r.feed(ip(kOurMac, kPeerMac, kPeerIp, kOurIp, 17, data, 7));
    LIEACT_CHECK(c.in_malformed == 4);
  }
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::WouldBlock);
  // Ethernet padding beyond the IP total length is ignored (a 2-byte datagram in 60 bytes),
  // and so are bytes beyond the UDP length inside the IP payload.
  {
    Frame f = udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 2);
    LIEACT_CHECK(f.n == 44);
    for (std::size_t k = f.n; k < 60; ++k) f.b[k] = 0xA5;
    f.n = 60;
    r.feed(f);
    LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 2 && same(buf, data, 2));
    // The UDP segment in an IP payload 3 bytes longer.
    static std::uint8_t u[64];
    const std::size_t n = udp_segment(u, kPeerIp, kPeerPort, kOurIp, kPort, data, 4);
    u[n] = 1;
    u[n + 1] = 2;
    u[n + 2] = 3;
    r.feed(ip(kOurMac, kPeerMac, kPeerIp, kOurIp, 17, u, n + 3));
    LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 4 && same(buf, data, 4));
  }
  // With IP options.
  IpOpts o;
  o.options = 8;
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 33, Sum::Valid, o));
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 33 && same(buf, data, 33));
  LIEACT_CHECK(r.dev.sent() == 0 && c.in_malformed == 4);
}

LIEACT_TEST(ipv4_udp_port_unreachable) {
  Rig& r = rig();
  std::uint8_t data[40];
  fill_pattern(data, sizeof data, 0x30);
  for (std::size_t opts : {std::size_t{0}, std::size_t{12}}) {
    r.dev.clear_sent();
    IpOpts o;
    o.options = opts;
    o.id = 0x5151;
    const Frame in = udp(kOurMac, kPeerMac, kPeerIp, 5555, kOurIp, 7777, data, sizeof data, Sum::Valid, o);
    r.feed(in);
    LIEACT_CHECK(r.dev.sent() == 1);
    const Frame& s = r.dev.sent_frame(0);
    const Parsed p = parse(s, kMaxFrame);
    LIEACT_CHECK(p.ok && p.proto == 1 && p.dst == kPeerMac && p.ip_dst == kPeerIp && p.ip_src == kOurIp);
    // Type 3 code 3, unused 0, the datagram's IP header and its first 8 bytes.
    static std::uint8_t m[128];
    const std::size_t quoted = 20 + opts + 8;
    const std::size_t len = icmp(m, 3, 3, 0, in.b.data() + 14, quoted);
    IpOpts ro;
    ro.id = p.ip_id;
    const Frame e = ip(kPeerMac, kOurMac, kOurIp, kPeerIp, 1, m, len, ro);
    LIEACT_CHECK(s.n == e.n && same(s.b.data(), e.b.data(), e.n));
  }
  LIEACT_CHECK(r.stack.counters().udp_no_socket == 2);
  // To broadcast on an unbound port: counted, nothing sent.
  r.dev.clear_sent();
  r.feed(udp(kAllMac, kPeerMac, kPeerIp, 5555, 0xFFFFFFFFu, 7777, data, 8));
  r.feed(udp(kAllMac, kPeerMac, kPeerIp, 5555, kSubnetBcast, 7777, data, 8));
  LIEACT_CHECK(r.dev.sent() == 0 && r.stack.counters().udp_no_socket == 4);
}

LIEACT_TEST(ipv4_no_icmp_to_what_is_not_one_host) {
  // RFC 1122 3.2.2: no ICMP error for a datagram sent as a link-layer broadcast or multicast,
  // or whose source is not one host (0, loopback, broadcast, multicast, class E); 3.2.1.3: such
  // sources are discarded, so no echo reply either.
  Rig& r = rig();
  const std::uint8_t d[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  const StackCounters& c = r.stack.counters();
  r.feed(udp(kAllMac, kPeerMac, kPeerIp, 5555, kOurIp, 7777, d, 8));  // our address, broadcast MAC
  r.feed(udp(Mac{0x01, 0x00, 0x5E, 0, 0, 1}, kPeerMac, kPeerIp, 5555, kOurIp, 7777, d, 8));  // multicast MAC
  LIEACT_CHECK(c.in_dropped == 1);  // the multicast MAC is not ours
  for (std::uint32_t src : std::array<std::uint32_t, 6>{0u, 0x7F000001u, kSubnetBcast, 0xFFFFFFFFu, 0xE0000001u, 0xF0000001u}) {
    r.feed(udp(kOurMac, kPeerMac, src, 5555, kOurIp, 7777, d, 8));
    r.feed(echo_request(kOurMac, kPeerMac, src, kOurIp, 1, d, 8));
  }
  LIEACT_CHECK(r.dev.sent() == 0);
  LIEACT_CHECK(c.udp_no_socket == 7 && c.in_dropped == 7 && c.echo_replies == 0);
  // From one host, both are answered.
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, 5555, kOurIp, 7777, d, 8));
  r.feed(echo_request(kOurMac, kPeerMac, kFarIp, kOurIp, 1, d, 8));
  LIEACT_CHECK(r.dev.sent() == 2 && c.echo_replies == 1);
}

LIEACT_TEST(ipv4_udp_ring_full_and_overflow) {
  Rig& r = rig(0, false);
  BasicUdpSocket<2, 64> s(r.stack);
  LIEACT_CHECK(s.open(Endpoint{kOurIp, kPort}) == HalStatus::Ok);
  std::uint8_t data[100], buf[128];
  fill_pattern(data, sizeof data, 0x40);
  for (std::uint8_t k = 0; k < 3; ++k) {
    data[0] = k;
    LIEACT_CHECK(r.dev.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 10)));
  }
  r.stack.poll();
  LIEACT_CHECK(s.rx_dropped() == 1);
  std::size_t got = 0;
  Endpoint from;
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 10 && buf[0] == 0);
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 10 && buf[0] == 1);
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::WouldBlock);
  // Larger than a slot (64): Overflow on receive, the next one fine.
  r.dev.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 65));
  r.dev.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 64));
  got = 99;
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::Overflow && got == 0);
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 64 && same(buf, data, 64));
  // Larger than the caller's buffer: Overflow, dropped.
  r.dev.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 20));
  LIEACT_CHECK(s.receive(buf, 19, got, from) == HalStatus::Overflow && got == 0);
  LIEACT_CHECK(s.receive(buf, sizeof buf, got, from) == HalStatus::WouldBlock);
  // Frames larger than the stack's buffer: the device's Overflow, counted in_too_big.
  BasicStack<64>& small = fresh<BasicStack<64>>();
  FakeDevice& d2 = fresh<FakeDevice, 1>();
  LIEACT_CHECK(small.start(our_config(), d2, r.clock) == HalStatus::Ok);
  d2.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 100));
  small.poll();
  LIEACT_CHECK(small.counters().in_too_big == 1 && small.counters().frames_in == 0);
  LIEACT_CHECK(small.max_payload() == 64 - 42);
  // A port unreachable (14 + 20 + 8 + 28 = 70 bytes) does not fit its 64: counted, not sent.
  d2.push(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, 9, data, 2));
  small.poll();
  LIEACT_CHECK(small.counters().udp_no_socket == 1 && d2.sent() == 0);
  s.close();  // before it goes out of scope (the stack outlives it)
}

// ---------------------------------------------------------------------------------------------
// UDP send

LIEACT_TEST(ipv4_udp_send_exact) {
  Rig& r = rig();
  r.learn_peer();
  std::uint8_t data[196];
  fill_pattern(data, sizeof data, 0x55);
  std::uint32_t last_id = 0;
  for (std::size_t n : {std::size_t{196}, std::size_t{1}, std::size_t{7}, std::size_t{1472}}) {
    static std::uint8_t big[1472];
    const std::uint8_t* d = n <= 196 ? data : big;
    if (n > 196) fill_pattern(big, n, 9);
    r.dev.clear_sent();
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, n) == HalStatus::Ok);
    LIEACT_CHECK(r.dev.sent() == 1);
    const Frame& s = r.dev.sent_frame(0);
    const Parsed p = parse(s, kMaxFrame);
    LIEACT_CHECK(p.ok && p.proto == 17 && p.sport == kPort && p.dport == kPeerPort && p.data_n == n);
    LIEACT_CHECK(s.b[14] == 0x45 && r16(s.b.data() + 16) == 20 + 8 + n && r16(s.b.data() + 20) == 0x4000 &&
                 s.b[22] == 64 && s.b[23] == 17);
    IpOpts o;
    o.id = p.ip_id;
    const Frame e = udp(kPeerMac, kOurMac, kOurIp, kPort, kPeerIp, kPeerPort, d, n, Sum::Valid, o);
    LIEACT_CHECK(s.n == e.n && same(s.b.data(), e.b.data(), e.n));
    if (n != 196) LIEACT_CHECK(p.ip_id != last_id);  // identifications differ
    last_id = p.ip_id;
  }
  LIEACT_CHECK(r.stack.max_payload() == 1472);
  const StackCounters& c = r.stack.counters();
  LIEACT_CHECK(c.frames_out == 1 + 4 && c.arp_requests == 0);
}

LIEACT_TEST(ipv4_udp_checksum_zero_sent_as_ffff) {
  // A 2-byte payload w whose checksum computes to 0: the sum of the pseudo header, the UDP
  // header (checksum field 0) and w must be ffff, so w = ~(sum of the rest).
  Rig& r = rig();
  r.learn_peer();
  std::uint8_t seg[10] = {};
  w16(seg, kPort);
  w16(seg + 2, kPeerPort);
  w16(seg + 4, 10);
  const std::uint16_t rest = static_cast<std::uint16_t>(~udp_checksum(kOurIp, kPeerIp, seg, 10));  // the sum, w = 0
  const std::uint16_t w = static_cast<std::uint16_t>(~rest);
  w16(seg + 8, w);
  LIEACT_CHECK(udp_checksum(kOurIp, kPeerIp, seg, 10) == 0);
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, seg + 8, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.udp_sum == 0xFFFF && p.data_n == 2 && same(p.data, seg + 8, 2));
  // And the stack takes such a datagram (ffff is a valid checksum).
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, seg + 8, 2));
  std::uint8_t buf[8];
  std::size_t got = 0;
  Endpoint from;
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 2);
}

LIEACT_TEST(ipv4_udp_send_unresolved_held_then_sent) {
  Rig& r = rig();
  std::uint8_t a[20], b[30];
  fill_pattern(a, sizeof a, 0xA0);
  fill_pattern(b, sizeof b, 0xB0);
  const Endpoint peer{kPeerIp, kPeerPort};
  LIEACT_CHECK(r.sock.send_to(peer, a, sizeof a) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  const Frame req = arp(1, kOurMac, kOurIp, kZeroMac, kPeerIp, kAllMac);
  LIEACT_CHECK(r.dev.sent_frame(0).n == 42 && same(r.dev.sent_frame(0).b.data(), req.b.data(), 42));
  // A second one before the reply replaces it; no second request.
  LIEACT_CHECK(r.sock.send_to(peer, b, sizeof b) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1 && r.stack.counters().tx_replaced == 1);
  r.clock.advance(10 * kMs);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 1);
  // The reply: the held datagram goes out with the learned MAC, once.
  r.dev.clear_sent();
  r.feed(arp(2, kPeerMac, kPeerIp, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == 1);
  const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.dst == kPeerMac && p.ip_dst == kPeerIp && p.data_n == sizeof b && same(p.data, b, sizeof b));
  IpOpts o;
  o.id = p.ip_id;
  const Frame e = udp(kPeerMac, kOurMac, kOurIp, kPort, kPeerIp, kPeerPort, b, sizeof b, Sum::Valid, o);
  LIEACT_CHECK(r.dev.sent_frame(0).n == e.n && same(r.dev.sent_frame(0).b.data(), e.b.data(), e.n));
  // Nothing more later: no retries, no second copy.
  for (int k = 0; k < 20; ++k) {
    r.clock.advance(250 * kMs);
    r.stack.poll();
  }
  LIEACT_CHECK(r.dev.sent() == 1);
  const StackCounters& c = r.stack.counters();
  LIEACT_CHECK(c.arp_requests == 1 && c.tx_unresolved == 0 && c.frames_out == 2);
}

LIEACT_TEST(ipv4_udp_send_arp_retries_and_gives_up) {
  Rig& r = rig();
  const std::uint8_t d[4] = {1, 2, 3, 4};
  const TimeNs t0 = r.clock.t;
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 4) == HalStatus::Ok);
  std::size_t requests = 1;
  TimeNs last = t0;
  // 10 ms steps for 3 s: a request every kArpRetryNs until kArpGiveUpNs, then none.
  for (int k = 1; k <= 300; ++k) {
    r.clock.advance(10 * kMs);
    const std::size_t before = r.dev.sent();
    r.stack.poll();
    const TimeNs t = r.clock.t;
    if (r.dev.sent() != before) {
      LIEACT_CHECK(r.dev.sent() == before + 1);
      const Parsed p = parse(r.dev.sent_frame(r.dev.sent() - 1), kMaxFrame);
      LIEACT_CHECK(p.ok && p.type == 0x0806 && p.op == 1 && p.tpa == kPeerIp);
      LIEACT_CHECK(t - last == StackBase::kArpRetryNs);
      LIEACT_CHECK(t - t0 < StackBase::kArpGiveUpNs);
      last = t;
      ++requests;
    }
    if (t - t0 < StackBase::kArpGiveUpNs) LIEACT_CHECK(r.stack.counters().tx_unresolved == 0);
    if (t - t0 >= StackBase::kArpGiveUpNs) LIEACT_CHECK(r.stack.counters().tx_unresolved == 1);
  }
  LIEACT_CHECK(requests == static_cast<std::size_t>(StackBase::kArpGiveUpNs / StackBase::kArpRetryNs));
  LIEACT_CHECK(r.stack.counters().arp_requests == requests);
  // A late reply sends nothing (the datagram is gone).
  const std::size_t before = r.dev.sent();
  r.feed(arp(2, kPeerMac, kPeerIp, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == before);
}

LIEACT_TEST(ipv4_udp_send_routes_and_errors) {
  const std::uint8_t d[4] = {1, 2, 3, 4};
  {  // Off the subnet through the gateway: ARP for the gateway, then its MAC, the far address.
    Rig& r = rig(kGwIp);
    LIEACT_CHECK(r.sock.send_to(Endpoint{kFarIp, 53}, d, 4) == HalStatus::Ok);
    LIEACT_CHECK(r.dev.sent() == 1);
    Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
    LIEACT_CHECK(p.ok && p.type == 0x0806 && p.op == 1 && p.tpa == kGwIp);
    r.dev.clear_sent();
    r.feed(arp(2, kGwMac, kGwIp, kOurMac, kOurIp, kOurMac));
    LIEACT_CHECK(r.dev.sent() == 1);
    p = parse(r.dev.sent_frame(0), kMaxFrame);
    LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kGwMac && p.ip_dst == kFarIp && p.dport == 53);
    // The next one straight out.
    LIEACT_CHECK(r.sock.send_to(Endpoint{kFarIp + 1, 53}, d, 4) == HalStatus::Ok);
    LIEACT_CHECK(r.dev.sent() == 2 && parse(r.dev.sent_frame(1), kMaxFrame).dst == kGwMac);
  }
  {  // No gateway: IoError, tx_no_route, nothing sent.
    Rig& r = rig();
    LIEACT_CHECK(r.sock.send_to(Endpoint{kFarIp, 53}, d, 4) == HalStatus::IoError);
    LIEACT_CHECK(r.stack.counters().tx_no_route == 1 && r.dev.sent() == 0 && r.sock.tx_errors() == 1);
    // Our own address: no loopback on this stack, IoError at once (not an ARP for ourselves).
    LIEACT_CHECK(r.sock.send_to(Endpoint{kOurIp, 53}, d, 4) == HalStatus::IoError);
    LIEACT_CHECK(r.stack.counters().tx_no_route == 2 && r.dev.sent() == 0 && r.stack.counters().arp_requests == 0);
    // Broadcast: to ff:ff:ff:ff:ff:ff without ARP.
    for (std::uint32_t bc : std::array<std::uint32_t, 2>{0xFFFFFFFFu, kSubnetBcast}) {
      r.dev.clear_sent();
      LIEACT_CHECK(r.sock.send_to(Endpoint{bc, 9}, d, 4) == HalStatus::Ok);
      LIEACT_CHECK(r.dev.sent() == 1);
      const Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
      LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kAllMac && p.ip_dst == bc);
    }
    LIEACT_CHECK(r.stack.counters().arp_requests == 0);
    // Device busy: WouldBlock, out_busy.
    r.learn_peer();
    r.dev.busy = true;
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 4) == HalStatus::WouldBlock);
    LIEACT_CHECK(r.stack.counters().out_busy == 1 && r.dev.sent() == 0);
    r.dev.busy = false;
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 4) == HalStatus::Ok);
    // Arguments.
    static std::uint8_t big[1473];
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 0) == HalStatus::BadArgument);
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, big, 1473) == HalStatus::BadArgument);
    LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, 0}, d, 4) == HalStatus::BadArgument);
    LIEACT_CHECK(r.stack.send_udp(kPort, Endpoint{kPeerIp, kPeerPort}, d, 0) == HalStatus::BadArgument);
    LIEACT_CHECK(r.stack.send_udp(kPort, Endpoint{kPeerIp, kPeerPort}, big, 1473) == HalStatus::BadArgument);
    LIEACT_CHECK(r.stack.send_udp(kPort, Endpoint{0, kPeerPort}, d, 4) == HalStatus::BadArgument);
    LIEACT_CHECK(r.stack.send_udp(0, Endpoint{kPeerIp, kPeerPort}, d, 4) == HalStatus::BadArgument);
    LIEACT_CHECK(r.stack.send_udp(kPort, Endpoint{kPeerIp, kPeerPort}, nullptr, 4) == HalStatus::BadArgument);
    LIEACT_CHECK(r.dev.sent() == 1);
  }
  {  // A smaller stack: n > max_payload() is BadArgument through the socket too.
    FakeDevice& dev = fresh<FakeDevice, 2>();
    HandClock clock;
    BasicStack<256>& s = fresh<BasicStack<256>>();
    LIEACT_CHECK(s.start(our_config(), dev, clock) == HalStatus::Ok);
    BasicUdpSocket<1, 64> sock(s);
    LIEACT_CHECK(sock.open(Endpoint{0, 0}) == HalStatus::Ok);
    static std::uint8_t big[215];
    LIEACT_CHECK(s.max_payload() == 214);
    LIEACT_CHECK(sock.send_to(Endpoint{0xFFFFFFFFu, 9}, big, 215) == HalStatus::BadArgument);
    LIEACT_CHECK(sock.send_to(Endpoint{0xFFFFFFFFu, 9}, big, 214) == HalStatus::Ok);
    LIEACT_CHECK(dev.sent() == 1 && dev.sent_frame(0).n == 256 && parse(dev.sent_frame(0), 256).ok);
    sock.close();
  }
}

LIEACT_TEST(ipv4_arp_entry_refreshed_when_old) {
  Rig& r = rig();
  r.learn_peer();
  const std::uint8_t d[4] = {1, 2, 3, 4};
  const Endpoint peer{kPeerIp, kPeerPort};
  r.clock.advance(StackBase::kArpRefreshNs - kMs);
  LIEACT_CHECK(r.sock.send_to(peer, d, 4) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);  // still fresh: no request
  r.clock.advance(kMs);
  r.dev.clear_sent();
  LIEACT_CHECK(r.sock.send_to(peer, d, 4) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kPeerMac);  // the datagram, old MAC, at once
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 2);
  p = parse(r.dev.sent_frame(1), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0806 && p.op == 1 && p.tpa == kPeerIp);  // then the refresh, at the poll
  // Right after: the datagram alone (a request went out just now), its request one retry later.
  LIEACT_CHECK(r.sock.send_to(peer, d, 4) == HalStatus::Ok);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 3 && parse(r.dev.sent_frame(2), kMaxFrame).type == 0x0800);
  r.clock.advance(StackBase::kArpRetryNs);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 4 && parse(r.dev.sent_frame(3), kMaxFrame).type == 0x0806);
  // No reply and no more datagrams: no more requests.
  r.clock.advance(StackBase::kArpRetryNs);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 4);
  // A datagram again: the request again (the entry is still old).
  LIEACT_CHECK(r.sock.send_to(peer, d, 4) == HalStatus::Ok);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 6 && parse(r.dev.sent_frame(5), kMaxFrame).type == 0x0806);
  r.dev.clear_sent();
  // The controller was replaced: its new MAC answers; the next datagram goes there, no request.
  r.feed(arp(2, kPeer2Mac, kPeerIp, kOurMac, kOurIp, kOurMac));
  r.clock.advance(StackBase::kArpRetryNs);
  LIEACT_CHECK(r.sock.send_to(peer, d, 4) == HalStatus::Ok);
  r.stack.poll();
  LIEACT_CHECK(r.dev.sent() == 1 && parse(r.dev.sent_frame(0), kMaxFrame).dst == kPeer2Mac);
}

LIEACT_TEST(ipv4_arp_table_replaces_the_oldest) {
  // kArpEntries (2): a third host that only ARPs us does not push a peer out of a full table;
  // one the stack sends to (its reply to our request) replaces the oldest entry.
  Rig& r = rig();
  static_assert(StackBase::kArpEntries == 2);
  const Mac third_mac = {0x52, 0x54, 0x00, 0x33, 0x33, 0x33};
  constexpr std::uint32_t kThirdIp = 0x0A000004u;
  r.learn_peer(kPeerIp, kPeerMac);
  r.clock.advance(kMs);
  r.learn_peer(kPeer2Ip, kPeer2Mac);
  r.clock.advance(kMs);
  r.learn_peer(kPeerIp, kPeerMac);  // the peer again: now the newer of the two
  r.clock.advance(kMs);
  r.learn_peer(kThirdIp, third_mac);  // answered, not learned: the table is full
  const std::uint8_t d[2] = {1, 2};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeer2Ip, kPeerPort}, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 2);
  LIEACT_CHECK(parse(r.dev.sent_frame(0), kMaxFrame).dst == kPeerMac);
  LIEACT_CHECK(parse(r.dev.sent_frame(1), kMaxFrame).dst == kPeer2Mac);
  // To the third host: asked for, held; its reply replaces the oldest entry (peer 2).
  LIEACT_CHECK(r.sock.send_to(Endpoint{kThirdIp, kPeerPort}, d, 2) == HalStatus::Ok);
  Parsed p = parse(r.dev.sent_frame(2), kMaxFrame);
  LIEACT_CHECK(r.dev.sent() == 3 && p.type == 0x0806 && p.tpa == kThirdIp);
  r.feed(arp(2, third_mac, kThirdIp, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == 4 && parse(r.dev.sent_frame(3), kMaxFrame).dst == third_mac);
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, d, 2) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 5 && parse(r.dev.sent_frame(4), kMaxFrame).dst == kPeerMac);
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeer2Ip, kPeerPort}, d, 2) == HalStatus::Ok);
  p = parse(r.dev.sent_frame(5), kMaxFrame);
  LIEACT_CHECK(r.dev.sent() == 6 && p.type == 0x0806 && p.tpa == kPeer2Ip);  // forgotten: asked again
}

LIEACT_TEST(ipv4_held_datagram_for_another_hop_replaced) {
  // One held frame: a datagram to a second unresolved hop replaces the first one's (counted)
  // and asks for the new hop; the first hop's late reply sends nothing, the second's sends it.
  Rig& r = rig();
  const std::uint8_t a[3] = {0xA, 0xA, 0xA}, b[5] = {0xB, 0xB, 0xB, 0xB, 0xB};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeerIp, kPeerPort}, a, 3) == HalStatus::Ok);
  r.clock.advance(100 * kMs);
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeer2Ip, kPeerPort}, b, 5) == HalStatus::Ok);
  LIEACT_CHECK(r.stack.counters().tx_replaced == 1 && r.dev.sent() == 2);
  LIEACT_CHECK(parse(r.dev.sent_frame(1), kMaxFrame).tpa == kPeer2Ip);
  r.feed(arp(2, kPeerMac, kPeerIp, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == 2);
  // Its give-up counts from its own request: 1.9 s after it, still held.
  for (int k = 0; k < 19; ++k) {
    r.clock.advance(100 * kMs);
    r.stack.poll();
  }
  LIEACT_CHECK(r.stack.counters().tx_unresolved == 0);
  r.feed(arp(2, kPeer2Mac, kPeer2Ip, kOurMac, kOurIp, kOurMac));
  const Parsed p = parse(r.dev.sent_frame(r.dev.sent() - 1), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kPeer2Mac && p.data_n == 5 && same(p.data, b, 5));
}

LIEACT_TEST(ipv4_counters_count_what_was_sent) {
  // arp_replies and arp_requests are frames sent (as echo_replies): a busy device sends none.
  Rig& r = rig();
  r.dev.busy = true;
  r.feed(arp(1, kPeerMac, kPeerIp, kZeroMac, kOurIp, kAllMac));
  const std::uint8_t d[4] = {1, 2, 3, 4};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeer2Ip, kPeerPort}, d, 4) == HalStatus::Ok);  // held, its request lost
  r.feed(echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 1, d, 4));
  const StackCounters& c = r.stack.counters();
  LIEACT_CHECK(c.out_busy == 3 && c.frames_out == 0);
  LIEACT_CHECK(c.arp_replies == 0 && c.arp_requests == 0 && c.echo_replies == 0);
  r.dev.busy = false;
  r.clock.advance(StackBase::kArpRetryNs);
  r.stack.poll();  // the retry goes out
  LIEACT_CHECK(c.arp_requests == 1 && c.frames_out == 1 && r.dev.sent() == 1);
}

LIEACT_TEST(ipv4_point_to_point_31) {
  // RFC 3021: a /31 has no broadcast address; both addresses are hosts. 10.0.0.2/31, the peer
  // 10.0.0.3: resolved by ARP, learned, sent to its MAC.
  Rig& r = fresh<Rig>();
  NetConfig cfg = our_config();
  cfg.netmask = 0xFFFFFFFEu;
  LIEACT_CHECK(r.stack.start(cfg, r.dev, r.clock) == HalStatus::Ok);
  LIEACT_CHECK(r.sock.open(Endpoint{0, kPort}) == HalStatus::Ok);
  const std::uint8_t d[4] = {1, 2, 3, 4};
  LIEACT_CHECK(r.sock.send_to(Endpoint{kPeer2Ip, kPeerPort}, d, 4) == HalStatus::Ok);
  LIEACT_CHECK(r.dev.sent() == 1);
  Parsed p = parse(r.dev.sent_frame(0), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0806 && p.op == 1 && p.tpa == kPeer2Ip);
  r.feed(arp(2, kPeer2Mac, kPeer2Ip, kOurMac, kOurIp, kOurMac));
  LIEACT_CHECK(r.dev.sent() == 2);
  p = parse(r.dev.sent_frame(1), kMaxFrame);
  LIEACT_CHECK(p.ok && p.type == 0x0800 && p.dst == kPeer2Mac && p.ip_dst == kPeer2Ip);
  // 255.255.255.255 stays broadcast; the peer's address is not (a UDP to it is not ours).
  r.feed(udp(kAllMac, kPeer2Mac, kOurIp, kPeerPort, kPeer2Ip, kPort, d, 4));
  LIEACT_CHECK(r.stack.counters().in_dropped == 1);
  r.feed(udp(kAllMac, kPeer2Mac, kPeer2Ip, kPeerPort, 0xFFFFFFFFu, kPort, d, 4));
  std::uint8_t buf[8];
  std::size_t got = 0;
  Endpoint from;
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 4);
}

// ---------------------------------------------------------------------------------------------
// Sockets

LIEACT_TEST(ipv4_sockets_bind_and_close) {
  Rig& r = rig(0, false);
  LIEACT_CHECK(r.sock.open(Endpoint{0, 0}) == HalStatus::Ok);
  LIEACT_CHECK(r.sock.local_endpoint().port >= StackBase::kFirstEphemeralPort);
  LIEACT_CHECK(r.sock.local_endpoint().address == kOurIp);  // any (0): the interface's address
  LIEACT_CHECK(r.sock.run_state() == RunState::Started);
  LIEACT_CHECK(r.sock2.open(Endpoint{kOurIp, 0}) == HalStatus::Ok);
  LIEACT_CHECK(r.sock2.local_endpoint().port >= StackBase::kFirstEphemeralPort);
  LIEACT_CHECK(r.sock2.local_endpoint().port != r.sock.local_endpoint().port);
  Socket third(r.stack);
  LIEACT_CHECK(third.open(Endpoint{0, 4000}) == HalStatus::IoError);  // kSockets == 2 bound
  LIEACT_CHECK(third.run_state() == RunState::Stopped);
  r.sock2.close();
  LIEACT_CHECK(r.sock2.open(Endpoint{0, r.sock.local_endpoint().port}) == HalStatus::AlreadyStarted);
  LIEACT_CHECK(r.sock2.open(Endpoint{kPeerIp, 4000}) == HalStatus::BadArgument);
  LIEACT_CHECK(r.sock2.open(Endpoint{0, 4000}) == HalStatus::Ok);
  LIEACT_CHECK(r.sock2.open(Endpoint{0, 4001}) == HalStatus::AlreadyStarted);
  // Delivered by port; close() unbinds: the port then answers port unreachable.
  const std::uint8_t d[3] = {9, 8, 7};
  std::uint8_t buf[16];
  std::size_t got = 0;
  Endpoint from;
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, 4000, d, 3));
  LIEACT_CHECK(r.sock2.receive(buf, sizeof buf, got, from) == HalStatus::Ok && got == 3);
  LIEACT_CHECK(r.sock.receive(buf, sizeof buf, got, from) == HalStatus::WouldBlock);
  r.sock2.close();
  r.sock2.close();
  LIEACT_CHECK(r.sock2.receive(buf, sizeof buf, got, from) == HalStatus::NotStarted);
  LIEACT_CHECK(r.sock2.send_to(Endpoint{kPeerIp, kPeerPort}, d, 3) == HalStatus::NotStarted);
  r.feed(udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, 4000, d, 3));
  LIEACT_CHECK(r.dev.sent() == 1);  // the port unreachable
  const Parsed p = parse(r.dev.sent_frame(r.dev.sent() - 1), kMaxFrame);
  LIEACT_CHECK(p.ok && p.proto == 1 && p.payload[0] == 3 && p.payload[1] == 3);
  // The third socket now binds.
  LIEACT_CHECK(third.open(Endpoint{0, 4000}) == HalStatus::Ok);
  third.close();
  // Ephemeral ports do not repeat while bound and wrap within the range.
  for (int k = 0; k < 20000; ++k) {
    LIEACT_CHECK(r.sock2.open(Endpoint{0, 0}) == HalStatus::Ok);
    const std::uint16_t port = r.sock2.local_endpoint().port;
    LIEACT_CHECK(port >= StackBase::kFirstEphemeralPort && port != r.sock.local_endpoint().port);
    r.sock2.close();
  }
}

// ---------------------------------------------------------------------------------------------
// Two stacks back to back

constexpr std::uint32_t kIpA = 0x0A000002u, kIpB = 0x0A000001u;

struct Pair {
  FakeDevice dev_a, dev_b;
  HandClock clock;
  BasicStack<kMaxFrame> a, b;
  BasicUdpSocket<4, DatagramSocket::kMaxDatagram> sa{a}, sb{b};
  Pair() {
    dev_a.peer = &dev_b;
    dev_b.peer = &dev_a;
    NetConfig ca = our_config();
    NetConfig cb = our_config();
    ca.address = kIpA;
    cb.address = kIpB;
    cb.mac = kPeerMac;
    LIEACT_CHECK(a.start(ca, dev_a, clock) == HalStatus::Ok);
    LIEACT_CHECK(b.start(cb, dev_b, clock) == HalStatus::Ok);
  }
  void settle() {
    for (int k = 0; k < 4; ++k) {
      a.poll();
      b.poll();
    }
  }
};

LIEACT_TEST(ipv4_back_to_back) {
  Pair& w = fresh<Pair>();
  LIEACT_CHECK(w.sa.open(Endpoint{0, 7000}) == HalStatus::Ok);
  LIEACT_CHECK(w.sb.open(Endpoint{kIpB, 0}) == HalStatus::Ok);
  std::uint8_t out[DatagramSocket::kMaxDatagram], in[DatagramSocket::kMaxDatagram];
  auto rng = lieact::test::rng_for(0xB2B);
  std::size_t got = 0;
  Endpoint from;
  const Endpoint to_a{kIpA, 7000}, to_b{kIpB, w.sb.local_endpoint().port};
  for (int k = 0; k < 200; ++k) {
    const std::size_t n = 1 + rng.below(DatagramSocket::kMaxDatagram);
    for (std::size_t j = 0; j < n; ++j) out[j] = static_cast<std::uint8_t>(rng.next_u64() >> 56);
    const bool ab = (k & 1) == 0;
    LIEACT_CHECK((ab ? w.sa : w.sb).send_to(ab ? to_b : to_a, out, n) == HalStatus::Ok);
    w.settle();
    LIEACT_CHECK((ab ? w.sb : w.sa).receive(in, sizeof in, got, from) == HalStatus::Ok);
    LIEACT_CHECK(got == n && same(in, out, n));
    LIEACT_CHECK(from == (ab ? Endpoint{kIpA, 7000} : to_b));
  }
  // One ARP exchange in all: the first datagram's.
  LIEACT_CHECK(w.a.counters().arp_requests == 1 && w.b.counters().arp_requests == 0);
  LIEACT_CHECK(w.b.counters().arp_replies == 1);
  // A ping built by hand, put on the wire as if from B: A answers it; B drops the reply.
  std::uint8_t data[48];
  fill_pattern(data, sizeof data, 0x70);
  const Frame ping = echo_request(kOurMac, kPeerMac, kIpB, kIpA, 0x0BAD0001u, data, sizeof data);
  LIEACT_CHECK(w.dev_b.send_frame(ping.b.data(), ping.n) == HalStatus::Ok);
  w.dev_a.clear_sent();
  w.settle();
  LIEACT_CHECK(w.a.counters().echo_replies == 1 && w.dev_a.sent() == 1);
  const Parsed p = parse(w.dev_a.sent_frame(0), kMaxFrame);
  const Frame e = expected_echo_reply(0x0BAD0001u, data, sizeof data, p.ip_id);
  LIEACT_CHECK(p.ok && w.dev_a.sent_frame(0).n == e.n && same(w.dev_a.sent_frame(0).b.data(), e.b.data(), e.n));
  LIEACT_CHECK(w.b.counters().in_dropped == 1);  // the echo reply: not an echo request
  // Every frame both sent was well-formed.
  LIEACT_CHECK(!w.dev_a.oversized && !w.dev_b.oversized);
}

// The DatagramSocket contract on two stacks back to back, the sockets opened on any address
// (0; the contract's round trip sends to the receiver's local_endpoint(), which names the
// stack's address). The ARP caches are primed first: a held datagram is replaced by the next one (one held frame), which the
// contract's two back-to-back sends would otherwise see.
struct Ipv4PairFixture {
  static constexpr const char* kName = "ipv4 BasicUdpSocket";
  Pair& w = fresh<Pair>();
  Ipv4PairFixture() {
    const std::uint8_t d[1] = {0};
    LIEACT_CHECK(w.a.send_udp(9, Endpoint{kIpB, 9}, d, 1) == HalStatus::Ok);
    w.settle();
    w.dev_a.clear_sent();
    w.dev_b.clear_sent();
  }
  DatagramSocket& a() { return w.sa; }
  DatagramSocket& b() { return w.sb; }
  Endpoint any_local() { return Endpoint{0, 0}; }
  void settle() { w.settle(); }
};

}  // namespace

LIEACT_DATAGRAM_CONTRACT(hal_datagram_ipv4, Ipv4PairFixture)

namespace {

// ---------------------------------------------------------------------------------------------
// A flood of mutated frames with valid datagrams among them.

LIEACT_TEST(ipv4_flood) {
  using FloodStack = BasicStack<600>;
  struct FloodRig {
    FakeDevice dev;
    HandClock clock;
    FloodStack stack;
    Socket sock{stack};
  };
  FloodRig& r = fresh<FloodRig>();
  LIEACT_CHECK(r.stack.start(our_config(kGwIp), r.dev, r.clock) == HalStatus::Ok);
  LIEACT_CHECK(r.sock.open(Endpoint{0, kPort}) == HalStatus::Ok);
  const std::uint64_t seed = lieact::test::seed() ^ 0x1F100Dull;
  lieact::test::print_u64("ipv4_flood seed", seed);
  lieact::test::Rng rng(seed);
  const int frames = static_cast<int>(10'000 * lieact::test::scale());

  // Templates to mutate.
  std::uint8_t data[300];
  fill_pattern(data, sizeof data, 0x11);
  data[0] = 'X';
  IpOpts opt;
  opt.options = 8;
  const Frame templates[] = {
      arp(1, kPeerMac, kPeerIp, kZeroMac, kOurIp, kAllMac),
      arp(1, kPeerMac, kPeerIp, kZeroMac, kPeer2Ip, kAllMac),
      arp(2, kPeer2Mac, kPeer2Ip, kOurMac, kOurIp, kOurMac),
      echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 0x00010001u, data, 56),
      echo_request(kOurMac, kPeerMac, kPeerIp, kOurIp, 0x00010002u, data, 300, opt),
      udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, data, 196),
      udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, 4444, data, 100, Sum::Valid, opt),
      udp(kAllMac, kPeerMac, kPeerIp, kPeerPort, 0xFFFFFFFFu, kPort, data, 20, Sum::Zero),
  };
  constexpr std::size_t kTemplates = sizeof templates / sizeof templates[0];

  std::uint32_t seq_sent = 0, seq_got = 0, other_delivered = 0, arp_replies_to_us = 0, pushed = 0, too_big = 0;
  std::size_t checked = 0;
  std::uint8_t buf[256];
  Frame f;
  for (int i = 0; i < frames; ++i) {
    const bool valid = rng.below(8) == 0;
    if (valid) {
      std::uint8_t v[12] = {'V', 0, 0, 0, 0};
      w32(v + 1, seq_sent);
      f = udp(kOurMac, kPeerMac, kPeerIp, kPeerPort, kOurIp, kPort, v, 5 + rng.below(7), rng.below(4) == 0 ? Sum::Zero : Sum::Valid);
      ++seq_sent;
    } else {
      f = templates[rng.below(kTemplates)];
      const std::uint32_t kind = rng.below(6);
      if (kind <= 2) {  // flip 1..4 bytes anywhere (mostly in the headers)
        const std::uint32_t flips = 1 + rng.below(4);
        for (std::uint32_t j = 0; j < flips; ++j) {
          const std::size_t at = rng.below(3) == 0 ? rng.below(static_cast<std::uint32_t>(f.n)) : rng.below(f.n < 50 ? static_cast<std::uint32_t>(f.n) : 50u);
          f.b[at] = static_cast<std::uint8_t>(f.b[at] ^ (1u + rng.below(255)));
        }
      } else if (kind == 3) {  // truncate
        f.n = rng.below(static_cast<std::uint32_t>(f.n));
      } else if (kind == 4) {  // change a length field (IP total, UDP length) or IHL
        const std::uint32_t which = rng.below(3);
        if (which == 0 && f.n > 18) w16(f.b.data() + 16, rng.below(700));
        if (which == 1 && f.n > 40) w16(f.b.data() + 14 + 4 * (f.b[14] & 0x0F) + 4, rng.below(700));
        if (which == 2 && f.n > 15) f.b[14] = static_cast<std::uint8_t>((f.b[14] & 0xF0) | rng.below(16));
      } else {  // extend with junk (padding, or beyond the stack's 600-byte buffer)
        const std::size_t n = f.n + rng.below(400);
        for (std::size_t k = f.n; k < n; ++k) f.b[k] = static_cast<std::uint8_t>(rng.next_u64() >> 56);
        f.n = n;
      }
      // The test's own classification of what it can tell from outside: ARP replies to us
      // (learned, counted nowhere in StackCounters).
      const std::uint8_t* b = f.b.data();
      const bool to_us = same(b, kOurMac.data(), 6) || same(b, kAllMac.data(), 6);
      if (f.n >= 42 && f.n <= 600 && to_us && r16(b + 12) == 0x0806 && r16(b + 14) == 1 && r16(b + 16) == 0x0800 &&
          b[18] == 6 && b[19] == 4 && r16(b + 20) == 2 && r32(b + 38) == kOurIp)
        ++arp_replies_to_us;
    }
    if (f.n > 600) ++too_big;
    LIEACT_CHECK(r.dev.push(f));
    ++pushed;
    r.clock.advance(static_cast<TimeNs>(rng.below(3)) * kMs);
    if (rng.below(4) != 0 || r.dev.rx_waiting() >= 4) {
      r.stack.poll();
      std::size_t got = 0;
      Endpoint from;
      for (;;) {
        const HalStatus s = r.sock.receive(buf, sizeof buf, got, from);
        if (s == HalStatus::WouldBlock) break;
        if (s != HalStatus::Ok) {
          ++other_delivered;
          continue;
        }
        if (got >= 5 && buf[0] == 'V') {
          LIEACT_CHECK(r32(buf + 1) == seq_got);
          ++seq_got;
        } else {
          ++other_delivered;
        }
      }
    }
    // Occasionally a send of our own, to the subnet and through the gateway.
    if (rng.below(64) == 0) {
      const std::uint32_t to = rng.below(2) == 0 ? kPeerIp : kFarIp;
      static_cast<void>(r.sock.send_to(Endpoint{to, kPeerPort}, data, 1 + rng.below(200)));
    }
    for (; checked < r.dev.sent(); ++checked) {
      const Parsed p = parse(r.dev.sent_frame(checked), 600);
      LIEACT_CHECK(p.ok);
      if (!p.ok) lieact::test::print(p.why);
    }
    if (r.dev.sent() > 30) {
      r.dev.clear_sent();
      checked = 0;
    }
  }
  r.stack.poll();
  for (; checked < r.dev.sent(); ++checked) LIEACT_CHECK(parse(r.dev.sent_frame(checked), 600).ok);
  std::size_t got = 0;
  Endpoint from;
  while (r.sock.receive(buf, sizeof buf, got, from) != HalStatus::WouldBlock) {
    if (got >= 5 && buf[0] == 'V') {
      LIEACT_CHECK(r32(buf + 1) == seq_got);
      ++seq_got;
    } else {
      ++other_delivered;
    }
  }
  const StackCounters& c = r.stack.counters();
  lieact::test::print_u64("ipv4_flood valid datagrams", seq_sent);
  lieact::test::print_u64("ipv4_flood malformed", c.in_malformed);
  lieact::test::print_u64("ipv4_flood dropped", c.in_dropped);
  lieact::test::print_u64("ipv4_flood other delivered", other_delivered);
  lieact::test::print_u64("ipv4_flood frames out", c.frames_out);
  LIEACT_CHECK(seq_got == seq_sent);
  LIEACT_CHECK(r.sock.rx_dropped() == 0);
  LIEACT_CHECK(c.in_too_big == too_big);
  LIEACT_CHECK(c.frames_in + c.in_too_big == pushed);
  LIEACT_CHECK(c.frames_in == total_in(c) + seq_got + other_delivered + r.sock.rx_dropped() + arp_replies_to_us);
  LIEACT_CHECK(c.out_busy == 0 && !r.dev.oversized && r.dev.largest_sent <= 600);
  LIEACT_CHECK(c.frames_out == r.dev.sent_total);
  LIEACT_CHECK(c.in_malformed > 1000 && c.echo_replies > 10 && c.arp_replies > 10 && c.udp_no_socket > 10);
}

}  // namespace
