/// bxCAN driver (hal/bxcan) on the RM0090 register model: the CanBus contract suite, and the
/// register-level behaviour: bit timing against its closed form, the initialization sequence,
/// request-order transmission through the three mailboxes, hardware filters, FIFO overrun,
/// error-passive, bus-off and recovery.
#include "bxcan_model.hpp"
#include "hal_contract/can.hpp"

using namespace lieact;
using namespace lieact::test_bxcan;

namespace {

constexpr std::uint32_t kPclk = 42'000'000;  // APB1 of the STM32F405 at 168 MHz

struct BxCanFixture {
  static constexpr const char* kName = "BxCan(register model)";
  static constexpr std::uint32_t kBitrate = 500'000;
  TickClock clock;
  BxCanModel ma, mb;
  Driver a{ma, clock, kPclk};
  Driver b{mb, clock, kPclk};
  ModelBus<2> net;
  BxCanFixture() {
    net.model = {&ma, &mb};
    net.driver = {&a, &b};
    net.clock = &clock;
  }
  CanBus& bus() { return a; }
  CanBus& peer() { return b; }
  void settle() { net.run(); }
  bool inject_bus_off() {
    ma.inject_bus_off();
    net.service();
    return true;
  }
};

CanFrame std_frame(std::uint32_t id, std::uint8_t v) {
  CanFrame f{};
  f.id = id;
  f.dlc = 1;
  f.data[0] = v;
  return f;
}

}  // namespace

LIEACT_CAN_CONTRACT(hal_can_bxcan, BxCanFixture)

