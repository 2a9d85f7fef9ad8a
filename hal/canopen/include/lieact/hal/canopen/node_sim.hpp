#pragma once
// GripperNodeSim: a CiA 402 CANopen gripper node on any CanBus (in-memory bus in unit tests,
// SocketCAN in the host tool lieact_gripper_sim). Object dictionary with the objects the master
// uses, NMT state machine, heartbeat producer, SDO server (expedited and segmented, aborts for
// missing objects, bad lengths, read-only, PDO rules), PDO mapping (RPDO1/2, TPDO1/2), the CiA
// 402 state machine with profile position and homing, and a gripper model: stroke 0..85 mm,
// velocity limit 0x607F, force limit 0x6072, an object between the jaws stops the fingers.
// Fault injection: heartbeat stop, EMCY, SDO abort, drive fault, following error, babbling.
// Allocation-free and exception-free; step(now) is the only place time passes.
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>
#include <lieact/hal/canopen/cia402.hpp>
#include <lieact/hal/canopen/frames.hpp>
#include <lieact/hal/gripper.hpp>

namespace lieact::hal::canopen {

struct GripperNodeConfig {
  std::uint8_t node = 1;
  std::uint32_t bitrate = 500'000;
  Micrometres stroke = 85'000;          ///< 0..85 mm
  std::int32_t counts_per_mm = 1000;    ///< position units (0x6064 / 0x607A) per mm of opening
  /// false: position = opening; true: position = stroke - opening (counts grow when closing).
  bool closing_positive = false;
  Micrometres start_width = 85'000;
  std::int32_t unhomed_offset = 1'234;  ///< counts added to 0x6064 until homing is done
  std::uint32_t max_velocity = 150'000; ///< 0x607F default, counts / s
  std::uint16_t heartbeat_ms = 0;       ///< 0x1017 after reset (0 = producer off)
  const char* name = "lieact gripper sim";
};

class GripperNodeSim {
 public:
  struct Entry {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint8_t size;      ///< bytes (1, 2, 4); 0 = string / domain (see name / domain)
    std::uint8_t access;    ///< kRo, kRw
    bool mappable;
    std::uint32_t value;
  };
  static constexpr std::uint8_t kRo = 1;
  static constexpr std::uint8_t kRw = 3;
  static constexpr std::size_t kDomainSize = 32;

  GripperNodeSim(CanBus& bus, const GripperNodeConfig& c = GripperNodeConfig{}) noexcept;

  /// Starts the bus and boots the node (boot-up message, then pre-operational).
  HalStatus power_on(TimeNs now) noexcept;
  /// Handles received frames and lets the model run to `now`.
  void step(TimeNs now) noexcept;

  // Gripper world.
  void place_object(Micrometres w) noexcept;
  void remove_object() noexcept { has_object_ = false; }

  // Fault injection.
  void set_heartbeat(bool on) noexcept { heartbeat_on_ = on; }
  /// Sends EMCY now (without a state change).
  void send_emcy(std::uint16_t code, std::uint8_t reg, std::uint8_t m0 = 0) noexcept;
  /// The next SDO request is answered with this abort code.
  void abort_next_sdo(std::uint32_t code) noexcept { forced_abort_ = code; }
  /// Drive fault: error code 0x603F = code, EMCY, CiA 402 Fault (until fault reset).
  void inject_fault(std::uint16_t code) noexcept;
  /// Statusword bit 13 in profile position (without contact) from now on, until fault reset.
  void inject_following_error() noexcept { following_forced_ = true; }
  /// `per_step` malformed or foreign frames every step (seeded, reproducible).
  void babble(std::uint32_t per_step, std::uint64_t seed) noexcept {
    babble_ = per_step;
    rng_ = seed | 1;
  }
  /// Object 0x2100 (u32, test hook): writing one of these by SDO injects the fault, so a
  /// master in another process can script faults over the bus.
  static constexpr std::uint32_t kInjectClear = 0, kInjectHeartbeatStop = 1, kInjectDriveFault = 2,
                                 kInjectSdoAbort = 3, kInjectFollowingError = 4, kInjectBabble = 5,
                                 kInjectRefuse = 6;
  void inject(std::uint32_t what) noexcept;
  /// The drive ignores every controlword (a refused command: no transition, no set-point ack).
  void refuse_commands(bool on) noexcept { refuse_commands_ = on; }
  /// No SDO answers at all (the server hangs).
  void mute_sdo(bool mute) noexcept { sdo_mute_ = mute; }

