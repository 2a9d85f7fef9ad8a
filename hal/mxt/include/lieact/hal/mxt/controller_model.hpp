#pragma once
// ControllerModel: the robot side of MXT as a pure state machine (no sockets, no clock of its
// own): what a CR controller answers to each datagram. The host simulator lieact_mxt_sim adds
// UDP, fault injection and the CSV log around it; the unit tests and the RobotArm contract
// suite run the backend against it in process. Allocation-free.
#include <array>
#include <cmath>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/mxt/protocol.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/scalar/traits.hpp>

namespace lieact::hal::mxt {

/// Error numbers the model puts in the reply's reserved word (offset 6) while it is in its
/// error state. (A real CR controller shows the error on its pendant and its Mxt program
/// stops answering; the backend handles both: a nonzero word is a controller error reply,
/// silence is a lost link.)
enum class ControllerError : std::uint16_t {
  None = 0,
  StepTooLarge = 1,   ///< a move further than the per-cycle limit of a joint
  OutOfRange = 2,     ///< a move outside the joint range
  NoSession = 3,      ///< a move before the null handshake (or after the end)
  NotJoint = 4,       ///< a send type the model does not move by (pulse; XYZ without kinematics)
  Unreachable = 5,    ///< an XYZ move with no joint solution next to the commanded joints
};

constexpr const char* to_string(ControllerError e) noexcept {
  switch (e) {
    case ControllerError::None: return "none";
    case ControllerError::StepTooLarge: return "step too large";
    case ControllerError::OutOfRange: return "out of range";
    case ControllerError::NoSession: return "no session";
    case ControllerError::NotJoint: return "not joint";
    case ControllerError::Unreachable: return "unreachable";
  }
  return "?";
}

/// Parameters: the joint range [q_min, q_max] and per-cycle limit qd_max * period (rad) of the
/// first `axes` joints, the Mxt filter time (ms, 0 = none: a first-order lag with this time
/// constant between the command and the "after filter" position), the encoders one cycle
/// behind the filter, pulses per rad for the pulse types, and the start position.
struct ControllerConfig {
  int axes = 6;
  std::array<float, kAxes> q_min{};
  std::array<float, kAxes> q_max{};
  std::array<float, kAxes> qd_max{};
  std::array<float, kAxes> q_start{};
  std::array<float, kAxes> pulses_per_rad{};
  TimeNs period_ns = 7'110'000;
  float filter_ms = 0.0f;
  /// Allowance on the per-cycle limit for a client whose period differs slightly (jitter:
  /// the limit is qd_max * period * (1 + step_margin)).
  float step_margin = 0.05f;
  /// Pose feedback (reply types 1 XYZ of the command, 4 of the filter, 7 of the encoders): the
  /// tool pose of joint values q[0..axes) as x, y, z (mm) and A, B, C (rad, xyz_abc_of's
  /// convention) into out[0..6). Null: the model has no kinematics and poses answer zeros.
  /// The structure flags and the additional axes stay 0.
  void (*pose)(const float* q, float* out, const void* ctx) = nullptr;
  const void* pose_ctx = nullptr;
  /// XYZ moves (send type 1): the joint values q[0..axes) whose tool pose is pose[0..6)
  /// (x, y, z mm, A, B, C rad), found next to `seed` (the commanded joints); false when there
  /// is none there (refused: Unreachable). Null: XYZ moves are refused (NotJoint). The joint
  /// solution then passes the same range and per-cycle checks as a joint move.
  bool (*joints)(const float* pose, const float* seed, float* q, const void* ctx) = nullptr;
  const void* joints_ctx = nullptr;
};

/// A, B, C (rad, into abc[0..3)) of a rotation matrix R (row-major 3 x 3), the angles of
/// the XYZ pose x, y, z (mm), A, B, C (xyz_abc_of below): R = Rz(C) Ry(B) Rx(A) (rotations about the fixed base axes X,
/// then Y, then Z: A roll, B pitch, C yaw). The public layout (protocols.md) names x, y, z in
/// mm and a, b, c in rad but not the order of the rotations; this is the order chosen here
/// (the roll-pitch-yaw of the base frame), stated in docs/mxt.md. B in [-pi/2, pi/2]; at
/// |B| = pi/2 (gimbal lock) A = 0 and C takes the whole rotation about Z. atan2 and sqrt are
/// ScalarTraits' (the inline atan2 the core uses: no C library atan2f in the M4F images).
template <typename R>
void abc_of(const R Rm[9], R abc[3]) noexcept {
  const auto atan2 = [](R y, R x) noexcept { return ScalarTraits<R>::atan2(y, x); };
  const R cb = ScalarTraits<R>::sqrt(Rm[0] * Rm[0] + Rm[3] * Rm[3]);
  abc[1] = atan2(-Rm[6], cb);
  if (cb > R(1e-9)) {  // fixed point (Q28): above 0, one step
    abc[0] = atan2(Rm[7], Rm[8]);
    abc[2] = atan2(Rm[3], Rm[0]);
  } else {
    abc[0] = R(0);
    abc[2] = atan2(-Rm[1], Rm[4]);
  }
}
/// x, y, z (mm) and A, B, C (abc_of) as floats.
template <typename R>
void xyz_abc_of(const R Rm[9], const R t[3], float out[6]) noexcept {
  R abc[3];
  abc_of(Rm, abc);
  const R v[6] = {t[0] * R(1e3), t[1] * R(1e3), t[2] * R(1e3), abc[0], abc[1], abc[2]};
  for (int i = 0; i < 6; ++i) out[i] = static_cast<float>(v[i]);
}

/// The inverse of xyz_abc_of: R = Rz(C) Ry(B) Rx(A) (row-major) and t (m) of x, y, z (mm)
/// and A, B, C (rad) in v[0..6).
template <typename R>
void rotation_translation_of(const float v[6], R Rm[9], R t[3]) noexcept {
  using std::cos;
  using std::sin;
  const R ca = cos(static_cast<R>(v[3])), sa = sin(static_cast<R>(v[3]));
  const R cb = cos(static_cast<R>(v[4])), sb = sin(static_cast<R>(v[4]));
  const R cc = cos(static_cast<R>(v[5])), sc = sin(static_cast<R>(v[5]));
  const R m[9] = {cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa,
                  sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa,
                  -sb,     cb * sa,                cb * ca};
  for (int i = 0; i < 9; ++i) Rm[i] = m[i];
  for (int i = 0; i < 3; ++i) t[i] = static_cast<R>(v[i]) * R(1e-3);
}

enum class Session : std::uint8_t { Idle, Active, Error, Ended };

/// Counters of the model since construction.
struct ControllerCounters {
  std::uint64_t datagrams = 0, nulls = 0, moves = 0, ends = 0, refused = 0, bad = 0;
  std::uint64_t decode_errors[kDecodeErrorCount] = {};
};

class ControllerModel {
 public:
  explicit ControllerModel(const ControllerConfig& c) noexcept : cfg_(c) {
    cmd_ = filt_ = enc_ = c.q_start;
  }

