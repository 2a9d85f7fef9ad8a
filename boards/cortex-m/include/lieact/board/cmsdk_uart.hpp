#pragma once
/// Driver of the ARM CMSDK APB UART (Cortex-M System Design Kit TRM, ARM DDI0479; QEMU model
/// hw/char/cmsdk-apb-uart.c) as a lieact::hal::SerialPort. 8N1, no flow control, a one-byte
/// holding register per direction.
///
/// Registers (offsets from the base, 32-bit):
///   0x00 DATA      read: received byte (clears STATE.RXFULL); write: byte to send
///   0x04 STATE     bit 0 TXFULL, 1 RXFULL (read only); 2 TXOVERRUN, 3 RXOVERRUN (write 1 to clear)
///   0x08 CTRL      bit 0 TX_EN, 1 RX_EN, 2 TX_INTEN, 3 RX_INTEN, 4 TXO_INTEN, 5 RXO_INTEN
///   0x0C INTSTATUS bit 0 TX, 1 RX, 2 TXO, 3 RXO; write 1 to clear (INTCLEAR)
///   0x10 BAUDDIV   pclk / baud, at least 16
/// The RX interrupt is latched when a byte arrives; the TX interrupt when TXFULL goes from set
/// to clear. Both stay asserted until cleared through INTCLEAR.
///
/// Design
/// - Receive: the RX interrupt drains the holding register into a ring buffer (single
///   producer: the ISR; single consumer: read() in the task). What a byte that finds the ring
///   full meets is the RxFull policy (set_rx_full):
///   - Hold (the default): the byte stays in the holding register, the interrupt returns
///     (counted: rx_holds), and the next read() that makes room raises the RX interrupt again
///     through the NVIC, which moves the held byte and what follows. The line waits on the
///     receiver: QEMU's model takes its next byte only once DATA was read, so an emulated board
///     loses nothing to a burst its task has not read yet (a flood from the host, a starved
///     emulator delivering a backlog at once). On silicon the sender does not wait: the next
///     byte overruns the holding register (STATE.RXOVERRUN), which is counted as a gap below,
///     so the loss is the same as with Drop, never silent.
///   - Drop: the byte is read and dropped (counted: rx_overflow).
///   A lost byte marks a gap: read() returns the bytes before the gap with Ok and then reports
///   Overflow once, so the caller knows exactly where the stream broke (losses before the task
///   reaches that gap are merged into it). A hardware overrun (STATE.RXOVERRUN, a byte lost in
///   the holding register) is counted the same way.
/// - Transmit: write() appends to a ring buffer (producer: the task) and starts the drain;
///   the drain moves bytes into DATA while TXFULL is clear. It runs in the TX interrupt and in
///   write() under an interrupt lock, so there is one consumer at a time. Never blocks.
/// - No heap: buffers are arrays inside CmsdkUart<RxCap, TxCap> (powers of two).
/// - Interrupts: the board's vector table routes UARTn RX/TX to this driver (mps2 boards);
///   start() registers the instance for its UART index and enables both lines in the NVIC at
///   kIrqPriority, stop() disables them and unregisters. One instance per UART index.
///
/// Contexts: start/stop/write/read/counters from the control task (thread mode) only, as in
/// the SerialPort contract; on_rx_interrupt/on_tx_interrupt from the UART's ISRs only.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include <lieact/hal/serial_port.hpp>

namespace lieact::board {

struct CmsdkUartConfig {
  std::uintptr_t base = 0;  ///< register block (mps2::kUart[i].base)
  unsigned rx_irq = 0;      ///< device IRQ numbers (mps2::kUart[i])
  unsigned tx_irq = 0;
  unsigned index = 0;  ///< UART number the vector table dispatches for (0..kCmsdkUartSlots-1)
  std::uint32_t pclk_hz = 0;  ///< APB clock (mps2::kSysClkHz)
};

inline constexpr unsigned kCmsdkUartSlots = 3;

/// Counters beyond the SerialPort ones.
struct CmsdkUartDiagnostics {
  std::uint32_t hw_overruns = 0;  ///< bytes lost in the holding register (STATE.RXOVERRUN)
  std::uint32_t rx_irqs = 0;
  std::uint32_t tx_irqs = 0;
  std::uint32_t rx_holds = 0;  ///< RX interrupts that left a byte in DATA, the ring full (RxFull::Hold)
};

/// What the receive interrupt does with a byte when the ring is full (see the design above).
enum class RxFull : std::uint8_t { Hold, Drop };

namespace detail {

/// Single-producer single-consumer byte ring on caller storage; capacity a power of two.
/// Free-running 32-bit indices (the size is head - tail modulo 2^32).
class ByteRing {
 public:
  ByteRing(std::uint8_t* storage, std::uint32_t capacity) noexcept : buf_(storage), cap_(capacity) {}
  std::uint32_t capacity() const noexcept { return cap_; }
  std::uint32_t head_acquire() const noexcept { return head_.load(std::memory_order_acquire); }
  std::uint32_t tail_acquire() const noexcept { return tail_.load(std::memory_order_acquire); }
  /// Producer.
  bool push(std::uint8_t b) noexcept {
    const std::uint32_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == cap_) return false;
    buf_[h & (cap_ - 1u)] = b;
    head_.store(h + 1u, std::memory_order_release);
    return true;
  }
  std::uint32_t free_space() const noexcept {
    return cap_ - (head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_acquire));
  }
  /// Consumer.
  bool pop(std::uint8_t& b) noexcept {
    const std::uint32_t t = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == t) return false;
    b = buf_[t & (cap_ - 1u)];
    tail_.store(t + 1u, std::memory_order_release);
    return true;
  }
  /// Consumer: copies the bytes [tail, limit) (limit <= head) and advances tail.
  std::uint32_t pop_until(std::uint8_t* out, std::uint32_t max, std::uint32_t limit) noexcept {
    std::uint32_t t = tail_.load(std::memory_order_relaxed);
    std::uint32_t n = 0;
    while (n < max && t != limit) out[n++] = buf_[t++ & (cap_ - 1u)];
    tail_.store(t, std::memory_order_release);
    return n;
  }
  /// Only while neither side runs (stopped device).
  void clear() noexcept {
    head_.store(0, std::memory_order_relaxed);
    tail_.store(0, std::memory_order_relaxed);
  }

 private:
  std::uint8_t* buf_;
  std::uint32_t cap_;
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
};

}  // namespace detail

