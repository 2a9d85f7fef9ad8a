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
#include <lieact/hal/datagram_socket.hpp>

struct netif;
struct pbuf;
struct udp_pcb;
struct ip4_addr;

namespace lieact::hal::lwip {

/// Raw Ethernet frames (without FCS). send_frame: Ok or WouldBlock (the frame is dropped, as
/// a busy wire would); receive_frame: Ok with one frame, WouldBlock when none.
class FrameDevice {
 public:
  virtual HalStatus send_frame(const std::uint8_t* frame, std::size_t n) noexcept = 0;
  virtual HalStatus receive_frame(std::uint8_t* buf, std::size_t cap, std::size_t& n) noexcept = 0;

 protected:
  FrameDevice() = default;
  FrameDevice(const FrameDevice&) = default;
  FrameDevice& operator=(const FrameDevice&) = default;
  ~FrameDevice() = default;
};

/// IPv4 addresses in host byte order.
struct NetConfig {
  std::uint32_t address = 0;
  std::uint32_t netmask = 0xFFFFFF00u;
  std::uint32_t gateway = 0;
  std::array<std::uint8_t, 6> mac{};
};

struct StackCounters {
  std::uint32_t frames_in = 0, frames_out = 0, out_busy = 0, in_no_pbuf = 0;
};

class Stack {
 public:
  static constexpr int kFramesPerPoll = 16;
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

 private:
  bool started_ = false;
  NetConfig cfg_{};
  FrameDevice* dev_ = nullptr;
  StackCounters counters_{};
  std::array<std::uint8_t, 1514> frame_{};
};

/// DatagramSocket over a udp_pcb of a started Stack. Received datagrams wait in a ring of
/// Depth slots of up to SlotBytes bytes (larger ones: Overflow, counted); send_to copies into
/// an lwIP buffer and sends at once (the first datagram to a new peer waits for its ARP reply
/// inside lwIP).
class UdpSocket final : public DatagramSocket {
 public:
  static constexpr std::size_t kDepth = 4;
  static constexpr std::size_t kSlotBytes = kMaxDatagram;
  explicit UdpSocket(Stack& s) noexcept : stack_(s) {}
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  HalStatus open(const Endpoint& local) noexcept override;
  void close() noexcept override;
  RunState run_state() const noexcept override { return pcb_ != nullptr ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return local_; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept override;
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override;

  std::uint32_t rx_dropped() const noexcept { return rx_dropped_; }
  std::uint32_t tx_errors() const noexcept { return tx_errors_; }

  // lwIP receive callback (internal).
  void deliver(struct pbuf* p, std::uint32_t from_addr, std::uint16_t from_port) noexcept;

 private:
  struct Slot {
    std::array<std::uint8_t, kSlotBytes> data{};
    std::size_t n = 0;  ///< kSlotBytes + 1: the datagram was larger (Overflow)
    Endpoint from{};
  };
  Stack& stack_;
  struct udp_pcb* pcb_ = nullptr;
  Endpoint local_{};
  std::array<Slot, kDepth> q_{};
  std::size_t head_ = 0, size_ = 0;
  std::uint32_t rx_dropped_ = 0, tx_errors_ = 0;
};

}  // namespace lieact::hal::lwip
