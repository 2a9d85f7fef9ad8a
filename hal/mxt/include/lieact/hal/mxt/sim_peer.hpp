#pragma once
// SimPeer: the controller model behind a DatagramSocket, answering in process (unit tests,
// the RobotArm contract suite) and in the simulator tool lieact_mxt_sim, with seeded faults:
// drop (at random or a burst), delay by a time, duplicate, reorder (swap with the next
// reply), corrupt a byte, stop answering.
// Allocation-free (fixed delay line).
#include <array>
#include <cstdint>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/mxt/controller_model.hpp>

namespace lieact::hal::mxt {

/// Faults of a SimPeer: probabilities per reply in [0, 1], delays in cycles.
struct PeerFaults {
  double drop = 0.0;
  double duplicate = 0.0;
  double reorder = 0.0;
  double corrupt = 0.0;
  TimeNs delay_ns = 0;        ///< every reply held back this long (sent by the first pump at or after)
  bool silent = false;        ///< answers nothing (receives and counts)
  std::uint64_t silent_after = 0;  ///< 0, or: silent from this many received datagrams on
  std::uint32_t burst_drop = 0;  ///< the next this many replies are dropped
};

/// splitmix64, the same generator the tests and the simulator tool use (seeded, never from a
/// clock).
class PeerRng {
 public:
  explicit PeerRng(std::uint64_t s) noexcept : s_(s) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  bool chance(double p) noexcept { return p > 0.0 && uniform() < p; }

 private:
  std::uint64_t s_;
};

/// What became of one received datagram (the simulator's log).
enum class Fate : std::uint8_t { Answered, Undecodable, Silent, Dropped, Corrupted, Duplicated, Held, Delayed };
constexpr const char* to_string(Fate f) noexcept {
  switch (f) {
    case Fate::Answered: return "answered";
    case Fate::Undecodable: return "undecodable";
    case Fate::Silent: return "silent";
    case Fate::Dropped: return "dropped";
    case Fate::Corrupted: return "corrupted";
    case Fate::Duplicated: return "duplicated";
    case Fate::Held: return "reordered";
    case Fate::Delayed: return "delayed";
  }
  return "?";
}

/// Called for every datagram received (after the model answered it), e.g. to log it.
using PeerObserver = void (*)(void* ctx, TimeNs now, const Datagram& command, std::size_t size, Fate fate);

struct PeerCounters {
  std::uint64_t received = 0, answered = 0, sent = 0, dropped = 0, duplicated = 0, reordered = 0,
                corrupted = 0, delayed = 0, unanswered = 0;
};

template <std::size_t Capacity = 32>
class SimPeer {
 public:
  SimPeer(DatagramSocket& socket, const ControllerConfig& c, std::uint64_t seed) noexcept
      : sock_(socket), model_(c), rng_(seed) {}

  HalStatus open(std::uint16_t port = kDefaultPort) noexcept { return sock_.open(Endpoint::loopback(port)); }

  /// Answers every datagram waiting on the socket at `now`; replies delayed from earlier
  /// pumps go out first when their time has come. One pump() per controller cycle.
  void pump(TimeNs now) noexcept {
    release(now);
    std::uint8_t in[kDatagramSize + 1];
    for (int k = 0; k < 64; ++k) {
      std::size_t n = 0;
      Endpoint from{};
      const HalStatus r = sock_.receive(in, sizeof in, n, from);
      if (r == HalStatus::WouldBlock || r == HalStatus::NotStarted || r == HalStatus::IoError) break;
      if (r != HalStatus::Ok) continue;
      ++counters_.received;
      last_from_ = from;
      if (n == kDatagramSize) last_command_ = parse(in);
      const Fate f = handle(in, n, from, now);
      if (observer_ != nullptr) observer_(observer_ctx_, now, last_command_, n, f);
    }
    release(now);
  }

  /// The time the next delayed reply is due (kTimeMax when none waits).
  TimeNs next_due() const noexcept { return count_ > 0 ? line_[head_].due : kTimeMax; }

  void set_observer(PeerObserver o, void* ctx) noexcept {
    observer_ = o;
    observer_ctx_ = ctx;
  }

  ControllerModel& model() noexcept { return model_; }
  const ControllerModel& model() const noexcept { return model_; }
  const PeerCounters& counters() const noexcept { return counters_; }
  const Datagram& last_command() const noexcept { return last_command_; }
  PeerFaults faults{};

 private:
  struct Entry {
    std::array<std::uint8_t, kDatagramSize> data{};
    Endpoint to{};
    TimeNs due = 0;
  };
  Fate handle(const std::uint8_t* in, std::size_t n, const Endpoint& from, TimeNs now) noexcept {
    Entry e;
    e.to = from;
    if (!model_.answer(in, n, now, e.data.data())) {
      ++counters_.unanswered;
      return Fate::Undecodable;
    }
    ++counters_.answered;
    if (faults.silent_after != 0 && counters_.received >= faults.silent_after) faults.silent = true;
    if (faults.silent) return Fate::Silent;
    if (faults.burst_drop > 0) {
      --faults.burst_drop;
      ++counters_.dropped;
      return Fate::Dropped;
    }
    if (rng_.chance(faults.drop)) {
      ++counters_.dropped;
      return Fate::Dropped;
    }
    Fate fate = Fate::Answered;
    if (rng_.chance(faults.corrupt)) {
      ++counters_.corrupted;
      const auto at = static_cast<std::size_t>(rng_.next() % kDatagramSize);
      e.data[at] = static_cast<std::uint8_t>(e.data[at] ^ (1u + rng_.next() % 255u));
      fate = Fate::Corrupted;
    }
    e.due = now + (faults.delay_ns > 0 ? faults.delay_ns : 0);
    if (faults.delay_ns > 0) {
      ++counters_.delayed;
      if (fate == Fate::Answered) fate = Fate::Delayed;
    }
    const bool dup = rng_.chance(faults.duplicate);
    if (rng_.chance(faults.reorder) && !held_) {
      held_ = true;  // goes out after the next reply
      held_entry_ = e;
      ++counters_.reordered;
      return Fate::Held;
    }
    queue(e);
    if (dup) {
      ++counters_.duplicated;
      queue(e);
      if (fate == Fate::Answered) fate = Fate::Duplicated;
    }
    if (held_) {
      held_ = false;
      held_entry_.due = e.due;
      queue(held_entry_);
    }
    return fate;
  }

  void queue(const Entry& e) noexcept {
    if (count_ == line_.size()) {
      ++counters_.dropped;  // delay line full: lost like a congested network
      return;
    }
    line_[(head_ + count_) % line_.size()] = e;
    ++count_;
  }
  void release(TimeNs now) noexcept {
    while (count_ > 0 && line_[head_].due <= now) {
      const Entry& e = line_[head_];
      if (sock_.send_to(e.to, e.data.data(), e.data.size()) == HalStatus::Ok) ++counters_.sent;
      head_ = (head_ + 1) % line_.size();
      --count_;
    }
  }

  DatagramSocket& sock_;
  ControllerModel model_;
  PeerRng rng_;
  PeerCounters counters_{};
  std::array<Entry, Capacity> line_{};
  std::size_t head_ = 0, count_ = 0;
  bool held_ = false;
  Entry held_entry_{};
  Endpoint last_from_{};
  PeerObserver observer_ = nullptr;
  void* observer_ctx_ = nullptr;
  Datagram last_command_{};
};

}  // namespace lieact::hal::mxt
