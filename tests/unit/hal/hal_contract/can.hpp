#pragma once
/// CanBus contract (lieact/hal/can_bus.hpp). Fixture:
///   static constexpr const char* kName;
///   static constexpr std::uint32_t kBitrate;  // a bitrate the backend supports
///   CanBus& bus();  CanBus& peer();            // two nodes on one bus
///   void settle();                             // let frames cross the bus
///   bool inject_bus_off();                     // drive bus() into BusOff; false = unsupported
#include <lieact/hal/can_bus.hpp>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct CanContract {
  static CanFrame frame(std::uint32_t id, bool ext, std::uint8_t dlc, std::uint8_t seed) {
    CanFrame f;
    f.id = id;
    f.extended = ext;
    f.dlc = dlc;
    for (std::uint8_t k = 0; k < dlc; ++k) f.data[k] = static_cast<std::uint8_t>(seed + 31u * k);
    return f;
  }
  static bool same(const CanFrame& a, const CanFrame& b) {
    if (a.id != b.id || a.extended != b.extended || a.remote != b.remote || a.dlc != b.dlc) return false;
    if (a.remote) return true;
    for (std::uint8_t k = 0; k < a.dlc; ++k)
      if (a.data[k] != b.data[k]) return false;
    return true;
  }
  static HalStatus receive(F& f, CanBus& b, CanFrame& out) {
    for (int a = 0; a < kSettleAttempts; ++a) {
      const HalStatus s = b.poll(out);
      if (s != HalStatus::WouldBlock) return s;
      f.settle();
    }
    return HalStatus::WouldBlock;
  }

  static void lifecycle() {
    F f;
    CanBus& b = f.bus();
    CanFrame fr = frame(0x123, false, 2, 1);
    LIEACT_CHECK(b.state() == BusState::Stopped);
    LIEACT_CHECK(b.send(fr) == HalStatus::NotStarted);
    LIEACT_CHECK(b.poll(fr) == HalStatus::NotStarted);
    LIEACT_CHECK(b.start(0) == HalStatus::BadArgument);
    LIEACT_CHECK(b.state() == BusState::Stopped);
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(b.state() == BusState::Active);
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::AlreadyStarted);
    LIEACT_CHECK(b.poll(fr) == HalStatus::WouldBlock);
    b.stop();
    b.stop();
    LIEACT_CHECK(b.state() == BusState::Stopped);
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    b.stop();
  }

  static void bad_frames() {
    F f;
    CanBus& b = f.bus();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    CanFrame fr = frame(0x800, false, 1, 0);  // 12-bit id in a standard frame
    LIEACT_CHECK(b.send(fr) == HalStatus::BadArgument);
    fr = frame(0x20000000u, true, 1, 0);
    LIEACT_CHECK(b.send(fr) == HalStatus::BadArgument);
    fr = frame(0x10, false, 0, 0);
    fr.dlc = 9;
    LIEACT_CHECK(b.send(fr) == HalStatus::BadArgument);
    LIEACT_CHECK(b.counters().sent == 0);
    b.stop();
  }

  /// Standard, extended, remote and every length arrive intact at the other node, not at the
  /// sender; frames with one identifier keep their order.
  static void round_trip() {
    F f;
    CanBus& b = f.bus();
    CanBus& p = f.peer();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(p.start(F::kBitrate) == HalStatus::Ok);
    auto rng = lieact::test::rng_for(0xca2);
    for (int k = 0; k < cases(60, 20); ++k) {
      const bool ext = rng.below(2) == 1;
      const std::uint32_t id = ext ? rng.below(CanFrame::kMaxExtendedId + 1u) : rng.below(CanFrame::kMaxStandardId + 1u);
      CanFrame out = frame(id, ext, static_cast<std::uint8_t>(k % 9), static_cast<std::uint8_t>(k));
      out.remote = (k % 7) == 3;
      CanBus& from = (k % 2) == 0 ? b : p;
      CanBus& to = (k % 2) == 0 ? p : b;
      LIEACT_CHECK(from.send(out) == HalStatus::Ok);
      CanFrame in;
      LIEACT_CHECK(receive(f, to, in) == HalStatus::Ok);
      LIEACT_CHECK(same(in, out));
      LIEACT_CHECK(time_valid(in.time));
      LIEACT_CHECK(from.poll(in) == HalStatus::WouldBlock);
    }
    // Same identifier: order kept.
    for (std::uint8_t k = 0; k < 4; ++k) LIEACT_CHECK(b.send(frame(0x321, false, 1, k)) == HalStatus::Ok);
    for (std::uint8_t k = 0; k < 4; ++k) {
      CanFrame in;
      LIEACT_CHECK(receive(f, p, in) == HalStatus::Ok);
      LIEACT_CHECK(in.id == 0x321 && in.dlc == 1 && in.data[0] == k);
    }
    const CanCounters cb = b.counters();
    const CanCounters cp = p.counters();
    LIEACT_CHECK(cb.sent + cp.sent == static_cast<std::uint32_t>(cases(60, 20) + 4));
    LIEACT_CHECK(cb.received == cp.sent);
    LIEACT_CHECK(cp.received == cb.sent);
    b.stop();
    p.stop();
  }

  /// Sending without the bus moving fills the transmit queue: WouldBlock, counted.
  static void transmit_full() {
    F f;
    CanBus& b = f.bus();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    bool blocked = false;
    std::uint32_t refused = 0;
    for (int k = 0; k < 10000 && !blocked; ++k) {
      const HalStatus s = b.send(frame(0x100, false, 8, 0));
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::WouldBlock);
      if (s == HalStatus::WouldBlock) {
        blocked = true;
        ++refused;
      }
    }
    if (!blocked) {
      skip(F::kName, "transmit queue never filled");
    } else {
      LIEACT_CHECK(b.counters().tx_refused == refused);
    }
    b.stop();
  }

  /// A receiver that does not poll loses frames: poll says Overflow once, then delivers the
  /// queued frames and WouldBlock; the loss is counted.
  static void receive_overflow() {
    F f;
    CanBus& b = f.bus();
    CanBus& p = f.peer();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(p.start(F::kBitrate) == HalStatus::Ok);
    std::uint32_t sent = 0;
    for (int round = 0; round < 64 && b.counters().rx_overflow == 0; ++round) {
      for (int k = 0; k < 8; ++k)
        if (p.send(frame(0x200, false, 1, static_cast<std::uint8_t>(sent))) == HalStatus::Ok) ++sent;
      f.settle();
    }
    f.settle();
    if (b.counters().rx_overflow == 0) {
      skip(F::kName, "receive queue never overflowed");
      return;
    }
    int overflows = 0, ok = 0;
    CanFrame in;
    for (int k = 0; k < 1000; ++k) {
      const HalStatus s = b.poll(in);
      if (s == HalStatus::WouldBlock) break;
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::Overflow);
      (s == HalStatus::Overflow ? overflows : ok) += 1;
    }
    LIEACT_CHECK(overflows == 1);
    const CanCounters c = b.counters();
    LIEACT_CHECK(c.received == static_cast<std::uint32_t>(ok));
    LIEACT_CHECK(c.received + c.rx_overflow == p.counters().sent);
    b.stop();
    p.stop();
  }

  /// Bus-off refuses sending (LinkDown) and a restart brings the node back to Active.
  static void bus_off() {
    F f;
    CanBus& b = f.bus();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    if (!f.inject_bus_off()) return skip(F::kName, "bus-off injection");
    LIEACT_CHECK(b.state() == BusState::BusOff);
    LIEACT_CHECK(b.send(frame(0x1, false, 0, 0)) == HalStatus::LinkDown);
    CanFrame bad = frame(0x1, false, 0, 0);
    bad.dlc = 9;
    LIEACT_CHECK(b.send(bad) == HalStatus::BadArgument);
    b.stop();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(b.state() == BusState::Active);
    LIEACT_CHECK(b.send(frame(0x1, false, 0, 0)) == HalStatus::Ok);
    b.stop();
  }

  /// stop() discards frames queued for reception.
  static void stop_discards() {
    F f;
    CanBus& b = f.bus();
    CanBus& p = f.peer();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(p.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(p.send(frame(0x42, false, 3, 9)) == HalStatus::Ok);
    CanFrame in;
    LIEACT_CHECK(receive(f, b, in) == HalStatus::Ok);  // the path works
    LIEACT_CHECK(p.send(frame(0x43, false, 3, 9)) == HalStatus::Ok);
    for (int k = 0; k < 20; ++k) f.settle();
    b.stop();
    LIEACT_CHECK(b.start(F::kBitrate) == HalStatus::Ok);
    LIEACT_CHECK(b.poll(in) == HalStatus::WouldBlock);
    b.stop();
    p.stop();
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_CAN_CONTRACT(prefix, Fixture)                                                         \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, lifecycle)         \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, bad_frames)        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, round_trip)        \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, transmit_full)     \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, receive_overflow)  \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, bus_off)           \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::CanContract, Fixture, stop_discards)
