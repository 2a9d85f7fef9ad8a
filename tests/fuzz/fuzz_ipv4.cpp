/// libFuzzer target: the IPv4 stack (hal/ipv4) on frames from the input, with a bound socket,
/// clock steps and sends of its own. The input is a sequence of records
///   [tag][length, 2 bytes big-endian][length bytes]
/// tag & 3: 0 a received frame as given; 1 the same with its IPv4 header checksum and its ICMP
/// or UDP checksum made valid (so the fuzzer reaches what lies behind them); 2 the clock steps
/// `length` ms; 3 the socket sends `length` bytes (at most max_payload() + 1) to the peer, the
/// broadcast address, an address off the subnet (through the gateway) or an unknown host
/// (tag >> 2 & 3). The stack polls after each record and the socket is drained. ASan finds
/// reads and writes outside the buffers; every frame the stack sends must be well-formed
/// (length <= the stack's frame bytes, the headers it writes, valid checksums, checked here
/// with this file's own sum).
#include "fuzz_common.hpp"

#include <lieact/hal/ipv4/stack.hpp>

using namespace lieact::hal;
using namespace lieact::hal::ipv4;

namespace {

constexpr std::size_t kFrameBytes = 600;
constexpr std::uint32_t kOurIp = 0x0A000002u, kPeerIp = 0x0A000001u, kGwIp = 0x0A0000FEu;

std::uint32_t rd16(const std::uint8_t* p) { return (static_cast<std::uint32_t>(p[0]) << 8) | p[1]; }
std::uint32_t rd32(const std::uint8_t* p) { return (rd16(p) << 16) | rd16(p + 2); }
void wr16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}

/// RFC 1071 sum, folded after every word (not the stack's code).
std::uint32_t oc_add(std::uint32_t s, const std::uint8_t* p, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    s += (k & 1u) == 0 ? static_cast<std::uint32_t>(p[k]) << 8 : p[k];
    s = (s & 0xFFFFu) + (s >> 16);
  }
  return s;
}
std::uint32_t pseudo(std::uint32_t src, std::uint32_t dst, std::size_t n) {
  std::uint8_t b[12] = {static_cast<std::uint8_t>(src >> 24), static_cast<std::uint8_t>(src >> 16),
                        static_cast<std::uint8_t>(src >> 8),  static_cast<std::uint8_t>(src),
                        static_cast<std::uint8_t>(dst >> 24), static_cast<std::uint8_t>(dst >> 16),
                        static_cast<std::uint8_t>(dst >> 8),  static_cast<std::uint8_t>(dst),
                        0, 17, static_cast<std::uint8_t>(n >> 8), static_cast<std::uint8_t>(n)};
  return oc_add(0, b, 12);
}

/// Every frame the stack sends: checked here, then dropped (or refused, busy).
class CheckingDevice final : public FrameDevice {
 public:
  HalStatus send_frame(const std::uint8_t* f, std::size_t n) noexcept override {
    check(f, n);
    return busy ? HalStatus::WouldBlock : HalStatus::Ok;
  }
  HalStatus receive_frame(std::uint8_t* buf, std::size_t cap, std::size_t& n) noexcept override {
    n = 0;
    if (pending_ == nullptr) return HalStatus::WouldBlock;
    const std::uint8_t* f = pending_;
    const std::size_t len = pending_n_;
    pending_ = nullptr;
    if (len > cap) return HalStatus::Overflow;
    for (std::size_t k = 0; k < len; ++k) buf[k] = f[k];
    n = len;
    return HalStatus::Ok;
  }
  void put(const std::uint8_t* f, std::size_t n) {
    pending_ = f;
    pending_n_ = n;
  }
  bool busy = false;

 private:
  static void check(const std::uint8_t* f, std::size_t n) {
    LIEACT_FUZZ_REQUIRE(n >= 42 && n <= kFrameBytes);
    LIEACT_FUZZ_REQUIRE(f[6] == 0x02 && f[11] == 0x02);  // our MAC as the source
    const std::uint32_t type = rd16(f + 12);
    if (type == 0x0806) {
      const std::uint8_t* a = f + 14;
      LIEACT_FUZZ_REQUIRE(n == 42 && rd16(a) == 1 && rd16(a + 2) == 0x0800 && a[4] == 6 && a[5] == 4);
      LIEACT_FUZZ_REQUIRE((rd16(a + 6) == 1 || rd16(a + 6) == 2) && rd32(a + 14) == kOurIp);
      return;
    }
    LIEACT_FUZZ_REQUIRE(type == 0x0800);
    const std::uint8_t* h = f + 14;
    LIEACT_FUZZ_REQUIRE(h[0] == 0x45 && rd16(h + 2) == n - 14 && rd16(h + 6) == 0x4000 && h[8] == 64);
    LIEACT_FUZZ_REQUIRE(oc_add(0, h, 20) == 0xFFFF && rd32(h + 12) == kOurIp);
    const std::uint8_t* p = h + 20;
    const std::size_t len = n - 34;
    if (h[9] == 1) {
      LIEACT_FUZZ_REQUIRE(len >= 8 && oc_add(0, p, len) == 0xFFFF);
      LIEACT_FUZZ_REQUIRE((p[0] == 0 && p[1] == 0) || (p[0] == 3 && p[1] == 3));
      // ICMP to one host only (RFC 1122 3.2.2).
      const std::uint32_t dst = rd32(h + 16);
      LIEACT_FUZZ_REQUIRE(dst != 0 && (dst >> 24) != 127 && dst < 0xE0000000u && dst != 0x0A0000FFu);
      return;
    }
    LIEACT_FUZZ_REQUIRE(h[9] == 17 && len >= 8 && rd16(p + 4) == len && rd16(p + 6) != 0);
    LIEACT_FUZZ_REQUIRE(oc_add(pseudo(kOurIp, rd32(h + 16), len), p, len) == 0xFFFF);
  }
  const std::uint8_t* pending_ = nullptr;
  std::size_t pending_n_ = 0;
};

