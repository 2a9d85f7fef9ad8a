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

/// A controller inbox fed in-process (lieact_controller --dds): features and commands from DDS
/// are handed over as they arrive, in Cyclone's receive thread (a data_available listener), with
/// their times still in host CLOCK_MONOTONIC; the bridge loop adds heartbeats and the Stop of a
/// lost publisher. Calls are serialized by the bridge (one at a time, from Cyclone's threads or
/// the bridge loop, under one mutex), so the implementation may be the single producer of an
/// SPSC inbox. Implementations map the times, validate and push.
class DirectInbox {
 public:
  enum class Result : std::uint8_t { Pushed, Full, Invalid };
  virtual ~DirectInbox() = default;
  /// `sent_ns`: the publisher's send stamp (Feature_.sent, host CLOCK_MONOTONIC).
  virtual Result feature(const wire::FeatureMessage<double>& m, std::int64_t sent_ns) = 0;
  virtual Result command(const wire::Command<double>& c) = 0;
};

struct BridgeOptions {
  dds_domainid_t domain = 0;
  std::optional<Security> security;
  std::string status_csv;       ///< every status frame as CSV ("" = none)
  double seconds = 0;           ///< stop after this long (0 = until the link closes or stop)
  std::int64_t heartbeat_ns = 100'000'000;
  const std::atomic<bool>* stop = nullptr;  ///< set by another thread to end the loop
  /// Null: features and commands go out on the link as wire frames (lieact_bridge), written
  /// from Cyclone's receive thread as they arrive. Set: they go to this inbox instead, and the
  /// link carries only the clock-offset exchange and the status (lieact_controller --dds).
  DirectInbox* inbox = nullptr;
  /// Called with the link's session before the first frame (lieact_bridge: the wire v2
  /// handshake, then SecureLink::attach); may throw to refuse the link. Empty: v1.
  std::function<void(host::stream::StreamSession&)> on_session;
};

struct BridgeCounts {
  std::uint64_t forwarded = 0, commands = 0, unsynced = 0, statuses = 0;
  std::uint64_t invalid = 0;  ///< DDS samples the wire encoder refused (non-finite, bad span)
  std::uint64_t publishers_lost = 0;  ///< all writers of activation / commands gone (liveliness)
  std::uint64_t stops_sent = 0;       ///< Stop commands sent for that
  std::uint64_t inbox_full = 0;       ///< direct inbox: refused because full
  int clock_samples = 0;
};

/// Creates the DDS entities, runs the clock-offset exchange on `link`, then forwards until the
/// link closes, `seconds` pass or *stop. Features and commands are delivered by data_available
/// listeners in Cyclone's receive thread (no polling, no second thread wake-up); the loop
/// waits on the link for status frames and keeps liveliness, heartbeats and the clock. Throws std::runtime_error when DDS refuses an entity
/// (e.g. an identity without the permissions) or the link fails.
BridgeCounts run_bridge(host::stream::Link& link, const BridgeOptions& opt);

}  // namespace lieact::transport
