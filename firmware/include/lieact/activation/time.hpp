#pragma once
#include <cstdint>

/// Time of the activation layer: int64 nanoseconds of the controller's clock.
///
/// Every time value inside lieact is controller time; host tools convert their own clock with
/// the offset from the clock-offset exchange (wire/clock_sync.hpp) before stamping a feature.
/// Valid instants lie in [0, kTimeMax]: the controller clock counts from boot, and the bound
/// 2^62 ns (about 146 years) keeps every difference of two valid instants representable, so
/// no subtraction below can overflow.

namespace lieact {

/// An instant or a duration in nanoseconds of the controller clock.
using TimeNs = std::int64_t;

/// Largest valid instant (2^62 ns).
inline constexpr TimeNs kTimeMax = TimeNs{1} << 62;

/// True when t is a valid instant, 0 <= t <= kTimeMax.
constexpr bool time_valid(TimeNs t) noexcept { return t >= 0 && t <= kTimeMax; }

/// The temporal context t of a feature (thesis eq. 3.1): the closed interval [begin, end]
/// over which the activation was observed or is meant to apply.
/// Invariant of a valid span: 0 <= begin <= end <= kTimeMax. A span with begin == end is an
/// instant.
struct TimeSpan {
  TimeNs begin = 0;
  TimeNs end = 0;

  static constexpr TimeSpan at(TimeNs t) noexcept { return TimeSpan{t, t}; }
  constexpr bool valid() const noexcept {
    return time_valid(begin) && time_valid(end) && begin <= end;
  }
  constexpr TimeNs duration() const noexcept { return end - begin; }
  /// begin + (end - begin) / 2, rounded towards begin (never overflows for valid spans).
  constexpr TimeNs midpoint() const noexcept { return begin + (end - begin) / 2; }
  friend constexpr bool operator==(const TimeSpan&, const TimeSpan&) = default;
};

/// Signed overlap of two valid spans: min(end) - max(begin). Positive: length of the common
/// interval; zero: they touch (or both are the same instant); negative: minus the gap between
/// them. This is the quantity the correspondence test of thesis section 3.2.1 thresholds.
constexpr TimeNs overlap(const TimeSpan& a, const TimeSpan& b) noexcept {
  const TimeNs lo = a.begin > b.begin ? a.begin : b.begin;
  const TimeNs hi = a.end < b.end ? a.end : b.end;
  return hi - lo;
}

/// Average of two valid instants, floor((a + b) / 2), without forming a + b.
constexpr TimeNs time_average(TimeNs a, TimeNs b) noexcept {
  return a < b ? a + (b - a) / 2 : b + (a - b) / 2;
}

/// Averaged temporal context t-bar of a combined feature (thesis eq. 3.17): the span whose
/// begin and end are the averages of the inputs' begins and ends (valid in, valid out).
constexpr TimeSpan average(const TimeSpan& a, const TimeSpan& b) noexcept {
  return TimeSpan{time_average(a.begin, b.begin), time_average(a.end, b.end)};
}

/// Smallest span containing both.
constexpr TimeSpan hull(const TimeSpan& a, const TimeSpan& b) noexcept {
  return TimeSpan{a.begin < b.begin ? a.begin : b.begin, a.end > b.end ? a.end : b.end};
}

/// Result of the controller's freshness check of a received time span.
enum class TimeCheck : std::uint8_t {
  Ok = 0,
  Invalid,  ///< not a valid span (negative, beyond kTimeMax, or begin > end)
  Stale,    ///< ended more than max_age before now
  Future,   ///< begins more than max_lead after now
};

/// Freshness window of received activation, in controller time. A span is accepted when it
/// ends no earlier than now - max_age and begins no later than now + max_lead.
/// Preconditions: 0 <= max_age, max_lead <= kTimeMax.
struct FreshnessWindow {
  TimeNs max_age = 0;
  TimeNs max_lead = 0;
};

/// Classifies span t against the controller time now (a valid instant). The host stamps
/// features in controller time through the clock-offset exchange; a feature whose stamp lies
/// outside the window comes from a stale link, a wrong offset, or a forged sender.
constexpr TimeCheck check_time(const TimeSpan& t, TimeNs now, const FreshnessWindow& w) noexcept {
  if (!t.valid() || !time_valid(now)) return TimeCheck::Invalid;
  if (now - t.end > w.max_age) return TimeCheck::Stale;
  if (t.begin - now > w.max_lead) return TimeCheck::Future;
  return TimeCheck::Ok;
}

}  // namespace lieact
