#pragma once
/// A register model of the STM32F4 bxCAN controller, written from the register description of
/// RM0090 (32.9: CAN_MCR, MSR, TSR, RF0R/RF1R, IER, ESR, BTR, the mailboxes, the filter
/// registers): access rules per bit (read-only, rc_w1, set-to-act, writable only in
/// initialization / filter-init mode or only while a mailbox is empty), the mode handshake
/// (INRQ -> INAK after a few MSR reads), three transmit mailboxes with TXFP order or identifier
/// priority, two 3-deep receive FIFOs with FMP / FULL / FOVR and RFLM, the filter banks (32/16
/// bit, mask/list, FIFO assignment, FMI), error states and the four interrupt lines.
/// ModelBus joins several models: arbitration, delivery through the receivers' filters, and
/// interrupt service of the drivers (an NVIC stand-in).
#include <lieact/hal/bxcan/bxcan.hpp>
#include <lieact/hal/sim/sim_can.hpp>

#include <array>
#include <cstdint>

namespace lieact::test_bxcan {

using namespace lieact::hal;
using namespace lieact::hal::bxcan;

class BxCanModel {
 public:
  static constexpr std::uint32_t kBanks = 28;
  BxCanModel() { reset(); }

  void reset() {
    mcr_ = 0x00010002;
    msr_ = 0x00000C02;
    tsr_ = 0x1C000000;
    rfr_ = {0, 0};
    ier_ = 0;
    esr_ = 0;
    btr_ = 0x01230000;
    fmr_ = 0x2A1C0E01;
    fm1r_ = fs1r_ = ffa1r_ = fa1r_ = 0;
    fr_ = {};
    box_ = {};
    fifo_ = {};
    count_ = {0, 0};
    inak_pending_ = 0;
  }

  // ---- the Regs interface the driver uses ----
  std::uint32_t read(std::uint32_t off) {
    ++reads;
    if (off == kMsr) {
      if (inak_pending_ > 0 && --inak_pending_ == 0) settle_mode();
      return msr_;
    }
    if (off == kMcr) return mcr_;
    if (off == kTsr) return tsr_with_code();
    if (off == kRf0r || off == kRf1r) {
      const std::size_t f = off == kRf0r ? 0 : 1;
      return (rfr_[f] & (rfr::kFull | rfr::kFovr)) | count_[f];
    }
    if (off == kIer) return ier_;
    if (off == kEsr) return esr_;
    if (off == kBtr) return btr_;
    for (std::uint32_t n = 0; n < 3; ++n) {
      if (off == tir(n)) return box_[n].tir;
      if (off == tdtr(n)) return box_[n].tdtr;
      if (off == tdlr(n)) return box_[n].tdlr;
      if (off == tdhr(n)) return box_[n].tdhr;
    }
    for (std::uint32_t f = 0; f < 2; ++f) {
      const Message& m = fifo_[f][0];
      if (off == rir(f)) return count_[f] ? m.rir : 0;
      if (off == rdtr(f)) return count_[f] ? m.rdtr : 0;
      if (off == rdlr(f)) return count_[f] ? m.rdlr : 0;
      if (off == rdhr(f)) return count_[f] ? m.rdhr : 0;
    }
    if (off == kFmr) return fmr_;
    if (off == kFm1r) return fm1r_;
    if (off == kFs1r) return fs1r_;
    if (off == kFfa1r) return ffa1r_;
    if (off == kFa1r) return fa1r_;
    if (off >= fr1(0) && off < fr1(kBanks)) return fr_[(off - fr1(0)) / 4];
    ++bad_accesses;
    return 0;
  }

