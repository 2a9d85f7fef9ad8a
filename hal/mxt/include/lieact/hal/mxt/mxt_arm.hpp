#pragma once
// MxtArm: the RobotArm interface over the MXT protocol (a Mitsubishi CR controller, or the
// simulator lieact_mxt_sim) on any DatagramSocket. Allocation-free and exception-free: the
// same code runs in the Linux controller and in firmware (docs/mxt.md).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <type_traits>
#include <lieact/control/types.hpp>
#include <lieact/hal/clock.hpp>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/mxt/protocol.hpp>
#include <lieact/hal/mxt/wire_scalar.hpp>
#include <lieact/hal/robot_arm.hpp>
#include <lieact/scalar/traits.hpp>

namespace lieact::hal::mxt {

/// Fault codes of JointFeedback::fault_code (class in the high 16 bits, detail in the low 16).
inline constexpr std::uint32_t kFaultControllerError = 0x00020000u;  ///< | the reply's error word
inline constexpr std::uint32_t kFaultRefusedSetpoint = 0x00030000u;  ///< | joint index: outside the configured range
inline constexpr std::uint32_t kFaultSessionEnded = 0x00040000u;     ///< the controller ended the session
inline constexpr std::uint32_t kFaultLinkLost = 0x00050000u;         ///< lost_after_misses in a row (latched)
inline constexpr std::uint32_t kFaultClassMask = 0xFFFF0000u;
static_assert(kFaultLinkLost == control::kArmFaultLinkLost && kFaultClassMask == control::kArmFaultClassMask,
              "the task reads kFaultLinkLost as a lost link");

/// How moves are sent: joint values (send type 2, the default) or the tool pose of the joint
/// set-point as x, y, z (mm), A, B, C (rad) (send type 1, XYZ; structure flags 0), computed by
/// MxtArmConfig::pose (e.g. ChainPose<S, N>::pose, chain_pose.hpp). The limit checks and the
/// step limit act on the joint set-point in both modes; the feedback stays joint values.
enum class CommandMode : std::uint8_t { Joint, Pose };

/// Parameters. Preconditions (valid()): 1 <= N <= 8; period_ns > 0; reply_deadline_cycles >= 1;
/// lost_after_misses >= 1; q_min < q_max per joint when check_limits; a pose callback for
/// CommandMode::Pose.
template <typename S, int N>
struct MxtArmConfig {
  using Vector = Eigen::Matrix<S, N, 1>;
  Endpoint local = Endpoint::loopback(0);      ///< opened by start() when the socket is closed
  Endpoint robot = Endpoint::loopback(kDefaultPort);
  TimeNs period_ns = 7'110'000;                ///< the controller's cycle (CR750/751)
  int reply_deadline_cycles = 2;               ///< a reply later than this is a miss
  int lost_after_misses = 3;                   ///< consecutive misses -> LinkState::Lost
  /// A Lost link stays a fault once replies come back (kFaultLinkLost, state Fault), so the
  /// task stops instead of resuming on a link that failed; false: Lost -> Up by itself.
  bool lost_latches_fault = true;
  /// Refuse (and latch a Fault, kFaultRefusedSetpoint) a set-point outside [q_min, q_max]
  /// before it is sent: nothing beyond the limits ever leaves the controller.
  bool check_limits = false;
  Vector q_min = Vector::Constant(S(-3.14159));
  Vector q_max = Vector::Constant(S(3.14159));
  /// Move toward the commanded set-point by at most qd_max * period per datagram (a CR
  /// controller refuses a longer step). The control task's own output is within its limits
  /// already; this guards callers that jump (counted: MxtArmCounters::rate_limited).
  bool limit_step = false;
  Vector qd_max = Vector::Constant(S(1));
  /// Monitor slots requested in every datagram: commanded, after the filter, encoder.
  std::array<DataType, kMonitors> monitors = {DataType::Joint, DataType::FilteredJoint, DataType::EncoderJoint,
                                              DataType::Null};
  CommandMode command_mode = CommandMode::Joint;
  /// CommandMode::Pose: x, y, z (mm), A, B, C (rad) into out[0..6) of the tool pose at joint
  /// values q[0..N) (ctx: pose_ctx): as floats (a floating-point S), or for a fixed-point S as
  /// binary32 words from S joints (ChainPose<S, N>::pose_words: no float on the Cortex-M3).
  using PoseFn = std::conditional_t<WireScalar<S>::kFloat, void (*)(const float* q, float* out, const void* ctx),
                                    void (*)(const S* q, std::uint32_t* out, const void* ctx)>;
  PoseFn pose = nullptr;
  const void* pose_ctx = nullptr;
  /// Hand on general outputs: every move writes hand bits under hand_mask at hand_bit_top.
  bool hand = false;
  std::uint16_t hand_bit_top = 900;
  std::uint16_t hand_mask = 0x00FF;

