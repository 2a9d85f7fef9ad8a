#pragma once
// RobotArm: typed joint-position interface to an arm controller (simulator, MXT over UDP, ...).
#include <Eigen/Core>
#include <cstdint>
#include <lieact/activation/time.hpp>
#include <lieact/hal/status.hpp>
#include <lieact/lie/types.hpp>

namespace lieact::hal {

enum class LinkState : std::uint8_t {
  Down = 0,     ///< stopped, or never heard from the arm
  Up = 1,       ///< feedback arrives within the backend's timeout
  Lost = 2,     ///< started, but feedback stopped arriving (watchdog expired)
  Fault = 3,    ///< the arm reports a fault (drive error, emergency stop, limit)
};

template <typename S, int N>
struct JointFeedback {
  TimeNs time = 0;                       ///< controller time the sample was taken by the arm
  std::uint32_t sequence = 0;            ///< increments by one per new sample
  Eigen::Matrix<S, N, 1> q = zero_of<Eigen::Matrix<S, N, 1>>();   ///< measured positions, rad
  Eigen::Matrix<S, N, 1> qd = zero_of<Eigen::Matrix<S, N, 1>>();  ///< measured velocities, rad/s
  std::uint32_t fault_code = 0;          ///< backend-specific, 0 = none
};

/// Contract (all operations: control-task context only, never from an ISR; none blocks)
/// - start(): Ok, AlreadyStarted, LinkDown (the arm cannot be reached), IoError.
/// - stop(): always succeeds; commanding stops, state() becomes Down. Idempotent.
/// - state(): Down when stopped; Up/Lost/Fault when started. Callable any time.
/// - read_feedback(out): Ok with the newest sample not read before; WouldBlock when no new
///   sample arrived since the last Ok (out untouched); NotStarted; LinkDown when state() is
///   Lost; Fault when the arm reports one (out holds the sample with fault_code set).
/// - command(q, time): queue the joint-position set-point for the arm's next cycle. Ok,
///   NotStarted, BadArgument (a non-finite entry: nothing is sent), LinkDown, Fault. The backend
///   never moves the arm beyond its own limits: a set-point out of range is clamped by the arm
///   and reported as Fault by the arm's feedback, not silently accepted.
/// - Recovery: a Fault (drive error, limit) stays latched; stop() followed by start() clears
///   it and the arm starts again holding its current position. Lost becomes Up by itself once
///   feedback arrives again.
template <typename S, int N>
class RobotArm {
 public:
  using Vector = Eigen::Matrix<S, N, 1>;
  virtual HalStatus start() noexcept = 0;
  virtual void stop() noexcept = 0;
  virtual LinkState state() const noexcept = 0;
  virtual HalStatus read_feedback(JointFeedback<S, N>& out) noexcept = 0;
  virtual HalStatus command(const Vector& q, TimeNs time) noexcept = 0;

 protected:
  RobotArm() = default;
  RobotArm(const RobotArm&) = default;
  RobotArm& operator=(const RobotArm&) = default;
  ~RobotArm() = default;
};

}  // namespace lieact::hal
