// CMSDK APB UART driver (see include/lieact/board/cmsdk_uart.hpp) and the interrupt entries
// the mps2 vector tables point at. This object is pulled into an image only when the image
// uses CmsdkUart; otherwise the weak entries of the board reject the interrupts.
#include <lieact/board/cmsdk_uart.hpp>
#include <lieact/board/cortex_m.hpp>

extern "C" void lieact_unexpected_irq();

namespace lieact::board {
namespace {

using cortex_m::reg32;

constexpr std::uintptr_t kData = 0x00;
constexpr std::uintptr_t kState = 0x04;
constexpr std::uintptr_t kCtrl = 0x08;
constexpr std::uintptr_t kIntStatus = 0x0C;  // INTCLEAR on write
constexpr std::uintptr_t kBaudDiv = 0x10;

constexpr std::uint32_t kStateTxFull = 1u << 0;
constexpr std::uint32_t kStateRxFull = 1u << 1;
constexpr std::uint32_t kStateTxOverrun = 1u << 2;
constexpr std::uint32_t kStateRxOverrun = 1u << 3;
constexpr std::uint32_t kCtrlTxEn = 1u << 0;
constexpr std::uint32_t kCtrlRxEn = 1u << 1;
constexpr std::uint32_t kCtrlTxIntEn = 1u << 2;
constexpr std::uint32_t kCtrlRxIntEn = 1u << 3;
constexpr std::uint32_t kIntTx = 1u << 0;
constexpr std::uint32_t kIntRx = 1u << 1;
constexpr std::uint32_t kIntAll = 0xFu;
constexpr std::uint32_t kMinBaudDiv = 16u;

std::atomic<CmsdkUartCore*> g_slots[kCmsdkUartSlots] = {};

void bump(std::atomic<std::uint32_t>& c) noexcept {
  c.store(c.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
}

}  // namespace

hal::HalStatus CmsdkUartCore::start(std::uint32_t baud) noexcept {
  if (started_.load(std::memory_order_relaxed)) return hal::HalStatus::AlreadyStarted;
  if (baud == 0 || cfg_.index >= kCmsdkUartSlots || cfg_.pclk_hz / baud < kMinBaudDiv)
    return hal::HalStatus::BadArgument;
  CmsdkUartCore* expected = nullptr;
  if (!g_slots[cfg_.index].compare_exchange_strong(expected, this)) return hal::HalStatus::IoError;

  const std::uintptr_t b = cfg_.base;
  reg32(b + kCtrl) = 0u;
  reg32(b + kBaudDiv) = cfg_.pclk_hz / baud;
  reg32(b + kState) = kStateTxOverrun | kStateRxOverrun;
  reg32(b + kIntStatus) = kIntAll;
  rx_.clear();
  tx_.clear();
  rx_held_.store(false, std::memory_order_relaxed);
  gap_ack_.store(gap_seq_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  started_.store(true, std::memory_order_release);

  for (unsigned irq : {cfg_.rx_irq, cfg_.tx_irq}) {
    cortex_m::nvic_set_priority(irq, kIrqPriority);
    cortex_m::nvic_clear_pending(irq);
    cortex_m::nvic_enable(irq);
  }
  reg32(b + kCtrl) = kCtrlTxEn | kCtrlRxEn | kCtrlTxIntEn | kCtrlRxIntEn;
  return hal::HalStatus::Ok;
}

void CmsdkUartCore::stop() noexcept {
  if (!started_.load(std::memory_order_relaxed)) return;
  cortex_m::nvic_disable(cfg_.rx_irq);
  cortex_m::nvic_disable(cfg_.tx_irq);
  reg32(cfg_.base + kCtrl) = 0u;
  reg32(cfg_.base + kIntStatus) = kIntAll;
  cortex_m::nvic_clear_pending(cfg_.rx_irq);
  cortex_m::nvic_clear_pending(cfg_.tx_irq);
  started_.store(false, std::memory_order_release);
  g_slots[cfg_.index].store(nullptr, std::memory_order_release);
}

hal::HalStatus CmsdkUartCore::write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept {
  written = 0;
  if (!started_.load(std::memory_order_acquire)) return hal::HalStatus::NotStarted;
  while (written < n && tx_.push(data[written])) ++written;
  {
    cortex_m::InterruptLock lock;
    drain_tx();
  }
  return written == n ? hal::HalStatus::Ok : hal::HalStatus::WouldBlock;
}

hal::HalStatus CmsdkUartCore::read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept {
  got = 0;
  if (!started_.load(std::memory_order_acquire)) return hal::HalStatus::NotStarted;
  // Head first, then the gap: a gap opened after this head lies beyond every byte copied now.
  std::uint32_t limit = rx_.head_acquire();
  const std::uint32_t seq = gap_seq_.load(std::memory_order_acquire);
  bool report_gap = false;
  if (seq != gap_ack_.load(std::memory_order_relaxed)) {
    const std::uint32_t pos = gap_pos_.load(std::memory_order_relaxed);
    if (pos == rx_.tail_acquire()) {
      report_gap = true;  // everything before the gap was delivered: report it now
      gap_ack_.store(seq, std::memory_order_release);
    } else {
      limit = pos;  // deliver up to the gap first
    }
  }
  const std::uint32_t max = cap > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(cap);
  got = rx_.pop_until(buf, max, limit);
  // Room again for a byte the ISR left in DATA: raise the RX interrupt, which moves it (the
  // ISR outranks this code, so it either left the byte before this check or found room).
  if (got > 0 && rx_held_.load(std::memory_order_acquire)) {
    rx_held_.store(false, std::memory_order_relaxed);
    cortex_m::nvic_set_pending(cfg_.rx_irq);
  }
  if (report_gap) return hal::HalStatus::Overflow;
  return got > 0 ? hal::HalStatus::Ok : hal::HalStatus::WouldBlock;
}

hal::SerialCounters CmsdkUartCore::counters() const noexcept {
  hal::SerialCounters c;
  c.rx_bytes = rx_bytes_.load(std::memory_order_relaxed);
  c.tx_bytes = tx_bytes_.load(std::memory_order_relaxed);
  c.rx_overflow = rx_overflow_.load(std::memory_order_relaxed) + hw_overruns_.load(std::memory_order_relaxed);
  return c;
}

CmsdkUartDiagnostics CmsdkUartCore::diagnostics() const noexcept {
  return {hw_overruns_.load(std::memory_order_relaxed), rx_irqs_.load(std::memory_order_relaxed),
          tx_irqs_.load(std::memory_order_relaxed), rx_holds_.load(std::memory_order_relaxed)};
}

void CmsdkUartCore::on_rx_interrupt() noexcept {
  const std::uintptr_t b = cfg_.base;
  bump(rx_irqs_);
  // Clear first: a byte arriving after the last RXFULL check latches the interrupt again.
  reg32(b + kIntStatus) = kIntRx;
  const bool hold = rx_full_.load(std::memory_order_relaxed) == RxFull::Hold;
  while ((reg32(b + kState) & kStateRxFull) != 0u) {
    if (hold && rx_.free_space() == 0u) {  // leave the byte in DATA until read() makes room
      bump(rx_holds_);
      rx_held_.store(true, std::memory_order_release);
      break;
    }
    const auto byte = static_cast<std::uint8_t>(reg32(b + kData) & 0xFFu);
    const std::uint32_t head = rx_.head_acquire();
    if (rx_.push(byte)) {
      bump(rx_bytes_);
      continue;
    }
    bump(rx_overflow_);
    const std::uint32_t seq = gap_seq_.load(std::memory_order_relaxed);
    if (seq == gap_ack_.load(std::memory_order_acquire)) {
      gap_pos_.store(head, std::memory_order_relaxed);
      gap_seq_.store(seq + 1u, std::memory_order_release);
    }
  }
  if ((reg32(b + kState) & kStateRxOverrun) != 0u) {
    reg32(b + kState) = kStateRxOverrun;
    bump(hw_overruns_);
    const std::uint32_t seq = gap_seq_.load(std::memory_order_relaxed);
    if (seq == gap_ack_.load(std::memory_order_acquire)) {
      gap_pos_.store(rx_.head_acquire(), std::memory_order_relaxed);
      gap_seq_.store(seq + 1u, std::memory_order_release);
    }
  }
}

void CmsdkUartCore::on_tx_interrupt() noexcept {
  bump(tx_irqs_);
  reg32(cfg_.base + kIntStatus) = kIntTx;
  drain_tx();
}

void CmsdkUartCore::drain_tx() noexcept {
  const std::uintptr_t b = cfg_.base;
  std::uint8_t byte = 0;
  while ((reg32(b + kState) & kStateTxFull) == 0u && tx_.pop(byte)) {
    reg32(b + kData) = byte;
    bump(tx_bytes_);
  }
}

}  // namespace lieact::board

namespace {
template <unsigned I, bool Rx>
void dispatch() noexcept {
  lieact::board::CmsdkUartCore* u = lieact::board::g_slots[I].load(std::memory_order_acquire);
  if (u == nullptr) {
    lieact_unexpected_irq();
    return;
  }
  if (Rx) u->on_rx_interrupt();
  else u->on_tx_interrupt();
}
}  // namespace

extern "C" void lieact_mps2_uart0_rx_irq() { dispatch<0, true>(); }
extern "C" void lieact_mps2_uart0_tx_irq() { dispatch<0, false>(); }
extern "C" void lieact_mps2_uart1_rx_irq() { dispatch<1, true>(); }
extern "C" void lieact_mps2_uart1_tx_irq() { dispatch<1, false>(); }
extern "C" void lieact_mps2_uart2_rx_irq() { dispatch<2, true>(); }
extern "C" void lieact_mps2_uart2_tx_irq() { dispatch<2, false>(); }
