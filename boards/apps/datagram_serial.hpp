#pragma once
// A DatagramSocket presented as the hal::SerialPort the controller node reads and writes
// (`link=udp` on the MPS2 controller images, controller_mps2.cpp; docs/hil.md, "The UDP
// link"): the node, wire v1 / v2, the session layer and the report stay as they are over UART0.
// - read(): the bytes of the received datagrams, in order, as one byte stream (a datagram
//   carries whole COBS frames with their delimiters: lieact_hil --link udp sends one wire frame
//   per datagram). The sender of the newest datagram is the peer the status goes to.
// - write(): bytes are gathered until a frame delimiter (0x00) ends a frame, then the frame is
//   sent as one datagram to the peer (COBS frames start with a delimiter too: a lone delimiter
//   is not sent on its own). Before any datagram arrived there is no peer: the bytes are
//   dropped and counted, as a UART with nothing attached loses them.
// Allocation-free, no exceptions; control-task context only (the socket polls its stack).
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/serial_port.hpp>

namespace lieact::app {

struct DatagramSerialCounters {
  std::uint32_t datagrams_in = 0, datagrams_out = 0;
  std::uint32_t tx_no_peer = 0;   ///< bytes written before any peer was known (dropped)
  std::uint32_t tx_errors = 0;    ///< datagrams the socket refused to send
  std::uint32_t rx_oversize = 0;  ///< datagrams larger than the receive buffer (dropped)
};

/// RxBytes: the largest datagram taken whole; TxBytes: the largest frame gathered before it
/// is sent (a longer run of bytes without a delimiter goes out in TxBytes pieces).
template <std::size_t RxBytes, std::size_t TxBytes>
class DatagramSerial final : public hal::SerialPort {
  static_assert(RxBytes >= 1 && RxBytes <= hal::DatagramSocket::kMaxDatagram, "one datagram");
  static_assert(TxBytes >= 2 && TxBytes <= hal::DatagramSocket::kMaxDatagram, "one datagram");

 public:
  DatagramSerial(hal::DatagramSocket& socket, std::uint16_t local_port) noexcept : sock_(socket), port_(local_port) {}

  /// Opens the socket on the local port (the baud rate is only checked, as a UART's).
  hal::HalStatus start(std::uint32_t baud) noexcept override {
    if (baud == 0) return hal::HalStatus::BadArgument;
    if (started_) return hal::HalStatus::AlreadyStarted;
    const hal::HalStatus s = sock_.open(hal::Endpoint{0, port_});
    if (s != hal::HalStatus::Ok) return s;
    started_ = true;
    return hal::HalStatus::Ok;
  }
  void stop() noexcept override {
    if (started_) sock_.close();
    started_ = false;
  }
  hal::RunState run_state() const noexcept override { return started_ ? hal::RunState::Started : hal::RunState::Stopped; }

  hal::HalStatus write(const std::uint8_t* data, std::size_t n, std::size_t& written) noexcept override {
    written = 0;
    if (!started_) return hal::HalStatus::NotStarted;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t b = data[i];
      tx_[tx_n_++] = b;
      if (b != 0) has_data_ = true;
      if ((b == 0 && has_data_) || tx_n_ == TxBytes) flush();
    }
    written = n;
    return hal::HalStatus::Ok;
  }

  hal::HalStatus read(std::uint8_t* buf, std::size_t cap, std::size_t& got) noexcept override {
    got = 0;
    if (!started_) return hal::HalStatus::NotStarted;
    bool overflow = false;
    while (got < cap) {
      if (rx_at_ == rx_n_) {  // the current datagram is used up: the next one
        std::size_t n = 0;
        hal::Endpoint from{};
        const hal::HalStatus s = sock_.receive(rx_.data(), rx_.size(), n, from);
        if (s == hal::HalStatus::WouldBlock || s == hal::HalStatus::NotStarted) break;
        if (s != hal::HalStatus::Ok) {  // larger than the buffer: lost, like bytes a full UART ring drops
          ++c_.rx_oversize;
          ++rx_overflow_;
          overflow = true;
          continue;
        }
        ++c_.datagrams_in;
        peer_ = from;
        have_peer_ = true;
        rx_n_ = n;
        rx_at_ = 0;
        if (n == 0) continue;
      }
      const std::size_t take = (rx_n_ - rx_at_) < (cap - got) ? (rx_n_ - rx_at_) : (cap - got);
      for (std::size_t k = 0; k < take; ++k) buf[got + k] = rx_[rx_at_ + k];
      rx_at_ += take;
      got += take;
    }
    rx_bytes_ += static_cast<std::uint32_t>(got);
    if (overflow) return hal::HalStatus::Overflow;
    return got > 0 ? hal::HalStatus::Ok : hal::HalStatus::WouldBlock;
  }

  hal::SerialCounters counters() const noexcept override {
    hal::SerialCounters s;
    s.rx_bytes = rx_bytes_;
    s.tx_bytes = tx_bytes_;
    s.rx_overflow = rx_overflow_;
    return s;
  }
  const DatagramSerialCounters& datagram_counters() const noexcept { return c_; }
  bool has_peer() const noexcept { return have_peer_; }
  hal::Endpoint peer() const noexcept { return peer_; }

 private:
  void flush() noexcept {
    if (!have_peer_) {
      c_.tx_no_peer += static_cast<std::uint32_t>(tx_n_);
    } else if (sock_.send_to(peer_, tx_.data(), tx_n_) == hal::HalStatus::Ok) {
      ++c_.datagrams_out;
      tx_bytes_ += static_cast<std::uint32_t>(tx_n_);
    } else {
      ++c_.tx_errors;
    }
    tx_n_ = 0;
    has_data_ = false;
  }

  hal::DatagramSocket& sock_;
  std::uint16_t port_;
  bool started_ = false;
  bool have_peer_ = false;
  hal::Endpoint peer_{};
  std::array<std::uint8_t, RxBytes> rx_{};
  std::size_t rx_n_ = 0, rx_at_ = 0;
  std::array<std::uint8_t, TxBytes> tx_{};
  std::size_t tx_n_ = 0;
  bool has_data_ = false;
  std::uint32_t rx_bytes_ = 0, tx_bytes_ = 0, rx_overflow_ = 0;
  DatagramSerialCounters c_{};
};

}  // namespace lieact::app