  void write(std::uint32_t off, std::uint32_t v) {
    ++writes;
    if (off == kMcr) {
      if ((v & mcr::kReset) != 0) return reset();
      mcr_ = v & (mcr::kInrq | mcr::kSleep | mcr::kTxfp | mcr::kRflm | mcr::kNart | mcr::kAwum | mcr::kAbom |
                  mcr::kTtcm | mcr::kDbf);
      inak_pending_ = mode_latency;  // the hardware acknowledges after a while
      if (inak_pending_ == 0) settle_mode();
      return;
    }
    if (off == kMsr) {  // ERRI, WKUI, SLAKI: rc_w1
      msr_ &= ~(v & (msr::kErri | msr::kWkui | msr::kSlaki));
      return;
    }
    if (off == kTsr) {
      for (std::uint32_t n = 0; n < 3; ++n) {
        if ((v & tsr::rqcp(n)) != 0) tsr_ &= ~(0xFu << (8 * n));  // RQCP clears TXOK, ALST, TERR too
        if ((v & tsr::abrq(n)) != 0 && box_[n].pending) {
          box_[n].pending = false;
          box_[n].tir &= ~id::kTxrq;
          tsr_ |= tsr::tme(n) | tsr::rqcp(n);
          tsr_ &= ~tsr::txok(n);
        }
      }
      return;
    }
    if (off == kRf0r || off == kRf1r) {
      const std::size_t f = off == kRf0r ? 0 : 1;
      rfr_[f] &= ~(v & (rfr::kFull | rfr::kFovr));
      if ((v & rfr::kRfom) != 0 && count_[f] > 0) {
        for (std::size_t k = 0; k + 1 < 3; ++k) fifo_[f][k] = fifo_[f][k + 1];
        --count_[f];
        ++released;
      }
      return;
    }
    if (off == kIer) {
      ier_ = v & 0x0003'8F7Fu;
      return;
    }
    if (off == kEsr) {
      esr_ = (esr_ & ~0x70u) | (v & 0x70u);  // only LEC is writable
      return;
    }
    if (off == kBtr) {
      if ((msr_ & msr::kInak) != 0) btr_ = v & 0xC37F'03FFu;
      else ++refused_writes;  // BTR is writable in initialization mode only
      return;
    }
    for (std::uint32_t n = 0; n < 3; ++n) {
      Mailbox& b = box_[n];
      const bool empty = (tsr_ & tsr::tme(n)) != 0;
      if (off == tir(n) || off == tdtr(n) || off == tdlr(n) || off == tdhr(n)) {
        if (!empty) {
          ++refused_writes;  // a mailbox is writable only while empty
          return;
        }
        if (off == tdtr(n)) b.tdtr = v & 0xFFFF'010Fu;
        if (off == tdlr(n)) b.tdlr = v;
        if (off == tdhr(n)) b.tdhr = v;
        if (off == tir(n)) {
          b.tir = v;
          if ((v & id::kTxrq) != 0) {
            b.pending = true;
            b.seq = ++seq_;
            tsr_ &= ~tsr::tme(n);
          }
        }
        return;
      }
    }
    if (off == kFmr) {
      fmr_ = (fmr_ & ~0x3F01u) | (v & 0x3F01u);
      return;
    }
    const bool finit = (fmr_ & 1u) != 0;
    if (off == kFm1r || off == kFs1r || off == kFfa1r) {
      if (!finit) {
        ++refused_writes;
        return;
      }
      (off == kFm1r ? fm1r_ : off == kFs1r ? fs1r_ : ffa1r_) = v & 0x0FFF'FFFFu;
      return;
    }
    if (off == kFa1r) {
      fa1r_ = v & 0x0FFF'FFFFu;
      return;
    }
    if (off >= fr1(0) && off < fr1(kBanks)) {
      const std::uint32_t bank = (off - fr1(0)) / 8;
      if (!finit && (fa1r_ & (1u << bank)) != 0) {
        ++refused_writes;  // an active bank's registers need FINIT
        return;
      }
      fr_[(off - fr1(0)) / 4] = v;
      return;
    }
    ++bad_accesses;
  }
  void lock() { ++locks; }
  void unlock() {}

  // ---- the bus side ----
  bool normal_mode() const { return (msr_ & (msr::kInak | msr::kSlak)) == 0 && (esr_ & esr::kBoff) == 0; }