  /// The reply to the datagram of n bytes received at `now`, written into out (196 bytes).
  /// Returns false when nothing is to be answered (a datagram that does not decode: a real
  /// controller drops it; it is counted by reason).
  bool answer(const std::uint8_t* p, std::size_t n, TimeNs now, std::uint8_t* out) noexcept {
    ++counters_.datagrams;
    const Decoded d = decode(p, n, false);
    if (!d.ok()) {
      ++counters_.bad;
      ++counters_.decode_errors[static_cast<std::size_t>(d.error)];
      return false;
    }
    const Datagram r = answer(d.value, now);
    return encode(r, out, kDatagramSize) == kDatagramSize;
  }

  /// The reply to a decoded command.
  Datagram answer(const Datagram& c, TimeNs now) noexcept {
    count_late(now);
    switch (static_cast<Command>(c.command)) {
      case Command::Null:
        ++counters_.nulls;
        if (session_ == Session::Idle || session_ == Session::Ended) {
          session_ = Session::Active;
          error_ = ControllerError::None;
          cmd_ = filt_;  // the program holds where the arm stands
        }
        break;
      case Command::Move:
        ++counters_.moves;
        move(c);
        break;
      case Command::End:
        ++counters_.ends;
        session_ = Session::Ended;
        break;
    }
    servo();
    return reply(c);
  }