  bool valid() const noexcept {
    if (N < 1 || N > kAxes || period_ns <= 0 || reply_deadline_cycles < 1 || lost_after_misses < 1) return false;
    if (command_mode == CommandMode::Pose && pose == nullptr) return false;
    for (int i = 0; i < N; ++i) {
      if (check_limits && !(q_min(i) < q_max(i))) return false;
      if (limit_step && !(qd_max(i) > S(0))) return false;
    }
    return true;
  }
};

/// Counters since construction (never reset by stop/start).
struct MxtArmCounters {
  std::uint64_t sent = 0;            ///< datagrams handed to the socket
  std::uint64_t send_errors = 0;     ///< send_to not Ok
  std::uint64_t replies = 0;         ///< accepted replies
  std::uint64_t late = 0;            ///< accepted after their deadline (already counted a miss)
  std::uint64_t duplicates = 0;      ///< counter equal to the last accepted (dropped)
  std::uint64_t reordered = 0;       ///< counter older than the last accepted (dropped)
  std::uint64_t unsolicited = 0;     ///< counter never sent, or from another endpoint (dropped)
  std::uint64_t misses = 0;          ///< datagrams without a reply by their deadline
  std::uint64_t lost_events = 0;     ///< Up -> Lost transitions
  std::uint64_t tcount_changes = 0;  ///< sum of TCount increments seen in replies
  std::uint64_t error_replies = 0;   ///< replies with a nonzero error word
  std::uint64_t refused_setpoints = 0;
  std::uint64_t rate_limited = 0;    ///< datagrams whose step was shortened (limit_step)
  std::uint64_t implausible = 0;     ///< decoded, but joints outside the range or jumping (dropped)
  std::uint64_t decode_errors[kDecodeErrorCount] = {};
};

/// The controller's answer as last received (all monitor slots as joints, where they are).
template <typename S, int N>
struct MxtSample {
  Eigen::Matrix<S, N, 1> commanded = zero_of<Eigen::Matrix<S, N, 1>>();
  Eigen::Matrix<S, N, 1> filtered = zero_of<Eigen::Matrix<S, N, 1>>();
  Eigen::Matrix<S, N, 1> encoder = zero_of<Eigen::Matrix<S, N, 1>>();
  std::uint16_t tcount = 0;
  std::uint16_t io_data = 0;
  std::uint16_t error = 0;
  std::uint32_t ccount = 0;
};

/// Cycle (docs/mxt.md):
/// - start(): opens the socket if closed, sends the null handshake (command 0); state Up.
///   Until its reply arrives every command() repeats the null (a set-point given meanwhile
///   becomes the target); the reply's commanded joints seed the set-point (the arm holds
///   where it stands).
/// - command(q): exactly one datagram per call: a joint move with the next counter value (in
///   Lost or Fault the held set-point). A task that sends nothing for 1.5 periods gets a held
///   move (or a repeated null) from read_feedback, so the controller hears from us each cycle.
/// - read_feedback(): drains the socket; accepts replies whose counter is newer than the last
///   accepted and not newer than the last sent (duplicates, reordered and stray replies are
///   dropped and counted: the backend resynchronises on the next good one); then datagrams
///   without a reply for more than reply_deadline_cycles periods count as misses, and
///   lost_after_misses consecutive misses make the link Lost (LinkDown); a datagram skipped by
///   a newer reply is a miss too. A late reply is used as data but does not end a run of
///   misses; an on-time reply does (Lost -> Up, or Fault with kFaultLinkLost when
///   Config::lost_latches_fault).
/// - Joint feedback: encoder joints when requested, else after the filter, else commanded;
///   velocity by difference over the controller cycles between the two replies.
/// - Plausibility (MXT has no checksum; UDP's may be off): with check_limits a reply whose
///   monitored joints lie outside [q_min, q_max] widened by kRangeSlack, and with limit_step
///   one whose feedback moved more than 1.5 qd_max per controller cycle, is dropped
///   (counted implausible) like a lost reply.
/// - Faults (latched until stop() + start()): the same nonzero error word in two consecutive
///   replies, two consecutive replies ending the session (one corrupted word is not a fault),
///   a set-point outside the configured limits (never sent).
/// - stop(): sends the end command (255) with the held set-point, closes the socket it opened.
template <typename S, int N>
class MxtArm final : public RobotArm<S, N> {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;
  using Config = MxtArmConfig<S, N>;

