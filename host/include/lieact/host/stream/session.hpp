#pragma once
/// A streaming session against a controller over a Link: clock-offset exchange, scenario
/// playback (features stamped in controller time), and reception of status frames, with
/// counts and an optional CSV log. Single-threaded: sending and receiving interleave through
/// Link::poll, so a HIL test can drive it step by step (send_step, pump) or all at once (run).
///
/// A stop is repeated until the controller shows it. Every Stop sent (send_step,
/// send_command_host_time) becomes the pending stop: its sequence number and the time it left
/// (controller time when controller_now() gives one, else host time). Each status frame then
/// decides: state Stopping, Stopped or Fault (the task holds the arm in every one of them and
/// only a Reset leaves them) confirms it, unless the status was sampled before the stop left
/// (its time earlier than the stop's controller time: an old picture, e.g. from before a Reset
/// of ours that was still on its way); Init holds it (the task refuses a stop before its first
/// feedback, nothing is commanded yet; once the status leaves Init the due repeat goes); Idle or
/// Moving with a last_sequence at or past the stop's (serial-number order, and not past the
/// newest frame sent) says the controller read frames sent after the stop but not the stop:
/// the stop is sent again at once; otherwise again once it is stop_retry old. A repeat is a
/// new Stop frame (next sequence number, stamped now) through the normal send path (the v2
/// Channel too) and restarts the interval; after stop_retry_max repeats the session gives up
/// (stops_given_up). A Reset sent clears the pending stop, so no repeat ever follows a Reset.

#include <cstdint>
#include <fstream>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>

#include <lieact/host/stream/link.hpp>
#include <lieact/host/stream/scenario.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/codec.hpp>

namespace lieact::host::stream {

/// CLOCK_MONOTONIC in ns: the host clock of the clock-offset exchange.
TimeNs host_now();

struct SessionOptions {
  std::string status_csv;       ///< write every decoded status here ("" = no file)
  /// Write a line per frame sent here ("" = no file): host time, controller time (the
  /// session's estimate, empty without one), the newest serial number, kind, size.
  std::string sent_csv;
  bool print_status = false;    ///< also print each status line to stdout
  std::uint64_t seed = 20261213;  ///< garbage bytes of malformed steps (printed by the tool)
  std::uint16_t source_id = 7;  ///< feature source id on the wire
  int sync_rounds = 8;          ///< clock-offset requests before the scenario
  TimeNs sync_timeout = 200'000'000;  ///< wait per request (ns)
  TimeNs linger = 300'000'000;  ///< keep receiving after the last step (ns)
  /// Send a Heartbeat command when nothing was sent for this long (ns; 0 = never): keeps the
  /// controller's command-link deadman alive between steps. In controller time while
  /// controller_clock gives a time, else in host time.
  TimeNs heartbeat = 0;
  /// Controller time source for the stamps and controller_now() (e.g. derived from the status
  /// stream); nullopt from it (or no function) = the clock-offset estimate.
  std::function<std::optional<TimeNs>()> controller_clock;
  /// A stop the status stream does not show yet is sent again when it is this old (ns; 0 =
  /// never repeat, only count confirmations), in controller time when it left in controller
  /// time, else host time; at once when the controller read frames sent after it.
  TimeNs stop_retry = 20'000'000;
  int stop_retry_max = 50;  ///< repeats per stop at most, then the session gives up on it
  /// Sequence number of the first frame (wraps at 2^32 like the controller's check).
  std::uint32_t first_sequence = 1;
};

struct SessionCounts {
  std::map<std::string, std::uint64_t> sent;      ///< by step kind
  std::uint64_t frames_sent = 0;
  std::uint64_t status_frames = 0;
  std::uint64_t clock_responses = 0;
  std::uint64_t clock_samples = 0;   ///< responses that gave a valid sample
  std::uint64_t other_frames = 0;    ///< valid frames of other types
  std::uint64_t cobs_errors = 0;
  std::uint64_t unsynced_stamps = 0;  ///< features stamped without an offset estimate
  std::uint64_t invalid_items = 0;    ///< host-time items the wire encoder refused
  std::map<std::string, std::uint64_t> rejected;  ///< received frames refused, by WireError
  std::uint64_t stop_repeats = 0;     ///< Stop frames sent again (also in sent["stop"])
  std::uint64_t stops_confirmed = 0;  ///< pending stops a status showed (Stopping, Stopped, Fault)
  std::uint64_t stops_given_up = 0;   ///< pending stops still not shown after stop_retry_max repeats
};

class StreamSession {
 public:
  StreamSession(Link& link, SessionOptions opt);

