#pragma once
// Wire v2 on the MPS2 controller images' UART link (docs/wire.md, "Wire v2 on the M4F image").
// Semihosting command-line words:
//   key=<file>    the key file (lieact_keygen's format), read from the debug host at boot; a
//                 build-time key (lieact_wire_key, -DLIEACT_WIRE_KEY_FILE=<file>) is used when
//                 no key= is given
//   boot=<file>   the persistent boot counter (one decimal number), read, incremented and
//                 written back before the link starts: the nonces' freshness across resets
//   insecure-v1   the unauthenticated v1 link, asked for by name
// Neither a key nor insecure-v1: the image refuses to start (exit 64; with selffeed=1, no host
// link, it runs without either); a key without boot=
// too (a nonce could repeat after a reset). The board has no entropy source: the controller's
// nonces are CounterNonces (a keyed PRF of the boot counter and a per-boot counter), drawn
// from the session's keyed state (hal::SessionNonces).
// Setup runs once before the loop; the cycle path is SessionPort's. No allocation.
#include <cstdint>
#include <cstring>
#include <new>

#include <lieact/board/board.hpp>
#include <lieact/board/semihosting_file.hpp>
#include <lieact/hal/counter_nonces.hpp>
#include <lieact/hal/session_port.hpp>
#include <lieact/util/format.hpp>
#include <lieact/wire/hmac_sha256.hpp>
#include <lieact/wire/key_text.hpp>

#include "wire_v2_report.hpp"

#if __has_include(<lieact/board/wire_key.hpp>)
#include <lieact/board/wire_key.hpp>
#define LIEACT_MPS2_BUILD_KEY 1
#endif

namespace lieact::app {

/// The value of `word` (e.g. "key=") in a space-separated command line, copied into out;
/// false when the word is absent, empty or does not fit.
inline bool cmdline_text(const char* cmd, const char* word, char* out, std::size_t cap) noexcept {
  const std::size_t wn = std::strlen(word);
  for (const char* p = cmd; (p = board::find_text(p, word)) != nullptr; p += wn) {
    if (p != cmd && p[-1] != ' ') continue;
    p += wn;
    std::size_t n = 0;
    while (p[n] != '\0' && p[n] != ' ') ++n;
    if (n == 0 || n >= cap) return false;
    std::memcpy(out, p, n);
    out[n] = '\0';
    return true;
  }
  return false;
}

/// True when `word` stands alone in the command line.
inline bool cmdline_flag(const char* cmd, const char* word) noexcept {
  const std::size_t wn = std::strlen(word);
  for (const char* p = cmd; (p = board::find_text(p, word)) != nullptr; p += wn)
    if ((p == cmd || p[-1] == ' ') && (p[wn] == '\0' || p[wn] == ' ')) return true;
  return false;
}

/// UpFrames: the session port's frames held for the link (hal::SessionPort; 2 on the
/// production MXT image, docs/mxt.md).
template <std::size_t UpFrames = 4>
class BasicWireV2Mps2 {
 public:
  using Mac = wire::HmacSha256;
  using Port = hal::SessionPort<Mac, UpFrames>;

