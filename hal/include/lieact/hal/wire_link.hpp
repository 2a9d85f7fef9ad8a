#pragma once
// WireLink: the communication side of a controller on a byte stream (UART, pty, socket).
// Reads COBS-delimited wire frames from a SerialPort, decodes them and hands features and
// commands to a sink (the control task's inbox), answers clock-offset requests with controller
// time, and writes status frames. Every byte and every frame is accounted for: frames accepted,
// rejected per WireError, COBS errors, inbox full, bytes that did not fit the transmit buffer.
//
// Contract: one context calls poll() and publish() (the control task between cycles, or a
// communication thread that is the inbox's only producer). Bounded work per call: poll() reads
// at most max_bytes_per_poll bytes (constructor; choose it at least the bytes the port can hold
// between two polls, so a stop behind a flood is decoded in the same poll: the Linux board
// drains its whole socket buffer, the M4F its whole UART ring). Stop and reset reach a
// ControlTask sink through its latch, so a full inbox does not drop them. No allocation.
//
// Every status frame carries the link's counters (link errors, including the frames the port
// itself refused: SerialCounters::rx_refused; input lost) and the flags
// fault::kLinkError (a frame refused since the previous status) and fault::kInputDropped (the
// port lost bytes since the previous status).
#include <cstddef>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/serial_port.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/frames.hpp>

namespace lieact::hal {

inline constexpr std::size_t kWireErrorCount = static_cast<std::size_t>(wire::WireError::BufferTooSmall) + 1;

struct WireLinkCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t frames_in = 0;        ///< complete COBS frames received (valid or not)
  std::uint64_t features = 0;         ///< decoded and handed to the sink
  std::uint64_t commands = 0;
  std::uint64_t clock_requests = 0;   ///< answered
  std::uint64_t unexpected = 0;       ///< valid frames of a type a controller does not accept
  std::uint64_t sink_full = 0;        ///< decoded but the sink refused (inbox full)
  std::uint64_t cobs_errors = 0;      ///< frames dropped by the COBS layer
  std::uint64_t serial_overflow = 0;  ///< read() reported bytes lost before they reached us
  std::uint64_t status_sent = 0;
  std::uint64_t tx_short = 0;         ///< frames (status/responses) cut short by a full transmit buffer
  std::uint32_t rejected[kWireErrorCount] = {};  ///< per WireError of the decoder
  std::uint32_t rejected_total() const noexcept {
    std::uint32_t n = 0;
    for (std::uint32_t r : rejected) n += r;
    return n;
  }
};

/// Sink: any type with `bool push_feature(const wire::FeatureMessage<S>&)` and
/// `bool push_command(const wire::Command<S>&)`, or the same with a second argument, the frame's
/// sequence number (`std::uint32_t`), which is then passed (control::ControlTask).
template <typename S, class Sink>
class WireLink {
 public:
  static constexpr std::size_t kMaxBytesPerPoll = 512;  ///< default bound of one poll()
  static constexpr std::size_t kFrameCapacity = wire::cobs_max_encoded_size(wire::kMaxFrameSize) + 2;

  WireLink(SerialPort& port, const Clock& clock, Sink& sink,
           std::size_t max_bytes_per_poll = kMaxBytesPerPoll) noexcept
      : port_(port), clock_(clock), sink_(sink), max_bytes_(max_bytes_per_poll > 0 ? max_bytes_per_poll : 1) {}

  /// Reads what arrived (at most max_bytes_per_poll), decodes complete frames and dispatches them.
  void poll() noexcept {
    std::uint8_t buf[128];
    std::size_t total = 0;
    while (total < max_bytes_) {
      std::size_t got = 0;
      const std::size_t want = max_bytes_ - total < sizeof buf ? max_bytes_ - total : sizeof buf;
      const HalStatus s = port_.read(buf, want, got);
      if (s == HalStatus::Overflow) ++c_.serial_overflow;
      if (s != HalStatus::Ok && s != HalStatus::Overflow) break;
      if (got == 0) {
        if (s == HalStatus::Overflow) continue;
        break;
      }
      total += got;
      c_.bytes_in += got;
      for (std::size_t i = 0; i < got; ++i) feed(buf[i]);
    }
  }

