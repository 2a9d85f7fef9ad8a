#pragma once
// A small IPv4 stack for one Ethernet interface with a static address: ARP (RFC 826), IPv4
// (RFC 791) without fragments, ICMP echo (RFC 792) and UDP (RFC 768), over any FrameDevice.
// What a controller image that talks to one robot controller needs, and nothing else: no TCP,
// no DHCP, no reassembly, no routing beyond one gateway. Allocation-free, no globals (a stack
// is an object; several can run in one process, the tests connect two), never blocks; the
// control task calls poll() (UdpSocket::receive does it when its ring is empty), so nothing
// runs in an interrupt. Builds for the host, the Linux board and the Cortex-M boards.
//
// Why not lwIP on the production MXT images (docs/mxt.md, "The image's own IPv4 stack"): the
// images use ARP, ICMP echo and one UDP socket; lwIP's buffers, pools, timers and general
// paths for them cost about 7.5 KB of the M4F image's 64 KiB. lwIP stays on the other images.
//
// Behaviour, for a user wiring it:
// - Received: Ethernet II frames to the interface's MAC or broadcast (others: in_dropped);
//   ARP requests for the address are answered; ARP senders are learned as RFC 826 says (an
//   entry is updated by any ARP from its address; added from a request or reply to us while
//   the table has room, into a full one only for the held datagram's next hop); IPv4
//   to the address (UDP also to 255.255.255.255 and the subnet's broadcast) with a valid
//   header checksum and lengths, options skipped; fragments are dropped and counted (the MXT
//   datagram is 196 bytes); ICMP echo requests with a valid checksum get their reply (the
//   request's options are not copied); UDP with a valid checksum (0: none) goes to the socket
//   bound to its port, else an ICMP port unreachable goes back. No ICMP goes to a source that
//   is not one host, nor for a link-layer broadcast (RFC 1122 3.2.2).
// - Sent: UDP datagrams with a checksum, TTL 64, don't-fragment, to an address of the subnet
//   (ARP for it) or through the gateway (gateway 0: no route, IoError; the stack's own address
//   has no loopback: IoError too), broadcast to
//   ff:ff:ff:ff:ff:ff. The first datagram to a next hop without an ARP entry waits in the
//   stack's held frame (one; a newer datagram replaces it, counted in tx_replaced) while the
//   request is repeated every kArpRetryNs; it is sent on the reply, or dropped after
//   kArpGiveUpNs (tx_unresolved). An entry older than kArpRefreshNs is used while a new
//   request refreshes it (a replaced robot controller is found again).
// - Malformed input (short frames, lengths that disagree, bad checksums) is dropped and counted
//   (in_malformed), never read beyond the frame.
#include <array>
#include <bit>
#include <cstddef>
#include <cstring>
#include <cstdint>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/datagram_ring.hpp>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/frame_device.hpp>

namespace lieact::hal::ipv4 {

using hal::FrameDevice;
using hal::NetConfig;

/// Sizes of the headers this stack writes (no options, no VLAN tag).
inline constexpr std::size_t kEthHeader = 14, kArpBody = 28, kIpHeader = 20, kUdpHeader = 8, kIcmpHeader = 8;
inline constexpr std::size_t kUdpOffset = kEthHeader + kIpHeader;  ///< the UDP header in a sent frame

struct StackCounters {
  std::uint32_t frames_in = 0;     ///< frames taken from the device
  std::uint32_t frames_out = 0;    ///< frames handed to the device
  std::uint32_t out_busy = 0;      ///< frames the device refused (WouldBlock): lost
  std::uint32_t in_dropped = 0;    ///< well-formed but not for us (another MAC, EtherType, protocol, address, ICMP type)
  std::uint32_t in_malformed = 0;  ///< short, inconsistent lengths, bad checksums, bad ARP sizes
  std::uint32_t in_fragments = 0;  ///< IPv4 fragments (not reassembled)
  std::uint32_t in_too_big = 0;    ///< frames larger than the stack's buffer (the device said Overflow)
  std::uint32_t arp_replies = 0;   ///< ARP replies sent (to requests for our address)
  std::uint32_t arp_requests = 0;  ///< ARP requests sent (for next hops)
  std::uint32_t echo_replies = 0;  ///< ICMP echo replies sent
  std::uint32_t udp_no_socket = 0;  ///< UDP to a port no socket is bound to (port unreachable sent)
  std::uint32_t tx_no_route = 0;    ///< datagrams outside the subnet without a gateway, or to our own address
  std::uint32_t tx_replaced = 0;    ///< held datagrams replaced by a newer one before their ARP reply
  std::uint32_t tx_unresolved = 0;  ///< held datagrams dropped: no ARP reply within kArpGiveUpNs
};

class UdpSocketBase;

/// The stack over frame buffers it does not own (BasicStack<FrameBytes> owns two of
/// FrameBytes: the working frame, which every received frame and every sent one passes
/// through, and the held frame waiting for an ARP reply).
class StackBase {
 public:
  static constexpr int kFramesPerPoll = 16;
  static constexpr std::size_t kSockets = 2;
  static constexpr std::size_t kArpEntries = 2;
  static constexpr TimeNs kArpRetryNs = 250'000'000;
  static constexpr TimeNs kArpGiveUpNs = 2'000'000'000;
  static constexpr TimeNs kArpRefreshNs = 60'000'000'000;
  static constexpr std::uint16_t kFirstEphemeralPort = 49152;

