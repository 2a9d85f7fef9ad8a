// UART0 end-to-end image for the mps2 boards, driven by tests/target/uart_harness.py over the
// QEMU chardev the harness gives UART0 (boards/cortex-m/qemu-run.sh, LIEACT_QEMU_UART). The
// semihosting console carries the report; UART0 carries only the exchange:
//   1. image -> "LIEACT UART READY\n"
//   2. host  -> echo=N bytes; image returns each byte + 1 as it arrives (no overflow allowed)
//      (RxFull::Hold, the default: the ring never overflows, the line waits)
//   3. image -> "PHASE2\n" (RxFull::Drop now); host -> over=K bytes (i & 0xFF) while the image
//      does not read: the first RxCap are kept, K - RxCap are dropped and counted; read()
//      returns the kept bytes with Ok, then Overflow once, then WouldBlock
//   4. image -> "PHASE3\n"; host -> 100 bytes (7 i & 0xFF): they follow the gap, read Ok
//   5. image -> "PHASE4\n" (RxFull::Hold again); host -> over=K bytes (11 i + 3 & 0xFF) while
//      the image does not read until the ring is full and a byte is held in DATA: then read()
//      returns all K in order, none dropped, no Overflow
//   6. image -> burst=T bytes (13 i + 5 & 0xFF) through write() with WouldBlock retries
//   7. image -> "DONE <failures>\n"; exit status = number of failed checks
#include <lieact/board/board.hpp>
#include <lieact/board/cmsdk_uart.hpp>
#include <lieact/board/cortex_m.hpp>
#include <lieact/board/mps2.hpp>
#include <lieact/util/format.hpp>

#include <cstdint>
#include <cstring>

namespace {

using lieact::hal::HalStatus;
namespace board = lieact::board;

constexpr std::size_t kRxCap = 256;
constexpr std::size_t kTxCap = 128;
board::CmsdkUart<kRxCap, kTxCap> g_uart({board::mps2::kUart[0].base, board::mps2::kUart[0].rx_irq,
                                         board::mps2::kUart[0].tx_irq, 0, board::mps2::kSysClkHz});
int g_failures = 0;

void say(const char* s) { board::write(s); }
void say_u(const char* label, std::uint64_t v) {
  char buf[24];
  lieact::fmt::put_u64(buf, sizeof buf, v);
  say(label);
  say(buf);
  say("\n");
}
void check(bool ok, const char* what) {
  if (ok) return;
  ++g_failures;
  say("FAIL: ");
  say(what);
  say("\n");
}

std::uint32_t arg(const char* cmd, const char* word, std::uint32_t fallback) {
  return board::cmdline_u32(cmd, word, fallback);
}

/// Writes all n bytes, retrying on WouldBlock; counts the retries.
std::uint32_t g_would_block = 0;
void send_all(const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    std::size_t w = 0;
    const HalStatus s = g_uart.write(p, n, w);
    if (s == HalStatus::WouldBlock) ++g_would_block;
    else check(s == HalStatus::Ok, "write returns Ok or WouldBlock");
    p += w;
    n -= w;
  }
}
void send_text(const char* s) { send_all(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s)); }

void wait_received(std::uint32_t total) {
  for (;;) {
    const auto c = g_uart.counters();
    if (c.rx_bytes + c.rx_overflow >= total) return;
    board::cortex_m::wait_for_interrupt();
  }
}

/// Reads n bytes as they arrive (waiting on WouldBlock), each read Ok (`what` otherwise);
/// true when byte k was (mul k + add) & 0xFF for every k.
bool read_pattern(std::uint32_t n, std::uint32_t mul, std::uint32_t add, const char* what) {
  std::uint8_t buf[64];
  std::uint32_t done = 0;
  bool ok = true;
  while (done < n) {
    std::size_t got = 0;
    const HalStatus s = g_uart.read(buf, sizeof buf, got);
    if (s == HalStatus::WouldBlock) {
      board::cortex_m::wait_for_interrupt();
      continue;
    }
    check(s == HalStatus::Ok, what);
    for (std::size_t i = 0; i < got; ++i) ok = ok && buf[i] == static_cast<std::uint8_t>(mul * (done + i) + add);
    done += static_cast<std::uint32_t>(got);
  }
  return done == n && ok;
}

void wait_tx_drained() {
  while (g_uart.tx_pending() != 0) board::cortex_m::wait_for_interrupt();
}

}  // namespace

