#pragma once
// The wire v2 lines of a controller's end-of-run report (docs/wire.md, "Wired in the tools"),
// on the board console: the same keys on the Linux controller and the M4F image, so the HIL
// tools read both alike. Allocation-free.
#include <lieact/board/board.hpp>
#include <lieact/hal/session_port.hpp>
#include <lieact/util/format.hpp>
#include <lieact/wire/session.hpp>

#include "node_report.hpp"

#include <cstdint>
#include <iterator>

namespace lieact::app {

inline void report_wire_v2(const wire::SessionCounters& s, const hal::SessionPortCounters& p) noexcept {
  board::write("wire: v2\n");
  const std::uint64_t v[] = {s.sessions,   s.opened,      s.sealed,   p.accepts_sent, p.v1_refused,
                             p.refused,    p.cobs_errors, p.no_nonce, p.tx_no_session};
  report::kv_list("v2_sessions\0v2_opened\0v2_sealed\0v2_accepts_sent\0v2_v1_refused\0v2_refused\0"
                  "v2_cobs_errors\0v2_no_nonce\0v2_tx_no_session",
                  v, std::size(v));
  for (std::size_t r = 0; r < wire::kSessionErrorCount; ++r) {
    if (s.refused[r] != 0) report::counter("v2_refused[", wire::to_string(static_cast<wire::SessionError>(r)), s.refused[r]);
  }
}

}  // namespace lieact::app