  /// Sends `rounds` requests, each answered or timed out before the next; returns the number
  /// of valid samples gathered.
  int sync_clock(int rounds, TimeNs timeout_each);
  /// Plays the scenario in host time (steps at start + step.at), receiving in between, then
  /// lingers for options.linger.
  void run(const Scenario& sc);
  /// Sends one step now.
  void send_step(const Step& st);
  /// Sends a feature / command stamped in host time (CLOCK_MONOTONIC, host_now()): its times
  /// are mapped to controller time with the current offset estimate (the bridge from DDS).
  /// Unsynced: before any offset sample (counted in unsynced_stamps); Invalid: the wire encoder
  /// refuses it (non-finite values, a span with begin > end, a time outside [0, 2^62]; counted
  /// in invalid_items). Nothing is sent then, nothing thrown: the input comes from the network.
  enum class HostSend : std::uint8_t { Sent, Unsynced, Invalid };
  HostSend send_feature_host_time(const wire::FeatureMessage<double>& m);
  HostSend send_command_host_time(const wire::Command<double>& c);
  /// Receives for `duration` ns (at least one poll). False when the peer closed the link.
  bool pump(TimeNs duration);

  /// Controller time now, from the best offset sample; nullopt before any sample.
  std::optional<TimeNs> controller_now() const;
  const wire::ClockOffsetEstimator<16>& clock() const { return clock_; }
  const SessionCounts& counts() const { return counts_; }
  const std::optional<wire::Status<double>>& last_status() const { return last_status_; }
  /// Frame sequence number of the last status decoded. The controller numbers every status it
  /// encodes, sent or not, one per status_every cycles: a gap is a status that did not reach us,
  /// and the difference of two counts the controller's cycles between them (times can not, when
  /// a cycle overran).
  std::uint32_t last_status_sequence() const { return last_status_seq_; }
  /// Sequence number of the last frame sent (first_sequence - 1 before any).
  std::uint32_t last_sequence_sent() const { return seq_ - 1; }
  /// The stop not yet shown by a status (none: no stop sent, confirmed, given up, or a Reset
  /// sent since).
  struct PendingStop {
    std::uint32_t sequence = 0;
    TimeNs sent_host = 0;                   ///< host_now() when it left
    std::optional<TimeNs> sent_controller;  ///< controller_now() then, if it gave one
    int repeats = 0;                        ///< repeats before this frame
  };
  const std::optional<PendingStop>& pending_stop() const { return stop_; }
  /// Drops the pending stop without a Reset: for a stop sent to be refused (lieact_stream
  /// --attack's forged one), whose repeat would be a genuine stop.
  void forget_pending_stop() { stop_.reset(); }
  /// True when run() ended because the peer closed the link before the scenario's end.
  bool closed_early() const { return closed_early_; }
  void print_summary(std::ostream& os) const;

  /// Wire v2: whole frames go through these instead of the link as they are
  /// (host::SecureLink::attach seals and opens them); raw bytes (noise) still go to the link.
  struct Channel {
    std::function<void(const std::uint8_t*, std::size_t)> send;
    std::function<bool(std::int64_t, const Deframer::FrameFn&, const Deframer::ErrorFn&)> poll;
  };
  void set_channel(Channel c) { channel_ = std::move(c); }

  /// Called for every decoded status (after counting and logging), with the host receive time.
  std::function<void(const wire::Status<double>&, TimeNs)> on_status;

 private:
  void on_frame(const std::uint8_t* f, std::size_t n);
  void send_frame(const std::uint8_t* f, std::size_t n, const char* kind);
  void send_heartbeat_if_due();
  /// Pending-stop bookkeeping after a command frame left (Stop: pending; Reset: cleared).
  void command_sent(wire::CommandKind kind, std::uint32_t sequence);
  /// The status's verdict on the pending stop (confirm, hold, repeat or give up).
  void check_pending_stop(const wire::Status<double>& s);
  std::uint32_t next_seq() { return seq_++; }

  Link& link_;
  Channel channel_;
  SessionOptions opt_;
  wire::ClockOffsetEstimator<16> clock_;
  SessionCounts counts_;
  std::optional<wire::Status<double>> last_status_;
  std::uint32_t last_status_seq_ = 0;
  std::ofstream csv_;
  std::ofstream sent_csv_;
  std::uint32_t seq_ = 1;
  std::optional<PendingStop> stop_;
  TimeNs last_sent_ = 0;
  std::optional<TimeNs> last_sent_ctrl_;  ///< controller_clock() at the last send, if it gave one
  bool closed_early_ = false;
  std::uint32_t pending_sync_seq_ = 0;
  TimeNs pending_sync_t1_ = -1;  ///< the pending request's host time (echoed in its answer)
  bool sync_answered_ = false;
  std::uint64_t rng_;
};

}  // namespace lieact::host::stream
