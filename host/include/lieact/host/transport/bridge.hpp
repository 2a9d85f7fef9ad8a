#pragma once
/// DDS <-> a controller's wire link (docs/transport.md "The bridge"): the loop of lieact_bridge
/// and of lieact_controller --dds (which runs it on a thread over an in-process socket pair).
#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/session.hpp>
#include <lieact/host/transport/dds.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace lieact::transport {

struct BridgeOptions {
  dds_domainid_t domain = 0;
  std::optional<Security> security;
  std::string status_csv;       ///< every status frame as CSV ("" = none)
  double seconds = 0;           ///< stop after this long (0 = until the link closes or stop)
  std::int64_t heartbeat_ns = 100'000'000;
  const std::atomic<bool>* stop = nullptr;  ///< set by another thread to end the loop
  /// Called with the link's session before the first frame (lieact_bridge: the wire v2
  /// handshake, then SecureLink::attach); may throw to refuse the link. Empty: v1.
  std::function<void(host::stream::StreamSession&)> on_session;
};

struct BridgeCounts {
  std::uint64_t forwarded = 0, commands = 0, unsynced = 0, statuses = 0;
  std::uint64_t invalid = 0;  ///< DDS samples the wire encoder refused (non-finite, bad span)
  std::uint64_t publishers_lost = 0;  ///< all writers of activation / commands gone (liveliness)
  std::uint64_t stops_sent = 0;       ///< Stop commands sent for that
  int clock_samples = 0;
};

/// Creates the DDS entities, runs the clock-offset exchange on `link`, then forwards until the
/// link closes, `seconds` pass or *stop. Throws std::runtime_error when DDS refuses an entity
/// (e.g. an identity without the permissions) or the link fails.
BridgeCounts run_bridge(host::stream::Link& link, const BridgeOptions& opt);

}  // namespace lieact::transport