int main() {
  char cmd[128];
  if (lieact_board_cmdline(cmd, sizeof cmd) < 0) cmd[0] = '\0';
  const std::uint32_t echo_n = arg(cmd, "echo=", 3000);
  const std::uint32_t over_k = arg(cmd, "over=", 300);
  const std::uint32_t burst_t = arg(cmd, "burst=", 2000);
  const std::uint32_t after_m = 100;

  std::uint8_t buf[64];
  std::size_t got = 0;
  std::size_t w = 0;
  check(g_uart.read(buf, sizeof buf, got) == HalStatus::NotStarted, "read before start: NotStarted");
  check(g_uart.write(buf, 1, w) == HalStatus::NotStarted, "write before start: NotStarted");
  check(g_uart.start(0) == HalStatus::BadArgument, "start(0): BadArgument");
  check(g_uart.start(board::mps2::kSysClkHz) == HalStatus::BadArgument, "baud above pclk/16: BadArgument");
  check(g_uart.start(115200) == HalStatus::Ok, "start(115200)");
  check(g_uart.start(115200) == HalStatus::AlreadyStarted, "second start: AlreadyStarted");
  check(g_uart.run_state() == lieact::hal::RunState::Started, "run_state Started");

  // 1-2: echo.
  send_text("LIEACT UART READY\n");
  std::uint32_t echoed = 0;
  while (echoed < echo_n) {
    std::size_t cap = sizeof buf;
    if (cap > echo_n - echoed) cap = echo_n - echoed;
    const HalStatus s = g_uart.read(buf, cap, got);
    if (s == HalStatus::WouldBlock) {
      board::cortex_m::wait_for_interrupt();
      continue;
    }
    check(s == HalStatus::Ok, "echo phase: read Ok");
    for (std::size_t i = 0; i < got; ++i) buf[i] = static_cast<std::uint8_t>(buf[i] + 1u);
    send_all(buf, got);
    echoed += static_cast<std::uint32_t>(got);
  }
  check(g_uart.counters().rx_overflow == 0, "echo phase: no overflow");
  say_u("echoed bytes ", echoed);

  // 3: overflow with a gap.
  g_uart.set_rx_full(board::RxFull::Drop);
  send_text("PHASE2\n");
  wait_tx_drained();
  wait_received(echo_n + over_k);
  const std::uint32_t dropped = g_uart.counters().rx_overflow;
  const std::uint32_t expect_drop = over_k > kRxCap ? over_k - static_cast<std::uint32_t>(kRxCap) : 0u;
  check(dropped == expect_drop, "overflow count = K - RxCap");
  say_u("dropped bytes ", dropped);
  std::uint32_t kept = 0;
  bool kept_ok = true;
  HalStatus s = HalStatus::Ok;
  for (;;) {
    s = g_uart.read(buf, sizeof buf, got);
    if (s != HalStatus::Ok) break;
    for (std::size_t i = 0; i < got; ++i) kept_ok = kept_ok && buf[i] == static_cast<std::uint8_t>(kept + i);
    kept += static_cast<std::uint32_t>(got);
  }
  check(kept == over_k - expect_drop, "bytes before the gap all delivered");
  check(kept_ok, "bytes before the gap in order");
  if (expect_drop > 0) {
    check(s == HalStatus::Overflow && got == 0, "then Overflow once, at the gap");
    check(g_uart.read(buf, sizeof buf, got) == HalStatus::WouldBlock, "then WouldBlock");
  } else {
    check(s == HalStatus::WouldBlock, "no gap: WouldBlock");
  }

  // 4: bytes after the gap.
  send_text("PHASE3\n");
  check(read_pattern(after_m, 7u, 0u, "after the gap: read Ok"), "bytes after the gap intact");
  check(g_uart.counters().rx_overflow == dropped, "no further drops");

  // 5: a burst beyond the ring with the line held: nothing lost.
  g_uart.set_rx_full(board::RxFull::Hold);
  const std::uint32_t holds0 = g_uart.diagnostics().rx_holds;
  send_text("PHASE4\n");
  while (g_uart.diagnostics().rx_holds == holds0) board::cortex_m::wait_for_interrupt();
  const std::uint32_t in_ring = g_uart.counters().rx_bytes - (echo_n + (over_k - expect_drop) + after_m);
  say_u("held with bytes in the ring ", in_ring);
  check(over_k <= kRxCap || in_ring == kRxCap, "the ring full when a byte is held");
  check(read_pattern(over_k, 11u, 3u, "held burst: read Ok (no gap)"), "held burst: every byte, in order");
  check(g_uart.counters().rx_overflow == dropped, "held burst: nothing dropped");
  say_u("receive holds ", g_uart.diagnostics().rx_holds - holds0);

  // 6: transmit burst larger than the TX ring.
  for (std::uint32_t i = 0; i < burst_t;) {
    std::uint8_t chunk[200];
    std::size_t n = 0;
    for (; n < sizeof chunk && i < burst_t; ++n, ++i) chunk[n] = static_cast<std::uint8_t>(13u * i + 5u);
    send_all(chunk, n);
  }
  wait_tx_drained();
  const auto c = g_uart.counters();
  say_u("rx bytes ", c.rx_bytes);
  say_u("tx bytes ", c.tx_bytes);
  say_u("write WouldBlock retries ", g_would_block);
  const auto d = g_uart.diagnostics();
  say_u("rx irqs ", d.rx_irqs);
  say_u("tx irqs ", d.tx_irqs);
  check(c.rx_bytes == echo_n + (over_k - expect_drop) + after_m + over_k, "rx byte count");

  char line[24] = "DONE ";
  lieact::fmt::put_u64(line + 5, sizeof line - 6, static_cast<std::uint64_t>(g_failures));
  std::strcat(line, "\n");
  send_text(line);
  wait_tx_drained();
  g_uart.stop();
  check(g_uart.run_state() == lieact::hal::RunState::Stopped, "run_state Stopped");
  say_u("failures ", static_cast<std::uint64_t>(g_failures));
  return g_failures > 255 ? 255 : g_failures;
}
