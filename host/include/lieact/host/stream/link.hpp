#pragma once
/// Host side of a controller link: a byte stream (unix socket, TCP on 127.0.0.1, pseudo-
/// terminal) carrying COBS-framed wire frames, or UDP on 127.0.0.1 carrying one frame per
/// datagram (docs/wire.md, "Links"). Host code: OS calls, heap and exceptions are fine here.
///
/// Link specs (open_link):
///   unix:<path>         connect to a listening unix stream socket
///   unix-listen:<path>  create <path>, listen, accept one peer (e.g. QEMU with
///                       LIEACT_QEMU_UART=unix:<path> connects to it)
///   tcp:<port>          connect to 127.0.0.1:<port>
///   tcp-listen:<port>   listen on 127.0.0.1:<port>, accept one peer
///   udp:<port>          datagrams to 127.0.0.1:<port> (from an ephemeral local port)
///   udp-cobs:<port>     the byte stream's COBS frames over datagrams to 127.0.0.1:<port>, one
///                       frame per datagram (the MPS2 controller images' link=udp through
///                       QEMU's user-mode network, docs/hil.md "The UDP link")
///   pty:<path> or a path starting with /dev/   open a terminal in raw mode (8N1, no echo)
/// Only loopback addresses are ever used.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <lieact/wire/cobs.hpp>
#include <lieact/wire/frames.hpp>

namespace lieact::host::stream {

struct LinkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// COBS-encodes one frame between two 0x00 delimiters (the leading one ends any noise before it).
std::vector<std::uint8_t> cobs_frame(const std::uint8_t* frame, std::size_t n);

/// Byte-stream deframer: feed any chunks, get whole frames (decoded COBS) or COBS errors.
class Deframer {
 public:
  using FrameFn = std::function<void(const std::uint8_t*, std::size_t)>;
  using ErrorFn = std::function<void(wire::CobsError)>;
  void feed(const std::uint8_t* data, std::size_t n, const FrameFn& on_frame, const ErrorFn& on_error);
  void reset() { dec_.reset(); }

 private:
  // A frame is at most 144 bytes (146 encoded); the slack lets oversized frames reach the
  // wire decoder, which names them (Oversized) rather than the deframer.
  wire::CobsStreamDecoder<512> dec_;
};

class Link {
 public:
  /// Takes ownership of fd. datagram: one frame per datagram, no COBS. cobs_datagrams (on a
  /// UDP socket, datagram false): the stream's COBS frames, each sent as one datagram, raw bytes
  /// in datagrams of at most kMaxRawDatagram; received datagrams feed the deframer.
  Link(int fd, bool datagram, std::string description, bool cobs_datagrams = false);
  static constexpr std::size_t kMaxRawDatagram = 512;
  ~Link();
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  /// Sends one wire frame (COBS + delimiter on streams). Throws LinkError on failure.
  void send_frame(const std::uint8_t* frame, std::size_t n);
  /// Sends bytes as they are (streams: e.g. deliberately broken COBS; datagrams: one datagram).
  void send_raw(const std::uint8_t* data, std::size_t n);
  /// Waits up to timeout_ns for input and delivers every complete frame / COBS error.
  /// Returns false once the peer closed the link.
  bool poll(std::int64_t timeout_ns, const Deframer::FrameFn& on_frame, const Deframer::ErrorFn& on_error);

  bool datagram() const { return datagram_; }
  bool cobs_datagrams() const { return cobs_datagrams_; }
  int fd() const { return fd_; }
  const std::string& description() const { return desc_; }
  std::uint64_t bytes_sent() const { return sent_; }
  std::uint64_t bytes_received() const { return received_; }

 private:
  void write_all(const std::uint8_t* p, std::size_t n);
  void send_datagram(const std::uint8_t* p, std::size_t n);
  int fd_;
  bool datagram_;
  bool cobs_datagrams_;
  std::string desc_;
  Deframer deframer_;
  std::uint64_t sent_ = 0;
  std::uint64_t received_ = 0;
};

/// Opens a link from a spec (above). Throws LinkError.
std::unique_ptr<Link> open_link(const std::string& spec);

}  // namespace lieact::host::stream
