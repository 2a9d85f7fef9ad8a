#pragma once
/// DatagramSocket contract (lieact/hal/datagram_socket.hpp). Fixture:
///   static constexpr const char* kName;
///   DatagramSocket& a();  DatagramSocket& b();  // two sockets that can reach each other
///   Endpoint any_local();                       // a local endpoint with port 0 (loopback)
///   void settle();
#include <lieact/hal/datagram_socket.hpp>

#include "common.hpp"

namespace lieact::hal::contract {

template <typename F>
struct DatagramContract {
  static HalStatus receive(F& f, DatagramSocket& s, std::uint8_t* buf, std::size_t cap, std::size_t& n,
                           Endpoint& from) {
    for (int k = 0; k < kSettleAttempts; ++k) {
      const HalStatus r = s.receive(buf, cap, n, from);
      if (r != HalStatus::WouldBlock) return r;
      f.settle();
    }
    return HalStatus::WouldBlock;
  }

  static void lifecycle() {
    F f;
    DatagramSocket& s = f.a();
    std::uint8_t b[8] = {};
    std::size_t n = 5;
    Endpoint from;
    LIEACT_CHECK(s.run_state() == RunState::Stopped);
    LIEACT_CHECK(s.send_to(Endpoint::loopback(9), b, 1) == HalStatus::NotStarted);
    LIEACT_CHECK(s.receive(b, sizeof b, n, from) == HalStatus::NotStarted);
    LIEACT_CHECK(s.open(f.any_local()) == HalStatus::Ok);
    LIEACT_CHECK(s.run_state() == RunState::Started);
    LIEACT_CHECK(s.local_endpoint().port != 0);
    LIEACT_CHECK(s.open(f.any_local()) == HalStatus::AlreadyStarted);
    LIEACT_CHECK(s.receive(b, sizeof b, n, from) == HalStatus::WouldBlock);
    s.close();
    s.close();
    LIEACT_CHECK(s.run_state() == RunState::Stopped);
    LIEACT_CHECK(s.open(f.any_local()) == HalStatus::Ok);
    s.close();
  }

  static void bad_arguments() {
    F f;
    DatagramSocket& s = f.a();
    LIEACT_CHECK(s.open(f.any_local()) == HalStatus::Ok);
    static std::uint8_t big[DatagramSocket::kMaxDatagram + 1];
    LIEACT_CHECK(s.send_to(Endpoint::loopback(9), big, 0) == HalStatus::BadArgument);
    LIEACT_CHECK(s.send_to(Endpoint::loopback(9), big, sizeof big) == HalStatus::BadArgument);
    s.close();
  }

  /// Datagrams of 1 byte up to kMaxDatagram arrive whole, once, with the sender's endpoint.
  static void round_trip() {
    F f;
    DatagramSocket& a = f.a();
    DatagramSocket& b = f.b();
    LIEACT_CHECK(a.open(f.any_local()) == HalStatus::Ok);
    LIEACT_CHECK(b.open(f.any_local()) == HalStatus::Ok);
    LIEACT_CHECK(!(a.local_endpoint() == b.local_endpoint()));
    static std::uint8_t out[DatagramSocket::kMaxDatagram];
    static std::uint8_t in[DatagramSocket::kMaxDatagram];
    auto rng = lieact::test::rng_for(0xd6);
    const std::size_t sizes[] = {1, 2, 100, 511, DatagramSocket::kMaxDatagram};
    for (std::size_t n : sizes) {
      fill_random(rng, out, n);
      LIEACT_CHECK(a.send_to(b.local_endpoint(), out, n) == HalStatus::Ok);
      std::size_t got = 0;
      Endpoint from;
      LIEACT_CHECK(receive(f, b, in, sizeof in, got, from) == HalStatus::Ok);
      LIEACT_CHECK(got == n);
      LIEACT_CHECK(from == a.local_endpoint());
      bool same = true;
      for (std::size_t k = 0; k < got && k < n; ++k) same = same && in[k] == out[k];
      LIEACT_CHECK(same);
      f.settle();
      LIEACT_CHECK(b.receive(in, sizeof in, got, from) == HalStatus::WouldBlock);
      // Reply.
      LIEACT_CHECK(b.send_to(from, out, 1) == HalStatus::Ok);
      LIEACT_CHECK(receive(f, a, in, sizeof in, got, from) == HalStatus::Ok);
      LIEACT_CHECK(got == 1 && in[0] == out[0]);
      LIEACT_CHECK(from == b.local_endpoint());
    }
    a.close();
    b.close();
  }

  /// A datagram larger than the buffer is dropped with Overflow and n_out = 0.
  static void too_small_buffer() {
    F f;
    DatagramSocket& a = f.a();
    DatagramSocket& b = f.b();
    LIEACT_CHECK(a.open(f.any_local()) == HalStatus::Ok);
    LIEACT_CHECK(b.open(f.any_local()) == HalStatus::Ok);
    std::uint8_t out[64] = {};
    std::uint8_t in[16] = {};
    LIEACT_CHECK(a.send_to(b.local_endpoint(), out, sizeof out) == HalStatus::Ok);
    LIEACT_CHECK(a.send_to(b.local_endpoint(), out, 8) == HalStatus::Ok);
    std::size_t got = 99;
    Endpoint from;
    LIEACT_CHECK(receive(f, b, in, sizeof in, got, from) == HalStatus::Overflow);
    LIEACT_CHECK(got == 0);
    LIEACT_CHECK(receive(f, b, in, sizeof in, got, from) == HalStatus::Ok);
    LIEACT_CHECK(got == 8);
    a.close();
    b.close();
  }
};

}  // namespace lieact::hal::contract

#define LIEACT_DATAGRAM_CONTRACT(prefix, Fixture)                                                       \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::DatagramContract, Fixture, lifecycle)       \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::DatagramContract, Fixture, bad_arguments)   \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::DatagramContract, Fixture, round_trip)      \
  LIEACT_HAL_CONTRACT_CASE(prefix, ::lieact::hal::contract::DatagramContract, Fixture, too_small_buffer)
