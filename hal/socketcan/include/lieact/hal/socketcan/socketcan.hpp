#pragma once
// SocketCanBus: the CanBus HAL over a Linux raw CAN socket (PF_CAN / CAN_RAW), classic frames.
// Linux only (host and LIEACT_BOARD=linux).
#include <array>
#include <cstddef>
#include <cstdint>
#include <lieact/hal/can_bus.hpp>

namespace lieact::hal {

/// A CAN FD frame (SocketCAN only; the CanBus HAL is classic CAN). len: 0-8, 12, 16, 20, 24,
/// 32, 48 or 64 bytes; brs: bit-rate switch for the data phase; fd false: a classic frame
/// (len <= 8) received on an FD socket.
struct CanFdFrame {
  std::uint32_t id = 0;
  bool extended = false;
  bool fd = true;
  bool brs = false;
  bool remote = false;  ///< classic remote request (RTR): len is the requested length, no data
  std::uint8_t len = 0;
  std::array<std::uint8_t, 64> data{};
  bool valid() const noexcept {
    const bool len_ok = len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 || len == 64;
    return len_ok && (fd || len <= 8) && (fd || !brs) && !(fd && remote) && id <= (extended ? 0x1FFFFFFFu : 0x7FFu);
  }
};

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

  /// CAN FD where the interface offers it: call before start(); start() then enables
  /// CAN_RAW_FD_FRAMES when the interface's MTU is CANFD_MTU (72: vcan, FD controllers) and
  /// fd_active() says so (false on a classic-only interface: start() still succeeds). With FD
  /// active, poll() returns classic frames and skips FD frames; poll_fd() returns both (fd
  /// false for classic). send_fd(): NotStarted, Unsupported when FD is not active,
  /// BadArgument for an invalid frame, LinkDown in bus-off, WouldBlock when the socket refuses
  /// (no queue for FD frames), IoError otherwise.
  void request_fd() noexcept { fd_requested_ = true; }
  bool fd_active() const noexcept { return fd_active_; }
  HalStatus send_fd(const CanFdFrame& frame) noexcept;
  HalStatus poll_fd(CanFdFrame& out) noexcept;
  HalStatus set_restart_ms(std::uint32_t ms) noexcept;

 private:
  bool write_now(const CanFrame& f) noexcept;  ///< false: the socket refused (try again later)
  void flush() noexcept;
  HalStatus can_link_attribute(unsigned short type, std::uint32_t value) noexcept;
  /// One frame from the socket into c (its length in bytes: CAN_MTU or CANFD_MTU); error
  /// frames and kernel drop reports are handled here. Ok, WouldBlock, Overflow or IoError.
  HalStatus read_frame(void* c, std::size_t& n) noexcept;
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
  bool fd_requested_ = false;
  bool fd_active_ = false;
  int errno_ = 0;
};

/// Writes one error frame (CAN_ERR_FLAG | err_class, data byte 1 = `controller`, the
/// CAN_ERR_CRTL_* bits) on `ifname` from a raw socket of its own: the kernel hands it to every
/// socket on the interface whose error filter has that class, the path a controller's bus-off
/// or error-passive report takes. For tests and HIL runs on vcan, which has no controller to
/// raise one. True if the whole frame was written.
bool write_error_frame(const char* ifname, std::uint32_t err_class, std::uint8_t controller = 0) noexcept;

}  // namespace lieact::hal
