#pragma once
#include <cstddef>
#include <cstdint>

#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/wire/bytes.hpp>
#include <lieact/wire/frames.hpp>

/// Clock-offset exchange of protocol version 1, so hosts stamp features in controller time.
///
///   host                                 controller
///   t1 = host clock, send Request{t1}  ->
///                                        t2 = controller clock at reception
///                                        t3 = controller clock at transmission
///                                     <- Response{t1, t2, t3}, same sequence number
///   t4 = host clock at reception
///
/// With a symmetric path delay the controller clock reads host + offset, where
///   offset = ((t2 - t1) + (t3 - t4)) / 2,   round-trip delay = (t4 - t1) - (t3 - t2).
/// Whatever the asymmetry, the true offset lies within delay / 2 of the estimate, so the
/// estimator keeps the sample of least delay among the last K. All stamps are int64 ns in
/// [0, 2^62], so every difference above is representable.
///
/// Request (type 4), payload 8:   0 i64 t1 host ns.
/// Response (type 5), payload 24: 0 i64 t1 host ns (echo) | 8 i64 t2 controller ns |
///                                16 i64 t3 controller ns   (t2 <= t3)

namespace lieact::wire {

struct ClockSyncRequest {
  TimeNs t1 = 0;
};

struct ClockSyncResponse {
  TimeNs t1 = 0;
  TimeNs t2 = 0;
  TimeNs t3 = 0;
};

/// Controller side: the answer to a request received at t2 and sent at t3 (t2 <= t3).
constexpr ClockSyncResponse answer(const ClockSyncRequest& req, TimeNs t2, TimeNs t3) noexcept {
  return ClockSyncResponse{req.t1, t2, t3};
}

inline Encoded encode_clock_request(const ClockSyncRequest& q, std::uint32_t sequence,
                                    std::uint8_t* out, std::size_t cap) noexcept {
  if (!time_valid(q.t1)) return {0, WireError::BadTime};
  ByteWriter w(out, cap);
  begin_frame(w, FrameType::ClockSyncRequest, sequence);
  w.i64(q.t1);
  const std::size_t n = finish_frame(w, out);
  if (n == 0) return {0, WireError::BufferTooSmall};
  return {n, WireError::None};
}

inline Encoded encode_clock_response(const ClockSyncResponse& p, std::uint32_t sequence,
                                     std::uint8_t* out, std::size_t cap) noexcept {
  if (!time_valid(p.t1) || !time_valid(p.t2) || !time_valid(p.t3) || p.t2 > p.t3)
    return {0, WireError::BadTime};
  ByteWriter w(out, cap);
  begin_frame(w, FrameType::ClockSyncResponse, sequence);
  w.i64(p.t1);
  w.i64(p.t2);
  w.i64(p.t3);
  const std::size_t n = finish_frame(w, out);
  if (n == 0) return {0, WireError::BufferTooSmall};
  return {n, WireError::None};
}

inline Decoded<ClockSyncRequest> decode_clock_request(const std::uint8_t* data,
                                                      std::size_t n) noexcept {
  Decoded<ClockSyncRequest> d;
  FrameView v;
  if (!open_payload(d, v, data, n, FrameType::ClockSyncRequest, kClockRequestPayload)) return d;
  ByteReader r(v.payload, v.header.length);
  ClockSyncRequest p;
  p.t1 = r.i64();
  return close_payload(d, p, time_valid(p.t1) ? WireError::None : WireError::BadTime);
}

inline Decoded<ClockSyncResponse> decode_clock_response(const std::uint8_t* data,
                                                        std::size_t n) noexcept {
  Decoded<ClockSyncResponse> d;
  FrameView v;
  if (!open_payload(d, v, data, n, FrameType::ClockSyncResponse, kClockResponsePayload)) return d;
  ByteReader r(v.payload, v.header.length);
  ClockSyncResponse p;
  p.t1 = r.i64();
  p.t2 = r.i64();
  p.t3 = r.i64();
  const bool valid = time_valid(p.t1) && time_valid(p.t2) && time_valid(p.t3) && p.t2 <= p.t3;
  return close_payload(d, p, valid ? WireError::None : WireError::BadTime);
}

/// One completed exchange. offset: controller minus host clock (ns); delay: round trip minus
/// the controller's turnaround (ns, >= 0); the offset's error is at most delay / 2.
struct ClockSample {
  TimeNs offset = 0;
  TimeNs delay = 0;
};

/// Host side: the sample of a response received at host time t4. BadTime when a stamp is
/// invalid or the stamps are inconsistent (t4 < t1, t3 < t2, or a negative delay).
inline Decoded<ClockSample> clock_sample(const ClockSyncResponse& p, TimeNs t4) noexcept {
  Decoded<ClockSample> d;
  if (!time_valid(p.t1) || !time_valid(p.t2) || !time_valid(p.t3) || !time_valid(t4) ||
      p.t2 > p.t3 || t4 < p.t1) {
    d.error = WireError::BadTime;
    return d;
  }
  const TimeNs delay = (t4 - p.t1) - (p.t3 - p.t2);
  if (delay < 0) {
    d.error = WireError::BadTime;
    return d;
  }
  // Each difference lies in [-2^62, 2^62], their sum in [-2^63 + ..., 2^63 - ...]: no overflow.
  const TimeNs a = p.t2 - p.t1;
  const TimeNs b = p.t3 - t4;
  d.value.offset = a / 2 + b / 2 + (a % 2 + b % 2) / 2;
  d.value.delay = delay;
  return d;
}

/// Keeps the last K samples and estimates the offset from the one of least delay (NTP's
/// clock filter idea). Host-side and allocation-free.
template <std::size_t K>
class ClockOffsetEstimator {
 public:
  void add(const ClockSample& s) noexcept { (void)samples_.push(s); }
  bool has_estimate() const noexcept { return !samples_.empty(); }
  /// The least-delay sample. Precondition: has_estimate().
  ClockSample best() const noexcept {
    ClockSample b = samples_[0];
    for (std::size_t i = 1; i < samples_.size(); ++i)
      if (samples_[i].delay < b.delay) b = samples_[i];
    return b;
  }
  /// Host time to controller time with the current estimate; BadTime when there is no
  /// estimate or the result leaves [0, 2^62].
  Decoded<TimeNs> to_controller(TimeNs host) const noexcept {
    Decoded<TimeNs> d;
    if (!has_estimate() || !time_valid(host)) {
      d.error = WireError::BadTime;
      return d;
    }
    const TimeNs off = best().offset;
    // host in [0, 2^62], |off| <= 2^62: test before adding so the sum cannot overflow.
    if (off > 0 && host > kTimeMax - off) {
      d.error = WireError::BadTime;
      return d;
    }
    const TimeNs c = host + off;
    if (!time_valid(c)) d.error = WireError::BadTime;
    else d.value = c;
    return d;
  }
  void clear() noexcept { samples_.clear(); }

 private:
  RingBuffer<ClockSample, K> samples_;
};

}  // namespace lieact::wire
