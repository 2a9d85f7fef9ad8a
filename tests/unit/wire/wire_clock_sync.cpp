/// The clock-offset exchange of protocol version 1: golden request/response frames, the
/// offset and delay arithmetic (exact on constructed exchanges, bounded by delay / 2 under
/// asymmetric paths), the estimator's least-delay choice, and every rejection reason.

#include <lieact/activation/time.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include "wire_support.hpp"

#include <cstdint>
#include <cstring>

using namespace lieact;
using namespace lieact::wire;
using lieact::test::Rng;
using lieact::test::rng_for;

namespace {

using lieact::test::cases;
using lieact::test::bytes_equal;

using lieact::wire_test::refresh_crc;

// Request, sequence 0x01020304, t1 = 123456789 ns.
const std::uint8_t kRequestGolden[] = {
    0x01, 0x04, 0x08, 0x00, 0x04, 0x03, 0x02, 0x01,  // version 1, type 4, length 8, seq
    0x15, 0xCD, 0x5B, 0x07, 0x00, 0x00, 0x00, 0x00,  // t1 = 123456789
    0xDC, 0x66, 0x0A, 0x4C,                          // CRC-32C
};

// Response to it: t2 = 5 000 000 000 ns, t3 = 5 000 001 000 ns.
const std::uint8_t kResponseGolden[] = {
    0x01, 0x05, 0x18, 0x00, 0x04, 0x03, 0x02, 0x01,  // version 1, type 5, length 24, seq
    0x15, 0xCD, 0x5B, 0x07, 0x00, 0x00, 0x00, 0x00,  // t1 (echo)
    0x00, 0xF2, 0x05, 0x2A, 0x01, 0x00, 0x00, 0x00,  // t2 = 5e9
    0xE8, 0xF5, 0x05, 0x2A, 0x01, 0x00, 0x00, 0x00,  // t3 = 5e9 + 1000
    0xD5, 0xBD, 0x2B, 0x36,                          // CRC-32C
};

}  // namespace

LIEACT_TEST(clock_sync_golden_frames) {
  std::uint8_t out[kMaxFrameSize];
  Encoded e = encode_clock_request(ClockSyncRequest{123456789}, 0x01020304u, out, sizeof out);
  LIEACT_CHECK(e.ok() && bytes_equal(out, e.size, kRequestGolden, sizeof kRequestGolden));
  const auto q = decode_clock_request(kRequestGolden, sizeof kRequestGolden);
  LIEACT_CHECK(q.ok() && q.value.t1 == 123456789 && q.sequence == 0x01020304u);
  const ClockSyncResponse p = answer(q.value, 5000000000ll, 5000001000ll);
  e = encode_clock_response(p, q.sequence, out, sizeof out);
  LIEACT_CHECK(e.ok() && bytes_equal(out, e.size, kResponseGolden, sizeof kResponseGolden));
  const auto r = decode_clock_response(kResponseGolden, sizeof kResponseGolden);
  LIEACT_CHECK(r.ok() && r.value.t1 == 123456789 && r.value.t2 == 5000000000ll &&
               r.value.t3 == 5000001000ll);
}

LIEACT_TEST(clock_sync_rejections) {
  std::uint8_t f[64];
  std::memcpy(f, kRequestGolden, sizeof kRequestGolden);
  LIEACT_CHECK(decode_clock_request(f, 7).error == WireError::Truncated);
  LIEACT_CHECK(decode_clock_request(f, sizeof kRequestGolden - 1).error == WireError::Truncated);
  LIEACT_CHECK(decode_clock_request(f, sizeof kRequestGolden + 1).error == WireError::Oversized);
  f[0] = 3;
  LIEACT_CHECK(decode_clock_request(f, sizeof kRequestGolden).error == WireError::WrongVersion);
  f[0] = 1;
  f[9] ^= 1;
  LIEACT_CHECK(decode_clock_request(f, sizeof kRequestGolden).error == WireError::BadCrc);
  f[9] ^= 1;
  f[15] = 0x80;  // t1 negative
  refresh_crc(f, sizeof kRequestGolden);
  LIEACT_CHECK(decode_clock_request(f, sizeof kRequestGolden).error == WireError::BadTime);
  LIEACT_CHECK(decode_clock_response(kRequestGolden, sizeof kRequestGolden).error ==
               WireError::WrongType);
  std::memcpy(f, kRequestGolden, 8);
  f[2] = 0;  // zero-length request
  refresh_crc(f, 12);
  LIEACT_CHECK(decode_clock_request(f, 12).error == WireError::BadLength);

  std::memcpy(f, kResponseGolden, sizeof kResponseGolden);
  // t2 > t3.
  f[8 + 8] = 0xE9;
  f[8 + 9] = 0xF5;
  refresh_crc(f, sizeof kResponseGolden);
  LIEACT_CHECK(decode_clock_response(f, sizeof kResponseGolden).error == WireError::BadTime);
  std::memcpy(f, kResponseGolden, sizeof kResponseGolden);
  f[8 + 23] = 0x41;  // t3 beyond 2^62
  refresh_crc(f, sizeof kResponseGolden);
  LIEACT_CHECK(decode_clock_response(f, sizeof kResponseGolden).error == WireError::BadTime);
  std::memcpy(f, kResponseGolden, sizeof kResponseGolden);
  f[2] = 16;
  refresh_crc(f, 28);
  LIEACT_CHECK(decode_clock_response(f, 28).error == WireError::BadLength);

  std::uint8_t out[kMaxFrameSize];
  LIEACT_CHECK(encode_clock_request(ClockSyncRequest{-1}, 0, out, sizeof out).error == WireError::BadTime);
  LIEACT_CHECK(encode_clock_request(ClockSyncRequest{1}, 0, out, 19).error == WireError::BufferTooSmall);
  LIEACT_CHECK(encode_clock_response(ClockSyncResponse{1, 5, 4}, 0, out, sizeof out).error == WireError::BadTime);
  LIEACT_CHECK(encode_clock_response(ClockSyncResponse{1, 4, 5}, 0, out, 35).error == WireError::BufferTooSmall);
}

