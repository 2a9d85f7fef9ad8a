#pragma once
// The end-of-run report's lines shared by the float and the fixed-point controller nodes
// (controller_node.hpp, controller_node_fixed.hpp): integer-only formatting on the board's
// console, and the task, link and loop counters both print under the same keys.
#include <cstdint>
#include <lieact/board/board.hpp>
#include <lieact/control/control.hpp>
#include <lieact/hal/wire_link.hpp>
#include <lieact/util/format.hpp>

namespace lieact::app::report {

inline void say(const char* s) noexcept { board::write(s); }
/// One of the controller's own lines: "controller: " and `text` (the prefix stored once, not in
/// every message).
[[gnu::noinline]] inline void tell(const char* text) noexcept {
  board::write("controller: ");
  board::write(text);
}

inline void num_u(std::uint64_t v) noexcept {
  char b[24];
  fmt::put_u64(b, sizeof b, v);
  say(b);
}

inline void num_i(std::int64_t v) noexcept {
  char b[24];
  fmt::put_i64(b, sizeof b, v);
  say(b);
}

/// "k: v\n"
inline void kv(const char* k, std::uint64_t v) noexcept {
  say(k);
  say(": ");
  num_u(v);
  say("\n");
}

/// kv(k_i, v[i]) for i < n, the keys k_0, k_1, ... one after another in `keys`, each ended by
/// its NUL (a string literal "a\0b\0c"): one call and one table instead of a call per line
/// (the production images' reports).
inline void kv_list(const char* keys, const std::uint64_t* v, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    kv(keys, v[i]);
    while (*keys != '\0') ++keys;
    ++keys;
  }
}

/// "k<what>]: v\n" (k ends in '[')
inline void counter(const char* k, const char* what, std::uint64_t v) noexcept {
  say(k);
  say(what);
  say("]: ");
  num_u(v);
  say("\n");
}

/// "k: n <count> p50 .. p99 .. p99.9 .. max .. overruns ..\n" of a timing histogram.
template <class Stats>
void timing(const char* k, const Stats& s) noexcept {
  say(k);
  say(": n ");
  num_u(s.count());
  say(" p50 ");
  num_i(s.p50());
  say(" p99 ");
  num_i(s.p99());
  say(" p99.9 ");
  num_i(s.p999());
  say(" max ");
  num_i(s.max());
  say(" overruns ");
  num_u(s.overruns());
  say("\n");
}

/// From "cycles" to "jitter_ns": the task's state and counters, the wire link's and the
/// loop's (the keys lieact_hil and the HIL scripts read).
template <class Task, class Loop>
void task_link_loop(const Task& t, const hal::WireLinkCounters& l, const Loop& loop) noexcept {
  const control::Counters& c = t.counters();
  kv("cycles", c.cycles);
  say("state: ");
  say(control::to_string(t.state()));
  say(" (");
  say(control::to_string(t.reason()));
  say("), faults ");
  char hex[12];
  fmt::put_hex32(hex, sizeof hex, t.faults());
  say(hex);
  say("\n");
  kv("features_accepted", c.features_accepted);
  kv("commands_accepted", c.commands_accepted);
  kv("stop_requests", c.stop_requests);
  kv("reset_requests", c.reset_requests);
  kv("heartbeats", c.heartbeats);
  kv("frozen_feedback", c.frozen_feedback);
  for (std::size_t r = 0; r < control::kRejectCount; ++r)
    if (c.rejected[r] != 0) counter("rejected_task[", control::to_string(static_cast<control::Reject>(r)), c.rejected[r]);
  for (std::size_t r = 0; r < hal::kWireErrorCount; ++r)
    if (l.rejected[r] != 0) counter("rejected_wire[", wire::to_string(static_cast<wire::WireError>(r)), l.rejected[r]);
  kv("cobs_errors", l.cobs_errors);
  kv("inbox_full", l.sink_full);
  kv("serial_overflow", l.serial_overflow);
  kv("status_sent", l.status_sent);
  kv("status_short", l.tx_short);
  kv("clock_requests", l.clock_requests);
  kv("overruns", c.overruns);
  kv("rescaled_cycles", c.rescaled_cycles);
  kv("missed_feedback", c.missed_feedback);
  kv("missed_deadlines", loop.errors().missed_deadlines);
  timing("exec_ns", loop.execution());
  timing("jitter_ns", loop.jitter());
}

}  // namespace lieact::app::report
