#pragma once
/// SerialPort contract (lieact/hal/serial_port.hpp). Fixture:
///   static constexpr const char* kName;
///   static constexpr std::size_t kRxCapacity;  // receive buffer of port(); 0 = cannot overflow
///   SerialPort& port();   // device under test
///   SerialPort& peer();   // the other end of its line (started by the contract)
///   void settle();        // let bytes travel
#include <lieact/hal/serial_port.hpp>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct SerialContract {
  static constexpr std::uint32_t kBaud = 115200;

  /// Reads from `from` until `want` bytes arrived or the attempts run out; returns the count.
  static std::size_t read_all(F& f, SerialPort& from, std::uint8_t* buf, std::size_t want) {
    std::size_t have = 0;
    for (int a = 0; a < kSettleAttempts && have < want; ++a) {
      std::size_t got = 0;
      const HalStatus s = from.read(buf + have, want - have, got);
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::WouldBlock);
      LIEACT_CHECK((s == HalStatus::Ok) == (got > 0));
      LIEACT_CHECK(got <= want - have);
      have += got;
      if (got == 0) f.settle();
    }
    return have;
  }

  /// Writes everything, settling whenever the transmit side is full; returns bytes queued.
  static std::size_t write_all(F& f, SerialPort& to, const std::uint8_t* d, std::size_t n) {
    std::size_t done = 0;
    for (int a = 0; a < kSettleAttempts && done < n; ++a) {
      std::size_t w = 0;
      const HalStatus s = to.write(d + done, n - done, w);
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::WouldBlock);
      LIEACT_CHECK((s == HalStatus::Ok) == (w == n - done));
      done += w;
      if (done < n) f.settle();
    }
    return done;
  }

  static void lifecycle() {
    F f;
    SerialPort& p = f.port();
    std::uint8_t b[4] = {1, 2, 3, 4};
    std::size_t n = 99;
    LIEACT_CHECK(p.run_state() == RunState::Stopped);
    LIEACT_CHECK(p.write(b, 4, n) == HalStatus::NotStarted);
    LIEACT_CHECK(n == 0);
    n = 99;
    LIEACT_CHECK(p.read(b, 4, n) == HalStatus::NotStarted);
    LIEACT_CHECK(n == 0);
    LIEACT_CHECK(p.start(0) == HalStatus::BadArgument);
    LIEACT_CHECK(p.run_state() == RunState::Stopped);
    LIEACT_CHECK(p.start(kBaud) == HalStatus::Ok);
    LIEACT_CHECK(p.run_state() == RunState::Started);
    LIEACT_CHECK(p.start(kBaud) == HalStatus::AlreadyStarted);
    LIEACT_CHECK(p.read(b, 4, n) == HalStatus::WouldBlock);
    LIEACT_CHECK(n == 0);
    p.stop();
    p.stop();
    LIEACT_CHECK(p.run_state() == RunState::Stopped);
    LIEACT_CHECK(p.write(b, 4, n) == HalStatus::NotStarted);
    LIEACT_CHECK(p.start(kBaud) == HalStatus::Ok);
    p.stop();
  }

  /// Random chunks both ways arrive complete and in order; the counters agree.
  static void round_trip() {
    F f;
    SerialPort& p = f.port();
    SerialPort& q = f.peer();
    LIEACT_CHECK(p.start(kBaud) == HalStatus::Ok);
    LIEACT_CHECK(q.start(kBaud) == HalStatus::Ok);
    auto rng = lieact::test::rng_for(0x5e71a1);
    std::uint8_t out[200];
    std::uint8_t in[200];
    std::size_t sent_pq = 0, sent_qp = 0;
    for (int round = 0; round < cases(40, 10); ++round) {
      const std::size_t n = 1 + rng.below(sizeof out);
      fill_random(rng, out, n);
      const bool forward = (round % 2) == 0;
      SerialPort& from = forward ? p : q;
      SerialPort& to = forward ? q : p;
      LIEACT_CHECK(write_all(f, from, out, n) == n);
      const std::size_t got = read_all(f, to, in, n);
      LIEACT_CHECK(got == n);
      bool same = true;
      for (std::size_t k = 0; k < got; ++k) same = same && in[k] == out[k];
      LIEACT_CHECK(same);
      (forward ? sent_pq : sent_qp) += n;
    }
    std::size_t n = 0;
    f.settle();
    LIEACT_CHECK(p.read(in, sizeof in, n) == HalStatus::WouldBlock);
    LIEACT_CHECK(p.counters().tx_bytes == sent_pq);
    LIEACT_CHECK(p.counters().rx_bytes == sent_qp);
    LIEACT_CHECK(q.counters().tx_bytes == sent_qp);
    LIEACT_CHECK(q.counters().rx_bytes == sent_pq);
    LIEACT_CHECK(p.counters().rx_overflow == 0);
    p.stop();
    q.stop();
  }

  /// Writing without anyone reading fills the transmit path: WouldBlock with a partial count,
  /// and whatever was accepted still arrives in order once the peer reads.
  static void backpressure() {
    F f;
    SerialPort& p = f.port();
    SerialPort& q = f.peer();
    LIEACT_CHECK(p.start(kBaud) == HalStatus::Ok);
    LIEACT_CHECK(q.start(kBaud) == HalStatus::Ok);
    static std::uint8_t chunk[512];
    for (std::size_t k = 0; k < sizeof chunk; ++k) chunk[k] = static_cast<std::uint8_t>(k * 7u + 3u);
    std::size_t accepted = 0;
    bool blocked = false;
    for (int a = 0; a < 4096 && !blocked; ++a) {
      std::size_t w = 0;
      const HalStatus s = p.write(chunk, sizeof chunk, w);
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::WouldBlock);
      LIEACT_CHECK(w <= sizeof chunk);
      accepted += w;
      if (s == HalStatus::WouldBlock) {
        LIEACT_CHECK(w < sizeof chunk);
        blocked = true;
      }
    }
    if (!blocked) skip(F::kName, "transmit never filled within 2 MiB");
    // Drain: every accepted byte arrives, in order (byte i of the stream is chunk[i % 512]).
    std::size_t seen = 0;
    bool ordered = true;
    std::uint8_t in[256];
    for (int a = 0; a < 50 * kSettleAttempts && seen < accepted; ++a) {
      std::size_t got = 0;
      const HalStatus s = q.read(in, sizeof in, got);
      if (s == HalStatus::Overflow) break;  // only when the peer's buffer overflowed (sim: no)
      for (std::size_t k = 0; k < got; ++k) ordered = ordered && in[k] == chunk[(seen + k) % sizeof chunk];
      seen += got;
      if (got == 0) f.settle();
    }
    LIEACT_CHECK(seen == accepted);
    LIEACT_CHECK(ordered);
    p.stop();
    q.stop();
  }

  /// More bytes than the receive buffer holds, with nobody reading: the bytes before the gap,
  /// then Overflow exactly once, then normal reads; the drop is counted.
  static void overflow() {
    if (F::kRxCapacity == 0) return skip(F::kName, "receive overflow cannot be provoked");
    F f;
    SerialPort& p = f.port();
    SerialPort& q = f.peer();
    LIEACT_CHECK(p.start(kBaud) == HalStatus::Ok);
    LIEACT_CHECK(q.start(kBaud) == HalStatus::Ok);
    constexpr std::size_t total = 3 * F::kRxCapacity;
    std::uint8_t b[64];
    std::size_t sent = 0;
    for (int a = 0; a < kSettleAttempts && sent < total; ++a) {
      std::size_t n = total - sent < sizeof b ? total - sent : sizeof b;
      for (std::size_t k = 0; k < n; ++k) b[k] = static_cast<std::uint8_t>(sent + k);
      std::size_t w = 0;
      (void)q.write(b, n, w);
      sent += w;
      f.settle();
    }
    f.settle();
    LIEACT_CHECK(sent == total);
    std::size_t got_total = 0;
    int overflows = 0;
    bool prefix_in_order = true;  // bytes before the gap are the stream's first bytes
    for (int a = 0; a < kSettleAttempts; ++a) {
      std::size_t got = 0;
      const HalStatus s = p.read(b, sizeof b, got);
      if (s == HalStatus::WouldBlock) break;
      LIEACT_CHECK(s == HalStatus::Ok || s == HalStatus::Overflow);
      if (s == HalStatus::Overflow) ++overflows;
      for (std::size_t k = 0; k < got && overflows == 0; ++k)
        prefix_in_order = prefix_in_order && b[k] == static_cast<std::uint8_t>(got_total + k);
      got_total += got;
    }
    LIEACT_CHECK(overflows == 1);
    LIEACT_CHECK(prefix_in_order);
    const SerialCounters c = p.counters();
    LIEACT_CHECK(c.rx_overflow > 0);
    LIEACT_CHECK(got_total + c.rx_overflow == total);
    LIEACT_CHECK(c.rx_bytes == got_total);
    std::size_t n = 0;
    LIEACT_CHECK(p.read(b, sizeof b, n) == HalStatus::WouldBlock);
    p.stop();
    q.stop();
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_SERIAL_CONTRACT(prefix, Fixture)                                                    \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::SerialContract, Fixture, lifecycle)    \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::SerialContract, Fixture, round_trip)   \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::SerialContract, Fixture, backpressure) \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::SerialContract, Fixture, overflow)