  MxtArm(DatagramSocket& socket, Clock& clock, const Config& c) noexcept
      : sock_(socket), clock_(clock), cfg_(c), ok_(c.valid()) {}

  HalStatus start() noexcept override {
    if (running_) return HalStatus::AlreadyStarted;
    if (!ok_) return HalStatus::IoError;
    if (sock_.run_state() != RunState::Started) {
      const HalStatus o = sock_.open(cfg_.local);
      if (o != HalStatus::Ok) return o == HalStatus::BadArgument ? HalStatus::LinkDown : HalStatus::IoError;
      own_socket_ = true;
    }
    drain_stale();
    running_ = true;
    state_ = LinkState::Up;
    fault_code_ = 0;
    handshaken_ = false;
    unread_ = false;
    have_prev_q_ = false;
    consecutive_ = 0;
    acked_ = missed_upto_ = sent_;
    have_tcount_ = false;
    lost_run_ = false;
    pending_ = false;
    prev_ended_ = false;
    prev_error_ = 0;
    const HalStatus s = send(Command::Null);
    if (s == HalStatus::IoError) {
      stop();
      return HalStatus::LinkDown;
    }
    return HalStatus::Ok;
  }

  void stop() noexcept override {
    if (running_ && handshaken_) static_cast<void>(send(Command::End));
    running_ = false;
    state_ = LinkState::Down;
    unread_ = false;
    if (own_socket_) {
      sock_.close();
      own_socket_ = false;
    }
  }

  LinkState state() const noexcept override { return state_; }

  HalStatus read_feedback(JointFeedback<S, N>& out) noexcept override {
    if (!running_) return HalStatus::NotStarted;
    const TimeNs now = clock_.now();
    drain(now);
    account_misses(now);
    keep_alive(now);
    if (state_ == LinkState::Lost) return HalStatus::LinkDown;
    if (!unread_) return HalStatus::WouldBlock;
    unread_ = false;
    out = sample_;
    return sample_.fault_code != 0 ? HalStatus::Fault : HalStatus::Ok;
  }

  HalStatus command(const Vector& q, TimeNs time) noexcept override {
    if (!running_) return HalStatus::NotStarted;
    for (int i = 0; i < N; ++i)
      if (!ScalarTraits<S>::isfinite(q(i))) return HalStatus::BadArgument;
    last_command_time_ = time;
    // Every call sends exactly one datagram (the controller hears from us each cycle): the
    // move, or while the handshake is pending the null again, or in Lost/Fault the held
    // set-point.
    HalStatus r = HalStatus::Ok;
    if (state_ == LinkState::Lost) {
      r = HalStatus::LinkDown;
    } else if (state_ == LinkState::Fault) {
      r = HalStatus::Fault;
    } else if (cfg_.check_limits) {
      for (int i = 0; i < N && r == HalStatus::Ok; ++i) {
        if (!(q(i) >= cfg_.q_min(i) && q(i) <= cfg_.q_max(i))) {
          ++counters_.refused_setpoints;
          latch(kFaultRefusedSetpoint | static_cast<std::uint32_t>(i));
          r = HalStatus::Fault;
        }
      }
    }
    if (r == HalStatus::Ok) {
      target_ = q;
      pending_ = !handshaken_;  // taken as the target once the handshake seeded the set-point
    }
    const HalStatus s = send(handshaken_ ? Command::Move : Command::Null);
    if (r == HalStatus::Ok && s == HalStatus::IoError) r = HalStatus::LinkDown;
    return r;
  }

  /// Hand bits for the general outputs (written with every move when Config::hand).
  void set_hand(std::uint16_t bits) noexcept { hand_bits_ = bits; }

  const MxtArmCounters& counters() const noexcept { return counters_; }
  const MxtSample<S, N>& last_reply() const noexcept { return reply_; }
  const Config& config() const noexcept { return cfg_; }
  const Vector& setpoint() const noexcept { return setpoint_; }  ///< last sent
  const Vector& target() const noexcept { return target_; }      ///< last commanded
  bool handshaken() const noexcept { return handshaken_; }
  std::uint32_t fault_code() const noexcept { return fault_code_; }
  int consecutive_misses() const noexcept { return consecutive_; }
  std::uint32_t last_sent_counter() const noexcept { return sent_; }

