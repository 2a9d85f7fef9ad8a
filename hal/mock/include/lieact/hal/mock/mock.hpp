#pragma once
// cmocka mocks of every HAL interface (host unit tests only).
//
// Operations take their result from cmocka's return queue and check their arguments against
// cmocka's expectations, keyed "Mock<Class>_<operation>" so one test can mix mocks:
//   will_return(MockArm_command, HalStatus::Ok);
//   expect_value(MockArm_command, time, 4000000);
//   expect_any(MockArm_command, q);            // or expect_check(..., q, fn, &wanted)
// Every argument named in a mock's comment is checked, so each call needs an expectation for
// each (expect_any when it does not matter), and leftover queued values fail the test: the
// strict cmocka style. Queries (state(), run_state(), counters(), limits(),
// local_endpoint()) return plain settable fields instead, so tests script only operations.
// Output parameters come from the queue too (will_return of a pointer to the value), after
// the status, when the status says the output is valid.
// cmocka.h defines macros such as fail(), which clash with names in standard headers
// (<ios>): include this header after the standard and Eigen headers a test needs.
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/gripper.hpp>
#include <lieact/hal/robot_arm.hpp>
#include <lieact/hal/serial_port.hpp>

#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <csetjmp>

extern "C" {
#include <cmocka.h>
}

namespace lieact::hal::mock_detail {
inline HalStatus status(const char* fn, const char* file, int line) {
  return static_cast<HalStatus>(_mock(fn, file, line));
}
template <typename T>
T value(const char* fn, const char* file, int line) {
  return static_cast<T>(_mock(fn, file, line));
}
template <typename T>
const T& ref(const char* fn, const char* file, int line) {
  return *reinterpret_cast<const T*>(static_cast<std::uintptr_t>(_mock(fn, file, line)));
}
template <typename T>
void check(const char* fn, const char* param, const char* file, int line, T v) {
  _check_expected(fn, param, file, line, static_cast<LargestIntegralType>(v));
}
template <typename T>
void check_ptr(const char* fn, const char* param, const char* file, int line, const T* p) {
  _check_expected(fn, param, file, line, static_cast<LargestIntegralType>(reinterpret_cast<std::uintptr_t>(p)));
}
}  // namespace lieact::hal::mock_detail

#define LIEACT_MOCK_STATUS(fn) ::lieact::hal::mock_detail::status(#fn, __FILE__, __LINE__)
#define LIEACT_MOCK_VALUE(T, fn) ::lieact::hal::mock_detail::value<T>(#fn, __FILE__, __LINE__)
#define LIEACT_MOCK_REF(T, fn) ::lieact::hal::mock_detail::ref<T>(#fn, __FILE__, __LINE__)
#define LIEACT_MOCK_CHECK(fn, param, v) ::lieact::hal::mock_detail::check(#fn, #param, __FILE__, __LINE__, v)
#define LIEACT_MOCK_CHECK_PTR(fn, param, p) ::lieact::hal::mock_detail::check_ptr(#fn, #param, __FILE__, __LINE__, p)

namespace lieact::hal {

/// now(): queued TimeNs. wait_until(deadline): checks `deadline`, queued status.
class MockClock final : public Clock {
 public:
  TimeNs now() const noexcept override { return LIEACT_MOCK_VALUE(TimeNs, MockClock_now); }
  HalStatus wait_until(TimeNs deadline) noexcept override {
    LIEACT_MOCK_CHECK(MockClock_wait_until, deadline, deadline);
    return LIEACT_MOCK_STATUS(MockClock_wait_until);
  }
};

/// start(), read_feedback(out) (then a `const JointFeedback*` when Ok or Fault),
/// command(q, time) (checks `q` as a pointer to the vector, and `time`): queued status.
/// stop() sets state Down; state() returns the field `link`. The last commanded vector is kept.
template <typename S, int N>
class MockArm final : public RobotArm<S, N> {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;
  using Feedback = JointFeedback<S, N>;
  LinkState link = LinkState::Down;
  Vector last_q = Vector::Zero();
  int stops = 0;

