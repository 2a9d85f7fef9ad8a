/// POSIX backend specifics (host only): the UDP loopback guard, pty naming, fd errors.
#include <lieact/hal/posix/posix_clock.hpp>
#include <lieact/hal/posix/serial.hpp>
#include <lieact/hal/posix/udp_socket.hpp>
#include <lieact_test/test.hpp>

#include <cstring>

using namespace lieact::hal;

/// Without explicit permission nothing outside 127.0.0.0/8 is bound or sent to.
LIEACT_TEST(hal_posix_udp_loopback_guard) {
  UdpSocket s;
  LIEACT_CHECK(s.open(Endpoint{0, 0}) == HalStatus::BadArgument);            // INADDR_ANY
  LIEACT_CHECK(s.open(Endpoint{0xC0A80001u, 0}) == HalStatus::BadArgument);  // 192.168.0.1
  LIEACT_CHECK(s.run_state() == RunState::Stopped);
  LIEACT_CHECK(s.open(Endpoint{0x7F000002u, 0}) == HalStatus::Ok);          // 127.0.0.2
  const std::uint8_t d[1] = {0};
  LIEACT_CHECK(s.send_to(Endpoint{0x08080808u, 53}, d, 1) == HalStatus::BadArgument);
  LIEACT_CHECK(s.send_to(Endpoint{0xE0000001u, 9}, d, 1) == HalStatus::BadArgument);  // multicast
  LIEACT_CHECK(s.send_to(Endpoint::loopback(0), d, 1) == HalStatus::BadArgument);       // port 0
  s.close();
  LIEACT_CHECK(UdpSocket::is_loopback(0x7FFFFFFFu) && !UdpSocket::is_loopback(0x80000000u));
}

/// Binding a port that is taken is IoError with the errno kept.
LIEACT_TEST(hal_posix_udp_port_in_use) {
  UdpSocket a, b;
  LIEACT_CHECK(a.open(Endpoint::loopback(0)) == HalStatus::Ok);
  LIEACT_CHECK(b.open(a.local_endpoint()) == HalStatus::IoError);
  LIEACT_CHECK(b.last_errno() != 0);
}

LIEACT_TEST(hal_posix_pty_and_fd) {
  PtySerialPort pty;
  LIEACT_CHECK(std::strncmp(pty.slave_name(), "/dev/pts/", 9) == 0);
  LIEACT_CHECK(pty.fd() >= 0);
  FdSerialPort none(-1);
  LIEACT_CHECK(none.start(115200) == HalStatus::IoError);
  LIEACT_CHECK(FdSerialPort::open_path("") == -1);
  LIEACT_CHECK(FdSerialPort::open_path(nullptr) == -1);
}

/// Ordering only: the clock starts near zero and a wait for a deadline ends after it.
LIEACT_TEST(hal_posix_clock_epoch) {
  PosixClock c;
  const lieact::TimeNs t0 = c.now();
  LIEACT_CHECK(t0 >= 0);
  LIEACT_CHECK(c.epoch() > 0);
  LIEACT_CHECK(c.wait_until(t0 + 50'000) == HalStatus::Ok);
  LIEACT_CHECK(c.now() >= t0 + 50'000);
}
