#include <lieact/host/secure_link.hpp>

#include <sys/random.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <sstream>
#include <string>
#include <utility>

namespace lieact::host {

SecureLink::SecureLink(stream::Link& link, const SessionKey& key) : link_(link) {
  if (!session_.set_key(key.key_id, key.bytes, key.size))
    throw stream::LinkError("wire v2: key refused (16..64 bytes)");
}

void SecureLink::start_handshake() {
  std::uint8_t nh[wire::kNonceSize];
  std::size_t got = 0;
  while (got < sizeof nh) {
    const ssize_t r = ::getrandom(nh + got, sizeof nh - got, 0);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw stream::LinkError(std::string("getrandom: ") + std::strerror(errno));
    got += static_cast<std::size_t>(r);
  }
  std::uint8_t f[wire::kHelloFrameSize];
  const wire::Sealed h = session_.hello(nh, f, sizeof f);
  if (!h.ok()) throw stream::LinkError(std::string("wire v2 hello: ") + wire::to_string(h.error));
  link_.send_frame(f, h.size);
}

bool SecureLink::handshake(std::int64_t timeout_ns) {
  const std::uint64_t before = session_.counters().sessions;
  start_handshake();
  const auto end = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  while (session_.counters().sessions == before) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(end - std::chrono::steady_clock::now()).count();
    if (left <= 0) return false;
    if (!poll(left, [](const std::uint8_t*, std::size_t) {})) return false;
  }
  return true;
}

void SecureLink::send_frame(const std::uint8_t* frame, std::size_t n) {
  std::uint8_t f[wire::kMaxSessionFrameSize];
  const wire::Sealed s = session_.seal(frame, n, f, sizeof f);
  if (!s.ok()) throw stream::LinkError(std::string("wire v2 seal: ") + wire::to_string(s.error));
  const Tamper t = tamper_;
  tamper_ = Tamper::None;
  switch (t) {
    case Tamper::Forge: f[s.size - 1] ^= 0x01u; break;
    case Tamper::Reorder:
      std::memcpy(held_, f, s.size);
      held_size_ = s.size;
      return;
    default: break;
  }
  link_.send_frame(f, s.size);
  if (t == Tamper::Replay) link_.send_frame(f, s.size);
  if (held_size_ > 0) {
    link_.send_frame(held_, held_size_);
    held_size_ = 0;
  }
}

bool SecureLink::poll(std::int64_t timeout_ns, const FrameFn& on_frame, const RefusedFn& on_refused) {
  return link_.poll(
      timeout_ns,
      [&](const std::uint8_t* f, std::size_t n) {
        const wire::Received r = session_.receive(f, n);
        if (!r.ok()) {
          if (on_refused) on_refused(r.error);
          return;
        }
        if (r.kind == wire::SessionKind::Data) on_frame(r.inner, r.inner_size);
      },
      [&](wire::CobsError) {
        if (on_refused) on_refused(wire::SessionError::Truncated);
      });
}

void SecureLink::attach(stream::StreamSession& s) {
  stream::StreamSession::Channel c;
  c.send = [this](const std::uint8_t* f, std::size_t n) { send_frame(f, n); };
  c.poll = [this](std::int64_t timeout, const stream::Deframer::FrameFn& on_frame, const stream::Deframer::ErrorFn&) {
    return poll(timeout, on_frame);
  };
  s.set_channel(std::move(c));
}

void SecureLink::print_counters(std::ostream& os) const {
  const wire::SessionCounters& c = session_.counters();
  os << "v2_sessions: " << c.sessions << "\nv2_opened: " << c.opened << "\nv2_sealed: " << c.sealed
     << "\nv2_refused: " << c.refused_total() << "\n";
  for (std::size_t r = 0; r < wire::kSessionErrorCount; ++r)
    if (c.refused[r] != 0)
      os << "v2_refused[" << wire::to_string(static_cast<wire::SessionError>(r)) << "]: " << c.refused[r] << "\n";
}

SecureStart start_secure_link(stream::Link& link, stream::StreamSession& session, const std::string& key_file,
                              std::int64_t timeout_ns) {
  SecureStart r;
  SessionKey key;
  if (!load_session_key(key_file, key, r.error)) {
    r.error = "--key " + key_file + ": " + r.error;
    r.failure = 2;
    return r;
  }
  auto secure = std::make_unique<SecureLink>(link, key);
  std::memset(key.bytes, 0, sizeof key.bytes);
  if (!secure->handshake(timeout_ns)) {
    std::ostringstream os;
    os << "wire v2: the controller did not accept the handshake (wrong key, or a v1 controller)\n";
    secure->print_counters(os);
    r.error = os.str();
    r.failure = 1;
    return r;
  }
  secure->attach(session);
  r.key_id = key.key_id;
  r.link = std::move(secure);
  return r;
}

}  // namespace lieact::host
