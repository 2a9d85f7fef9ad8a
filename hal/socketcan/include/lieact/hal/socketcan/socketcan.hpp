#pragma once
// SocketCanBus: the CanBus HAL over a Linux raw CAN socket (PF_CAN / CAN_RAW), classic frames.
// Linux only (host and LIEACT_BOARD=linux).
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>

namespace lieact::hal {

/// Contract additions to CanBus (lieact/hal/can_bus.hpp):
/// - start(bitrate): bitrate 0 is BadArgument; any other value is accepted and NOT applied: a
///   raw socket cannot set it (that is `ip link set <if> type can bitrate <b>`, netlink).
///   IoError when the kernel has no CAN (EAFNOSUPPORT), the interface does not exist or is down.
/// - send(): never blocks; when the socket refuses (EAGAIN / ENOBUFS: the interface's queue is
///   full) the frame waits in a bounded queue of kTxQueue frames, flushed by later send()/poll()
///   calls in order; a full queue refuses with WouldBlock (counted in tx_refused).
/// - poll(): error frames are consumed here: bus-off -> BusOff (send LinkDown), controller
///   error-passive -> Passive, "restarted" -> Active (after `ip link set <if> type can
///   restart-ms <ms>` or a manual restart). Frames the kernel dropped for a full socket buffer
///   (SO_RXQ_OVFL) are counted in rx_overflow and reported once as Overflow.
/// - set_filter(): receive filters (CAN_RAW_FILTER) applied at start(); at most kMaxFilters.
class SocketCanBus final : public CanBus {
 public:
  static constexpr std::size_t kTxQueue = 64;
  static constexpr std::size_t kMaxFilters = 8;

  /// ifname: e.g. "vcan0", "can0" (copied, at most 15 characters).
  explicit SocketCanBus(const char* ifname) noexcept;
  ~SocketCanBus();
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  HalStatus start(std::uint32_t bitrate) noexcept override;
  void stop() noexcept override;
  BusState state() const noexcept override { return state_; }
  HalStatus send(const CanFrame& frame) noexcept override;
  HalStatus poll(CanFrame& out) noexcept override;
  CanCounters counters() const noexcept override { return counters_; }

  /// Accept frames with (id & mask) == (want & mask); extended selects 29-bit ids. BadArgument
  /// when kMaxFilters are set; AlreadyStarted after start(). No filter: everything.
  HalStatus set_filter(std::uint32_t want, std::uint32_t mask, bool extended) noexcept;
  /// errno of the last failed system call (0 = none).
  int last_errno() const noexcept { return errno_; }
  std::size_t tx_queued() const noexcept { return tx_size_; }

  /// Controller restart and automatic restart over rtnetlink (what `ip link set <if> type can
  /// restart` / `restart-ms <ms>` send: RTM_NEWLINK, IFLA_LINKINFO kind "can", IFLA_CAN_RESTART
  /// / IFLA_CAN_RESTART_MS). Needs CAP_NET_ADMIN and a can-dev controller (not vcan: the
  /// kernel answers EOPNOTSUPP). The kernel refuses restart() unless the controller is bus-off
  /// and set_restart_ms() while the interface is up (EBUSY). IoError with last_errno() set on
  /// a refusal; Ok when the kernel acknowledged. A successful restart is reported to the socket
  /// as a "restarted" error frame, which poll() turns into Active. Usable before start().
  HalStatus restart() noexcept;
  HalStatus set_restart_ms(std::uint32_t ms) noexcept;

 private:
  bool write_now(const CanFrame& f) noexcept;  ///< false: the socket refused (try again later)
  void flush() noexcept;
  HalStatus can_link_attribute(unsigned short type, std::uint32_t value) noexcept;
  void on_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;

  std::array<char, 16> ifname_{};
  int fd_ = -1;
  BusState state_ = BusState::Stopped;
  CanCounters counters_{};
  bool overflow_pending_ = false;
  std::uint32_t kernel_drops_ = 0;
  std::array<CanFrame, kTxQueue> tx_{};
  std::size_t tx_head_ = 0;
  std::size_t tx_size_ = 0;
  struct Filter {
    std::uint32_t id, mask;
  };
  std::array<Filter, kMaxFilters> filters_{};
  std::size_t filter_count_ = 0;
  int errno_ = 0;
};

}  // namespace lieact::hal
