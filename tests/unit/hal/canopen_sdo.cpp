/// SDO client against the node simulator's SDO server (and against a scripted fake server for
/// the client's own aborts), on the in-memory bus; frame bytes checked against CiA 301 7.2.4.3.
#include <lieact/hal/canopen/node_sim.hpp>
#include <lieact/hal/canopen/sdo_client.hpp>
#include <lieact/hal/sim/sim_can.hpp>
#include <lieact_test/test.hpp>

using namespace lieact;
using namespace lieact::hal;
using namespace lieact::hal::canopen;

namespace {

constexpr TimeNs kMs = 1'000'000;

struct SdoBench {
  SimCanNetwork<3, 32> net;
  GripperNodeSim node{net.endpoint(1)};
  SdoClient client;
  TimeNs now = 0;
  CanFrame last_request{};
  std::uint32_t requests = 0;
  bool use_node = true;
  SdoBench() {
    (void)net.endpoint(0).start(500'000);
    (void)net.endpoint(2).start(500'000);
    (void)node.power_on(0);
    client.attach(&net.endpoint(0), 1, 50 * kMs);
  }
  void step() {
    now += kMs;
    (void)net.deliver(now);
    if (use_node) node.step(now);
    (void)net.deliver(now);
    CanFrame f{};
    while (net.endpoint(2).poll(f) == HalStatus::Ok)
      if (f.id == cob_sdo_rx(1)) {
        last_request = f;
        ++requests;
      }
    while (net.endpoint(0).poll(f) == HalStatus::Ok) (void)client.on_frame(f, now);
    client.tick(now);
  }
  SdoState run(int max_ms = 200) {
    for (int k = 0; k < max_ms && client.busy(); ++k) step();
    return client.state();
  }
  /// Upload of a numeric value; returns the outcome status.
  HalStatus read(std::uint16_t i, std::uint8_t s, std::uint32_t& v) {
    static std::uint8_t buf[8];
    client.clear();
    if (client.upload(i, s, buf, sizeof buf, now) != HalStatus::Ok) return HalStatus::IoError;
    (void)run();
    v = client.value();
    return client.outcome().status;
  }
  HalStatus write(std::uint16_t i, std::uint8_t s, std::uint32_t v, std::size_t n) {
    client.clear();
    if (client.download_value(i, s, v, n, now) != HalStatus::Ok) return HalStatus::IoError;
    (void)run();
    return client.outcome().status;
  }
  bool aborted_with(std::uint32_t code) const {
    return client.state() == SdoState::Failed && client.outcome().status == HalStatus::Fault &&
           client.outcome().server_abort && client.outcome().abort_code == code;
  }
};

bool same(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k)
    if (a[k] != b[k]) return false;
  return true;
}

}  // namespace

LIEACT_TEST(canopen_sdo_expedited_upload_download) {
  SdoBench b;
  std::uint32_t v = 0;
  LIEACT_CHECK(b.read(0x1000, 0, v) == HalStatus::Ok);
  LIEACT_CHECK(v == 0x00020192u);  // CiA 402 device (servo drive)
  // The request on the wire: 0x40, index LE, subindex, 4 reserved zero bytes.
  const CanFrame& r = b.last_request;
  LIEACT_CHECK(r.dlc == 8 && r.data[0] == 0x40 && r.data[1] == 0x00 && r.data[2] == 0x10 && r.data[3] == 0);
  LIEACT_CHECK(b.write(0x6083, 0, 123'456, 4) == HalStatus::Ok);
  LIEACT_CHECK(b.last_request.data[0] == 0x23 && get_u32(&b.last_request.data[4]) == 123'456u);
  LIEACT_CHECK(b.node.find(0x6083, 0)->value == 123'456u);
  LIEACT_CHECK(b.write(0x6040, 0, 0x0006, 2) == HalStatus::Ok && b.last_request.data[0] == 0x2B);
  LIEACT_CHECK(b.write(0x6060, 0, 1, 1) == HalStatus::Ok && b.last_request.data[0] == 0x2F);
  LIEACT_CHECK(b.read(0x6061, 0, v) == HalStatus::Ok && v == 1);
  LIEACT_CHECK(b.client.outcome().size == 1);  // 0x4F: one byte
  LIEACT_CHECK(b.read(0x1018, 0, v) == HalStatus::Ok && v == 4);
}

LIEACT_TEST(canopen_sdo_segmented_upload_and_download) {
  SdoBench b;
  std::uint8_t buf[40] = {};
  LIEACT_CHECK(b.client.upload(0x1008, 0, buf, sizeof buf, b.now) == HalStatus::Ok);
  LIEACT_CHECK(b.run() == SdoState::Done);
  const char* name = "lieact gripper sim";
  LIEACT_CHECK(b.client.outcome().size == 18 && same(buf, reinterpret_cast<const std::uint8_t*>(name), 18));
  LIEACT_CHECK(b.requests == 4);  // initiate + 3 segments of 7, 7, 4 bytes
  LIEACT_CHECK(b.last_request.data[0] == 0x60);  // third segment request: toggles 0, 1, 0 (0x60 0x70 0x60)
  // Round trips through the 32-byte domain 0x2000 for every length 1..32, seeded data.
  lieact::test::Rng rng = lieact::test::rng_for(0xC0);
  for (std::size_t n = 1; n <= 32; ++n) {
    std::uint8_t out[32];
    for (std::size_t k = 0; k < n; ++k) out[k] = static_cast<std::uint8_t>(rng.next_u64());
    b.client.clear();
    LIEACT_CHECK(b.client.download(0x2000, 0, out, n, b.now, true) == HalStatus::Ok);
    LIEACT_CHECK(b.run() == SdoState::Done);
    std::size_t size = 0;
    const std::uint8_t* d = b.node.domain(size);
    LIEACT_CHECK(size == n && same(d, out, n));
    b.client.clear();
    std::uint8_t back[32] = {};
    LIEACT_CHECK(b.client.upload(0x2000, 0, back, sizeof back, b.now) == HalStatus::Ok);
    LIEACT_CHECK(b.run() == SdoState::Done);
    LIEACT_CHECK(b.client.outcome().size == n && same(back, out, n));
  }
  // The client refuses an upload larger than its buffer (abort 0x05040005 to the server).
  b.client.clear();
  std::uint8_t small[8];
  LIEACT_CHECK(b.client.upload(0x1008, 0, small, sizeof small, b.now) == HalStatus::Ok);
  (void)b.run();
  b.step();  // the abort reaches the observer
  LIEACT_CHECK(b.client.state() == SdoState::Failed && b.client.outcome().abort_code == sdo::kAbortOutOfMemory);
  LIEACT_CHECK(!b.client.outcome().server_abort && b.last_request.data[0] == 0x80);
  LIEACT_CHECK(get_u32(&b.last_request.data[4]) == sdo::kAbortOutOfMemory);
}

LIEACT_TEST(canopen_sdo_server_abort_codes) {
  SdoBench b;
  std::uint32_t v = 0;
  LIEACT_CHECK(b.read(0x5000, 0, v) == HalStatus::Fault && b.aborted_with(sdo::kAbortNoObject));
  LIEACT_CHECK(b.read(0x1018, 9, v) == HalStatus::Fault && b.aborted_with(sdo::kAbortNoSubindex));
  LIEACT_CHECK(b.write(0x1000, 0, 1, 4) == HalStatus::Fault && b.aborted_with(sdo::kAbortReadOnly));
  LIEACT_CHECK(b.write(0x6083, 0, 1, 2) == HalStatus::Fault && b.aborted_with(sdo::kAbortLengthLow));
  LIEACT_CHECK(b.write(0x6040, 0, 1, 4) == HalStatus::Fault && b.aborted_with(sdo::kAbortLengthHigh));
  LIEACT_CHECK(b.write(0x6060, 0, 3, 1) == HalStatus::Fault && b.aborted_with(sdo::kAbortRange));
  std::uint8_t big[33] = {};
  b.client.clear();
  LIEACT_CHECK(b.client.download(0x2000, 0, big, sizeof big, b.now) == HalStatus::Ok);
  (void)b.run();
  LIEACT_CHECK(b.aborted_with(sdo::kAbortLengthHigh));
  // PDO rules: no remap while valid; sub0 = 0 first; mappable objects only; 64 bits at most.
  LIEACT_CHECK(b.write(0x1A00, 1, pdo_map_entry(0x6064, 0, 32), 4) == HalStatus::Fault &&
               b.aborted_with(sdo::kAbortIncompatible));
  LIEACT_CHECK(b.write(0x1800, 1, kPdoInvalid | 0x181, 4) == HalStatus::Ok);
  LIEACT_CHECK(b.write(0x1A00, 2, pdo_map_entry(0x6064, 0, 32), 4) == HalStatus::Fault &&
               b.aborted_with(sdo::kAbortIncompatible));  // sub0 still 1
  LIEACT_CHECK(b.write(0x1A00, 0, 0, 1) == HalStatus::Ok);
  LIEACT_CHECK(b.write(0x1A00, 1, pdo_map_entry(0x1000, 0, 32), 4) == HalStatus::Fault &&
               b.aborted_with(sdo::kAbortNotMappable));
  LIEACT_CHECK(b.write(0x1A00, 1, pdo_map_entry(0x6064, 0, 16), 4) == HalStatus::Fault &&
               b.aborted_with(sdo::kAbortNotMappable));  // wrong bit length
  for (std::uint8_t s = 1; s <= 3; ++s) LIEACT_CHECK(b.write(0x1A00, s, pdo_map_entry(0x6064, 0, 32), 4) == HalStatus::Ok);
  LIEACT_CHECK(b.write(0x1A00, 0, 3, 1) == HalStatus::Fault && b.aborted_with(sdo::kAbortPdoLength));  // 96 bits
  LIEACT_CHECK(b.write(0x1A00, 0, 2, 1) == HalStatus::Ok);
  LIEACT_CHECK(b.write(0x1800, 1, 0x20000181u, 4) == HalStatus::Fault && b.aborted_with(sdo::kAbortRange));
  LIEACT_CHECK(b.write(0x1800, 2, 0, 1) == HalStatus::Fault && b.aborted_with(sdo::kAbortRange));
  // Injected abort on the next request, whatever it is.
  b.node.abort_next_sdo(sdo::kAbortDeviceState);
  LIEACT_CHECK(b.read(0x1000, 0, v) == HalStatus::Fault && b.aborted_with(sdo::kAbortDeviceState));
  LIEACT_CHECK(b.read(0x1000, 0, v) == HalStatus::Ok);
}

LIEACT_TEST(canopen_sdo_timeout_sends_abort) {
  SdoBench b;
  b.node.mute_sdo(true);
  std::uint32_t v = 0;
  const TimeNs t0 = b.now;
  LIEACT_CHECK(b.read(0x1000, 0, v) == HalStatus::Timeout);
  LIEACT_CHECK(b.now - t0 >= 50 * kMs && b.now - t0 <= 52 * kMs);  // simulated time: timeout 50 ms
  b.step();
  LIEACT_CHECK(b.last_request.data[0] == 0x80 && get_u32(&b.last_request.data[4]) == sdo::kAbortTimeout);
  LIEACT_CHECK(sdo::index_of(b.last_request) == 0x1000);
  b.node.mute_sdo(false);
  LIEACT_CHECK(b.read(0x1000, 0, v) == HalStatus::Ok && v == 0x00020192u);
}

LIEACT_TEST(canopen_sdo_client_refuses_bad_answers) {
  // A scripted server on endpoint 1 answers whatever the test says.
  SdoBench b;
  b.use_node = false;
  CanBus& server = b.net.endpoint(1);
  auto answer = [&](CanFrame f) {
    (void)server.send(f);
    b.step();
    b.step();  // the client's next request reaches the observer
  };
  std::uint8_t buf[16];
  // 1. Malformed answers (DLC 5, remote, extended) are refused and counted; the transfer goes on.
  LIEACT_CHECK(b.client.upload(0x2000, 0, buf, sizeof buf, b.now) == HalStatus::Ok);
  b.step();
  CanFrame bad = sdo::frame(cob_sdo_tx(1), 0x41, 0x2000, 0, 10);
  bad.dlc = 5;
  answer(bad);
  LIEACT_CHECK(b.client.busy() && b.client.refused() == 1 && b.client.last_error() == FrameError::WrongLength);
  // 2. The right initiate answer, then a segment with the wrong toggle: client aborts 0x05030000.
  answer(sdo::frame(cob_sdo_tx(1), 0x41, 0x2000, 0, 10));
  LIEACT_CHECK(b.client.busy() && b.last_request.data[0] == 0x60);
  CanFrame seg = make_frame(cob_sdo_tx(1), 8);
  seg.data[0] = 0x10;  // toggle 1 where 0 is due
  answer(seg);
  b.step();
  LIEACT_CHECK(b.client.state() == SdoState::Failed && b.client.outcome().abort_code == sdo::kAbortToggle);
  LIEACT_CHECK(b.last_request.data[0] == 0x80 && get_u32(&b.last_request.data[4]) == sdo::kAbortToggle);
  // 3. A download answered with an upload response: command specifier not valid (0x05040001).
  b.client.clear();
  LIEACT_CHECK(b.client.download_value(0x6040, 0, 6, 2, b.now) == HalStatus::Ok);
  b.step();
  answer(sdo::frame(cob_sdo_tx(1), 0x4B, 0x6040, 0, 6));
  b.step();
  LIEACT_CHECK(b.client.outcome().abort_code == sdo::kAbortCommand && !b.client.outcome().server_abort);
  // 4. An answer for another object: refused with a general error abort.
  b.client.clear();
  LIEACT_CHECK(b.client.download_value(0x6040, 0, 6, 2, b.now) == HalStatus::Ok);
  b.step();
  answer(sdo::frame(cob_sdo_tx(1), 0x60, 0x6041, 0, 0));
  LIEACT_CHECK(b.client.state() == SdoState::Failed && b.client.outcome().abort_code == sdo::kAbortGeneral);
  // 5. An upload segment longer than the indicated size: out of memory abort.
  b.client.clear();
  LIEACT_CHECK(b.client.upload(0x2000, 0, buf, sizeof buf, b.now) == HalStatus::Ok);
  b.step();
  answer(sdo::frame(cob_sdo_tx(1), 0x41, 0x2000, 0, 3));
  seg = make_frame(cob_sdo_tx(1), 8);
  seg.data[0] = 0x00;  // 7 bytes, not last
  answer(seg);
  LIEACT_CHECK(b.client.outcome().abort_code == sdo::kAbortOutOfMemory);
  // 6. An answer when nothing is pending is refused, not acted on.
  const std::uint32_t before = b.client.refused();
  answer(sdo::frame(cob_sdo_tx(1), 0x60, 0x6040, 0, 0));
  LIEACT_CHECK(b.client.refused() == before + 1 && b.client.state() == SdoState::Failed);
}
