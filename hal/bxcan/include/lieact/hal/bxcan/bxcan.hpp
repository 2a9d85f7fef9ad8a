#pragma once
// BxCan: the CanBus HAL on the STM32F4 bxCAN controller (RM0090 chapter 32), interrupt
// driven: three transmit mailboxes fed from a software queue in request order (TXFP = 1),
// receive FIFOs 0 and 1 drained by their interrupts into a software queue, status change /
// error interrupt for error-passive and bus-off. Header-only, allocation-free, exception-free.
//
// `Regs` is the register access: `std::uint32_t read(std::uint32_t offset)`,
// `void write(std::uint32_t offset, std::uint32_t value)`, `void lock()` / `void unlock()`
// (mask the controller's interrupts around task-side queue access). On the board it is MMIO at
// CAN1 0x40006400 (boards/netduinoplus2/bxcan_mmio.hpp); on the host it is the register model
// tests/unit/hal/bxcan_model.hpp, written from the RM0090 register description.
//
// Contract additions to CanBus:
// - start(bitrate): bitrates whose bit time divides the APB1 clock into 8..25 time quanta
//   with a prescaler of 1..1024 (sample point near 87.5 %); others BadArgument. IoError when
//   the controller does not acknowledge initialization / normal mode within kModeWaits reads.
// - Bus-off: automatic bus-off management is off (ABOM = 0): BusOff holds until stop() +
//   start() (or recover()), which request initialization and leave it; the controller then
//   rejoins after 128 x 11 recessive bits.
// - Interrupt entry points: on_tx_interrupt() (CAN1_TX), on_rx_interrupt(0/1) (CAN1_RX0/1),
//   on_status_interrupt() (CAN1_SCE). They never block.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/clock.hpp>