 private:
  static constexpr std::size_t kRing = 16;
  static constexpr S kRangeSlack = S(0.05);  ///< rad beyond the range a reply may report
  static constexpr S kJumpFactor = S(1.5);   ///< x qd_max: the feedback step a reply may show
  static constexpr S kJumpSlack = S(1e-6);   ///< rad
  using Wire = WireScalar<S>;                ///< S <-> binary32 words (wire_scalar.hpp)

  /// The period in seconds, in the scalar's precision (float on the M4F: no soft double).
  S period_s() const noexcept { return Wire::seconds(cfg_.period_ns); }

  /// The set-point of the next move: the target, or a step toward it (limit_step).
  void advance_setpoint() noexcept {
    if (!cfg_.limit_step) {
      setpoint_ = target_;
      return;
    }
    const S dt = period_s();
    bool limited = false;
    for (int i = 0; i < N; ++i) {
      const S step = cfg_.qd_max(i) * dt;
      const S e = target_(i) - setpoint_(i);
      if (e > step) {
        setpoint_(i) += step;
        limited = true;
      } else if (e < -step) {
        setpoint_(i) -= step;
        limited = true;
      } else {
        setpoint_(i) = target_(i);
      }
    }
    if (limited) ++counters_.rate_limited;
  }

  HalStatus send(Command cmd) noexcept {
    if (cmd == Command::Move) advance_setpoint();
    Datagram d = joint_command(cmd, nullptr, 0, sent_ + 1u, cfg_.monitors);
    if (cmd == Command::Move)
      for (int i = 0; i < N; ++i) d.payload.axis[static_cast<std::size_t>(i)] = Wire::word(setpoint_(i));
    if (cmd == Command::Move && cfg_.command_mode == CommandMode::Pose) {
      if constexpr (Wire::kFloat) {
        float q[kAxes] = {};
        for (int i = 0; i < N; ++i) q[i] = d.payload.real(i);
        float v[6] = {};
        cfg_.pose(q, v, cfg_.pose_ctx);
        d.payload = make_pose(Pose{v[0], v[1], v[2], v[3], v[4], v[5]});
      } else {
        Payload p;  // the additional axes and the structure flags 0
        cfg_.pose(setpoint_.data(), p.axis.data(), cfg_.pose_ctx);
        d.payload = p;
      }
      d.send_type = static_cast<std::uint16_t>(DataType::Pose);
    }
    if (cfg_.hand && cmd == Command::Move) {
      d.send_io_type = static_cast<std::uint16_t>(IoType::Output);
      d.reply_io_type = static_cast<std::uint16_t>(IoType::Output);
      d.bit_top = cfg_.hand_bit_top;
      d.bit_mask = cfg_.hand_mask;
      d.io_data = static_cast<std::uint16_t>(hand_bits_ & cfg_.hand_mask);
    }
    std::uint8_t buf[kDatagramSize];
    static_cast<void>(encode(d, buf, sizeof buf));
    const HalStatus s = sock_.send_to(cfg_.robot, buf, sizeof buf);
    // The counter advances even when the send failed: that datagram is then a miss.
    ++sent_;
    sent_at_[sent_ % kRing] = clock_.now();
    last_send_ = sent_at_[sent_ % kRing];
    if (s == HalStatus::Ok) ++counters_.sent;
    else ++counters_.send_errors;
    return s;
  }

  void drain_stale() noexcept {
    std::uint8_t buf[kDatagramSize + 1];
    std::size_t n = 0;
    Endpoint from{};
    for (int k = 0; k < 64 && sock_.receive(buf, sizeof buf, n, from) != HalStatus::WouldBlock; ++k) {
    }
  }

