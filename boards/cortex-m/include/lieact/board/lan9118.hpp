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
///   frame with the error bit, or one longer than kMaxFrame, is read out and dropped (counted).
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
};

inline constexpr std::uintptr_t kLan9118Base = 0x40200000u;
inline constexpr unsigned kLan9118Irq = 13u;

class Lan9118 {
 public:
  static constexpr std::size_t kMaxFrame = 1514;  ///< without FCS
  static constexpr std::size_t kRxSlots = 8;
  using Mac = std::array<std::uint8_t, 6>;

  explicit Lan9118(std::uintptr_t base = kLan9118Base, unsigned irq = kLan9118Irq) noexcept : base_(base), irq_(irq) {}
  Lan9118(const Lan9118&) = delete;
  Lan9118& operator=(const Lan9118&) = delete;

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

  struct Slot {
    std::array<std::uint8_t, kMaxFrame> data{};
    std::size_t n = 0;
  };
  std::uintptr_t base_;
  unsigned irq_;
  bool started_ = false;
  Mac mac_{};
  std::array<Slot, kRxSlots> rx_{};
  std::atomic<std::uint32_t> rx_head_{0};  ///< consumer index (task)
  std::atomic<std::uint32_t> rx_tail_{0};  ///< producer index (ISR)
  std::atomic<std::uint32_t> rx_frames_{0}, rx_errors_{0}, rx_dropped_{0}, rx_irqs_{0};
  std::uint32_t tx_frames_ = 0, tx_errors_ = 0, tx_full_ = 0, tx_tag_ = 0;
};

}  // namespace lieact::board