  /// The mailbox that would go on the bus next (TXFP: request order; else identifier priority).
  int next_mailbox() const {
    if (!normal_mode()) return -1;
    int best = -1;
    for (int n = 0; n < 3; ++n) {
      const Mailbox& b = box_[static_cast<std::size_t>(n)];
      if (!b.pending) continue;
      if (best < 0) {
        best = n;
        continue;
      }
      const Mailbox& c = box_[static_cast<std::size_t>(best)];
      const bool better = (mcr_ & mcr::kTxfp) != 0 ? b.seq < c.seq : sim_detail::can_wins(frame_of(b), frame_of(c));
      if (better) best = n;
    }
    return best;
  }
  CanFrame mailbox_frame(int n) const { return frame_of(box_[static_cast<std::size_t>(n)]); }
  /// Mailbox n won arbitration and was acknowledged.
  void transmitted(int n) {
    Mailbox& b = box_[static_cast<std::size_t>(n)];
    b.pending = false;
    b.tir &= ~id::kTxrq;
    tsr_ |= tsr::tme(static_cast<std::uint32_t>(n)) | tsr::rqcp(static_cast<std::uint32_t>(n)) |
            tsr::txok(static_cast<std::uint32_t>(n));
  }

  /// A frame seen on the bus: through the filters into a FIFO. Returns the FIFO or -1.
  int receive(const CanFrame& f) {
    if (!normal_mode()) return -1;
    const std::uint32_t r = (f.extended ? (f.id << 3) | id::kIde : f.id << 21) | (f.remote ? id::kRtr : 0u);
    std::uint32_t fmi = 0;
    int fifo = -1;
    if (!match(r, fifo, fmi)) {
      ++filtered_out;
      return -1;
    }
    const std::size_t q = static_cast<std::size_t>(fifo);
    Message m{r, (fmi << 8) | f.dlc, 0, 0};
    for (std::size_t k = 0; k < 4; ++k) {
      m.rdlr |= static_cast<std::uint32_t>(f.data[k]) << (8 * k);
      m.rdhr |= static_cast<std::uint32_t>(f.data[4 + k]) << (8 * k);
    }
    if (count_[q] == 3) {
      rfr_[q] |= rfr::kFovr;
      ++hw_overruns;
      if ((mcr_ & mcr::kRflm) == 0) fifo_[q][2] = m;  // not locked: the last one is overwritten
      return fifo;
    }
    fifo_[q][count_[q]++] = m;
    if (count_[q] == 3) rfr_[q] |= rfr::kFull;
    return fifo;
  }

  void inject_bus_off() {
    esr_ |= esr::kBoff | esr::kEpvf | esr::kEwgf | (0xFFu << 16);
    raise_erri(ier::kBofie);
  }
  void inject_error_passive() {
    esr_ = (esr_ & ~(0xFFu << 16)) | esr::kEpvf | esr::kEwgf | (128u << 16);
    raise_erri(ier::kEpvie);
  }

  // Interrupt lines (RM0090 32.8).
  bool tx_irq() const { return (ier_ & ier::kTmeie) != 0 && (tsr_ & (tsr::rqcp(0) | tsr::rqcp(1) | tsr::rqcp(2))) != 0; }
  bool rx_irq(std::size_t f) const {
    const std::uint32_t fmp = f == 0 ? ier::kFmpie0 : ier::kFmpie1, ff = f == 0 ? ier::kFfie0 : ier::kFfie1,
                        fov = f == 0 ? ier::kFovie0 : ier::kFovie1;
    return ((ier_ & fmp) != 0 && count_[f] > 0) || ((ier_ & ff) != 0 && (rfr_[f] & rfr::kFull) != 0) ||
           ((ier_ & fov) != 0 && (rfr_[f] & rfr::kFovr) != 0);
  }
  bool sce_irq() const { return (ier_ & ier::kErrie) != 0 && (msr_ & msr::kErri) != 0; }