  Session session() const noexcept { return session_; }
  ControllerError error() const noexcept { return error_; }
  std::uint16_t tcount() const noexcept { return tcount_; }
  const std::array<float, kAxes>& commanded() const noexcept { return cmd_; }
  const std::array<float, kAxes>& filtered() const noexcept { return filt_; }
  const std::array<float, kAxes>& encoder() const noexcept { return enc_; }
  /// The last move that was refused (the joint targets, or the XYZ pose, the client asked for).
  const std::array<float, kAxes>& refused_target() const noexcept { return refused_; }
  const ControllerCounters& counters() const noexcept { return counters_; }
  const ControllerConfig& config() const noexcept { return cfg_; }
  std::uint16_t outputs() const noexcept { return outputs_; }
  std::uint16_t output_top() const noexcept { return output_top_; }

 private:
  void count_late(TimeNs now) noexcept {
    // A client that skips cycles leaves the controller without a datagram: each whole cycle
    // without one counts as a failed cycle (the MXTTOUT behaviour).
    if (have_last_ && session_ == Session::Active && now > last_rx_) {
      const TimeNs gap = now - last_rx_;
      const TimeNs missed = (gap + cfg_.period_ns / 2) / cfg_.period_ns - 1;
      if (missed > 0) tcount_ = static_cast<std::uint16_t>(tcount_ + static_cast<std::uint16_t>(missed));
    }
    have_last_ = true;
    last_rx_ = now;
  }

  void move(const Datagram& c) noexcept {
    if (session_ == Session::Error) return;  // holds until the session ends
    if (session_ != Session::Active) {
      refuse(c, ControllerError::NoSession);
      return;
    }
    std::array<float, kAxes> q{};
    if (c.send_type == static_cast<std::uint16_t>(DataType::Joint)) {
      for (int i = 0; i < cfg_.axes; ++i) q[static_cast<std::size_t>(i)] = c.payload.real(i);
    } else if (c.send_type == static_cast<std::uint16_t>(DataType::Pose) && cfg_.joints != nullptr) {
      float pose[6];
      for (int i = 0; i < 6; ++i) pose[i] = c.payload.real(i);
      if (!cfg_.joints(pose, cmd_.data(), q.data(), cfg_.joints_ctx)) {
        refuse(c, ControllerError::Unreachable);
        return;
      }
    } else {
      refuse(c, ControllerError::NotJoint);
      return;
    }
    for (int i = 0; i < cfg_.axes; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!(q[k] >= cfg_.q_min[k] && q[k] <= cfg_.q_max[k])) {
        refuse(c, ControllerError::OutOfRange);
        return;
      }
      const float step = cfg_.qd_max[k] * static_cast<float>(static_cast<double>(cfg_.period_ns) * 1e-9) *
                         (1.0f + cfg_.step_margin);
      if (std::fabs(q[k] - cmd_[k]) > step) {
        refuse(c, ControllerError::StepTooLarge);
        return;
      }
    }
    for (int i = 0; i < cfg_.axes; ++i) cmd_[static_cast<std::size_t>(i)] = q[static_cast<std::size_t>(i)];
    if (c.send_io_type == static_cast<std::uint16_t>(IoType::Output)) {
      output_top_ = c.bit_top;
      outputs_ = static_cast<std::uint16_t>((outputs_ & ~c.bit_mask) | (c.io_data & c.bit_mask));
    }
  }

  void refuse(const Datagram& c, ControllerError e) noexcept {
    ++counters_.refused;
    for (int i = 0; i < kAxes; ++i) refused_[static_cast<std::size_t>(i)] = c.payload.real(i);
    error_ = e;
    session_ = Session::Error;
  }