  StackBase(const StackBase&) = delete;
  StackBase& operator=(const StackBase&) = delete;

  /// Ok; AlreadyStarted; BadArgument for address 0, a netmask that is not a prefix, a gateway
  /// outside the subnet, a multicast or all-zero MAC.
  HalStatus start(const NetConfig& c, FrameDevice& dev, const Clock& clock) noexcept;
  /// Takes up to kFramesPerPoll received frames (ARP, ICMP echo, UDP delivery), then repeats or
  /// gives up the held datagram's ARP request. Control-task context.
  void poll() noexcept;
  bool started() const noexcept { return dev_ != nullptr; }
  const StackCounters& counters() const noexcept { return counters_; }
  const NetConfig& config() const noexcept { return cfg_; }
  /// The largest UDP payload a sent frame holds.
  std::size_t max_payload() const noexcept { return frame_bytes_ - kUdpOffset - kUdpHeader; }

  /// One UDP datagram from `from_port` to `to` (UdpSocketBase::send_to). Ok when sent or held
  /// for its ARP reply; WouldBlock when the device is busy; IoError without a route (outside
  /// the subnet without a gateway, or the stack's own address);
  /// BadArgument for n == 0 or n > max_payload(), port 0, address 0; NotStarted.
  HalStatus send_udp(std::uint16_t from_port, const Endpoint& to, const std::uint8_t* data, std::size_t n) noexcept;

  /// Sockets (UdpSocketBase::open / close): Ok; AlreadyStarted when the port is taken;
  /// WouldBlock when kSockets are bound. `port` 0 takes a free ephemeral port.
  HalStatus bind(UdpSocketBase& s, std::uint16_t& port) noexcept;
  void unbind(const UdpSocketBase& s) noexcept;

 protected:
  StackBase(std::uint8_t* frame, std::uint8_t* held, std::size_t frame_bytes) noexcept
      : frame_(frame), held_(held), frame_bytes_(frame_bytes) {}
  ~StackBase() = default;