namespace lieact::hal::bxcan {

// Register offsets and bits (RM0090 32.9).
inline constexpr std::uint32_t kMcr = 0x000, kMsr = 0x004, kTsr = 0x008, kRf0r = 0x00C, kRf1r = 0x010,
                               kIer = 0x014, kEsr = 0x018, kBtr = 0x01C;
constexpr std::uint32_t tir(std::uint32_t n) noexcept { return 0x180 + 0x10 * n; }
constexpr std::uint32_t tdtr(std::uint32_t n) noexcept { return 0x184 + 0x10 * n; }
constexpr std::uint32_t tdlr(std::uint32_t n) noexcept { return 0x188 + 0x10 * n; }
constexpr std::uint32_t tdhr(std::uint32_t n) noexcept { return 0x18C + 0x10 * n; }
constexpr std::uint32_t rir(std::uint32_t f) noexcept { return 0x1B0 + 0x10 * f; }
constexpr std::uint32_t rdtr(std::uint32_t f) noexcept { return 0x1B4 + 0x10 * f; }
constexpr std::uint32_t rdlr(std::uint32_t f) noexcept { return 0x1B8 + 0x10 * f; }
constexpr std::uint32_t rdhr(std::uint32_t f) noexcept { return 0x1BC + 0x10 * f; }
inline constexpr std::uint32_t kFmr = 0x200, kFm1r = 0x204, kFs1r = 0x20C, kFfa1r = 0x214, kFa1r = 0x21C;
constexpr std::uint32_t fr1(std::uint32_t bank) noexcept { return 0x240 + 8 * bank; }
constexpr std::uint32_t fr2(std::uint32_t bank) noexcept { return 0x244 + 8 * bank; }

namespace mcr {
inline constexpr std::uint32_t kInrq = 1u << 0, kSleep = 1u << 1, kTxfp = 1u << 2, kRflm = 1u << 3, kNart = 1u << 4,
                               kAwum = 1u << 5, kAbom = 1u << 6, kTtcm = 1u << 7, kReset = 1u << 15, kDbf = 1u << 16;
}
namespace msr {
inline constexpr std::uint32_t kInak = 1u << 0, kSlak = 1u << 1, kErri = 1u << 2, kWkui = 1u << 3, kSlaki = 1u << 4;
}
namespace tsr {
constexpr std::uint32_t rqcp(std::uint32_t n) noexcept { return 1u << (8 * n); }
constexpr std::uint32_t txok(std::uint32_t n) noexcept { return 2u << (8 * n); }
constexpr std::uint32_t alst(std::uint32_t n) noexcept { return 4u << (8 * n); }
constexpr std::uint32_t terr(std::uint32_t n) noexcept { return 8u << (8 * n); }
constexpr std::uint32_t abrq(std::uint32_t n) noexcept { return 0x80u << (8 * n); }
constexpr std::uint32_t tme(std::uint32_t n) noexcept { return 1u << (26 + n); }
inline constexpr std::uint32_t kCodeShift = 24;
}
namespace rfr {
inline constexpr std::uint32_t kFmpMask = 3u, kFull = 1u << 3, kFovr = 1u << 4, kRfom = 1u << 5;
}
namespace ier {
inline constexpr std::uint32_t kTmeie = 1u << 0, kFmpie0 = 1u << 1, kFfie0 = 1u << 2, kFovie0 = 1u << 3,
                               kFmpie1 = 1u << 4, kFfie1 = 1u << 5, kFovie1 = 1u << 6, kEwgie = 1u << 8,
                               kEpvie = 1u << 9, kBofie = 1u << 10, kLecie = 1u << 11, kErrie = 1u << 15;
}
namespace esr {
inline constexpr std::uint32_t kEwgf = 1u << 0, kEpvf = 1u << 1, kBoff = 1u << 2;
}
namespace id {  // TIxR / RIxR
inline constexpr std::uint32_t kTxrq = 1u << 0, kRtr = 1u << 1, kIde = 1u << 2;
inline constexpr std::uint32_t kStdShift = 21, kExtShift = 3;
}

/// Bit timing for `bitrate` from `pclk` (Hz): prescaler 1..1024, 8..25 quanta, the sample
/// point closest to 87.5 % (ties: more quanta); 0 when no prescaler divides exactly.
constexpr std::uint32_t bit_timing(std::uint32_t pclk, std::uint32_t bitrate) noexcept {
  if (bitrate == 0 || pclk == 0) return 0;
  std::uint32_t best = 0;
  std::uint64_t best_err_num = 0, best_err_den = 1;
  for (std::uint32_t tq = 8; tq <= 25; ++tq) {
    const std::uint64_t per_bit = static_cast<std::uint64_t>(bitrate) * tq;
    if (pclk % per_bit != 0) continue;
    const std::uint64_t brp = pclk / per_bit;
    if (brp < 1 || brp > 1024) continue;
    std::uint32_t ts1 = (tq * 7 + 4) / 8 - 1;  // quanta from after sync to the sample point
    if (ts1 > 16) ts1 = 16;
    const std::uint32_t ts2 = tq - 1 - ts1;
    if (ts2 < 1 || ts2 > 8) continue;
    const std::int64_t diff = 8 * static_cast<std::int64_t>(1 + ts1) - 7 * static_cast<std::int64_t>(tq);
    const std::uint64_t err_num = static_cast<std::uint64_t>(diff < 0 ? -diff : diff);
    if (best != 0 && err_num * best_err_den > best_err_num * tq) continue;  // |err| = err_num / (8 tq)
    best_err_num = err_num;
    best_err_den = tq;
    const std::uint32_t sjw = ts2 < 4 ? ts2 : 4;
    best = static_cast<std::uint32_t>(brp - 1) | ((ts1 - 1) << 16) | ((ts2 - 1) << 20) | ((sjw - 1) << 24);
  }
  return best;
}

template <typename Regs, std::size_t RxDepth = 32, std::size_t TxDepth = 16>
class BxCan final : public CanBus {
 public:
  static constexpr int kModeWaits = 100'000;  ///< MSR reads while waiting for INAK to follow INRQ
  static constexpr std::uint32_t kFilterBanks = 14;  ///< CAN1's share (FMR.CAN2SB reset value)

  BxCan(Regs& regs, const Clock& clock, std::uint32_t pclk_hz) noexcept : r_(regs), clock_(clock), pclk_(pclk_hz) {}

  /// Receive filter (32-bit mask mode, one bank each, alternating FIFO 0 / 1) for frames with
  /// (id & mask) == (want & mask); set before start(). None: accept everything.
  HalStatus add_filter(std::uint32_t want, std::uint32_t mask, bool extended) noexcept {
    if (state_ != BusState::Stopped) return HalStatus::AlreadyStarted;
    if (filters_ == kFilterBanks) return HalStatus::BadArgument;
    filter_[filters_++] = Filter{encode_id(want, extended, false), encode_id(mask, extended, false) | id::kIde};
    return HalStatus::Ok;
  }

  HalStatus start(std::uint32_t bitrate) noexcept override {
    if (state_ != BusState::Stopped) return HalStatus::AlreadyStarted;
    const std::uint32_t btr = bit_timing(pclk_, bitrate);
    if (btr == 0) return HalStatus::BadArgument;
    if (!enter_init()) return HalStatus::IoError;
    // Chronological transmit order, receive FIFOs locked on overrun (the newest frame is
    // dropped, FOVR counts it), automatic retransmission, no automatic bus-off recovery.
    r_.write(kMcr, mcr::kInrq | mcr::kTxfp | mcr::kRflm);
    r_.write(kBtr, btr);
    configure_filters();
    r_.write(kIer, ier::kTmeie | ier::kFmpie0 | ier::kFmpie1 | ier::kFovie0 | ier::kFovie1 | ier::kEpvie |
                       ier::kBofie | ier::kErrie);
    r_.lock();
    rx_head_ = rx_size_ = tx_head_ = tx_size_ = 0;
    overflow_pending_ = false;
    r_.unlock();
    if (!leave_init()) {
      r_.write(kIer, 0);
      return HalStatus::IoError;
    }
    state_ = BusState::Active;
    return HalStatus::Ok;
  }