  HalStatus start() noexcept override {
    const HalStatus s = LIEACT_MOCK_STATUS(MockArm_start);
    if (s == HalStatus::Ok) link = LinkState::Up;
    return s;
  }
  void stop() noexcept override {
    ++stops;
    link = LinkState::Down;
  }
  LinkState state() const noexcept override { return link; }
  HalStatus read_feedback(JointFeedback<S, N>& out) noexcept override {
    const HalStatus s = LIEACT_MOCK_STATUS(MockArm_read_feedback);
    if (s == HalStatus::Ok || s == HalStatus::Fault) out = LIEACT_MOCK_REF(Feedback, MockArm_read_feedback);
    return s;
  }
  HalStatus command(const Vector& q, TimeNs time) noexcept override {
    LIEACT_MOCK_CHECK_PTR(MockArm_command, q, &q);
    LIEACT_MOCK_CHECK(MockArm_command, time, time);
    last_q = q;
    return LIEACT_MOCK_STATUS(MockArm_command);
  }
};

/// start(), open(), close(), move_to(width, speed), grip(width, force), reset(),
/// poll(now, out) (then a `const GripperStatus*` when Ok): queued status, named arguments
/// checked. limits() returns the field `lim`.
class MockGripper final : public Gripper {
 public:
  GripperLimits lim{0, 85'000, 150'000, 140'000};
  bool running = false;

  HalStatus start() noexcept override {
    const HalStatus s = LIEACT_MOCK_STATUS(MockGripper_start);
    running = running || s == HalStatus::Ok;
    return s;
  }
  void stop() noexcept override { running = false; }
  RunState run_state() const noexcept override { return running ? RunState::Started : RunState::Stopped; }
  GripperLimits limits() const noexcept override { return lim; }
  HalStatus open() noexcept override { return LIEACT_MOCK_STATUS(MockGripper_open); }
  HalStatus close() noexcept override { return LIEACT_MOCK_STATUS(MockGripper_close); }
  HalStatus move_to(Micrometres width, MicrometresPerS speed) noexcept override {
    LIEACT_MOCK_CHECK(MockGripper_move_to, width, width);
    LIEACT_MOCK_CHECK(MockGripper_move_to, speed, speed);
    return LIEACT_MOCK_STATUS(MockGripper_move_to);
  }
  HalStatus grip(Micrometres width, Millinewtons force) noexcept override {
    LIEACT_MOCK_CHECK(MockGripper_grip, width, width);
    LIEACT_MOCK_CHECK(MockGripper_grip, force, force);
    return LIEACT_MOCK_STATUS(MockGripper_grip);
  }
  HalStatus reset() noexcept override { return LIEACT_MOCK_STATUS(MockGripper_reset); }
  HalStatus poll(TimeNs now, GripperStatus& out) noexcept override {
    LIEACT_MOCK_CHECK(MockGripper_poll, now, now);
    const HalStatus s = LIEACT_MOCK_STATUS(MockGripper_poll);
    if (s == HalStatus::Ok) out = LIEACT_MOCK_REF(GripperStatus, MockGripper_poll);
    return s;
  }
};

/// start(bitrate), send(frame) (checks `id` and `dlc`), poll(out) (then a `const CanFrame*`
/// when Ok): queued status. state() and counters() return the fields `bus` and `count`.
class MockCanBus final : public CanBus {
 public:
  BusState bus = BusState::Stopped;
  CanCounters count{};
  CanFrame last_sent{};