  void servo() noexcept {
    // Encoders one cycle behind the filter; the filter a first-order lag of the command.
    enc_ = filt_;
    const double dt_ms = static_cast<double>(cfg_.period_ns) * 1e-6;
    const float a = cfg_.filter_ms > 0.0f ? static_cast<float>(1.0 - std::exp(-dt_ms / static_cast<double>(cfg_.filter_ms))) : 1.0f;
    for (int i = 0; i < cfg_.axes; ++i) {
      const auto k = static_cast<std::size_t>(i);
      filt_[k] += a * (cmd_[k] - filt_[k]);
    }
  }

  void fill(Payload& d, std::uint16_t type) const noexcept {
    d = Payload{};
    if (layout_of(type) == Layout::Pose) {
      if (cfg_.pose == nullptr) return;
      const std::array<float, kAxes>& q = type == 1 ? cmd_ : type == 4 ? filt_ : enc_;
      float v[6] = {};
      cfg_.pose(q.data(), v, cfg_.pose_ctx);
      for (int i = 0; i < 6; ++i) d.set_real(i, v[i]);
      return;
    }
    const std::array<float, kAxes>* src = nullptr;
    switch (type) {
      case 2: case 3: src = &cmd_; break;
      case 5: case 6: src = &filt_; break;
      case 8: case 9: src = &enc_; break;
      default: break;  // currents: this model has no drives (zeros)
    }
    if (src == nullptr) return;
    const bool pulse = layout_of(type) == Layout::Integer;
    for (int i = 0; i < cfg_.axes; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (pulse) d.set_integer(i, static_cast<std::int32_t>(std::lround((*src)[k] * cfg_.pulses_per_rad[k])));
      else d.set_real(i, (*src)[k]);
    }
  }

  Datagram reply(const Datagram& c) const noexcept {
    Datagram r;
    r.command = c.command;
    r.reply_type = c.reply_type;
    r.send_type = c.reply_type;  // payload 0 of a reply is monitor slot 0
    r.reserved = static_cast<std::uint16_t>(error_);
    for (int k = 0; k < kMonitors; ++k) {
      const std::uint16_t t = c.monitor_type(k);
      if (k > 0) r.set_monitor_type(k, static_cast<DataType>(t));
      fill(r.monitor(k), t);
    }
    r.reply_io_type = c.reply_io_type;
    r.send_io_type = c.send_io_type;
    r.bit_top = c.bit_top;
    r.bit_mask = c.bit_mask;
    r.io_data = c.reply_io_type == static_cast<std::uint16_t>(IoType::Output) ? outputs_ : 0;
    r.tcount = tcount_;
    r.ccount = c.ccount;
    return r;
  }

  ControllerConfig cfg_;
  Session session_ = Session::Idle;
  ControllerError error_ = ControllerError::None;
  std::array<float, kAxes> cmd_{}, filt_{}, enc_{}, refused_{};
  std::uint16_t tcount_ = 0;
  std::uint16_t outputs_ = 0, output_top_ = 0;
  bool have_last_ = false;
  TimeNs last_rx_ = 0;
  ControllerCounters counters_{};
};

/// A controller for the joints of a robot model's limits (position range, velocity per
/// cycle), starting at q_start, with pulses_per_rad for the pulse types.
template <typename S, int N>
ControllerConfig controller_config(const JointLimits<S, N>& l, const Eigen::Matrix<S, N, 1>& q_start,
                                   TimeNs period_ns, float filter_ms = 0.0f) noexcept {
  static_assert(N >= 1 && N <= kAxes);
  ControllerConfig c;
  c.axes = N;
  c.period_ns = period_ns;
  c.filter_ms = filter_ms;
  for (int i = 0; i < N; ++i) {
    const auto k = static_cast<std::size_t>(i);
    c.q_min[k] = static_cast<float>(l.lower(i));
    c.q_max[k] = static_cast<float>(l.upper(i));
    c.qd_max[k] = static_cast<float>(l.velocity(i));
    c.q_start[k] = static_cast<float>(q_start(i));
    c.pulses_per_rad[k] = 100000.0f;
  }
  return c;
}

}  // namespace lieact::hal::mxt