 private:
  struct ArpEntry {
    std::uint32_t ip = 0;  ///< 0: free
    std::array<std::uint8_t, 6> mac{};
    TimeNs learned = 0;
  };
  void input(std::size_t n) noexcept;
  void input_arp(std::size_t n) noexcept;
  void input_ip(std::size_t n) noexcept;
  void learn(std::uint32_t ip, const std::uint8_t* mac, bool add) noexcept;
  ArpEntry* lookup(std::uint32_t ip) noexcept;
  bool on_subnet(std::uint32_t ip) const noexcept { return ((ip ^ cfg_.address) & cfg_.netmask) == 0; }
  /// 255.255.255.255 or the subnet's broadcast; a /31 or /32 has none (RFC 3021: both of a /31's
  /// addresses are hosts).
  bool is_broadcast(std::uint32_t ip) const noexcept {
    return ip == 0xFFFFFFFFu || (cfg_.netmask < 0xFFFFFFFEu && on_subnet(ip) && (ip | cfg_.netmask) == 0xFFFFFFFFu);
  }
  /// One host (RFC 1122 3.2.1.3): not 0, loopback, broadcast, multicast or class E.
  bool is_host(std::uint32_t ip) const noexcept {
    return ip != 0 && (ip >> 24) != 127 && ip < 0xE0000000u && !is_broadcast(ip);
  }
  void send_arp(std::uint16_t op, const std::uint8_t* to_mac, std::uint32_t to_ip) noexcept;
  /// Ethernet and IPv4 headers into frame[0..34): from us to `to_ip` / `to_mac`, `payload`
  /// bytes of protocol `proto` after them.
  void put_ip(std::uint8_t* frame, const std::uint8_t* to_mac, std::uint32_t to_ip, std::uint8_t proto,
              std::size_t payload) noexcept;
  /// The ICMP message in frame_[34..34 + len) (its checksum field any) to `to_ip`, through the
  /// received frame's source MAC (the sender, or the router it came through): its checksum, the
  /// headers, sent. true when the device took it.
  bool send_icmp(std::uint32_t to_ip, std::size_t len) noexcept;
  /// Sends f[0..n) (counts frames_out / out_busy); Ok or WouldBlock.
  HalStatus emit(const std::uint8_t* f, std::size_t n) noexcept;
  void flush_held() noexcept;

  // The constructor's arguments first, then every member whose initial value is zero in one
  // block (the constructor clears it at once; start() sets cfg_).
  std::uint8_t* frame_;
  std::uint8_t* held_;
  std::size_t frame_bytes_;
  std::uint16_t next_port_ = kFirstEphemeralPort;
  std::uint16_t ip_id_ = 0;
  NetConfig cfg_{0, 0, 0, {}};
  FrameDevice* dev_ = nullptr;
  const Clock* clock_ = nullptr;
  StackCounters counters_{};
  std::array<ArpEntry, kArpEntries> arp_{};
  std::array<UdpSocketBase*, kSockets> sockets_{};
  std::size_t held_n_ = 0;  ///< 0: nothing held
  std::uint32_t held_hop_ = 0;
  std::uint32_t stale_hop_ = 0;  ///< an old entry a datagram went to, for poll()'s request (0: none)
  TimeNs held_since_ = 0, last_request_ = 0;
};

namespace detail {
// Written before they are read: not value-initialised (a global's are zero in .bss anyway, and
// its constructor does not clear them again).
template <std::size_t Bytes>
struct StackBuffers {
  std::array<std::uint8_t, Bytes> frame;
  std::array<std::uint8_t, Bytes> held;
};
}  // namespace detail

/// The stack with its two frame buffers of FrameBytes (the largest frame it takes or sends).
template <std::size_t FrameBytes>
class BasicStack final : private detail::StackBuffers<FrameBytes>, public StackBase {
  static_assert(FrameBytes >= 64 && FrameBytes <= 1514, "an Ethernet frame without FCS");

 public:
  static constexpr std::size_t kFrameBytes = FrameBytes;
  BasicStack() noexcept
      : StackBase(detail::StackBuffers<FrameBytes>::frame.data(), detail::StackBuffers<FrameBytes>::held.data(), FrameBytes) {}
};

/// DatagramSocket over a started stack. Received datagrams wait in a hal::DatagramRing over
/// slots it does not own (BasicUdpSocket<Depth, SlotBytes> owns them; a full ring drops the
/// newest, rx_dropped; a datagram larger than a slot is received as Overflow). local address 0 or the stack's;
/// local_endpoint() names the stack's address either way (the endpoint a peer sends to).
/// close() an open socket before it is destroyed: the destructor is trivial (the images'
/// sockets are globals, never destroyed; a destructor would cost an atexit registration), so
/// a socket destroyed open stays bound and the stack delivers into freed memory.
class UdpSocketBase : public DatagramSocket {
 public:
  UdpSocketBase(const UdpSocketBase&) = delete;
  UdpSocketBase& operator=(const UdpSocketBase&) = delete;