  void drain(TimeNs now) noexcept {
    std::uint8_t buf[kDatagramSize + 1];  // one more: an oversized datagram is seen as such
    bool fresh = false;
    Datagram best{};
    for (int k = 0; k < 64; ++k) {
      std::size_t n = 0;
      Endpoint from{};
      const HalStatus r = sock_.receive(buf, sizeof buf, n, from);
      if (r == HalStatus::WouldBlock || r == HalStatus::NotStarted || r == HalStatus::IoError) break;
      if (r == HalStatus::Overflow) {
        ++counters_.decode_errors[static_cast<std::size_t>(DecodeError::WrongSize)];
        continue;
      }
      if (!(from == cfg_.robot)) {
        ++counters_.unsolicited;
        continue;
      }
      const Decoded d = decode(buf, n, true, CounterRule{true, acked_});
      if (d.error == DecodeError::CounterRepeated) {
        ++counters_.duplicates;
        continue;
      }
      if (d.error == DecodeError::CounterBackwards) {
        ++counters_.reordered;
        continue;
      }
      if (!d.ok()) {
        ++counters_.decode_errors[static_cast<std::size_t>(d.error)];
        continue;
      }
      if (static_cast<std::int32_t>(d.value.ccount - sent_) > 0) {
        ++counters_.unsolicited;
        continue;
      }
      if (!plausible(d.value)) {
        ++counters_.implausible;
        continue;
      }
      ++counters_.replies;
      if (static_cast<std::int32_t>(d.value.ccount - missed_upto_) > 0) {
        // On time. The unanswered datagrams before it are misses now (their replies, if they
        // come, are older than this one and will be dropped); then the run of misses ends.
        const std::uint32_t first = static_cast<std::int32_t>(acked_ - missed_upto_) > 0 ? acked_ : missed_upto_;
        const std::uint32_t skipped = d.value.ccount - first - 1u;
        counters_.misses += skipped;
        consecutive_ += static_cast<int>(skipped < 1000u ? skipped : 1000u);
        missed_upto_ = d.value.ccount;
        check_lost();
        consecutive_ = 0;
      } else {
        ++counters_.late;
      }
      acked_ = d.value.ccount;
      best = d.value;
      fresh = true;
    }
    if (fresh) take(best, now);
  }

  void take(const Datagram& d, TimeNs now) noexcept {
    if (have_tcount_) counters_.tcount_changes += static_cast<std::uint16_t>(d.tcount - reply_.tcount);
    have_tcount_ = true;
    reply_.tcount = d.tcount;
    reply_.io_data = d.io_data;
    reply_.error = d.reserved;
    const std::uint32_t prev_ccount = reply_.ccount;
    reply_.ccount = d.ccount;
    bool have[3] = {false, false, false};
    for (int k = 0; k < kMonitors; ++k) {
      const std::uint16_t t = d.monitor_type(k);
      Vector* v = t == 2 ? &reply_.commanded : t == 5 ? &reply_.filtered : t == 8 ? &reply_.encoder : nullptr;
      if (v == nullptr) continue;
      have[t == 2 ? 0 : t == 5 ? 1 : 2] = true;
      for (int i = 0; i < N; ++i) (*v)(i) = Wire::value(d.monitor(k).axis[static_cast<std::size_t>(i)]);
    }
    const Vector& q = have[2] ? reply_.encoder : have[1] ? reply_.filtered : reply_.commanded;
    if (!handshaken_) {
      handshaken_ = true;
      setpoint_ = have[0] ? reply_.commanded : q;
      if (!pending_) target_ = setpoint_;
      pending_ = false;
    }
    if (d.reserved != 0) ++counters_.error_replies;
    if (d.reserved != 0 && d.reserved == prev_error_) latch(kFaultControllerError | d.reserved);
    const bool ended = d.command == static_cast<std::uint16_t>(Command::End);
    if (ended && prev_ended_) latch(kFaultSessionEnded);
    prev_error_ = d.reserved;
    prev_ended_ = ended;
    if (have_prev_q_ && d.ccount != prev_ccount) {
      const S dt = Wire::span(cfg_.period_ns, static_cast<std::uint32_t>(d.ccount - prev_ccount));
      sample_.qd = (q - sample_.q) / dt;
    } else {
      sample_.qd.setZero();
    }
    have_prev_q_ = true;
    sample_.q = q;
    sample_.time = now;
    ++sample_.sequence;
    sample_.fault_code = fault_code_;
    unread_ = true;
    if (consecutive_ == 0) lost_run_ = false;
    if (state_ == LinkState::Lost && consecutive_ == 0) state_ = fault_code_ != 0 ? LinkState::Fault : LinkState::Up;
  }