  std::uint32_t mcr() const { return mcr_; }
  std::uint32_t btr() const { return btr_; }
  std::uint32_t ier_bits() const { return ier_; }
  std::uint32_t filter_reg(std::uint32_t i) const { return fr_[i]; }
  std::uint32_t fifo_count(std::size_t f) const { return count_[f]; }
  std::uint32_t fa1r() const { return fa1r_; }
  std::uint32_t fs1r() const { return fs1r_; }
  std::uint32_t fm1r() const { return fm1r_; }
  std::uint32_t ffa1r() const { return ffa1r_; }
  std::uint32_t fmr() const { return fmr_; }

  int mode_latency = 3;  ///< MSR reads before INAK / SLAK follow a mode request
  std::uint64_t reads = 0, writes = 0, locks = 0, released = 0;
  std::uint32_t refused_writes = 0, bad_accesses = 0, filtered_out = 0, hw_overruns = 0;

 private:
  struct Mailbox {
    std::uint32_t tir = 0, tdtr = 0, tdlr = 0, tdhr = 0;
    bool pending = false;
    std::uint64_t seq = 0;
  };
  struct Message {
    std::uint32_t rir = 0, rdtr = 0, rdlr = 0, rdhr = 0;
  };

  static CanFrame frame_of(const Mailbox& b) {
    CanFrame f{};
    f.extended = (b.tir & id::kIde) != 0;
    f.remote = (b.tir & id::kRtr) != 0;
    f.id = f.extended ? b.tir >> 3 : b.tir >> 21;
    f.dlc = static_cast<std::uint8_t>((b.tdtr & 0xF) > 8 ? 8 : (b.tdtr & 0xF));
    for (std::size_t k = 0; k < 4; ++k) {
      f.data[k] = static_cast<std::uint8_t>(b.tdlr >> (8 * k));
      f.data[4 + k] = static_cast<std::uint8_t>(b.tdhr >> (8 * k));
    }
    if (f.remote) f.data = {};
    for (std::size_t k = f.dlc; k < 8; ++k) f.data[k] = 0;
    return f;
  }