  HalStatus open(const Endpoint& local) noexcept override;
  void close() noexcept override;
  RunState run_state() const noexcept override { return open_ ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return local_; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept override;
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override;

  std::uint32_t rx_dropped() const noexcept { return ring_.dropped(); }
  std::uint32_t tx_errors() const noexcept { return tx_errors_; }
  std::uint16_t port() const noexcept { return local_.port; }

  /// The stack's delivery (internal): one datagram from `from`.
  void deliver(const std::uint8_t* d, std::size_t n, const Endpoint& from) noexcept {
    if (std::uint8_t* slot = ring_.push(n, from)) std::memcpy(slot, d, n);
  }

  using SlotInfo = DatagramRing::SlotInfo;

 protected:
  UdpSocketBase(StackBase& s, std::uint8_t* data, SlotInfo* info, std::size_t depth, std::size_t slot_bytes) noexcept
      : stack_(s), ring_(data, info, depth, slot_bytes) {}
  ~UdpSocketBase() = default;

 private:
  StackBase& stack_;
  DatagramRing ring_;
  bool open_ = false;
  Endpoint local_{};
  std::uint32_t tx_errors_ = 0;
};

/// The socket with its receive ring: Depth datagrams of up to SlotBytes.
template <std::size_t Depth, std::size_t SlotBytes>
class BasicUdpSocket final : private hal::detail::DatagramSlots<Depth, SlotBytes>, public UdpSocketBase {
  using Slots = hal::detail::DatagramSlots<Depth, SlotBytes>;