  /// Encodes and writes one status frame with the link's counters and flags added; false when
  /// it did not fit (counted).
  bool publish(const wire::Status<S>& status) noexcept {
    wire::Status<S> st = status;
    // Frames refused inside the port (wire v2 session: forged, replayed, unauthenticated) count
    // as link errors too: a host sees an attack while it happens.
    const std::uint64_t errors = static_cast<std::uint64_t>(c_.rejected_total()) + c_.cobs_errors +
                                 port_.counters().rx_refused;
    st.link_errors = static_cast<std::uint32_t>(errors);
    st.input_lost = static_cast<std::uint32_t>(c_.serial_overflow);
    if (errors != errors_seen_) st.faults |= wire::fault::kLinkError;
    if (c_.serial_overflow != overflow_seen_) st.faults |= wire::fault::kInputDropped;
    errors_seen_ = errors;
    overflow_seen_ = c_.serial_overflow;
    std::uint8_t frame[wire::kMaxFrameSize];
    const wire::Encoded e = wire::encode_status(st, tx_seq_++, frame, sizeof frame);
    if (!e.ok()) return false;
    if (!send(frame, e.size)) return false;
    ++c_.status_sent;
    return true;
  }

  const WireLinkCounters& counters() const noexcept { return c_; }

 private:
  void feed(std::uint8_t b) noexcept {
    using Ev = typename wire::CobsStreamDecoder<kFrameCapacity>::Event;
    const Ev ev = dec_.feed(b);
    if (ev == Ev::Error) {
      ++c_.cobs_errors;
      return;
    }
    if (ev != Ev::Frame) return;
    ++c_.frames_in;
    dispatch(dec_.frame(), dec_.frame_size());
  }

  void reject(wire::WireError e) noexcept {
    const auto i = static_cast<std::size_t>(e);
    if (i < kWireErrorCount) ++c_.rejected[i];
  }

  /// True for a decoded frame; a refused one is counted by its reason.
  template <typename T>
  bool accepted(const wire::Decoded<T>& d) noexcept {
    if (!d.ok()) reject(d.error);
    return d.ok();
  }

  void dispatch(const std::uint8_t* f, std::size_t n) noexcept {
    const wire::FrameView v = wire::check_frame(f, n);
    if (!v.ok()) {
      reject(v.error);
      return;
    }
    switch (v.header.type) {
      case wire::FrameType::Feature: {
        const auto d = wire::decode_feature<S>(f, n);
        if (!accepted(d)) return;
        ++c_.features;
        bool ok = false;
        if constexpr (requires { sink_.push_feature(d.value, d.sequence); }) ok = sink_.push_feature(d.value, d.sequence);
        else ok = sink_.push_feature(d.value);
        if (!ok) ++c_.sink_full;
        return;
      }
      case wire::FrameType::Command: {
        const auto d = wire::decode_command<S>(f, n);
        if (!accepted(d)) return;
        ++c_.commands;
        bool ok = false;
        if constexpr (requires { sink_.push_command(d.value, d.sequence); }) ok = sink_.push_command(d.value, d.sequence);
        else ok = sink_.push_command(d.value);
        if (!ok) ++c_.sink_full;
        return;
      }
      case wire::FrameType::ClockSyncRequest: {
        const TimeNs t2 = clock_.now();
        const auto d = wire::decode_clock_request(f, n);
        if (!accepted(d)) return;
        std::uint8_t out[wire::kMaxFrameSize];
        const TimeNs t3 = clock_.now();
        // The request's sequence number, as the protocol says (wire/clock_sync.hpp): the host
        // pairs the answer with its request by it. The status stream's own numbers go on.
        const wire::Encoded e = wire::encode_clock_response(wire::answer(d.value, t2, t3), d.sequence, out, sizeof out);
        if (e.ok() && send(out, e.size)) ++c_.clock_requests;
        return;
      }
      case wire::FrameType::Status:
      case wire::FrameType::ClockSyncResponse:
        ++c_.unexpected;
        return;
    }
    ++c_.unexpected;
  }

  /// COBS-encodes and writes a frame with a leading and a trailing delimiter. A frame that does
  /// not fit is cut short; the trailing delimiter still ends it, so the peer's decoder drops
  /// the fragment and resynchronises.
  bool send(const std::uint8_t* frame, std::size_t n) noexcept {
    std::uint8_t enc[kFrameCapacity];
    const wire::CobsResult r = wire::cobs_frame(frame, n, enc, sizeof enc);
    if (!r.ok()) return false;
    if (write_frame(port_, enc, r.size)) return true;
    ++c_.tx_short;
    return false;
  }

  SerialPort& port_;
  const Clock& clock_;
  Sink& sink_;
  wire::CobsStreamDecoder<kFrameCapacity> dec_{};
  WireLinkCounters c_{};
  std::size_t max_bytes_;
  std::uint64_t errors_seen_ = 0;
  std::uint64_t overflow_seen_ = 0;
  std::uint32_t tx_seq_ = 0;
};

}  // namespace lieact::hal
