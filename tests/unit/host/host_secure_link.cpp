/// The host end of wire v2 (host/secure_link.hpp) against the controller's end (SessionPort +
/// the unchanged WireLink) over a real socket pair: handshake, a clock-offset exchange, a
/// command, authenticated status; a raw v1 command from the host side is not acted on, and a
/// raw v1 "stopped" status from the controller's side is not believed.
#include <lieact/hal/posix/serial.hpp>
#include <lieact/hal/session_port.hpp>
#include <lieact/hal/sim/sim.hpp>
#include <lieact/hal/wire_link.hpp>
#include <lieact/host/secure_link.hpp>
#include <lieact/wire/clock_sync.hpp>
#include <lieact_test/test.hpp>
#include <lieact_test/frames.hpp>

#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <vector>

using namespace lieact;

namespace {

struct Sink {
  int commands = 0;
  bool push_feature(const wire::FeatureMessage<double>&) { return true; }
  bool push_command(const wire::Command<double>&) {
    ++commands;
    return true;
  }
};

struct Nonces final : hal::NonceSource {
  std::uint8_t n = 0;
  bool fill(std::uint8_t* out, std::size_t len) noexcept override {
    for (std::size_t i = 0; i < len; ++i) out[i] = static_cast<std::uint8_t>(++n * 13);
    return true;
  }
};

host::SessionKey test_key() {
  std::ifstream f(LIEACT_TEST_KEY_FILE);
  std::stringstream t;
  t << f.rdbuf();
  host::SessionKey k;
  std::string e;
  LIEACT_CHECK(host::parse_session_key(t.str(), k, e));
  return k;
}

}  // namespace

LIEACT_TEST(secure_link_against_session_port) {
  int sv[2];
  LIEACT_CHECK(::socketpair(AF_UNIX, SOCK_STREAM, 0, sv) == 0);
  host::stream::Link link(sv[0], false, "socketpair");
  const host::SessionKey key = test_key();
  host::SecureLink sl(link, key);

  hal::FdSerialPort raw(sv[1]);
  LIEACT_CHECK(raw.start(115200) == hal::HalStatus::Ok);
  wire::Session<wire::HmacSha256> ctrl(wire::Role::Controller);
  LIEACT_CHECK(ctrl.set_key(key.key_id, key.bytes, key.size));
  Nonces nonces;
  hal::SessionPort<wire::HmacSha256> port(raw, ctrl, nonces);
  hal::SimClock clock(5000);
  Sink sink;
  hal::WireLink<double, Sink> wl(port, clock, sink);

  std::vector<std::vector<std::uint8_t>> got;
  std::vector<wire::SessionError> refused;
  auto on_frame = [&](const std::uint8_t* f, std::size_t n) { got.emplace_back(f, f + n); };
  auto on_refused = [&](wire::SessionError e) { refused.push_back(e); };
  auto exchange = [&] {
    for (int k = 0; k < 5; ++k) {
      wl.poll();
      LIEACT_CHECK(sl.poll(20'000'000, on_frame, on_refused));
    }
  };

  sl.start_handshake();
  exchange();
  LIEACT_CHECK(sl.established());
  std::uint8_t inner[wire::kMaxFrameSize];
  const wire::Encoded q = wire::encode_clock_request(wire::ClockSyncRequest{77}, 1, inner, sizeof inner);
  LIEACT_CHECK(q.ok());
  sl.send_frame(inner, q.size);
  exchange();
  LIEACT_CHECK(got.size() == 1);
  if (got.size() == 1) {
    const auto r = wire::decode_clock_response(got[0].data(), got[0].size());
    LIEACT_CHECK(r.ok() && r.value.t1 == 77);
  }
  wire::Command<double> c;
  c.kind = wire::CommandKind::Stop;
  const wire::Encoded ec = wire::encode_command(c, 2, inner, sizeof inner);
  sl.send_frame(inner, ec.size);
  link.send_frame(inner, ec.size);  // the same command, raw v1: not acted on
  exchange();
  LIEACT_CHECK(sink.commands == 1);
  LIEACT_CHECK(port.session_counters().v1_refused == 1);

  wire::Status<double> st;
  st.state = wire::WireState::Moving;
  LIEACT_CHECK(wl.publish(st));
  exchange();
  LIEACT_CHECK(got.size() == 2);
  if (got.size() == 2) {
    const auto s = wire::decode_status<double>(got[1].data(), got[1].size());
    LIEACT_CHECK(s.ok() && s.value.state == wire::WireState::Moving);
  }
  // A raw v1 "stopped" written on the controller's line is refused by the host.
  st.state = wire::WireState::Stopped;
  const wire::Encoded es = wire::encode_status(st, 9, inner, sizeof inner);
  test::write_frame_whole(raw, inner, es.size);
  exchange();
  LIEACT_CHECK(got.size() == 2);
  LIEACT_CHECK(refused.size() == 1 && !refused.empty() && refused[0] == wire::SessionError::WrongVersion);
  LIEACT_CHECK(sl.counters().opened == 2);
}
