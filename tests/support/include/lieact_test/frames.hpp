#pragma once
#include <cstddef>
#include <cstdint>
#include <lieact/hal/serial_port.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact_test/test.hpp>

/// Test helpers for byte-stream peers: one delimited frame (wire::cobs_frame) written whole
/// on a serial end, as a host or a hostile peer would.
namespace lieact::test {

inline void write_frame_whole(hal::SerialPort& end, const std::uint8_t* f, std::size_t n) {
  std::uint8_t enc[512];  // any test frame, oversized ones included
  const wire::CobsResult r = wire::cobs_frame(f, n, enc, sizeof enc);
  LIEACT_CHECK(r.ok());
  std::size_t w = 0;
  LIEACT_CHECK(end.write(enc, r.size, w) == hal::HalStatus::Ok && w == r.size);
}

}  // namespace lieact::test