  HalStatus start(std::uint32_t bitrate) noexcept override {
    LIEACT_MOCK_CHECK(MockCanBus_start, bitrate, bitrate);
    const HalStatus s = LIEACT_MOCK_STATUS(MockCanBus_start);
    if (s == HalStatus::Ok) bus = BusState::Active;
    return s;
  }
  void stop() noexcept override { bus = BusState::Stopped; }
  BusState state() const noexcept override { return bus; }
  HalStatus send(const CanFrame& frame) noexcept override {
    LIEACT_MOCK_CHECK(MockCanBus_send, id, frame.id);
    LIEACT_MOCK_CHECK(MockCanBus_send, dlc, frame.dlc);
    last_sent = frame;
    return LIEACT_MOCK_STATUS(MockCanBus_send);
  }
  HalStatus poll(CanFrame& out) noexcept override {
    const HalStatus s = LIEACT_MOCK_STATUS(MockCanBus_poll);
    if (s == HalStatus::Ok) out = LIEACT_MOCK_REF(CanFrame, MockCanBus_poll);
    return s;
  }
  CanCounters counters() const noexcept override { return count; }
};

/// open(local) (checks `port`), send_to(peer, data, n) (checks `port` of the peer and `n`),
/// receive(buf, cap, n_out, from) (then a `const MockDatagram*` when Ok, copied into buf):
/// queued status. local_endpoint() returns the field `local`.
struct MockDatagram {
  const std::uint8_t* data;
  std::size_t n;
  Endpoint from;
};
class MockDatagramSocket final : public DatagramSocket {
 public:
  Endpoint local{};
  bool is_open = false;

  HalStatus open(const Endpoint& l) noexcept override {
    LIEACT_MOCK_CHECK(MockDatagramSocket_open, port, l.port);
    const HalStatus s = LIEACT_MOCK_STATUS(MockDatagramSocket_open);
    if (s == HalStatus::Ok) {
      is_open = true;
      if (local.port == 0) local = l;
    }
    return s;
  }
  void close() noexcept override { is_open = false; }
  RunState run_state() const noexcept override { return is_open ? RunState::Started : RunState::Stopped; }
  Endpoint local_endpoint() const noexcept override { return local; }
  HalStatus send_to(const Endpoint& peer, const std::uint8_t*, std::size_t n) noexcept override {
    LIEACT_MOCK_CHECK(MockDatagramSocket_send_to, port, peer.port);
    LIEACT_MOCK_CHECK(MockDatagramSocket_send_to, n, n);
    return LIEACT_MOCK_STATUS(MockDatagramSocket_send_to);
  }
  HalStatus receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept override {
    n_out = 0;
    const HalStatus s = LIEACT_MOCK_STATUS(MockDatagramSocket_receive);
    if (s != HalStatus::Ok) return s;
    const MockDatagram& d = LIEACT_MOCK_REF(MockDatagram, MockDatagramSocket_receive);
    from_out = d.from;
    if (d.n > cap) return HalStatus::Overflow;
    for (std::size_t k = 0; k < d.n; ++k) buf[k] = d.data[k];
    n_out = d.n;
    return s;
  }
};

/// start(baud) (checks `baud`), write(data, n, written) (checks `n`; then a queued count of
/// bytes written), read(buf, cap, got) (then a `const MockBytes*` when Ok or Overflow):
/// queued status. counters() returns the field `count`.
struct MockBytes {
  const std::uint8_t* data;
  std::size_t n;
};
class MockSerialPort final : public SerialPort {
 public:
  SerialCounters count{};
  bool running = false;

  HalStatus start(std::uint32_t baud) noexcept override {
    LIEACT_MOCK_CHECK(MockSerialPort_start, baud, baud);
    const HalStatus s = LIEACT_MOCK_STATUS(MockSerialPort_start);
    running = running || s == HalStatus::Ok;
    return s;
  }
  void stop() noexcept override { running = false; }
  RunState run_state() const noexcept override { return running ? RunState::Started : RunState::Stopped; }
  HalStatus write(const std::uint8_t*, std::size_t n, std::size_t& written) noexcept override {
    LIEACT_MOCK_CHECK(MockSerialPort_write, n, n);
    const HalStatus s = LIEACT_MOCK_STATUS(MockSerialPort_write);
    written = LIEACT_MOCK_VALUE(std::size_t, MockSerialPort_write);
    return s;
  }
  HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override {
    got = 0;
    const HalStatus s = LIEACT_MOCK_STATUS(MockSerialPort_read);
    if (s != HalStatus::Ok && s != HalStatus::Overflow) return s;
    const MockBytes& b = LIEACT_MOCK_REF(MockBytes, MockSerialPort_read);
    for (; got < b.n && got < cap; ++got) buf[got] = b.data[got];
    return s;
  }
  SerialCounters counters() const noexcept override { return count; }
};

}  // namespace lieact::hal