  void stop() noexcept override {
    if (state_ == BusState::Stopped) return;
    r_.write(kIer, 0);
    r_.write(kTsr, tsr::abrq(0) | tsr::abrq(1) | tsr::abrq(2));
    (void)enter_init();
    r_.lock();
    rx_head_ = rx_size_ = tx_head_ = tx_size_ = 0;
    overflow_pending_ = false;
    state_ = BusState::Stopped;
    r_.unlock();
  }

  /// Leaves bus-off (or error-passive bookkeeping) through an initialization request.
  HalStatus recover() noexcept {
    if (state_ == BusState::Stopped) return HalStatus::NotStarted;
    if (!enter_init() || !leave_init()) return HalStatus::IoError;
    update_state();
    return HalStatus::Ok;
  }

  BusState state() const noexcept override { return state_; }

  HalStatus send(const CanFrame& f) noexcept override {
    if (state_ == BusState::Stopped) return HalStatus::NotStarted;
    if (!f.valid()) return HalStatus::BadArgument;
    if (state_ == BusState::BusOff) return HalStatus::LinkDown;
    r_.lock();
    HalStatus s = HalStatus::Ok;
    if (tx_size_ == 0 && load_mailbox(f)) {
      // went straight into a mailbox
    } else if (tx_size_ == TxDepth) {
      ++counters_.tx_refused;
      s = HalStatus::WouldBlock;
    } else {
      tx_[(tx_head_ + tx_size_) % TxDepth] = f;
      ++tx_size_;
    }
    r_.unlock();
    return s;
  }

  HalStatus poll(CanFrame& out) noexcept override {
    if (state_ == BusState::Stopped) return HalStatus::NotStarted;
    r_.lock();
    HalStatus s = HalStatus::WouldBlock;
    if (overflow_pending_) {
      overflow_pending_ = false;
      s = HalStatus::Overflow;
    } else if (rx_size_ > 0) {
      out = rx_[rx_head_];
      rx_head_ = (rx_head_ + 1) % RxDepth;
      --rx_size_;
      s = HalStatus::Ok;
    }
    r_.unlock();
    return s;
  }

  CanCounters counters() const noexcept override { return counters_; }

  // ---- interrupt handlers ----

  /// CAN1_TX: completed mailboxes are acknowledged (RQCP), queued frames fill them.
  void on_tx_interrupt() noexcept {
    const std::uint32_t t = r_.read(kTsr);
    std::uint32_t ack = 0;
    for (std::uint32_t n = 0; n < 3; ++n) {
      if ((t & tsr::rqcp(n)) == 0) continue;
      ack |= tsr::rqcp(n);
      if ((t & tsr::txok(n)) != 0) ++counters_.sent;
    }
    if (ack != 0) r_.write(kTsr, ack);
    while (tx_size_ > 0 && state_ != BusState::BusOff && load_mailbox(tx_[tx_head_])) {
      tx_head_ = (tx_head_ + 1) % TxDepth;
      --tx_size_;
    }
  }

  /// CAN1_RX0 / CAN1_RX1: every pending message of FIFO `fifo` into the receive queue.
  void on_rx_interrupt(std::uint32_t fifo) noexcept {
    const std::uint32_t rf = fifo == 0 ? kRf0r : kRf1r;
    for (int guard = 0; guard < 3; ++guard) {
      const std::uint32_t v = r_.read(rf);
      if ((v & rfr::kFovr) != 0) {  // the hardware dropped a frame: count it, clear the flag
        ++counters_.rx_overflow;
        overflow_pending_ = true;
        r_.write(rf, rfr::kFovr);
      }
      if ((v & rfr::kFmpMask) == 0) return;
      CanFrame f{};
      const std::uint32_t i = r_.read(rir(fifo));
      f.extended = (i & id::kIde) != 0;
      f.remote = (i & id::kRtr) != 0;
      f.id = f.extended ? i >> id::kExtShift : i >> id::kStdShift;
      f.dlc = static_cast<std::uint8_t>(r_.read(rdtr(fifo)) & 0xF);
      if (f.dlc > 8) f.dlc = 8;
      const std::uint32_t lo = r_.read(rdlr(fifo)), hi = r_.read(rdhr(fifo));
      for (std::size_t k = 0; k < 4; ++k) {
        f.data[k] = static_cast<std::uint8_t>(lo >> (8 * k));
        f.data[4 + k] = static_cast<std::uint8_t>(hi >> (8 * k));
      }
      if (f.remote) f.data = {};
      for (std::size_t k = f.dlc; k < 8; ++k) f.data[k] = 0;
      f.time = clock_.now();
      r_.write(rf, rfr::kRfom);  // release the output mailbox
      if (rx_size_ == RxDepth) {
        ++counters_.rx_overflow;
        overflow_pending_ = true;
        continue;
      }
      rx_[(rx_head_ + rx_size_) % RxDepth] = f;
      ++rx_size_;
      ++counters_.received;
    }
  }

