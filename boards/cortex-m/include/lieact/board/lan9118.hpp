#pragma once
/// Driver of the SMSC LAN9118 Ethernet controller of the MPS2 boards (AN385/AN386: register
/// block at 0x40200000, IRQ 13; QEMU model hw/net/lan9118.c): raw Ethernet frames in and out.
/// No heap, no exceptions.
///
/// Registers used (offsets, 32-bit): 0x00 RX data FIFO, 0x20 TX data FIFO, 0x40 RX status
/// FIFO, 0x48 TX status FIFO, 0x50 ID_REV, 0x54 IRQ_CFG, 0x58 INT_STS, 0x5C INT_EN,
/// 0x64 BYTE_TEST (reads 0x87654321), 0x68 FIFO_INT, 0x70 TX_CFG, 0x74 HW_CFG, 0x7C RX_FIFO_INF,
/// 0x80 TX_FIFO_INF, 0x84 PMT_CTRL, 0xA4/0xA8 MAC CSR command/data (indirect MAC registers:
/// 1 MAC_CR, 2 ADDRH, 3 ADDRL, 6 MII_ACC, 7 MII_DATA; the PHY at MII address 1).
///
/// Design
/// - Receive is interrupt driven: the RX-status-level interrupt (INT_STS.RSFL) moves every
///   complete frame from the device FIFOs into a ring of RxSlots frames (the ISR is the only
///   producer, receive() in the task the only consumer). A frame that finds the ring full, a
///   frame with the error bit, or one longer than kMaxFrame, is read out and dropped (counted);
///   so is one longer than the ring's slots (rx_oversize). The ring is the image's choice:
///   BasicLan9118<Slots, FrameBytes> (Lan9118 = 8 full-size frames, 12 KiB; the production MXT
///   image keeps 4 slots of 256 bytes, its traffic being 238-byte MXT frames, ARP and pings).
///   The 4-byte FCS the device stores after each frame is not returned.
/// - Transmit is direct: send() writes the TX commands and the frame into the TX data FIFO when
///   it has room (else WouldBlock) and collects the TX status words of earlier frames.
/// - start(mac, phy_loopback): soft reset, MAC address, TX and RX on, full duplex; with
///   phy_loopback the PHY loops transmitted frames back (used by the board test, no network
///   needed).
/// Contexts: start/stop/send/receive/counters from the control task; on_interrupt from IRQ 13.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include <lieact/hal/status.hpp>

namespace lieact::board {

struct Lan9118Counters {
  std::uint32_t tx_frames = 0, tx_errors = 0, tx_full = 0;
  std::uint32_t rx_frames = 0, rx_errors = 0, rx_dropped = 0, rx_irqs = 0;
  std::uint32_t rx_oversize = 0;  ///< longer than the ring's slots (dropped)
};

inline constexpr std::uintptr_t kLan9118Base = 0x40200000u;
inline constexpr unsigned kLan9118Irq = 13u;

/// The driver over a receive ring it does not own (see BasicLan9118).
class Lan9118Driver {
 public:
  static constexpr std::size_t kMaxFrame = 1514;  ///< without FCS
  using Mac = std::array<std::uint8_t, 6>;

  Lan9118Driver(const Lan9118Driver&) = delete;
  Lan9118Driver& operator=(const Lan9118Driver&) = delete;

  /// Ok; AlreadyStarted; IoError when the device does not answer (BYTE_TEST, reset timeout).
  hal::HalStatus start(const Mac& mac, bool phy_loopback = false, bool promiscuous = false) noexcept;
  void stop() noexcept;
  /// Ok (queued for transmission); WouldBlock (TX FIFO full); BadArgument (n < 14 or n >
  /// kMaxFrame); NotStarted.
  hal::HalStatus send(const std::uint8_t* frame, std::size_t n) noexcept;
  /// Ok with one frame (n_out bytes, FCS removed); WouldBlock; Overflow (frame larger than
  /// cap: dropped, n_out = 0); NotStarted.
  hal::HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out) noexcept;

  std::uint32_t id_rev() const noexcept;
  const Mac& mac() const noexcept { return mac_; }
  Lan9118Counters counters() const noexcept;
  bool started() const noexcept { return started_; }

  /// The IRQ 13 handler (the board's vector table calls it for the started instance).
  void on_interrupt() noexcept;

 private:
  std::uint32_t reg(std::uint32_t off) const noexcept;
  void set(std::uint32_t off, std::uint32_t v) noexcept;
  bool mac_write(std::uint32_t index, std::uint32_t v) noexcept;
  bool mac_read(std::uint32_t index, std::uint32_t& v) noexcept;
  bool phy_write(std::uint32_t index, std::uint16_t v) noexcept;
  void drain_rx() noexcept;
  void collect_tx_status() noexcept;

  std::uintptr_t base_;
  unsigned irq_;
  bool started_ = false;
  Mac mac_{};
  std::uint8_t* rx_data_;   ///< rx_slots_ frames of rx_frame_bytes_ each
  std::size_t* rx_len_;     ///< their lengths
  std::uint32_t rx_slots_;
  std::size_t rx_frame_bytes_;
  std::atomic<std::uint32_t> rx_head_{0};  ///< consumer index (task)
  std::atomic<std::uint32_t> rx_tail_{0};  ///< producer index (ISR)
  std::atomic<std::uint32_t> rx_frames_{0}, rx_errors_{0}, rx_dropped_{0}, rx_irqs_{0}, rx_oversize_{0};
  std::uint32_t tx_frames_ = 0, tx_errors_ = 0, tx_full_ = 0, tx_tag_ = 0;

 protected:
  Lan9118Driver(std::uint8_t* rx_data, std::size_t* rx_len, std::uint32_t rx_slots, std::size_t rx_frame_bytes,
                std::uintptr_t base, unsigned irq) noexcept
      : base_(base), irq_(irq), rx_data_(rx_data), rx_len_(rx_len), rx_slots_(rx_slots), rx_frame_bytes_(rx_frame_bytes) {}
  ~Lan9118Driver() = default;
};

namespace detail {
template <std::size_t Slots, std::size_t FrameBytes>
struct Lan9118Ring {
  std::array<std::array<std::uint8_t, FrameBytes>, Slots> data{};
  std::array<std::size_t, Slots> len{};
};
}  // namespace detail

/// The driver with its receive ring: RxSlots frames of up to RxFrameBytes (<= kMaxFrame). The
/// ring is the first base, so it exists before the driver takes its address.
template <std::size_t RxSlots, std::size_t RxFrameBytes>
class BasicLan9118 final : private detail::Lan9118Ring<RxSlots, RxFrameBytes>, public Lan9118Driver {
  static_assert(RxSlots >= 1 && RxFrameBytes >= 60 && RxFrameBytes <= kMaxFrame, "ring of at least one minimum frame");
  using Ring = detail::Lan9118Ring<RxSlots, RxFrameBytes>;

 public:
  static constexpr std::size_t kRxSlots = RxSlots;
  static constexpr std::size_t kRxFrameBytes = RxFrameBytes;
  explicit BasicLan9118(std::uintptr_t base = kLan9118Base, unsigned irq = kLan9118Irq) noexcept
      : Ring(), Lan9118Driver(Ring::data[0].data(), Ring::len.data(), static_cast<std::uint32_t>(RxSlots), RxFrameBytes,
                              base, irq) {}
};

/// Eight full-size frames (the board tests, the HIL image).
using Lan9118 = BasicLan9118<8, Lan9118Driver::kMaxFrame>;

}  // namespace lieact::board
