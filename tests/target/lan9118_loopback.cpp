/// LAN9118 driver under QEMU (mps2): the device answers (BYTE_TEST, ID_REV), and with the
/// PHY in loopback every frame sent comes back byte for byte through the RX interrupt:
/// sizes from the 14-byte header (padded to the 60-byte minimum) to 1514, seeded payloads, to our address and to broadcast;
/// a frame to another address is filtered out; more frames than the receive ring holds are
/// dropped and counted, never corrupted.
#include <lieact/board/lan9118.hpp>
#include <lieact_test/test.hpp>

#include <array>
#include <cstdint>

namespace {

using lieact::board::Lan9118;
using lieact::hal::HalStatus;

constexpr Lan9118::Mac kMac = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x01};  // locally administered

Lan9118& nic() {
  static Lan9118 n;
  return n;
}

void build(std::array<std::uint8_t, Lan9118::kMaxFrame>& f, std::size_t n, const std::uint8_t* dst,
           lieact::test::Rng& rng) {
  for (std::size_t k = 0; k < 6; ++k) f[k] = dst[k];
  for (std::size_t k = 0; k < 6; ++k) f[6 + k] = kMac[k];
  f[12] = 0x88;  // local experimental EtherType 0x88B5
  f[13] = 0xB5;
  for (std::size_t k = 14; k < n; ++k) f[k] = static_cast<std::uint8_t>(rng.next_u64() >> 56);
}

/// Waits (bounded by attempts, not time) for one received frame.
HalStatus wait_frame(std::uint8_t* buf, std::size_t cap, std::size_t& n) {
  HalStatus s = HalStatus::WouldBlock;
  for (int k = 0; k < 200000 && s == HalStatus::WouldBlock; ++k) s = nic().receive(buf, cap, n);
  return s;
}

LIEACT_TEST(lan9118_answers_and_loops_frames_back) {
  Lan9118& n = nic();
  LIEACT_CHECK(n.send(nullptr, 0) == HalStatus::NotStarted);
  LIEACT_CHECK(n.start(kMac, true) == HalStatus::Ok);
  LIEACT_CHECK((n.id_rev() >> 16) == 0x0118u);
  LIEACT_CHECK(n.start(kMac, true) == HalStatus::AlreadyStarted);
  auto rng = lieact::test::rng_for(0x9118);
  static std::array<std::uint8_t, Lan9118::kMaxFrame> out{}, in{};
  const std::uint8_t bcast[6] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  const std::size_t sizes[] = {14, 15, 16, 17, 60, 61, 62, 63, 64, 65, 128, 255, 1000, 1513, 1514};
  int good = 0;
  for (const std::size_t size : sizes) {
    for (int to_bcast = 0; to_bcast < 2; ++to_bcast) {
      build(out, size, to_bcast != 0 ? bcast : kMac.data(), rng);
      LIEACT_CHECK(n.send(out.data(), size) == HalStatus::Ok);
      std::size_t got = 0;
      LIEACT_CHECK(wait_frame(in.data(), in.size(), got) == HalStatus::Ok);
      // Frames shorter than the Ethernet minimum (60 bytes without FCS) arrive padded.
      const std::size_t expect = size < 60 ? 60 : size;
      LIEACT_CHECK(got == expect);
      if (got != expect) {
        lieact::test::print_u64("  sent", size);
        lieact::test::print_u64("  got", got);
      }
      bool same = got == expect;
      for (std::size_t k = 0; same && k < size; ++k) same = in[k] == out[k];
      LIEACT_CHECK(same);
      if (same) ++good;
    }
  }
  LIEACT_CHECK(good == 30);
  LIEACT_CHECK(n.send(out.data(), 13) == HalStatus::BadArgument);
  LIEACT_CHECK(n.send(out.data(), 1515) == HalStatus::BadArgument);
  // Another station's address: filtered by the MAC (not promiscuous).
  const std::uint8_t other[6] = {0x02, 0x00, 0x5E, 0x10, 0x00, 0x02};
  build(out, 60, other, rng);
  LIEACT_CHECK(n.send(out.data(), 60) == HalStatus::Ok);
  std::size_t got = 0;
  LIEACT_CHECK(wait_frame(in.data(), in.size(), got) == HalStatus::WouldBlock);
  // A frame larger than the caller's buffer: Overflow, dropped.
  build(out, 200, kMac.data(), rng);
  LIEACT_CHECK(n.send(out.data(), 200) == HalStatus::Ok);
  LIEACT_CHECK(wait_frame(in.data(), 100, got) == HalStatus::Overflow);
  LIEACT_CHECK(got == 0u);
  // More than the ring holds before the task reads: the extra frames are dropped (counted),
  // the kept ones intact and in order.
  const lieact::board::Lan9118Counters before = n.counters();
  constexpr int kBurst = static_cast<int>(Lan9118::kRxSlots) + 4;
  for (int k = 0; k < kBurst; ++k) {
    build(out, 100, kMac.data(), rng);
    out[14] = static_cast<std::uint8_t>(k);
    HalStatus s = HalStatus::WouldBlock;
    for (int a = 0; a < 1000 && s == HalStatus::WouldBlock; ++a) s = n.send(out.data(), 100);
    LIEACT_CHECK(s == HalStatus::Ok);
  }
  for (int spin = 0; spin < 200000 && n.counters().rx_frames + n.counters().rx_dropped - before.rx_frames - before.rx_dropped < kBurst; ++spin) {
  }
  int kept = 0, last = -1;
  bool ordered = true;
  while (n.receive(in.data(), in.size(), got) == HalStatus::Ok) {
    ordered = ordered && got == 100 && static_cast<int>(in[14]) > last;
    last = in[14];
    ++kept;
  }
  const lieact::board::Lan9118Counters after = n.counters();
  LIEACT_CHECK(ordered);
  LIEACT_CHECK(kept == static_cast<int>(Lan9118::kRxSlots));
  LIEACT_CHECK(after.rx_dropped - before.rx_dropped == 4u);
  LIEACT_CHECK(after.rx_irqs > 0u);
  LIEACT_CHECK(after.rx_errors == 0u && after.tx_errors == 0u);
  lieact::test::print_u64("  frames sent", after.tx_frames);
  lieact::test::print_u64("  frames received", after.rx_frames);
  lieact::test::print_u64("  rx interrupts", after.rx_irqs);
  n.stop();
  LIEACT_CHECK(n.send(out.data(), 60) == HalStatus::NotStarted);
}

}  // namespace