  /// Reads the words; on a key replaces `port` by the authenticated one. 0 to go on, else the
  /// exit code (64 usage or refused start, 2 key or boot counter unusable).
  /// no_host_link: the node feeds itself (selffeed=1): without a key the link stays
  /// unauthenticated but nothing is attached to it, as the Linux controller's --link none.
  int setup(const char* cmd, hal::SerialPort*& port, std::size_t max_raw, bool no_host_link = false) noexcept {
    char path[160];
    insecure_ = cmdline_flag(cmd, "insecure-v1");
    const bool key_word = cmdline_text(cmd, "key=", path, sizeof path);
    wire::KeyText k;
    bool have_key = false;
    if (key_word) {
      if (!read_key(path, k)) return 2;
      have_key = true;
    } else {
#ifdef LIEACT_MPS2_BUILD_KEY
      k.key_id = board::wire_key::kKeyId;
      std::memcpy(k.bytes, board::wire_key::kKey, board::wire_key::kKeySize);
      k.size = board::wire_key::kKeySize;
      have_key = true;
#endif
    }
    if (have_key && insecure_) return refuse("a key and insecure-v1 exclude each other\n", 64);
    if (insecure_) {
      report::tell("wire v1 (insecure)\n");
      return 0;
    }
    if (!have_key && no_host_link) {
      report::tell("no host link (selffeed)\n");
      return 0;
    }
    if (!have_key)
      return refuse("refusing to start: no key=<file> (wire v2: else anyone on the link commands the arm; "
                    "insecure-v1 asks for v1)\n", 64);
    if (!cmdline_text(cmd, "boot=", path, sizeof path))
      return refuse("refusing to start: no boot=<file> (the boot counter keeps wire v2's nonces fresh)\n", 64);
    std::uint64_t boot = 0;
    if (!next_boot(path, boot)) return 2;
    const bool keyed = session_.set_key(k.key_id, k.bytes, k.size);
    nonces_.start(session_, boot);  // the session's keyed state (no second one)
    std::memset(k.bytes, 0, sizeof k.bytes);
    if (!keyed) return refuse("key refused\n", 2);
    port_ = new (port_storage_) Port(*port, session_, nonces_, Port::Policy::V2Only, max_raw);
    port = port_;
    char id[12], b[24];
    fmt::put_hex32(id, sizeof id, k.key_id);
    fmt::put_u64(b, sizeof b, boot);
    report::tell("wire v2, key id ");
    board::write(id);
    board::write(", boot ");
    board::write(b);
    board::write("\n");
    return 0;
  }

  void on_new_session(void (*fn)(void*), void* ctx) noexcept {
    if (port_ != nullptr) port_->on_new_session(fn, ctx);
  }

  void report() const noexcept {
    if (insecure_) board::write("wire: v1 (insecure)\n");
    if (port_ != nullptr) report_wire_v2(session_.counters(), port_->session_counters());
  }

 private:
  static int refuse(const char* why, int code) noexcept {
    report::tell(why);
    return code;
  }

  static bool read_key(const char* path, wire::KeyText& k) noexcept {
    char text[512];
    const int n = board::semihosting_read_file(path, text, sizeof text);
    if (n < 0) {
      report::tell("key=");
      board::write(path);
      board::write(": cannot read\n");
      return false;
    }
    const wire::KeyTextResult r = wire::parse_key_text(text, static_cast<std::size_t>(n), k);
    std::memset(text, 0, sizeof text);
    if (r.ok()) return true;
    char line[24];
    fmt::put_u64(line, sizeof line, static_cast<std::uint64_t>(r.line));
    report::tell("key=");
    board::write(path);
    board::write(": line ");
    board::write(line);
    board::write(": ");
    board::write(r.error);
    board::write("\n");
    return false;
  }

  /// The stored counter + 1, written back before use. An absent file is the first boot (1);
  /// unreadable content or a failed write refuses the start.
  static bool next_boot(const char* path, std::uint64_t& boot) noexcept {
    char text[32];
    const int n = board::semihosting_read_file(path, text, sizeof text - 1);
    std::uint64_t v = 0;
    if (n >= 0) {
      int i = 0;
      while (i < n && text[i] >= '0' && text[i] <= '9') {
        if (v > (~std::uint64_t{0} - 9) / 10) return bad_boot(path);
        v = v * 10u + static_cast<std::uint64_t>(text[i] - '0');
        ++i;
      }
      while (i < n && (text[i] == '\n' || text[i] == '\r' || text[i] == ' ')) ++i;
      if (i == 0 || i != n || v == ~std::uint64_t{0}) return bad_boot(path);
    }
    boot = v + 1;
    char out[24];
    const std::size_t len = fmt::put_u64(out, sizeof out - 1, boot);
    out[len] = '\n';
    if (!board::semihosting_write_file(path, out, len + 1)) return bad_boot(path);
    return true;
  }

  static bool bad_boot(const char* path) noexcept {
    report::tell("boot=");
    board::write(path);
    board::write(": not a decimal counter, or cannot be written\n");
    return false;
  }

  bool insecure_ = false;
  wire::Session<Mac> session_{wire::Role::Controller};
  hal::SessionNonces<Mac> nonces_;  ///< CounterNonces from session_'s keyed state
  alignas(Port) unsigned char port_storage_[sizeof(Port)] = {};
  Port* port_ = nullptr;
};

using WireV2Mps2 = BasicWireV2Mps2<>;

}  // namespace lieact::app