  void settle_mode() {
    const bool init = (mcr_ & mcr::kInrq) != 0, sleep = (mcr_ & mcr::kSleep) != 0;
    const bool was_init = (msr_ & msr::kInak) != 0;
    msr_ = (msr_ & ~(msr::kInak | msr::kSlak)) | (init ? msr::kInak : 0u) | (!init && sleep ? msr::kSlak : 0u);
    if (was_init && !init && (esr_ & esr::kBoff) != 0) {
      // ABOM = 0: leaving initialization starts the recovery; the bus is idle here, so the
      // 128 x 11 recessive bits pass at once and the error counters restart from 0.
      esr_ &= ~(esr::kBoff | esr::kEpvf | esr::kEwgf | 0xFFFF'0000u);
    }
  }

  std::uint32_t tsr_with_code() const {
    std::uint32_t code = 0;
    for (std::uint32_t n = 0; n < 3; ++n)
      if ((tsr_ & tsr::tme(n)) != 0) {
        code = n;
        break;
      }
    return (tsr_ & ~(3u << 24)) | (code << 24);
  }

  void raise_erri(std::uint32_t cause_enable) {
    if ((ier_ & cause_enable) != 0) msr_ |= msr::kErri;
  }

  /// Filter match with the RM0090 priority: 32-bit before 16-bit, list before mask, lower
  /// filter number first. FMI counts filter numbers per FIFO over the banks in order.
  bool match(std::uint32_t r, int& fifo, std::uint32_t& fmi) const {
    int best_rank = 1 << 30;
    bool found = false;
    std::array<std::uint32_t, 2> number{0, 0};
    for (std::uint32_t b = 0; b < kBanks; ++b) {
      const bool wide = (fs1r_ & (1u << b)) != 0, list = (fm1r_ & (1u << b)) != 0;
      const std::size_t q = (ffa1r_ & (1u << b)) != 0 ? 1 : 0;
      const int count = wide ? (list ? 2 : 1) : (list ? 4 : 2);
      if ((fa1r_ & (1u << b)) == 0) {
        number[q] += static_cast<std::uint32_t>(count);
        continue;
      }
      const std::uint32_t r1 = fr_[2 * b], r2 = fr_[2 * b + 1];
      for (int k = 0; k < count; ++k) {
        bool hit = false;
        if (wide) {
          if (list) hit = ((r ^ (k == 0 ? r1 : r2)) & ~1u) == 0;
          else hit = ((r ^ r1) & r2 & ~1u) == 0;
        } else {
          // 16-bit: STID[10:0] RTR IDE EXID[17:15]
          const std::uint32_t r16 = ((r >> 21) << 5) | (((r >> 1) & 1u) << 4) | (((r >> 2) & 1u) << 3) | ((r >> 18) & 7u);
          const std::uint32_t reg = k < 2 ? r1 : r2;
          if (list) hit = r16 == ((k % 2 == 0) ? (reg & 0xFFFF) : (reg >> 16));
          else hit = ((r16 ^ (reg & 0xFFFF)) & (reg >> 16)) == 0;
        }
        const int rank = (wide ? 0 : 2) * 100000 + (list ? 0 : 1) * 10000 + static_cast<int>(number[q]) * 2 + static_cast<int>(q);
        if (hit && rank < best_rank) {
          best_rank = rank;
          fifo = static_cast<int>(q);
          fmi = number[q];
          found = true;
        }
        ++number[q];
      }
    }
    return found;
  }

  std::uint32_t mcr_, msr_, tsr_, ier_, esr_, btr_, fmr_, fm1r_, fs1r_, ffa1r_, fa1r_;
  std::array<std::uint32_t, 2> rfr_{};
  std::array<std::uint32_t, 2 * kBanks> fr_{};
  std::array<Mailbox, 3> box_{};
  std::array<std::array<Message, 3>, 2> fifo_{};
  std::array<std::uint32_t, 2> count_{};
  std::uint64_t seq_ = 0;
  int inak_pending_ = 0;
};

/// A manual clock for the drivers' receive time stamps.
struct TickClock final : Clock {
  TimeNs t = 1'000;
  TimeNs now() const noexcept override { return t; }
  HalStatus wait_until(TimeNs) noexcept override { return HalStatus::Ok; }
};

using Driver = BxCan<BxCanModel, 16, 8>;

/// Models on one bus, with their drivers' interrupt handlers as the NVIC would call them.
template <std::size_t N>
struct ModelBus {
  std::array<BxCanModel*, N> model{};
  std::array<Driver*, N> driver{};
  TickClock* clock = nullptr;
  std::uint64_t frames = 0;
  bool irqs_enabled = true;

  void service() {
    if (!irqs_enabled) return;
    for (std::size_t i = 0; i < N; ++i) {
      for (int guard = 0; guard < 8; ++guard) {
        bool any = false;
        if (model[i]->sce_irq()) { driver[i]->on_status_interrupt(); any = true; }
        if (model[i]->rx_irq(0)) { driver[i]->on_rx_interrupt(0); any = true; }
        if (model[i]->rx_irq(1)) { driver[i]->on_rx_interrupt(1); any = true; }
        if (model[i]->tx_irq()) { driver[i]->on_tx_interrupt(); any = true; }
        if (!any) break;
      }
    }
  }
  /// One frame on the bus: arbitration among the nodes' next mailboxes. False when idle.
  bool step() {
    int winner = -1, box = -1;
    CanFrame best{};
    for (std::size_t i = 0; i < N; ++i) {
      const int n = model[i]->next_mailbox();
      if (n < 0) continue;
      const CanFrame f = model[i]->mailbox_frame(n);
      if (winner < 0 || sim_detail::can_wins(f, best)) {
        winner = static_cast<int>(i);
        box = n;
        best = f;
      }
    }
    if (winner < 0) return false;
    model[static_cast<std::size_t>(winner)]->transmitted(box);
    for (std::size_t i = 0; i < N; ++i)
      if (static_cast<int>(i) != winner) (void)model[i]->receive(best);
    ++frames;
    if (clock != nullptr) clock->t += 100'000;
    service();
    return true;
  }
  void run(int max_frames = 1000) {
    service();
    for (int k = 0; k < max_frames && step(); ++k) {
    }
  }
};

}  // namespace lieact::test_bxcan
