#include <lieact/board/cortex_m.hpp>
#include <lieact/board/lan9118.hpp>

#include <bit>
#include <cstring>

extern "C" void lieact_unexpected_irq();

namespace lieact::board {

namespace {
// Register offsets.
constexpr std::uint32_t kRxData = 0x00, kTxData = 0x20, kRxStatus = 0x40, kTxStatus = 0x48, kIdRev = 0x50,
                        kIrqCfg = 0x54, kIntSts = 0x58, kIntEn = 0x5C, kByteTest = 0x64, kFifoInt = 0x68,
                        kTxCfg = 0x70, kHwCfg = 0x74, kRxFifoInf = 0x7C, kTxFifoInf = 0x80, kPmtCtrl = 0x84,
                        kMacCsrCmd = 0xA4, kMacCsrData = 0xA8;
// Bits.
constexpr std::uint32_t kHwCfgSrst = 1u << 0, kPmtReady = 1u << 0;
constexpr std::uint32_t kCsrBusy = 1u << 31, kCsrRead = 1u << 30;
constexpr std::uint32_t kMacCr = 1, kAddrH = 2, kAddrL = 3, kMiiAcc = 6, kMiiData = 7;
constexpr std::uint32_t kMacCrRxEn = 1u << 2, kMacCrTxEn = 1u << 3, kMacCrPrms = 1u << 18, kMacCrFdpx = 1u << 20;
constexpr std::uint32_t kMiiBusy = 1u << 0, kMiiWrite = 1u << 1, kPhyAddr = 1;
constexpr std::uint16_t kPhyLoopback = 1u << 14, kPhyFullDuplex = 1u << 8;
constexpr std::uint32_t kTxOn = 1u << 1;
constexpr std::uint32_t kIntRsfl = 1u << 3;
constexpr std::uint32_t kIrqEn = 1u << 8, kIrqPushPull = 1u << 0, kIrqPolHigh = 1u << 4;
constexpr std::uint32_t kTxFirst = 1u << 13, kTxLast = 1u << 12;
constexpr std::uint32_t kRxErr = 1u << 15;
constexpr int kSpin = 100000;  ///< bounded waits (the device answers within a few accesses)
constexpr std::uint8_t kIrqPriority = 0x60;

Lan9118Driver* g_instance = nullptr;

// The FIFOs carry a frame's bytes in little-endian words, the Cortex-M's own order: a word is
// the bytes as they lie in memory.
static_assert(std::endian::native == std::endian::little);

/// +1 on a counter only the interrupt handler writes (one writer: no read-modify-write loop).
void bump(std::atomic<std::uint32_t>& c, std::uint32_t by = 1) noexcept {
  c.store(c.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}
}  // namespace

std::uint32_t Lan9118Driver::reg(std::uint32_t off) const noexcept { return cortex_m::reg32(base_ + off); }
void Lan9118Driver::set(std::uint32_t off, std::uint32_t v) noexcept { cortex_m::reg32(base_ + off) = v; }

bool Lan9118Driver::mac_write(std::uint32_t index, std::uint32_t v) noexcept {
  set(kMacCsrData, v);
  set(kMacCsrCmd, kCsrBusy | index);
  for (int k = 0; k < kSpin; ++k)
    if ((reg(kMacCsrCmd) & kCsrBusy) == 0) return true;
  return false;
}
bool Lan9118Driver::mac_read(std::uint32_t index, std::uint32_t& v) noexcept {
  set(kMacCsrCmd, kCsrBusy | kCsrRead | index);
  for (int k = 0; k < kSpin; ++k) {
    if ((reg(kMacCsrCmd) & kCsrBusy) == 0) {
      v = reg(kMacCsrData);
      return true;
    }
  }
  return false;
}
bool Lan9118Driver::phy_write(std::uint32_t index, std::uint16_t v) noexcept {
  if (!mac_write(kMiiData, v)) return false;
  if (!mac_write(kMiiAcc, (kPhyAddr << 11) | (index << 6) | kMiiWrite | kMiiBusy)) return false;
  for (int k = 0; k < kSpin; ++k) {
    std::uint32_t a = 0;
    if (!mac_read(kMiiAcc, a)) return false;
    if ((a & kMiiBusy) == 0) return true;
  }
  return false;
}

std::uint32_t Lan9118Driver::id_rev() const noexcept { return reg(kIdRev); }

hal::HalStatus Lan9118Driver::start(const Mac& mac, bool phy_loopback, bool promiscuous) noexcept {
  if (started_) return hal::HalStatus::AlreadyStarted;
  if (reg(kByteTest) != 0x87654321u) return hal::HalStatus::IoError;
  set(kHwCfg, kHwCfgSrst);
  bool reset = false;
  for (int k = 0; k < kSpin && !reset; ++k) reset = (reg(kHwCfg) & kHwCfgSrst) == 0 && (reg(kPmtCtrl) & kPmtReady) != 0;
  if (!reset) return hal::HalStatus::IoError;
  mac_ = mac;
  const std::uint32_t lo = static_cast<std::uint32_t>(mac[0]) | (static_cast<std::uint32_t>(mac[1]) << 8) |
                           (static_cast<std::uint32_t>(mac[2]) << 16) | (static_cast<std::uint32_t>(mac[3]) << 24);
  const std::uint32_t hi = static_cast<std::uint32_t>(mac[4]) | (static_cast<std::uint32_t>(mac[5]) << 8);
  if (!mac_write(kAddrL, lo) || !mac_write(kAddrH, hi)) return hal::HalStatus::IoError;
  if (!phy_write(0, static_cast<std::uint16_t>(kPhyFullDuplex | (phy_loopback ? kPhyLoopback : 0u))))
    return hal::HalStatus::IoError;
  if (!mac_write(kMacCr, kMacCrTxEn | kMacCrRxEn | kMacCrFdpx | (promiscuous ? kMacCrPrms : 0u))) return hal::HalStatus::IoError;
  set(kTxCfg, kTxOn);
  rx_head_.store(0, std::memory_order_relaxed);
  rx_tail_.store(0, std::memory_order_relaxed);
  set(kFifoInt, 0);  // interrupt as soon as one RX status is waiting
  set(kIntSts, 0xFFFFFFFFu);
  set(kIntEn, kIntRsfl);
  set(kIrqCfg, kIrqEn | kIrqPushPull | kIrqPolHigh);
  g_instance = this;
  started_ = true;
  cortex_m::nvic_set_priority(irq_, kIrqPriority);
  cortex_m::nvic_clear_pending(irq_);
  cortex_m::nvic_enable(irq_);
  return hal::HalStatus::Ok;
}

void Lan9118Driver::stop() noexcept {
  if (!started_) return;
  cortex_m::nvic_disable(irq_);
  set(kIntEn, 0);
  set(kIrqCfg, 0);
  static_cast<void>(mac_write(kMacCr, 0));
  set(kTxCfg, 0);
  started_ = false;
  g_instance = nullptr;
}

void Lan9118Driver::collect_tx_status() noexcept {
  while (((reg(kTxFifoInf) >> 16) & 0xFFu) != 0) {
    if ((reg(kTxStatus) & kRxErr) != 0) ++tx_errors_;  // bit 15: error summary in both FIFOs
  }
}

hal::HalStatus Lan9118Driver::send(const std::uint8_t* frame, std::size_t n) noexcept {
  if (!started_) return hal::HalStatus::NotStarted;
  if (frame == nullptr || n < 14 || n > kMaxFrame) return hal::HalStatus::BadArgument;
  collect_tx_status();
  const std::uint32_t words = static_cast<std::uint32_t>((n + 3) / 4);
  if ((reg(kTxFifoInf) & 0xFFFFu) < 4 * words + 8) {
    ++tx_full_;
    return hal::HalStatus::WouldBlock;
  }
  const auto len = static_cast<std::uint32_t>(n);
  set(kTxData, kTxFirst | kTxLast | len);
  set(kTxData, ((++tx_tag_ & 0xFFFFu) << 16) | len);
  for (std::size_t at = 0; at < n; at += 4) {
    std::uint32_t v = 0;
    if (at + 4 <= n) std::memcpy(&v, frame + at, 4);  // one (unaligned) load
    else
      for (std::size_t k = at; k < n; ++k) v |= static_cast<std::uint32_t>(frame[k]) << (8 * (k - at));
    set(kTxData, v);
  }
  ++tx_frames_;
  return hal::HalStatus::Ok;
}

void Lan9118Driver::drain_rx() noexcept {
  while (((reg(kRxFifoInf) >> 16) & 0xFFu) != 0) {
    const std::uint32_t status = reg(kRxStatus);
    const std::uint32_t len = (status >> 16) & 0x3FFFu;  // includes the 4-byte FCS
    const std::uint32_t words = (len + 3) / 4;
    const std::uint32_t tail = rx_tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = rx_head_.load(std::memory_order_acquire);
    const bool bad = (status & kRxErr) != 0 || len < 4 || len - 4 > kMaxFrame;
    const bool oversize = !bad && len - 4 > rx_frame_bytes_;
    const bool full = tail - head >= rx_slots_;
    if (bad || oversize || full) {
      for (std::uint32_t w = 0; w < words; ++w) static_cast<void>(reg(kRxData));
      bump(bad ? rx_errors_ : oversize ? rx_oversize_ : rx_dropped_);
      continue;
    }
    std::uint8_t* const data = rx_data_ + (tail % rx_slots_) * rx_frame_bytes_;
    const std::size_t n = len - 4;
    for (std::size_t at = 0; at < 4 * std::size_t{words}; at += 4) {
      const std::uint32_t v = reg(kRxData);
      if (at + 4 <= n) std::memcpy(data + at, &v, 4);  // one (unaligned) store
      else
        for (std::size_t k = at; k < n; ++k) data[k] = static_cast<std::uint8_t>(v >> (8 * (k - at)));  // the FCS's bytes dropped
    }
    rx_len_[tail % rx_slots_] = n;
    rx_tail_.store(tail + 1, std::memory_order_release);
    bump(rx_frames_);
  }
}

void Lan9118Driver::on_interrupt() noexcept {
  bump(rx_irqs_);
  drain_rx();
  set(kIntSts, kIntRsfl);
}

hal::HalStatus Lan9118Driver::receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out) noexcept {
  n_out = 0;
  if (!started_) return hal::HalStatus::NotStarted;
  const std::uint32_t head = rx_head_.load(std::memory_order_relaxed);
  if (rx_tail_.load(std::memory_order_acquire) == head) return hal::HalStatus::WouldBlock;
  const std::uint8_t* const data = rx_data_ + (head % rx_slots_) * rx_frame_bytes_;
  const std::size_t n = rx_len_[head % rx_slots_];
  hal::HalStatus r = hal::HalStatus::Ok;
  if (n > cap || buf == nullptr) {
    r = hal::HalStatus::Overflow;
  } else {
    for (std::size_t k = 0; k < n; ++k) buf[k] = data[k];
    n_out = n;
  }
  rx_head_.store(head + 1, std::memory_order_release);
  return r;
}

Lan9118Counters Lan9118Driver::counters() const noexcept {
  Lan9118Counters c;
  c.tx_frames = tx_frames_;
  c.tx_errors = tx_errors_;
  c.tx_full = tx_full_;
  c.rx_frames = rx_frames_.load(std::memory_order_relaxed);
  c.rx_errors = rx_errors_.load(std::memory_order_relaxed);
  c.rx_dropped = rx_dropped_.load(std::memory_order_relaxed);
  c.rx_irqs = rx_irqs_.load(std::memory_order_relaxed);
  c.rx_oversize = rx_oversize_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace lieact::board

extern "C" void lieact_mps2_eth_irq() {
  if (lieact::board::g_instance != nullptr) lieact::board::g_instance->on_interrupt();
  else lieact_unexpected_irq();
}
