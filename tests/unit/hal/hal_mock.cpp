/// How the cmocka mocks are used: a small piece of control logic written against the HAL
/// interfaces is tested with scripted device answers and checked arguments (host only).
#include <lieact/hal/mock/mock.hpp>
#include <lieact_test/test.hpp>

using namespace lieact;
using namespace lieact::hal;

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

/// The logic under test: read the newest sample and command it shifted by dq; on a lost link
/// stop the arm; with no new sample do nothing.
HalStatus nudge(RobotArm<double, 6>& arm, const Vec6& dq, TimeNs now) {
  JointFeedback<double, 6> fb;
  const HalStatus s = arm.read_feedback(fb);
  if (s == HalStatus::LinkDown) {
    arm.stop();
    return s;
  }
  if (s != HalStatus::Ok) return s;
  return arm.command(fb.q + dq, now);
}

/// cmocka checker: the commanded vector (passed as a pointer) equals the expected one.
int vector_is(const LargestIntegralType value, const LargestIntegralType wanted) {
  const auto* q = reinterpret_cast<const Vec6*>(static_cast<std::uintptr_t>(value));
  const auto* w = reinterpret_cast<const Vec6*>(static_cast<std::uintptr_t>(wanted));
  return (*q - *w).cwiseAbs().maxCoeff() < 1e-12 ? 1 : 0;
}

}  // namespace

LIEACT_TEST(hal_mock_arm_commands_feedback_plus_increment) {
  MockArm<double, 6> arm;
  will_return(MockArm_start, HalStatus::Ok);
  LIEACT_CHECK(arm.start() == HalStatus::Ok);

  static JointFeedback<double, 6> fb;
  fb.q << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  static Vec6 dq = Vec6::Constant(0.01);
  static Vec6 wanted = fb.q + dq;
  will_return(MockArm_read_feedback, HalStatus::Ok);
  will_return(MockArm_read_feedback, &fb);
  expect_check(MockArm_command, q, vector_is, &wanted);
  expect_value(MockArm_command, time, 4'000'000);
  will_return(MockArm_command, HalStatus::Ok);
  LIEACT_CHECK(nudge(arm, dq, 4'000'000) == HalStatus::Ok);
  LIEACT_CHECK(arm.last_q.isApprox(wanted));
}

LIEACT_TEST(hal_mock_arm_no_sample_no_command_lost_link_stops) {
  MockArm<double, 6> arm;
  arm.link = LinkState::Up;
  will_return(MockArm_read_feedback, HalStatus::WouldBlock);  // no command expected
  LIEACT_CHECK(nudge(arm, Vec6::Zero(), 0) == HalStatus::WouldBlock);
  will_return(MockArm_read_feedback, HalStatus::LinkDown);
  LIEACT_CHECK(nudge(arm, Vec6::Zero(), 0) == HalStatus::LinkDown);
  LIEACT_CHECK(arm.stops == 1 && arm.state() == LinkState::Down);
}

LIEACT_TEST(hal_mock_gripper_and_clock) {
  MockGripper g;
  will_return(MockGripper_start, HalStatus::Ok);
  LIEACT_CHECK(g.start() == HalStatus::Ok);
  expect_value(MockGripper_grip, width, 20'000);
  expect_value(MockGripper_grip, force, 30'000);
  will_return(MockGripper_grip, HalStatus::Ok);
  LIEACT_CHECK(g.grip(20'000, 30'000) == HalStatus::Ok);
  static GripperStatus held{GripperState::Holding, 31'000, 30'000, 0, 8'000'000};
  expect_value(MockGripper_poll, now, 8'000'000);
  will_return(MockGripper_poll, HalStatus::Ok);
  will_return(MockGripper_poll, &held);
  GripperStatus st;
  LIEACT_CHECK(g.poll(8'000'000, st) == HalStatus::Ok);
  LIEACT_CHECK(st.state == GripperState::Holding && st.width == 31'000);

  MockClock c;
  will_return(MockClock_now, TimeNs{1'000});
  expect_value(MockClock_wait_until, deadline, 5'000);
  will_return(MockClock_wait_until, HalStatus::Ok);
  LIEACT_CHECK(c.wait_until(c.now() + 4'000) == HalStatus::Ok);
}

LIEACT_TEST(hal_mock_buses) {
  MockCanBus can;
  expect_value(MockCanBus_start, bitrate, 500'000);
  will_return(MockCanBus_start, HalStatus::Ok);
  LIEACT_CHECK(can.start(500'000) == HalStatus::Ok);
  CanFrame f;
  f.id = 0x601;
  f.dlc = 8;
  expect_value(MockCanBus_send, id, 0x601);
  expect_value(MockCanBus_send, dlc, 8);
  will_return(MockCanBus_send, HalStatus::WouldBlock);
  LIEACT_CHECK(can.send(f) == HalStatus::WouldBlock);
  static CanFrame reply;
  reply.id = 0x581;
  will_return(MockCanBus_poll, HalStatus::Ok);
  will_return(MockCanBus_poll, &reply);
  LIEACT_CHECK(can.poll(f) == HalStatus::Ok && f.id == 0x581);

  MockSerialPort serial;
  expect_value(MockSerialPort_start, baud, 115200);
  will_return(MockSerialPort_start, HalStatus::Ok);
  LIEACT_CHECK(serial.start(115200) == HalStatus::Ok);
  const std::uint8_t out[5] = {1, 2, 3, 4, 5};
  std::size_t n = 0;
  expect_value(MockSerialPort_write, n, 5);
  will_return(MockSerialPort_write, HalStatus::WouldBlock);
  will_return(MockSerialPort_write, 3);
  LIEACT_CHECK(serial.write(out, 5, n) == HalStatus::WouldBlock && n == 3);

  MockDatagramSocket udp;
  expect_value(MockDatagramSocket_open, port, 0);
  will_return(MockDatagramSocket_open, HalStatus::Ok);
  LIEACT_CHECK(udp.open(Endpoint::loopback(0)) == HalStatus::Ok);
  static const std::uint8_t payload[3] = {7, 8, 9};
  static MockDatagram d{payload, 3, Endpoint::loopback(4000)};
  will_return(MockDatagramSocket_receive, HalStatus::Ok);
  will_return(MockDatagramSocket_receive, &d);
  std::uint8_t in[2];
  Endpoint from;
  LIEACT_CHECK(udp.receive(in, sizeof in, n, from) == HalStatus::Overflow);  // too small
  LIEACT_CHECK(n == 0 && from.port == 4000);
}
