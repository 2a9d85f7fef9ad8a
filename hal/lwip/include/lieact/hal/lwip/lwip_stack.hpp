#pragma once
// lwIP (NO_SYS) behind the HAL: Stack runs one Ethernet interface over any FrameDevice (e.g.
// the LAN9118 driver of the mps2 boards) with a static IPv4 address, answering ARP and ICMP
// echo; UdpSocket is a DatagramSocket over an lwIP udp_pcb. No heap (lwIP's static pools),
// no threads: everything runs in the control task, which calls Stack::poll() (UdpSocket does
// it in receive()), so lwIP is never entered from an interrupt.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/datagram_ring.hpp>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/frame_device.hpp>

struct netif;
struct pbuf;
struct udp_pcb;
struct ip4_addr;

namespace lieact::hal::lwip {

/// The frame device and the interface settings (lieact/hal/frame_device.hpp), shared with
/// the image's own stack (hal/ipv4).
using hal::FrameDevice;
using hal::NetConfig;

struct StackCounters {
  std::uint32_t frames_in = 0, frames_out = 0, out_busy = 0, in_no_pbuf = 0;
};

/// The stack over a frame buffer it does not own (BasicStack<FrameBytes> owns one): received
/// frames pass through it into lwIP's pool, sent ones out of lwIP's buffers to the device; a
/// frame larger than the buffer is not received (the device says Overflow) nor sent (ERR_BUF).
/// (The production MXT images run the smaller hal/ipv4 stack instead: docs/mxt.md.)
class StackBase {
 public:
  static constexpr int kFramesPerPoll = 16;
  StackBase(const StackBase&) = delete;
  StackBase& operator=(const StackBase&) = delete;
  /// One stack per image (lwIP keeps global state). start(): Ok; AlreadyStarted; BadArgument.
  HalStatus start(const NetConfig& c, FrameDevice& dev, const Clock& clock) noexcept;
  /// Takes up to kFramesPerPoll received frames into lwIP (ARP, ICMP echo, UDP delivery) and
  /// runs lwIP's timers. Control-task context.
  void poll() noexcept;
  bool started() const noexcept { return started_; }
  const StackCounters& counters() const noexcept { return counters_; }
  const NetConfig& config() const noexcept { return cfg_; }

  // lwIP callbacks (internal).
  static signed char link_output(struct netif* n, struct pbuf* p) noexcept;
  static signed char netif_init(struct netif* n) noexcept;

 protected:
  StackBase(std::uint8_t* frame, std::size_t frame_bytes) noexcept : frame_(frame), frame_bytes_(frame_bytes) {}
  ~StackBase() = default;

 private:
  bool started_ = false;
  NetConfig cfg_{};
  FrameDevice* dev_ = nullptr;
  StackCounters counters_{};
  std::uint8_t* frame_;
  std::size_t frame_bytes_;
};

namespace detail {
template <std::size_t Bytes>
struct FrameBuffer {
  std::array<std::uint8_t, Bytes> frame{};
};
}  // namespace detail

/// The stack with its frame buffer of FrameBytes (the buffer is the first base, so it exists
/// before the stack takes its address).
template <std::size_t FrameBytes>
class BasicStack final : private detail::FrameBuffer<FrameBytes>, public StackBase {
  static_assert(FrameBytes >= 60 && FrameBytes <= 1514, "an Ethernet frame without FCS");

 public:
  static constexpr std::size_t kFrameBytes = FrameBytes;
  BasicStack() noexcept : detail::FrameBuffer<FrameBytes>(), StackBase(detail::FrameBuffer<FrameBytes>::frame.data(), FrameBytes) {}
};

/// Full-size frames (the board tests, the HIL image).
using Stack = BasicStack<1514>;

/// DatagramSocket over a udp_pcb of a started Stack. Received datagrams wait in a ring of
/// slots it does not own (BasicUdpSocket<Depth, SlotBytes> owns one; larger datagrams:
/// Overflow, counted); send_to copies into an lwIP buffer and sends at once (the first
/// datagram to a new peer waits for its ARP reply inside lwIP).
class UdpSocketBase : public DatagramSocket {
 public:
  UdpSocketBase(const UdpSocketBase&) = delete;
  UdpSocketBase& operator=(const UdpSocketBase&) = delete;

  HalStatus open(const Endpoint& local) noexcept override;
  void close() noexcept override;
  RunState run_state() const noexcept override { return pcb_ != nullptr ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return local_; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept override;
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override;

  std::uint32_t rx_dropped() const noexcept { return ring_.dropped(); }
  std::uint32_t tx_errors() const noexcept { return tx_errors_; }

  // lwIP receive callback (internal).
  void deliver(struct pbuf* p, std::uint32_t from_addr, std::uint16_t from_port) noexcept;

 public:
  using SlotInfo = DatagramRing::SlotInfo;

 protected:
  UdpSocketBase(StackBase& s, std::uint8_t* data, SlotInfo* info, std::size_t depth, std::size_t slot_bytes) noexcept
      : stack_(s), ring_(data, info, depth, slot_bytes) {}
  ~UdpSocketBase() = default;

 private:
  StackBase& stack_;
  DatagramRing ring_;  ///< the received datagrams (lieact/hal/datagram_ring.hpp, as hal/ipv4's)
  struct udp_pcb* pcb_ = nullptr;
  Endpoint local_{};
  std::uint32_t tx_errors_ = 0;
};

/// The socket with its receive ring: Depth datagrams of up to SlotBytes. The ring is the first
/// base, so it exists before the socket takes its address.
template <std::size_t Depth, std::size_t SlotBytes>
class BasicUdpSocket final : private hal::detail::DatagramSlots<Depth, SlotBytes>, public UdpSocketBase {
  using Slots = hal::detail::DatagramSlots<Depth, SlotBytes>;

 public:
  static constexpr std::size_t kDepth = Depth;
  static constexpr std::size_t kSlotBytes = SlotBytes;
  explicit BasicUdpSocket(StackBase& s) noexcept : Slots(), UdpSocketBase(s, Slots::data[0].data(), Slots::info.data(), Depth, SlotBytes) {}
};

/// Four datagrams of any size (the board tests, the HIL image).
using UdpSocket = BasicUdpSocket<4, DatagramSocket::kMaxDatagram>;

}  // namespace lieact::hal::lwip
