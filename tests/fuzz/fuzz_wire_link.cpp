/// libFuzzer target: the controller's communication side (hal/wire_link.hpp) on an arbitrary
/// byte stream arriving through a simulated serial link in arbitrary chunks. Invariants: every
/// complete frame is accounted for exactly once (handed on, answered, unexpected, or rejected
/// with a reason), items handed to the sink decoded cleanly (finite values, valid spans), and
/// whatever the controller sends back is well-formed COBS.
#include "fuzz_common.hpp"

#include <lieact/hal/sim/sim.hpp>
#include <lieact/hal/wire_link.hpp>

#include <cmath>

namespace {

struct Sink {
  std::uint64_t items = 0;
  bool push_feature(const lieact::wire::FeatureMessage<double>& m) {
    LIEACT_FUZZ_REQUIRE(m.feature.t.valid());
    for (int i = 0; i < 6; ++i) LIEACT_FUZZ_REQUIRE(std::isfinite(m.feature.s(i)));
    ++items;
    return (items % 7) != 0;  // refuse some: a full inbox is counted, not lost silently
  }
  bool push_command(const lieact::wire::Command<double>& c) {
    LIEACT_FUZZ_REQUIRE(lieact::time_valid(c.stamp));
    ++items;
    return (items % 7) != 0;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lieact::hal;
  static SimSerialLink<8192, 8192> link;
  link.a().stop();
  link.b().stop();
  LIEACT_FUZZ_REQUIRE(link.a().start(1) == HalStatus::Ok && link.b().start(1) == HalStatus::Ok);
  SimClock clock(1000);
  Sink sink;
  WireLink<double, Sink> wl(link.a(), clock, sink);
  // The first byte chooses the chunk size, so frames straddle polls in every way.
  const std::size_t chunk = size > 0 ? 1u + data[0] % 97u : 1u;
  for (std::size_t at = size > 0 ? 1 : 0; at < size; at += chunk) {
    const std::size_t n = size - at < chunk ? size - at : chunk;
    std::size_t w = 0;
    static_cast<void>(link.b().write(data + at, n, w));
    link.transfer();
    wl.poll();
    static_cast<void>(clock.advance(7'110'000));
  }
  const WireLinkCounters& c = wl.counters();
  LIEACT_FUZZ_REQUIRE(c.bytes_in <= size);
  LIEACT_FUZZ_REQUIRE(c.features + c.commands == sink.items);
  LIEACT_FUZZ_REQUIRE(c.sink_full <= sink.items);
  // A clock request whose answer did not fit would be counted in tx_short; none here (the
  // transmit ring holds every answer of one input).
  LIEACT_FUZZ_REQUIRE(c.frames_in == c.features + c.commands + c.clock_requests + c.unexpected + c.rejected_total());
  // What came back decodes as COBS frames of clock responses only.
  link.transfer();
  lieact::wire::CobsStreamDecoder<300> d;
  std::uint8_t buf[256];
  std::size_t got = 0;
  std::uint64_t answers = 0;
  while (link.b().read(buf, sizeof buf, got) == HalStatus::Ok) {
    for (std::size_t i = 0; i < got; ++i) {
      const auto ev = d.feed(buf[i]);
      LIEACT_FUZZ_REQUIRE(ev != decltype(d)::Event::Error);
      if (ev == decltype(d)::Event::Frame) {
        LIEACT_FUZZ_REQUIRE(lieact::wire::decode_clock_response(d.frame(), d.frame_size()).ok());
        ++answers;
      }
    }
  }
  LIEACT_FUZZ_REQUIRE(answers == c.clock_requests);
  return 0;
}
