#pragma once
// The wire v2 lines of a controller's end-of-run report (docs/wire.md, "Wired in the tools"),
// on the board console: the same keys on the Linux controller and the M4F image, so the HIL
// tools read both alike. Allocation-free.
#include <lieact/board/board.hpp>
#include <lieact/hal/session_port.hpp>
#include <lieact/util/format.hpp>
#include <lieact/wire/session.hpp>

#include "node_report.hpp"

namespace lieact::app {

inline void report_wire_v2(const wire::SessionCounters& s, const hal::SessionPortCounters& p) noexcept {
  using report::kv;
  board::write("wire: v2\n");
  kv("v2_sessions", s.sessions);
  kv("v2_opened", s.opened);
  kv("v2_sealed", s.sealed);
  kv("v2_accepts_sent", p.accepts_sent);
  kv("v2_v1_refused", p.v1_refused);
  kv("v2_refused", p.refused);
  kv("v2_cobs_errors", p.cobs_errors);
  kv("v2_no_nonce", p.no_nonce);
  kv("v2_tx_no_session", p.tx_no_session);
  for (std::size_t r = 0; r < wire::kSessionErrorCount; ++r) {
    if (s.refused[r] != 0) report::counter("v2_refused[", wire::to_string(static_cast<wire::SessionError>(r)), s.refused[r]);
  }
}

}  // namespace lieact::app
