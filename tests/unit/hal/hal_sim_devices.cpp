/// SimGripper, SimCanNetwork, SimSerialLink and SimDatagramNetwork specifics beyond the
/// contracts: exact finger travel, contact and release, arbitration order, wire speed.
#include <lieact/hal/sim/sim.hpp>
#include <lieact_test/test.hpp>

using namespace lieact;
using namespace lieact::hal;

/// Width after time t at speed v is start - floor(v t / 1 s), whatever the poll spacing.
LIEACT_TEST(hal_sim_gripper_exact_travel) {
  SimGripperConfig c;
  c.start_width = 80'000;
  SimGripper g(c);
  LIEACT_CHECK(g.start() == HalStatus::Ok);
  GripperStatus st;
  TimeNs now = 1'000;
  LIEACT_CHECK(g.poll(now, st) == HalStatus::Ok);
  LIEACT_CHECK(g.move_to(10'000, 12'345) == HalStatus::Ok);
  auto rng = test::rng_for(0x61);
  TimeNs elapsed = 0;
  while (elapsed < 3'000'000'000) {
    const TimeNs dt = 1 + static_cast<TimeNs>(rng.below(7'000'000));
    elapsed += dt;
    now += dt;
    LIEACT_CHECK(g.poll(now, st) == HalStatus::Ok);
    const std::int64_t travelled = 12'345 * elapsed / 1'000'000'000;
    LIEACT_CHECK(st.width == 80'000 - travelled);
    LIEACT_CHECK(st.state == GripperState::Moving);
    LIEACT_CHECK(st.time == now);
  }
  now += 10'000'000'000;  // one long gap finishes the move
  LIEACT_CHECK(g.poll(now, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Idle && st.width == 10'000);
}

/// Grip on an object holds with the commanded force at its width; taking the object away
/// lets the fingers close on to the expected width: Lost. A position move blocked by the
/// object reports Holding with the blocked force; opening releases.
LIEACT_TEST(hal_sim_gripper_contact) {
  SimGripperConfig c;
  c.blocked_force = 20'000;
  SimGripper g(c);
  LIEACT_CHECK(g.start() == HalStatus::Ok);
  g.place_object(30'000);
  GripperStatus st;
  TimeNs now = 0;
  LIEACT_CHECK(g.poll(now, st) == HalStatus::Ok);
  LIEACT_CHECK(g.grip(25'000, 50'000) == HalStatus::Ok);
  for (int k = 0; k < 200; ++k) LIEACT_CHECK(g.poll(now += 4'000'000, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Holding);
  LIEACT_CHECK(st.width == 30'000 && st.force == 50'000);
  g.remove_object();
  for (int k = 0; k < 200; ++k) LIEACT_CHECK(g.poll(now += 4'000'000, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Lost && st.width == 25'000 && st.force == 0);

  LIEACT_CHECK(g.open() == HalStatus::Ok);
  for (int k = 0; k < 200; ++k) LIEACT_CHECK(g.poll(now += 4'000'000, st) == HalStatus::Ok);
  g.place_object(40'000);
  LIEACT_CHECK(g.close() == HalStatus::Ok);
  for (int k = 0; k < 200; ++k) LIEACT_CHECK(g.poll(now += 4'000'000, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Holding && st.width == 40'000 && st.force == 20'000);
  LIEACT_CHECK(g.move_to(60'000, 10'000) == HalStatus::Ok);
  LIEACT_CHECK(g.poll(now += 4'000'000, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Moving && st.force == 0);

  g.set_link(false);
  LIEACT_CHECK(g.poll(now, st) == HalStatus::LinkDown);
  LIEACT_CHECK(g.open() == HalStatus::LinkDown);
  g.set_link(true);
  g.stop();
  LIEACT_CHECK(g.start() == HalStatus::Ok);
}

/// Lowest identifier at the head of the nodes' queues wins arbitration; a stopped node receives nothing; the
/// receive stamp is the delivery time.
LIEACT_TEST(hal_sim_can_arbitration) {
  SimCanNetwork<3, 8> net;
  auto& a = net.endpoint(0);
  auto& b = net.endpoint(1);
  auto& c = net.endpoint(2);
  LIEACT_CHECK(a.start(1'000'000) == HalStatus::Ok);
  LIEACT_CHECK(b.start(1'000'000) == HalStatus::Ok);
  CanFrame f;
  f.dlc = 1;
  f.id = 0x300;
  LIEACT_CHECK(a.send(f) == HalStatus::Ok);
  f.id = 0x100;
  LIEACT_CHECK(a.send(f) == HalStatus::Ok);
  f.id = 0x200;
  LIEACT_CHECK(b.send(f) == HalStatus::Ok);
  f.extended = true;  // extended, base identifier 0x080: wins over every standard id above
  f.id = (0x080u << 18) | 5u;
  LIEACT_CHECK(b.send(f) == HalStatus::Ok);
  LIEACT_CHECK(c.start(125'000) == HalStatus::Ok);  // other bitrate: hears nothing
  LIEACT_CHECK(net.deliver(777) == 4u);
  // Each node sends its queue in order; among the queue heads the lowest identifier wins:
  // 0x200 (b) beats 0x300 (a), then b's extended 0x080 beats 0x300, then a's 0x300, 0x100.
  CanFrame in;
  LIEACT_CHECK(a.poll(in) == HalStatus::Ok && in.id == 0x200 && in.time == 777);
  LIEACT_CHECK(a.poll(in) == HalStatus::Ok && in.extended);
  LIEACT_CHECK(b.poll(in) == HalStatus::Ok && in.id == 0x300);
  LIEACT_CHECK(b.poll(in) == HalStatus::Ok && in.id == 0x100);
  LIEACT_CHECK(c.poll(in) == HalStatus::WouldBlock);
  LIEACT_CHECK(net.frames_on_bus() == 4u);
  CanFrame s0, e0, r0;
  s0.id = 0x080;
  e0.extended = true;
  e0.id = 0x080u << 18;
  r0.id = 0x080;
  r0.remote = true;
  LIEACT_CHECK(sim_detail::can_wins(s0, e0) && !sim_detail::can_wins(e0, s0));
  LIEACT_CHECK(sim_detail::can_wins(s0, r0) && !sim_detail::can_wins(r0, s0));
}

/// The wire carries baud / 10 bytes per second; fractions carry over between calls.
LIEACT_TEST(hal_sim_serial_wire_speed) {
  SimSerialLink<256, 256> link;
  LIEACT_CHECK(link.a().start(9600) == HalStatus::Ok);
  LIEACT_CHECK(link.b().start(9600) == HalStatus::Ok);
  std::uint8_t d[200] = {};
  std::size_t w = 0;
  LIEACT_CHECK(link.a().write(d, sizeof d, w) == HalStatus::Ok && w == sizeof d);
  // 960 bytes/s: 100 ms carries 96 bytes, in ten 10 ms slices of 9.6 bytes each.
  std::size_t moved = 0;
  for (int k = 0; k < 10; ++k) moved += link.advance(10'000'000);
  LIEACT_CHECK(moved == 96u);
  LIEACT_CHECK(link.b().rx_pending() == 96u && link.a().tx_pending() == 104u);
  // Bytes towards a stopped end are lost on the wire.
  link.b().stop();
  LIEACT_CHECK(link.transfer() == 104u);
  LIEACT_CHECK(link.b().counters().rx_overflow == 0u);
}

/// UDP semantics: datagrams to nobody or to a full queue are lost and counted; a bound port
/// cannot be bound twice.
LIEACT_TEST(hal_sim_datagram_drops) {
  static SimDatagramNetwork<2, 4> net;
  auto& a = net.socket(0);
  auto& b = net.socket(1);
  LIEACT_CHECK(a.open(Endpoint::loopback(5000)) == HalStatus::Ok);
  LIEACT_CHECK(b.open(Endpoint::loopback(5000)) == HalStatus::IoError);
  LIEACT_CHECK(b.open(Endpoint::loopback(5001)) == HalStatus::Ok);
  const std::uint8_t d[3] = {1, 2, 3};
  LIEACT_CHECK(a.send_to(Endpoint::loopback(6000), d, 3) == HalStatus::Ok);
  LIEACT_CHECK(net.dropped() == 1u);
  for (int k = 0; k < 6; ++k) LIEACT_CHECK(a.send_to(b.local_endpoint(), d, 3) == HalStatus::Ok);
  LIEACT_CHECK(b.rx_pending() == 4u && b.rx_dropped() == 2u && net.delivered() == 4u);
  a.close();
  b.close();
}