LIEACT_TEST(clock_sync_offset_and_delay) {
  // Controller = host + 5 s; one-way delays 300 ns out, 300 ns back; turnaround 1000 ns.
  const TimeNs off = 5000000000ll;
  ClockSyncResponse p{1000, 1000 + 300 + off, 1000 + 300 + off + 1000};
  Decoded<ClockSample> s = clock_sample(p, 1000 + 300 + 1000 + 300);
  LIEACT_CHECK(s.ok() && s.value.offset == off && s.value.delay == 600);
  // Negative offset (controller booted after the host's epoch).
  p = ClockSyncResponse{9000000, 1000 + 300, 1000 + 300 + 50};
  s = clock_sample(p, 9000000 + 650);
  LIEACT_CHECK(s.ok() && s.value.offset == 1300 - 9000300 && s.value.delay == 600);
  // Extremes: no overflow.
  s = clock_sample(ClockSyncResponse{0, kTimeMax, kTimeMax}, 0);
  LIEACT_CHECK(s.ok() && s.value.offset == kTimeMax && s.value.delay == 0);
  s = clock_sample(ClockSyncResponse{kTimeMax, 0, 0}, kTimeMax);
  LIEACT_CHECK(s.ok() && s.value.offset == -kTimeMax);
  // Inconsistent stamps.
  LIEACT_CHECK(clock_sample(ClockSyncResponse{10, 5, 4}, 20).error == WireError::BadTime);
  LIEACT_CHECK(clock_sample(ClockSyncResponse{10, 5, 6}, 9).error == WireError::BadTime);
  LIEACT_CHECK(clock_sample(ClockSyncResponse{10, 0, 100}, 20).error == WireError::BadTime);
  LIEACT_CHECK(clock_sample(ClockSyncResponse{-1, 0, 0}, 20).error == WireError::BadTime);

  // Asymmetric random paths: |estimate - truth| <= delay / 2 always.
  Rng rng = rng_for(501);
  bool ok = true;
  for (int i = 0; i < cases(5000, 500); ++i) {
    const TimeNs truth = static_cast<TimeNs>(rng.next_u64() >> 34) - (TimeNs{1} << 29);
    const TimeNs t1 = (TimeNs{1} << 31) + static_cast<TimeNs>(rng.below(1u << 30));
    const TimeNs up = rng.below(1000000);
    const TimeNs turn = rng.below(100000);
    const TimeNs down = rng.below(1000000);
    const ClockSyncResponse r{t1, t1 + up + truth, t1 + up + truth + turn};
    const auto c = clock_sample(r, t1 + up + turn + down);
    const TimeNs err = c.value.offset - truth;
    ok = ok && c.ok() && c.value.delay == up + down && 2 * (err < 0 ? -err : err) <= c.value.delay + 1;
  }
  LIEACT_CHECK(ok);
}

LIEACT_TEST(clock_offset_estimator_least_delay) {
  ClockOffsetEstimator<4> est;
  LIEACT_CHECK(!est.has_estimate());
  LIEACT_CHECK(est.to_controller(100).error == WireError::BadTime);
  est.add(ClockSample{1000, 500});
  est.add(ClockSample{1200, 100});
  est.add(ClockSample{900, 300});
  LIEACT_CHECK(est.best().offset == 1200);
  const auto c = est.to_controller(50);
  LIEACT_CHECK(c.ok() && c.value == 1250);
  // The best sample ages out after K newer ones.
  for (int i = 0; i < 4; ++i) est.add(ClockSample{700 + i, 200 + i});
  LIEACT_CHECK(est.best().offset == 700);
  LIEACT_CHECK(est.to_controller(-1).error == WireError::BadTime);
  est.clear();
  est.add(ClockSample{-100, 0});
  LIEACT_CHECK(est.to_controller(50).error == WireError::BadTime);  // before controller boot
  est.clear();
  est.add(ClockSample{kTimeMax, 0});
  LIEACT_CHECK(est.to_controller(kTimeMax).error == WireError::BadTime);  // would overflow
  LIEACT_CHECK(est.to_controller(0).ok());
}