LIEACT_TEST(hal_bxcan_bit_timing_closed_form) {
  const std::uint32_t rates[] = {10'000, 20'000, 50'000, 100'000, 125'000, 250'000, 500'000, 1'000'000};
  for (const std::uint32_t r : rates) {
    const std::uint32_t btr = bit_timing(kPclk, r);
    LIEACT_CHECK(btr != 0);
    const std::uint32_t brp = (btr & 0x3FF) + 1, ts1 = ((btr >> 16) & 0xF) + 1, ts2 = ((btr >> 20) & 0x7) + 1;
    const std::uint32_t sjw = ((btr >> 24) & 3) + 1;
    const std::uint32_t tq = 1 + ts1 + ts2;
    LIEACT_CHECK(kPclk % (brp * tq) == 0 && kPclk / (brp * tq) == r);  // RM0090: baud = 1 / ((1 + TS1 + TS2) tq)
    LIEACT_CHECK(tq >= 8 && tq <= 25 && sjw <= ts2);
    const double sample = static_cast<double>(1 + ts1) / tq;
    LIEACT_CHECK(sample >= 0.75 && sample <= 0.9);
  }
  LIEACT_CHECK(bit_timing(kPclk, 800'000) == 0);  // 52.5 quanta clocks: not exact
  LIEACT_CHECK(bit_timing(kPclk, 0) == 0);
}

LIEACT_TEST(hal_bxcan_initialization_sequence) {
  BxCanFixture f;
  LIEACT_CHECK(f.a.start(800'000) == HalStatus::BadArgument);
  LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok);
  // Normal mode, request-order transmission, FIFOs locked on overrun, no automatic bus-off recovery.
  LIEACT_CHECK(f.ma.mcr() == (mcr::kTxfp | mcr::kRflm));
  LIEACT_CHECK(f.ma.btr() == bit_timing(kPclk, 500'000));
  LIEACT_CHECK((f.ma.fmr() & 1u) == 0 && f.ma.fa1r() == 1u && f.ma.fs1r() == 1u && f.ma.fm1r() == 0u);
  LIEACT_CHECK(f.ma.filter_reg(0) == 0 && f.ma.filter_reg(1) == 0);  // bank 0: accept all into FIFO 0
  const std::uint32_t want = ier::kTmeie | ier::kFmpie0 | ier::kFmpie1 | ier::kFovie0 | ier::kFovie1 | ier::kEpvie |
                             ier::kBofie | ier::kErrie;
  LIEACT_CHECK(f.ma.ier_bits() == want);
  LIEACT_CHECK(f.ma.refused_writes == 0 && f.ma.bad_accesses == 0);
  f.a.stop();
  LIEACT_CHECK(f.ma.ier_bits() == 0);
  // A controller that never acknowledges initialization: IoError, still stopped.
  BxCanFixture g;
  g.ma.mode_latency = Driver::kModeWaits + 10;
  LIEACT_CHECK(g.a.start(500'000) == HalStatus::IoError);
  LIEACT_CHECK(g.a.state() == BusState::Stopped);
}

LIEACT_TEST(hal_bxcan_transmit_in_request_order) {
  BxCanFixture f;
  LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok && f.b.start(500'000) == HalStatus::Ok);
  // Descending priority requested first: identifier priority would send 0x100 first.
  const std::uint32_t ids[] = {0x300, 0x200, 0x100, 0x050, 0x7FF, 0x001, 0x400, 0x123, 0x124, 0x000, 0x555};
  for (std::uint32_t k = 0; k < 11; ++k) LIEACT_CHECK(f.a.send(std_frame(ids[k], static_cast<std::uint8_t>(k))) == HalStatus::Ok);
  f.settle();
  for (std::uint32_t k = 0; k < 11; ++k) {
    CanFrame in{};
    LIEACT_CHECK(f.b.poll(in) == HalStatus::Ok);
    LIEACT_CHECK(in.id == ids[k] && in.data[0] == k);
  }
  LIEACT_CHECK(f.a.counters().sent == 11 && f.ma.refused_writes == 0);
}

LIEACT_TEST(hal_bxcan_hardware_filters) {
  BxCanFixture f;
  LIEACT_CHECK(f.b.add_filter(0x181, 0x7FF, false) == HalStatus::Ok);   // TPDO1 of node 1, FIFO 0
  LIEACT_CHECK(f.b.add_filter(0x700, 0x780, false) == HalStatus::Ok);   // every heartbeat, FIFO 1
  LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok && f.b.start(500'000) == HalStatus::Ok);
  LIEACT_CHECK(f.b.add_filter(0, 0, false) == HalStatus::AlreadyStarted);
  LIEACT_CHECK(f.mb.fa1r() == 3u && f.mb.ffa1r() == 2u);
  CanFrame ext = std_frame(0x181, 1);
  ext.extended = true;
  const CanFrame out[] = {std_frame(0x181, 1), std_frame(0x182, 2), std_frame(0x705, 3), ext, std_frame(0x77F, 4)};
  for (const CanFrame& o : out) LIEACT_CHECK(f.a.send(o) == HalStatus::Ok);
  f.settle();
  CanFrame in{};
  int got = 0;
  std::uint32_t seen = 0;
  while (f.b.poll(in) == HalStatus::Ok) {
    ++got;
    seen |= in.id == 0x181 && !in.extended ? 1u : in.id == 0x705 ? 2u : in.id == 0x77F ? 4u : 8u;
  }
  LIEACT_CHECK(got == 3 && seen == 7u);
  LIEACT_CHECK(f.mb.filtered_out == 2);
}

LIEACT_TEST(hal_bxcan_fifo_overrun_counted) {
  BxCanFixture f;
  LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok && f.b.start(500'000) == HalStatus::Ok);
  f.net.irqs_enabled = false;  // the receiver's interrupt is held off: its 3-deep FIFO fills
  for (std::uint8_t k = 0; k < 3; ++k) LIEACT_CHECK(f.a.send(std_frame(0x10, k)) == HalStatus::Ok);
  f.settle();
  f.a.on_tx_interrupt();
  for (std::uint8_t k = 3; k < 5; ++k) LIEACT_CHECK(f.a.send(std_frame(0x10, k)) == HalStatus::Ok);
  f.settle();
  LIEACT_CHECK(f.mb.fifo_count(0) == 3 && f.mb.hw_overruns == 2);
  f.net.irqs_enabled = true;
  f.net.service();
  CanFrame in{};
  LIEACT_CHECK(f.b.poll(in) == HalStatus::Overflow);
  for (std::uint8_t k = 0; k < 3; ++k) {  // FIFO locked on overrun: the oldest three survive
    LIEACT_CHECK(f.b.poll(in) == HalStatus::Ok && in.data[0] == k);
  }
  LIEACT_CHECK(f.b.poll(in) == HalStatus::WouldBlock);
  LIEACT_CHECK(f.b.counters().rx_overflow == 1);  // FOVR flags the event; the hardware does not count frames
}

LIEACT_TEST(hal_bxcan_error_passive_bus_off_recovery) {
  BxCanFixture f;
  LIEACT_CHECK(f.a.start(500'000) == HalStatus::Ok && f.b.start(500'000) == HalStatus::Ok);
  f.ma.inject_error_passive();
  f.net.service();
  LIEACT_CHECK(f.a.state() == BusState::Passive);
  LIEACT_CHECK(f.a.send(std_frame(0x1, 0)) == HalStatus::Ok);  // error-passive still sends
  f.settle();
  f.net.irqs_enabled = false;
  for (std::uint8_t k = 0; k < 5; ++k) (void)f.a.send(std_frame(0x2, k));
  f.ma.inject_bus_off();
  f.net.irqs_enabled = true;
  f.net.service();
  LIEACT_CHECK(f.a.state() == BusState::BusOff);
  LIEACT_CHECK(f.a.send(std_frame(0x3, 0)) == HalStatus::LinkDown);
  f.settle();
  CanFrame in{};
  (void)f.b.poll(in);  // 0x1
  LIEACT_CHECK(f.b.poll(in) == HalStatus::WouldBlock);  // nothing left the bus-off node
  LIEACT_CHECK(f.ma.next_mailbox() < 0);
  LIEACT_CHECK(f.a.recover() == HalStatus::Ok);
  LIEACT_CHECK(f.a.state() == BusState::Active);
  LIEACT_CHECK(f.a.send(std_frame(0x4, 9)) == HalStatus::Ok);
  f.settle();
  LIEACT_CHECK(f.b.poll(in) == HalStatus::Ok && in.id == 0x4 && in.data[0] == 9);
}