class StepClock final : public Clock {
 public:
  lieact::TimeNs now() const noexcept override { return t; }
  HalStatus wait_until(lieact::TimeNs d) noexcept override {
    if (d > t) t = d;
    return HalStatus::Ok;
  }
  lieact::TimeNs t = 1'000'000'000;
};

/// The frame with valid checksums where its own lengths allow (record tag 1).
void fix_checksums(std::uint8_t* f, std::size_t n) {
  if (n < 34 || rd16(f + 12) != 0x0800) return;
  std::uint8_t* h = f + 14;
  const std::size_t ihl = static_cast<std::size_t>(h[0] & 0x0Fu) * 4;
  if (ihl < 20 || 14 + ihl > n) return;
  wr16(h + 10, 0);
  wr16(h + 10, ~oc_add(0, h, ihl));
  const std::size_t total = rd16(h + 2);
  if (total < ihl || 14 + total > n) return;
  std::uint8_t* p = h + ihl;
  const std::size_t len = total - ihl;
  if (h[9] == 1 && len >= 4) {
    wr16(p + 2, 0);
    wr16(p + 2, ~oc_add(0, p, len));
  } else if (h[9] == 17 && len >= 8) {
    const std::size_t ulen = rd16(p + 4);
    if (ulen < 8 || ulen > len) return;
    wr16(p + 6, 0);
    const std::uint32_t c = ~oc_add(pseudo(rd32(h + 12), rd32(h + 16), ulen), p, ulen) & 0xFFFFu;
    wr16(p + 6, c == 0 ? 0xFFFFu : c);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::uint8_t frame[2048];
  static std::uint8_t payload[kFrameBytes];
  CheckingDevice dev;
  StepClock clock;
  BasicStack<kFrameBytes> stack;
  BasicUdpSocket<2, 128> sock(stack);
  NetConfig cfg;
  cfg.address = kOurIp;
  cfg.netmask = 0xFFFFFF00u;
  cfg.gateway = kGwIp;
  cfg.mac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x02};
  LIEACT_FUZZ_REQUIRE(stack.start(cfg, dev, clock) == HalStatus::Ok);
  LIEACT_FUZZ_REQUIRE(sock.open(Endpoint{0, 10000}) == HalStatus::Ok);
  std::uint32_t received = 0, delivered = 0;
  std::size_t at = 0;
  while (at + 3 <= size) {
    const std::uint8_t tag = data[at];
    std::size_t n = rd16(data + at + 1);
    at += 3;
    if ((tag & 3u) <= 1) {
      if (n > size - at) n = size - at;
      if (n > sizeof frame) n = sizeof frame;
      for (std::size_t k = 0; k < n; ++k) frame[k] = data[at + k];
      at += n;
      if ((tag & 3u) == 1) fix_checksums(frame, n);
      dev.busy = (tag & 0x80u) != 0;
      dev.put(frame, n);
      ++received;
    } else if ((tag & 3u) == 2) {
      clock.t += static_cast<lieact::TimeNs>(n) * 1'000'000;
    } else {
      const std::uint32_t to[4] = {kPeerIp, 0xFFFFFFFFu, 0xC0A80107u, 0x0A000009u};
      const std::size_t len = n % (stack.max_payload() + 2);
      for (std::size_t k = 0; k < len; ++k) payload[k] = static_cast<std::uint8_t>(k);
      const HalStatus s = sock.send_to(Endpoint{to[(tag >> 2) & 3u], 9}, payload, len);
      LIEACT_FUZZ_REQUIRE(len == 0 || len > stack.max_payload() ? s == HalStatus::BadArgument
                                                                  : s == HalStatus::Ok || s == HalStatus::WouldBlock);
    }
    stack.poll();
    dev.busy = false;
    std::uint8_t buf[128];
    std::size_t got = 0;
    Endpoint from;
    for (HalStatus s; (s = sock.receive(buf, sizeof buf, got, from)) != HalStatus::WouldBlock;) {
      LIEACT_FUZZ_REQUIRE(s == HalStatus::Ok || s == HalStatus::Overflow);
      LIEACT_FUZZ_REQUIRE(got <= sizeof buf);
      ++delivered;
    }
  }
  const StackCounters& c = stack.counters();
  LIEACT_FUZZ_REQUIRE(c.frames_in + c.in_too_big == received);
  LIEACT_FUZZ_REQUIRE(c.in_dropped + c.in_malformed + c.in_fragments + c.udp_no_socket + delivered <= c.frames_in);
  sock.close();
  return 0;
}