  /// CAN1_SCE: error state changes (error-passive, bus-off).
  void on_status_interrupt() noexcept {
    r_.write(kMsr, msr::kErri);
    update_state();
  }

 private:
  struct Filter {
    std::uint32_t id, mask;
  };

  static constexpr std::uint32_t encode_id(std::uint32_t v, bool ext, bool rtr) noexcept {
    return (ext ? (v << id::kExtShift) | id::kIde : v << id::kStdShift) | (rtr ? id::kRtr : 0u);
  }

  bool wait_inak(bool set) noexcept {
    for (int k = 0; k < kModeWaits; ++k)
      if (((r_.read(kMsr) & msr::kInak) != 0) == set) return true;
    return false;
  }
  bool enter_init() noexcept {
    const std::uint32_t m = r_.read(kMcr);
    r_.write(kMcr, (m & ~mcr::kSleep) | mcr::kInrq);
    return wait_inak(true);
  }
  bool leave_init() noexcept {
    r_.write(kMcr, r_.read(kMcr) & ~mcr::kInrq);
    return wait_inak(false);
  }

  void configure_filters() noexcept {
    r_.write(kFmr, r_.read(kFmr) | 1u);  // FINIT
    r_.write(kFa1r, 0);
    std::uint32_t active = 0, scale = 0, fifo = 0;
    const std::uint32_t n = filters_ == 0 ? 1 : filters_;
    for (std::uint32_t b = 0; b < n; ++b) {
      const Filter f = filters_ == 0 ? Filter{0, 0} : filter_[b];  // accept all
      r_.write(fr1(b), f.id);
      r_.write(fr2(b), f.mask);
      active |= 1u << b;
      scale |= 1u << b;
      if ((b & 1) != 0) fifo |= 1u << b;
    }
    r_.write(kFm1r, 0);  // mask mode
    r_.write(kFs1r, scale);
    r_.write(kFfa1r, fifo);
    r_.write(kFa1r, active);
    r_.write(kFmr, r_.read(kFmr) & ~1u);
  }

  /// Writes f into an empty mailbox and requests transmission; false when all three are busy.
  bool load_mailbox(const CanFrame& f) noexcept {
    const std::uint32_t t = r_.read(kTsr);
    for (std::uint32_t n = 0; n < 3; ++n) {
      if ((t & tsr::tme(n)) == 0) continue;
      std::uint32_t lo = 0, hi = 0;
      for (std::size_t k = 0; k < 4; ++k) {
        lo |= static_cast<std::uint32_t>(f.data[k]) << (8 * k);
        hi |= static_cast<std::uint32_t>(f.data[4 + k]) << (8 * k);
      }
      r_.write(tdtr(n), f.dlc);
      r_.write(tdlr(n), f.remote ? 0 : lo);
      r_.write(tdhr(n), f.remote ? 0 : hi);
      r_.write(tir(n), encode_id(f.id, f.extended, f.remote) | id::kTxrq);
      return true;
    }
    return false;
  }

  void update_state() noexcept {
    const std::uint32_t e = r_.read(kEsr);
    if ((e & esr::kBoff) != 0) {
      if (state_ != BusState::BusOff) {
        tx_head_ = tx_size_ = 0;  // nothing more goes out; the mailboxes are aborted
        r_.write(kTsr, tsr::abrq(0) | tsr::abrq(1) | tsr::abrq(2));
      }
      state_ = BusState::BusOff;
    } else if ((e & esr::kEpvf) != 0) {
      state_ = BusState::Passive;
    } else {
      state_ = BusState::Active;
    }
  }

  Regs& r_;
  const Clock& clock_;
  std::uint32_t pclk_;
  BusState state_ = BusState::Stopped;
  CanCounters counters_{};
  bool overflow_pending_ = false;
  std::array<CanFrame, RxDepth> rx_{};
  std::size_t rx_head_ = 0, rx_size_ = 0;
  std::array<CanFrame, TxDepth> tx_{};
  std::size_t tx_head_ = 0, tx_size_ = 0;
  std::array<Filter, kFilterBanks> filter_{};
  std::uint32_t filters_ = 0;
};

}  // namespace lieact::hal::bxcan