  // Inspection.
  NmtState nmt_state() const noexcept { return nmt_; }
  cia402::State drive_state() const noexcept { return state_; }
  Micrometres width() const noexcept;   ///< true opening, um (rounded)
  Millinewtons force(Millinewtons rated) const noexcept;
  bool homed() const noexcept { return homed_; }
  bool blocked() const noexcept { return blocked_; }
  std::uint16_t statusword() const noexcept { return sw_; }
  std::uint32_t sdo_requests() const noexcept { return sdo_requests_; }
  std::uint32_t refused() const noexcept { return refused_; }
  std::uint32_t emcy_sent() const noexcept { return emcy_sent_; }
  std::uint32_t tpdo_sent() const noexcept { return tpdo_sent_; }
  /// Object dictionary lookup (nullptr: missing).
  const Entry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  const std::uint8_t* domain(std::size_t& size) const noexcept {
    size = domain_size_;
    return domain_.data();
  }

 private:
  Entry* find_mut(std::uint16_t index, std::uint8_t sub) noexcept;
  std::uint32_t get(std::uint16_t index, std::uint8_t sub = 0) const noexcept;
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t v) noexcept;
  void reset_od(bool communication_only) noexcept;
  void boot(TimeNs now) noexcept;
  void send(const CanFrame& f) noexcept;
  void on_frame(const CanFrame& f, TimeNs now) noexcept;
  void on_nmt(const CanFrame& f, TimeNs now) noexcept;
  void on_sdo(const CanFrame& f) noexcept;
  void on_rpdo(int n, const CanFrame& f) noexcept;
  void on_sync() noexcept;
  void send_tpdo(int n) noexcept;
  /// SDO write checks + side effects; returns an abort code or 0.
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, const std::uint8_t* d, std::size_t n) noexcept;
  std::uint32_t check_mapping(std::uint16_t map_index, std::uint8_t count) const noexcept;
  std::uint8_t mapped_bytes(std::uint16_t map_index) const noexcept;
  void sdo_abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code) noexcept;
  void controlword(std::uint16_t cw) noexcept;
  void go_fault(std::uint16_t code) noexcept;
  void advance(TimeNs dt) noexcept;
  void update_status() noexcept;
  void do_babble() noexcept;
  std::uint64_t next_random() noexcept;
  std::int64_t opening_of(std::int64_t position) const noexcept;

  CanBus& bus_;
  GripperNodeConfig cfg_;
  std::array<Entry, 72> od_{};  // 66 used
  std::size_t od_size_ = 0;
  std::array<std::uint8_t, kDomainSize> domain_{};
  std::size_t domain_size_ = 0;
  bool powered_ = false;

  NmtState nmt_ = NmtState::BootUp;
  TimeNs last_ = 0;
  bool time_known_ = false;
  TimeNs next_heartbeat_ = 0;
  bool heartbeat_on_ = true;
  std::array<TimeNs, 2> next_event_{};
  std::array<std::uint32_t, 2> sync_count_{};
  std::array<CanFrame, 2> rpdo_buffered_{};
  std::array<bool, 2> rpdo_pending_{};

  // SDO server transfer.
  enum class Sdo : std::uint8_t { Idle, Download, Upload };
  Sdo sdo_ = Sdo::Idle;
  std::uint16_t sdo_index_ = 0;
  std::uint8_t sdo_sub_ = 0;
  std::uint8_t sdo_toggle_ = 0;
  std::array<std::uint8_t, kDomainSize> sdo_buf_{};
  std::size_t sdo_size_ = 0;     ///< download: indicated size; upload: bytes to send
  std::size_t sdo_offset_ = 0;
  std::uint32_t forced_abort_ = 0;
  bool sdo_mute_ = false;
  bool refuse_commands_ = false;

  // CiA 402.
  cia402::State state_ = cia402::State::SwitchOnDisabled;
  std::uint16_t cw_ = 0;
  std::uint16_t sw_ = 0;
  bool homed_ = false;
  bool homing_ = false;
  bool moving_ = false;
  bool set_point_ack_ = false;
  bool target_reached_ = true;
  bool blocked_ = false;
  bool following_error_ = false;
  bool following_forced_ = false;
  TimeNs blocked_time_ = 0;

  // Model, in opening counts (0 = closed, stroke_counts = open).
  std::int64_t stroke_counts_ = 0;
  std::int64_t opening_ = 0;
  std::int64_t goal_ = 0;
  std::int64_t speed_ = 0;      ///< counts / s
  std::int64_t residual_ = 0;   ///< counts * ns not yet moved
  bool has_object_ = false;
  bool object_fits_ = false;
  std::int64_t object_ = 0;     ///< object width in opening counts

  std::uint32_t babble_ = 0;
  std::uint64_t rng_ = 1;
  std::uint32_t sdo_requests_ = 0;
  std::uint32_t refused_ = 0;
  std::uint32_t emcy_sent_ = 0;
  std::uint32_t tpdo_sent_ = 0;
};

}  // namespace lieact::hal::canopen