  /// Joint values of the reply against the configured range and rate (see the class notes).
  bool plausible(const Datagram& d) const noexcept {
    // A joint value S cannot hold (beyond Q28's +-8 rad on fixed point) is refused always.
    if (!cfg_.check_limits && !cfg_.limit_step && Wire::kFloat) return true;
    const S span = have_prev_q_ ? Wire::span(cfg_.period_ns, static_cast<std::uint32_t>(d.ccount - reply_.ccount)) : S(0);
    for (int k = 0; k < kMonitors; ++k) {
      const std::uint16_t t = d.monitor_type(k);
      if (layout_of(t) != Layout::Joint) continue;
      for (int i = 0; i < N; ++i) {
        const std::uint32_t w = d.monitor(k).axis[static_cast<std::size_t>(i)];
        if (!Wire::representable(w)) return false;
        const S q = Wire::value(w);
        if (cfg_.check_limits && (q < cfg_.q_min(i) - kRangeSlack || q > cfg_.q_max(i) + kRangeSlack))
          return false;
        if (cfg_.limit_step && have_prev_q_ && (t == 5 || t == 8)) {
          const S prev = static_cast<S>(t == 5 ? reply_.filtered(i) : reply_.encoder(i));
          const S jump = q > prev ? q - prev : prev - q;
          if (jump > kJumpFactor * cfg_.qd_max(i) * span + kJumpSlack) return false;
        }
      }
    }
    return true;
  }

  void latch(std::uint32_t code) noexcept {
    if (fault_code_ == 0) fault_code_ = code;
    target_ = setpoint_;  // hold what was sent last
    if (state_ != LinkState::Lost) state_ = LinkState::Fault;
  }

  void account_misses(TimeNs now) noexcept {
    const TimeNs deadline = static_cast<TimeNs>(cfg_.reply_deadline_cycles) * cfg_.period_ns;
    std::uint32_t c = static_cast<std::int32_t>(acked_ - missed_upto_) > 0 ? acked_ : missed_upto_;
    while (static_cast<std::int32_t>(sent_ - c) > 0) {
      const std::uint32_t next = c + 1u;
      // Beyond the ring the send time is gone: such a datagram is long overdue.
      const bool known = static_cast<std::uint32_t>(sent_ - next) < kRing;
      if (known && now - sent_at_[next % kRing] <= deadline) break;
      c = next;
      ++counters_.misses;
      ++consecutive_;
    }
    missed_upto_ = c;
    check_lost();
  }

  /// lost_after_misses datagrams in a row without a reply: the link is Lost (a Lost event).
  /// With Config::lost_latches_fault the next feedback carries kFaultLinkLost.
  void check_lost() noexcept {
    if (consecutive_ < cfg_.lost_after_misses || lost_run_) return;
    lost_run_ = true;
    ++counters_.lost_events;
    state_ = LinkState::Lost;
    unread_ = false;
    if (cfg_.lost_latches_fault && fault_code_ == 0) fault_code_ = kFaultLinkLost;
  }

  void keep_alive(TimeNs now) noexcept {
    // The task did not command in the last cycle (or not at all): repeat the handshake, or
    // hold the set-point, so that the controller still hears from us. Only after 1.5 periods
    // of our silence, so that a task that commands each cycle never sends two datagrams in
    // one cycle.
    if (now - last_send_ < cfg_.period_ns + cfg_.period_ns / 2) return;
    static_cast<void>(send(handshaken_ ? Command::Move : Command::Null));
  }

  DatagramSocket& sock_;
  Clock& clock_;
  Config cfg_;
  bool ok_;
  bool running_ = false;
  bool own_socket_ = false;
  bool handshaken_ = false;
  bool unread_ = false;
  bool have_prev_q_ = false;
  bool have_tcount_ = false;
  bool pending_ = false;   ///< a command arrived before the handshake reply
  bool lost_run_ = false;  ///< the current run of misses already made a Lost event
  bool prev_ended_ = false;
  std::uint16_t prev_error_ = 0;
  LinkState state_ = LinkState::Down;
  std::uint32_t fault_code_ = 0;
  std::uint32_t sent_ = 0, acked_ = 0, missed_upto_ = 0;
  int consecutive_ = 0;
  std::array<TimeNs, kRing> sent_at_{};
  TimeNs last_send_ = 0;
  TimeNs last_command_time_ = 0;
  std::uint16_t hand_bits_ = 0;
  Vector setpoint_ = zero_of<Vector>();  ///< last sent
  Vector target_ = zero_of<Vector>();    ///< last commanded
  JointFeedback<S, N> sample_{};
  MxtSample<S, N> reply_{};
  MxtArmCounters counters_{};
};

}  // namespace lieact::hal::mxt