 public:
  static constexpr std::size_t kDepth = Depth;
  static constexpr std::size_t kSlotBytes = SlotBytes;
  explicit BasicUdpSocket(StackBase& s) noexcept : UdpSocketBase(s, Slots::data[0].data(), Slots::info.data(), Depth, SlotBytes) {}
};

// ---------------------------------------------------------------------------------------------
// Implementation.

namespace detail {
// Network byte order at any alignment: one (unaligned) load or store and a byte swap on a
// little-endian machine (the Cortex-M3/M4 take unaligned halfwords and words), the plain
// access on a big-endian one.
inline std::uint16_t get16(const std::uint8_t* p) noexcept {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap16(v);
  return v;
}
inline std::uint32_t get32(const std::uint8_t* p) noexcept {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  return v;
}
inline void put16(std::uint8_t* p, std::uint32_t v32) noexcept {
  auto v = static_cast<std::uint16_t>(v32);
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap16(v);
  std::memcpy(p, &v, 2);
}
inline void put32(std::uint8_t* p, std::uint32_t v) noexcept {
  if constexpr (std::endian::native == std::endian::little) v = __builtin_bswap32(v);
  std::memcpy(p, &v, 4);
}
inline void copy(std::uint8_t* d, const std::uint8_t* s, std::size_t n) noexcept { std::memcpy(d, s, n); }
/// The ones' complement sum of p[0..n) as big-endian 16-bit words (an odd last byte padded with
/// zero), added to `sum` and not yet folded (RFC 1071).
inline std::uint32_t sum16(const std::uint8_t* p, std::size_t n, std::uint32_t sum = 0) noexcept {
  for (std::size_t k = 0; k + 1 < n; k += 2) sum += get16(p + k);
  if ((n & 1u) != 0) sum += static_cast<std::uint32_t>(p[n - 1]) << 8;
  return sum;
}
/// The Internet checksum of an unfolded sum: its folded ones' complement.
inline std::uint16_t fold(std::uint32_t sum) noexcept {
  while ((sum >> 16) != 0) sum = (sum & 0xFFFFu) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}
/// The UDP pseudo header's sum (RFC 768): source, destination, protocol 17, UDP length.
inline std::uint32_t pseudo_sum(std::uint32_t src, std::uint32_t dst, std::size_t udp_len) noexcept {
  return (src >> 16) + (src & 0xFFFFu) + (dst >> 16) + (dst & 0xFFFFu) + 17u + static_cast<std::uint32_t>(udp_len);
}
inline constexpr std::uint8_t kBroadcastMac[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
}  // namespace detail

inline HalStatus StackBase::start(const NetConfig& c, FrameDevice& dev, const Clock& clock) noexcept {
  if (started()) return HalStatus::AlreadyStarted;
  const std::uint32_t inv = ~c.netmask;
  const bool prefix = (inv & (inv + 1u)) == 0 && c.netmask != 0;
  const bool mac_ok = (c.mac[0] & 1u) == 0 && (c.mac[0] | c.mac[1] | c.mac[2] | c.mac[3] | c.mac[4] | c.mac[5]) != 0;
  cfg_ = c;
  if (c.address == 0 || !prefix || !mac_ok || (c.gateway != 0 && !on_subnet(c.gateway))) return HalStatus::BadArgument;
  clock_ = &clock;
  dev_ = &dev;
  return HalStatus::Ok;
}

inline HalStatus StackBase::emit(const std::uint8_t* f, std::size_t n) noexcept {
  if (dev_->send_frame(f, n) != HalStatus::Ok) {
    ++counters_.out_busy;
    return HalStatus::WouldBlock;
  }
  ++counters_.frames_out;
  return HalStatus::Ok;
}

inline void StackBase::poll() noexcept {
  if (!started()) return;
  for (int k = 0; k < kFramesPerPoll; ++k) {
    std::size_t n = 0;
    const HalStatus s = dev_->receive_frame(frame_, frame_bytes_, n);
    if (s == HalStatus::Overflow) {
      ++counters_.in_too_big;
      continue;
    }
    if (s != HalStatus::Ok) break;
    ++counters_.frames_in;
    input(n > frame_bytes_ ? frame_bytes_ : n);
  }
  // The held datagram's next hop, else an old entry a datagram just went to: its request, at
  // most every kArpRetryNs; the held datagram given up after kArpGiveUpNs. An old entry stays in
  // use, and is asked for again only while datagrams go to it (send_udp marks it each time).
  const std::uint32_t want = held_n_ != 0 ? held_hop_ : stale_hop_;
  if (want == 0) return;
  const TimeNs now = clock_->now();
  if (held_n_ != 0 && now - held_since_ >= kArpGiveUpNs) {
    held_n_ = 0;
    ++counters_.tx_unresolved;
  } else if (now - last_request_ >= kArpRetryNs) {
    last_request_ = now;
    stale_hop_ = 0;
    send_arp(1, detail::kBroadcastMac, want);
  }
}

inline void StackBase::input(std::size_t n) noexcept {
  const std::uint8_t* f = frame_;
  if (n < kEthHeader) {
    ++counters_.in_malformed;
    return;
  }
  bool to_us = true, to_all = true;
  for (int k = 0; k < 6; ++k) {
    to_us = to_us && f[k] == cfg_.mac[static_cast<std::size_t>(k)];
    to_all = to_all && f[k] == 0xFF;
  }
  const std::uint16_t type = detail::get16(f + 12);
  if (!to_us && !to_all) {
    ++counters_.in_dropped;
  } else if (type == 0x0806) {
    input_arp(n);
  } else if (type == 0x0800) {
    input_ip(n);
  } else {
    ++counters_.in_dropped;
  }
}

inline StackBase::ArpEntry* StackBase::lookup(std::uint32_t ip) noexcept {
  for (ArpEntry& e : arp_)
    if (e.ip == ip && ip != 0) return &e;
  return nullptr;
}

inline void StackBase::learn(std::uint32_t ip, const std::uint8_t* mac, bool add) noexcept {
  if (ip == 0 || ip == cfg_.address || is_broadcast(ip) || (mac[0] & 1u) != 0) return;
  ArpEntry* e = lookup(ip);
  if (e == nullptr) {
    if (!add) return;
    // A free entry; a full table replaces its oldest only for the held datagram's next hop (the
    // answer to our own request): a station that only ARPs us (to ping us: its replies go to the
    // frame's source anyway) never pushes out a peer the stack sends to.
    e = &arp_[0];
    bool free = false;
    for (ArpEntry& c : arp_) {
      if (c.ip == 0) {
        e = &c;
        free = true;
        break;
      }
      if (c.learned < e->learned) e = &c;
    }
    if (!free && !(held_n_ != 0 && held_hop_ == ip)) return;
  }
  e->ip = ip;
  for (std::size_t k = 0; k < 6; ++k) e->mac[k] = mac[k];
  e->learned = clock_->now();
  if (ip == stale_hop_) stale_hop_ = 0;
  if (held_n_ != 0 && held_hop_ == ip) flush_held();
}

inline void StackBase::flush_held() noexcept {
  const ArpEntry* e = lookup(held_hop_);
  if (e == nullptr) return;
  detail::copy(held_, e->mac.data(), 6);
  const std::size_t n = held_n_;
  held_n_ = 0;
  static_cast<void>(emit(held_, n));
}

inline void StackBase::input_arp(std::size_t n) noexcept {
  const std::uint8_t* a = frame_ + kEthHeader;
  // Ethernet (1) / IPv4 (0x0800), hardware 6 and protocol 4 bytes; request (1) or reply (2).
  if (n < kEthHeader + kArpBody || detail::get16(a) != 1 || detail::get16(a + 2) != 0x0800 || a[4] != 6 || a[5] != 4) {
    ++counters_.in_malformed;
    return;
  }
  const std::uint16_t op = detail::get16(a + 6);
  const std::uint32_t sender = detail::get32(a + 14), target = detail::get32(a + 24);
  if (op != 1 && op != 2) {
    ++counters_.in_malformed;
    return;
  }
  const bool for_us = target == cfg_.address;
  learn(sender, a + 8, for_us);
  if (!for_us) {
    ++counters_.in_dropped;
    return;
  }
  if (op == 1) {  // a probe (sender 0.0.0.0, RFC 5227) is answered too: the address is taken
    std::uint8_t mac[6];
    detail::copy(mac, a + 8, 6);
    send_arp(2, mac, sender);
  }
}

inline void StackBase::send_arp(std::uint16_t op, const std::uint8_t* to_mac, std::uint32_t to_ip) noexcept {
  std::uint8_t* f = frame_;
  std::uint8_t* a = f + kEthHeader;
  detail::copy(f, to_mac, 6);
  detail::copy(f + 6, cfg_.mac.data(), 6);
  detail::put16(f + 12, 0x0806);
  detail::put16(a, 1);
  detail::put16(a + 2, 0x0800);
  a[4] = 6;
  a[5] = 4;
  detail::put16(a + 6, op);
  detail::copy(a + 8, cfg_.mac.data(), 6);
  detail::put32(a + 14, cfg_.address);
  for (int k = 0; k < 6; ++k) a[18 + k] = op == 1 ? 0 : to_mac[k];
  detail::put32(a + 24, to_ip);
  const HalStatus s = emit(f, kEthHeader + kArpBody);
  if (s == HalStatus::Ok) ++(op == 1 ? counters_.arp_requests : counters_.arp_replies);  // sent ones
}

inline void StackBase::put_ip(std::uint8_t* f, const std::uint8_t* to_mac, std::uint32_t to_ip, std::uint8_t proto,
                              std::size_t payload) noexcept {
  detail::copy(f, to_mac, 6);
  detail::copy(f + 6, cfg_.mac.data(), 6);
  detail::put16(f + 12, 0x0800);
  std::uint8_t* h = f + kEthHeader;
  h[0] = 0x45;
  h[1] = 0;
  detail::put16(h + 2, static_cast<std::uint32_t>(kIpHeader + payload));
  detail::put16(h + 4, ip_id_++);
  detail::put16(h + 6, 0x4000);  // don't fragment
  h[8] = 64;
  h[9] = proto;
  detail::put16(h + 10, 0);
  detail::put32(h + 12, cfg_.address);
  detail::put32(h + 16, to_ip);
  detail::put16(h + 10, detail::fold(detail::sum16(h, kIpHeader)));
}

inline void StackBase::input_ip(std::size_t n) noexcept {
  std::uint8_t* f = frame_;
  const std::uint8_t* h = f + kEthHeader;
  const std::size_t avail = n - kEthHeader;
  const std::size_t ihl = avail > 0 ? static_cast<std::size_t>(h[0] & 0x0Fu) * 4 : 0;
  const std::size_t total = avail >= 4 ? detail::get16(h + 2) : 0;
  if (avail < kIpHeader || (h[0] >> 4) != 4 || ihl < kIpHeader || total < ihl || total > avail ||
      detail::fold(detail::sum16(h, ihl)) != 0) {
    ++counters_.in_malformed;
    return;
  }
  const std::uint32_t src = detail::get32(h + 12), dst = detail::get32(h + 16);
  const bool unicast = dst == cfg_.address;
  if (!unicast && !(is_broadcast(dst) && h[9] == 17)) {
    ++counters_.in_dropped;
    return;
  }
  if ((detail::get16(h + 6) & 0x3FFFu) != 0) {  // more fragments, or an offset
    ++counters_.in_fragments;
    return;
  }
  std::uint8_t* p = f + kEthHeader + ihl;
  const std::size_t len = total - ihl;
  if (h[9] == 1) {  // ICMP
    if (len < kIcmpHeader || detail::fold(detail::sum16(p, len)) != 0) {
      ++counters_.in_malformed;
      return;
    }
    if (p[0] != 8 || p[1] != 0 || !is_host(src)) {  // an echo request from one host only
      ++counters_.in_dropped;
      return;
    }
    // The reply: the message moved behind a header without options, type 0.
    std::memmove(f + kUdpOffset, p, len);
    f[kUdpOffset] = 0;
    if (send_icmp(src, len)) ++counters_.echo_replies;
    return;
  }
  if (h[9] != 17) {
    ++counters_.in_dropped;
    return;
  }
  const std::size_t ulen = len >= kUdpHeader ? detail::get16(p + 4) : 0;
  if (ulen < kUdpHeader || ulen > len ||
      (detail::get16(p + 6) != 0 && detail::fold(detail::sum16(p, ulen, detail::pseudo_sum(src, dst, ulen))) != 0)) {
    ++counters_.in_malformed;
    return;
  }
  const std::uint16_t port = detail::get16(p + 2);
  for (UdpSocketBase* s : sockets_) {
    if (s != nullptr && s->port() == port) {
      s->deliver(p + kUdpHeader, ulen - kUdpHeader, Endpoint{src, detail::get16(p)});
      return;
    }
  }
  ++counters_.udp_no_socket;
  // No ICMP error for a broadcast, a link-layer broadcast or multicast, or a source that is not
  // one host (RFC 1122 3.2.2).
  if (!unicast || (f[0] & 1u) != 0 || !is_host(src)) return;
  // Port unreachable (type 3, code 3) with the datagram's IP header and 8 bytes (RFC 792),
  // to the sender through the frame's source MAC.
  const std::size_t quoted = ihl + 8;
  if (kUdpOffset + kIcmpHeader + quoted > frame_bytes_) return;
  std::uint8_t* r = f + kUdpOffset;
  std::memmove(r + kIcmpHeader, h, quoted);
  std::memset(r, 0, kIcmpHeader);
  r[0] = 3;
  r[1] = 3;
  static_cast<void>(send_icmp(src, kIcmpHeader + quoted));
}

inline bool StackBase::send_icmp(std::uint32_t to_ip, std::size_t len) noexcept {
  std::uint8_t* f = frame_;
  std::uint8_t* r = f + kUdpOffset;
  std::uint8_t mac[6];
  detail::copy(mac, f + 6, 6);
  detail::put16(r + 2, 0);
  detail::put16(r + 2, detail::fold(detail::sum16(r, len)));
  put_ip(f, mac, to_ip, 1, len);
  return emit(f, kUdpOffset + len) == HalStatus::Ok;
}

inline HalStatus StackBase::send_udp(std::uint16_t from_port, const Endpoint& to, const std::uint8_t* data,
                                     std::size_t n) noexcept {
  if (!started()) return HalStatus::NotStarted;
  if (n == 0 || n > max_payload() || data == nullptr || to.port == 0 || to.address == 0 || from_port == 0)
    return HalStatus::BadArgument;
  const bool all = is_broadcast(to.address);
  const std::uint32_t hop = all || on_subnet(to.address) ? to.address : cfg_.gateway;
  if (hop == 0 || to.address == cfg_.address) {  // no gateway; or to ourselves (no loopback here)
    ++counters_.tx_no_route;
    return HalStatus::IoError;
  }
  const TimeNs now = clock_->now();
  const ArpEntry* e = all ? nullptr : lookup(hop);
  const bool resolved = all || e != nullptr;
  // Resolved: built in the working frame and sent; else built in the held frame.
  std::uint8_t* f = resolved ? frame_ : held_;
  std::uint8_t* u = f + kUdpOffset;
  detail::put16(u, from_port);
  detail::put16(u + 2, to.port);
  detail::put16(u + 4, static_cast<std::uint32_t>(kUdpHeader + n));
  detail::put16(u + 6, 0);
  detail::copy(u + kUdpHeader, data, n);
  std::uint16_t c = detail::fold(detail::sum16(u, kUdpHeader + n, detail::pseudo_sum(cfg_.address, to.address, kUdpHeader + n)));
  detail::put16(u + 6, c == 0 ? 0xFFFFu : c);  // 0 means "no checksum": sent as its other zero
  put_ip(f, all ? detail::kBroadcastMac : (e != nullptr ? e->mac.data() : detail::kBroadcastMac), to.address, 17, kUdpHeader + n);
  const std::size_t len = kUdpOffset + kUdpHeader + n;
  if (!resolved) {
    // A new next hop: its request now (poll() repeats it); the same: the request already out.
    const bool fresh = held_n_ == 0 || held_hop_ != hop;
    if (held_n_ != 0) ++counters_.tx_replaced;
    held_n_ = len;
    held_hop_ = hop;
    if (fresh) {
      held_since_ = last_request_ = now;
      send_arp(1, detail::kBroadcastMac, hop);
    }
    return HalStatus::Ok;
  }
  // An old entry (not broadcast) is used while poll() refreshes it.
  if (e != nullptr && now - e->learned >= kArpRefreshNs) stale_hop_ = hop;
  return emit(f, len);
}

inline HalStatus StackBase::bind(UdpSocketBase& s, std::uint16_t& port) noexcept {
  const auto taken = [this](std::uint16_t p) noexcept {
    for (const UdpSocketBase* o : sockets_)
      if (o != nullptr && o->port() == p) return true;
    return false;
  };
  if (port == 0) {
    // The ephemeral ports are 0xC000..0xFFFF (the top 16384): the next one wraps by setting the
    // two top bits again (0xFFFF + 1 -> 0 -> 0xC000).
    static_assert(kFirstEphemeralPort == 0xC000u);
    const auto advance = [this]() noexcept { next_port_ = static_cast<std::uint16_t>((next_port_ + 1u) | 0xC000u); };
    for (int k = 0; k < 16384 && taken(next_port_); ++k) advance();
    port = next_port_;
    advance();
  }
  if (taken(port)) return HalStatus::AlreadyStarted;
  for (UdpSocketBase*& slot : sockets_) {
    if (slot == nullptr) {
      slot = &s;
      return HalStatus::Ok;
    }
  }
  return HalStatus::WouldBlock;
}

inline void StackBase::unbind(const UdpSocketBase& s) noexcept {
  for (UdpSocketBase*& slot : sockets_)
    if (slot == &s) slot = nullptr;
}

inline HalStatus UdpSocketBase::open(const Endpoint& local) noexcept {
  if (open_) return HalStatus::AlreadyStarted;
  if (!stack_.started()) return HalStatus::IoError;
  if (local.address != 0 && local.address != stack_.config().address) return HalStatus::BadArgument;
  std::uint16_t port = local.port;
  local_ = Endpoint{};  // not matched by the stack while binding
  const HalStatus s = stack_.bind(*this, port);
  if (s != HalStatus::Ok) return s == HalStatus::WouldBlock ? HalStatus::IoError : s;
  local_ = Endpoint{stack_.config().address, port};  // 0 (any) is the one interface's address
  open_ = true;
  ring_.clear();
  return HalStatus::Ok;
}

inline void UdpSocketBase::close() noexcept {
  stack_.unbind(*this);
  open_ = false;
  local_ = Endpoint{};
  ring_.clear();
}

inline HalStatus UdpSocketBase::send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept {
  if (!open_) return HalStatus::NotStarted;
  // send_udp checks the rest (n == 0, n > max_payload() <= kMaxDatagram, null data, port 0).
  const HalStatus s = stack_.send_udp(local_.port, peer, data, n);
  if (s != HalStatus::Ok) ++tx_errors_;
  return s;
}

inline HalStatus UdpSocketBase::receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept {
  n_out = 0;
  if (!open_) return HalStatus::NotStarted;
  if (ring_.empty()) stack_.poll();
  return ring_.pop(buf, cap, n_out, from_out);
}

}  // namespace lieact::hal::ipv4