/// The driver proper, on caller-owned ring storage (use CmsdkUart<RxCap, TxCap>).
class CmsdkUartCore {
 public:
  static constexpr std::uint8_t kIrqPriority = 0x80;  ///< below SysTick (0): see SysTickClock

  CmsdkUartCore(const CmsdkUartConfig& cfg, std::uint8_t* rx, std::uint32_t rx_cap, std::uint8_t* tx,
                std::uint32_t tx_cap) noexcept
      : cfg_(cfg), rx_(rx, rx_cap), tx_(tx, tx_cap) {}
  CmsdkUartCore(const CmsdkUartCore&) = delete;
  CmsdkUartCore& operator=(const CmsdkUartCore&) = delete;

  hal::HalStatus start(std::uint32_t baud) noexcept;
  void stop() noexcept;
  hal::RunState run_state() const noexcept {
    return started_.load(std::memory_order_acquire) ? hal::RunState::Started : hal::RunState::Stopped;
  }
  hal::HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept;
  hal::HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept;
  hal::SerialCounters counters() const noexcept;
  CmsdkUartDiagnostics diagnostics() const noexcept;
  /// Before start() or while running (takes effect at the next receive interrupt).
  void set_rx_full(RxFull policy) noexcept { rx_full_.store(policy, std::memory_order_relaxed); }
  /// Bytes queued for transmission and not yet handed to the UART.
  std::uint32_t tx_pending() const noexcept { return tx_.capacity() - tx_.free_space(); }

  void on_rx_interrupt() noexcept;
  void on_tx_interrupt() noexcept;

 private:
  void drain_tx() noexcept;  ///< single consumer of tx_: ISR, or the task under InterruptLock

  CmsdkUartConfig cfg_;
  detail::ByteRing rx_;
  detail::ByteRing tx_;
  std::atomic<bool> started_{false};
  std::atomic<RxFull> rx_full_{RxFull::Hold};
  std::atomic<bool> rx_held_{false};  ///< ISR sets (a byte left in DATA), read() clears and re-raises
  std::atomic<std::uint32_t> rx_holds_{0};  ///< ISR
  // Written by the RX ISR only.
  std::atomic<std::uint32_t> rx_bytes_{0};
  std::atomic<std::uint32_t> rx_overflow_{0};
  std::atomic<std::uint32_t> hw_overruns_{0};
  std::atomic<std::uint32_t> rx_irqs_{0};
  std::atomic<std::uint32_t> gap_seq_{0};  ///< ISR: +1 when a gap opens while none is pending
  std::atomic<std::uint32_t> gap_pos_{0};  ///< ring index of the gap (valid while pending)
  // Written by the task only.
  std::atomic<std::uint32_t> gap_ack_{0};  ///< task: gap_seq_ value it has reported
  // Written by the TX consumer (ISR or locked task).
  std::atomic<std::uint32_t> tx_bytes_{0};
  std::atomic<std::uint32_t> tx_irqs_{0};
};

/// A CMSDK UART with its ring buffers: RxCap and TxCap bytes (powers of two, >= 2).
template <std::size_t RxCap, std::size_t TxCap>
class CmsdkUart final : public hal::SerialPort {
  static_assert(RxCap >= 2 && (RxCap & (RxCap - 1)) == 0, "RxCap: a power of two");
  static_assert(TxCap >= 2 && (TxCap & (TxCap - 1)) == 0, "TxCap: a power of two");
  static_assert(RxCap <= (1u << 30) && TxCap <= (1u << 30), "32-bit ring indices");

 public:
  explicit CmsdkUart(const CmsdkUartConfig& cfg) noexcept
      : core_(cfg, rx_buf_.data(), static_cast<std::uint32_t>(RxCap), tx_buf_.data(),
              static_cast<std::uint32_t>(TxCap)) {}

  hal::HalStatus start(std::uint32_t baud) noexcept override { return core_.start(baud); }
  void stop() noexcept override { core_.stop(); }
  hal::RunState run_state() const noexcept override { return core_.run_state(); }
  hal::HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept override {
    return core_.write(data, n, written);
  }
  hal::HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override {
    return core_.read(buf, cap, got);
  }
  hal::SerialCounters counters() const noexcept override { return core_.counters(); }
  CmsdkUartDiagnostics diagnostics() const noexcept { return core_.diagnostics(); }
  void set_rx_full(RxFull policy) noexcept { core_.set_rx_full(policy); }
  std::uint32_t tx_pending() const noexcept { return core_.tx_pending(); }
  static constexpr std::size_t rx_capacity() noexcept { return RxCap; }
  static constexpr std::size_t tx_capacity() noexcept { return TxCap; }

 private:
  std::array<std::uint8_t, RxCap> rx_buf_{};
  std::array<std::uint8_t, TxCap> tx_buf_{};
  CmsdkUartCore core_;
};

}  // namespace lieact::board
