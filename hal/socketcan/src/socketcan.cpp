#include <lieact/hal/socketcan/socketcan.hpp>

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/netlink.h>
#include <linux/can/raw.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstring>

namespace lieact::hal {

namespace {

TimeNs monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

SocketCanBus::SocketCanBus(const char* ifname) noexcept {
  for (std::size_t k = 0; ifname != nullptr && ifname[k] != '\0' && k + 1 < ifname_.size(); ++k) ifname_[k] = ifname[k];
}

SocketCanBus::~SocketCanBus() { stop(); }

HalStatus SocketCanBus::set_filter(std::uint32_t want, std::uint32_t mask, bool extended) noexcept {
  if (fd_ >= 0) return HalStatus::AlreadyStarted;
  if (filter_count_ == kMaxFilters) return HalStatus::BadArgument;
  const std::uint32_t flag = extended ? CAN_EFF_FLAG : 0;
  filters_[filter_count_++] = Filter{(want & (extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | flag,
                                     (mask & (extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG};
  return HalStatus::Ok;
}

HalStatus SocketCanBus::start(std::uint32_t bitrate) noexcept {
  if (fd_ >= 0) return HalStatus::AlreadyStarted;
  if (bitrate == 0) return HalStatus::BadArgument;
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname_.data(), ifname_.size() < IFNAMSIZ ? ifname_.size() : IFNAMSIZ);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    errno_ = errno;
    close(fd);
    return HalStatus::IoError;
  }
  const can_err_mask_t errs = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
  (void)setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errs, sizeof errs);
  const int on = 1;
  (void)setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on);
  fd_active_ = false;
  ifreq mtu = ifr;  // SIOCGIFMTU overwrites the union that holds the index
  if (fd_requested_ && ioctl(fd, SIOCGIFMTU, &mtu) == 0 && mtu.ifr_mtu == static_cast<int>(CANFD_MTU))
    fd_active_ = setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) == 0;
  if (filter_count_ > 0) {
    can_filter f[kMaxFilters];
    for (std::size_t k = 0; k < filter_count_; ++k) {
      f[k].can_id = filters_[k].id;
      f[k].can_mask = filters_[k].mask;
    }
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f, static_cast<socklen_t>(filter_count_ * sizeof(can_filter))) < 0) {
      errno_ = errno;
      close(fd);
      return HalStatus::IoError;
    }
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    errno_ = errno;
    close(fd);
    return HalStatus::IoError;
  }
  fd_ = fd;
  state_ = BusState::Active;
  tx_head_ = tx_size_ = 0;
  overflow_pending_ = false;
  return HalStatus::Ok;
}

void SocketCanBus::stop() noexcept {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  state_ = BusState::Stopped;
  tx_head_ = tx_size_ = 0;
  overflow_pending_ = false;
}

bool SocketCanBus::write_now(const CanFrame& f) noexcept {
  can_frame c{};
  c.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0) | (f.remote ? CAN_RTR_FLAG : 0);
  c.len = f.dlc;
  if (!f.remote) std::memcpy(c.data, f.data.data(), f.dlc);
  const ssize_t n = write(fd_, &c, sizeof c);
  if (n == static_cast<ssize_t>(sizeof c)) {
    ++counters_.sent;
    return true;
  }
  errno_ = n < 0 ? errno : EIO;
  return false;
}

void SocketCanBus::flush() noexcept {
  while (tx_size_ > 0 && state_ != BusState::BusOff) {
    if (!write_now(tx_[tx_head_])) return;
    tx_head_ = (tx_head_ + 1) % kTxQueue;
    --tx_size_;
  }
}

HalStatus SocketCanBus::send(const CanFrame& frame) noexcept {
  if (fd_ < 0) return HalStatus::NotStarted;
  if (!frame.valid()) return HalStatus::BadArgument;
  if (state_ == BusState::BusOff) return HalStatus::LinkDown;
  flush();
  if (tx_size_ == 0 && write_now(frame)) return HalStatus::Ok;
  if (errno_ != EAGAIN && errno_ != EWOULDBLOCK && errno_ != ENOBUFS) return HalStatus::IoError;
  if (tx_size_ == kTxQueue) {
    ++counters_.tx_refused;
    return HalStatus::WouldBlock;
  }
  tx_[(tx_head_ + tx_size_) % kTxQueue] = frame;
  ++tx_size_;
  return HalStatus::Ok;
}

void SocketCanBus::on_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  if ((can_id & CAN_ERR_BUSOFF) != 0) {
    state_ = BusState::BusOff;
    tx_head_ = tx_size_ = 0;
    return;
  }
  if ((can_id & CAN_ERR_RESTARTED) != 0) state_ = BusState::Active;
  if ((can_id & CAN_ERR_CRTL) != 0) {
    if ((data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) state_ = BusState::Passive;
#ifdef CAN_ERR_CRTL_ACTIVE
    if ((data[1] & CAN_ERR_CRTL_ACTIVE) != 0) state_ = BusState::Active;
#endif
  }
}

HalStatus SocketCanBus::read_frame(void* c, std::size_t& n) noexcept {
  for (;;) {
    if (overflow_pending_) {
      overflow_pending_ = false;
      return HalStatus::Overflow;
    }
    iovec iov{c, fd_active_ ? sizeof(canfd_frame) : sizeof(can_frame)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t got = recvmsg(fd_, &msg, 0);
    if (got < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return HalStatus::WouldBlock;
      errno_ = errno;
      return HalStatus::IoError;
    }
    for (cmsghdr* h = CMSG_FIRSTHDR(&msg); h != nullptr; h = CMSG_NXTHDR(&msg, h)) {
      if (h->cmsg_level == SOL_SOCKET && h->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(h), sizeof drops);
        if (drops != kernel_drops_) {
          counters_.rx_overflow += drops - kernel_drops_;
          kernel_drops_ = drops;
          overflow_pending_ = true;
        }
      }
    }
    if (got != static_cast<ssize_t>(CAN_MTU) && got != static_cast<ssize_t>(CANFD_MTU)) continue;
    const auto* head = static_cast<const can_frame*>(c);
    if ((head->can_id & CAN_ERR_FLAG) != 0) {
      on_error_frame(head->can_id, head->data);
      continue;
    }
    n = static_cast<std::size_t>(got);
    return HalStatus::Ok;
  }
}

HalStatus SocketCanBus::poll(CanFrame& out) noexcept {
  if (fd_ < 0) return HalStatus::NotStarted;
  flush();
  for (;;) {
    canfd_frame c{};
    std::size_t n = 0;
    const HalStatus r = read_frame(&c, n);
    if (r != HalStatus::Ok) return r;
    if (n != CAN_MTU) continue;  // an FD frame: for poll_fd()
    out = CanFrame{};
    out.extended = (c.can_id & CAN_EFF_FLAG) != 0;
    out.remote = (c.can_id & CAN_RTR_FLAG) != 0;
    out.id = c.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.dlc = c.len > 8 ? 8 : c.len;
    if (!out.remote) std::memcpy(out.data.data(), c.data, out.dlc);
    out.time = monotonic_now();
    ++counters_.received;
    return HalStatus::Ok;  // a loss seen with this frame is reported by the next poll
  }
}

HalStatus SocketCanBus::poll_fd(CanFdFrame& out) noexcept {
  if (fd_ < 0) return HalStatus::NotStarted;
  flush();
  canfd_frame c{};
  std::size_t n = 0;
  const HalStatus r = read_frame(&c, n);
  if (r != HalStatus::Ok) return r;
  out = CanFdFrame{};
  out.fd = n == CANFD_MTU;
  out.extended = (c.can_id & CAN_EFF_FLAG) != 0;
  out.id = c.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  out.brs = out.fd && (c.flags & CANFD_BRS) != 0;
  out.remote = !out.fd && (c.can_id & CAN_RTR_FLAG) != 0;
  const std::uint8_t max_len = out.fd ? 64 : 8;
  out.len = c.len > max_len ? max_len : c.len;  // a remote request's len is the length asked for
  if (!out.remote) std::memcpy(out.data.data(), c.data, out.len);
  ++counters_.received;
  return HalStatus::Ok;
}

HalStatus SocketCanBus::send_fd(const CanFdFrame& frame) noexcept {
  if (fd_ < 0) return HalStatus::NotStarted;
  if (!fd_active_) return HalStatus::Unsupported;
  if (!frame.valid()) return HalStatus::BadArgument;
  if (state_ == BusState::BusOff) return HalStatus::LinkDown;
  canfd_frame c{};
  c.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0) | (frame.remote ? CAN_RTR_FLAG : 0);
  c.len = frame.len;
  c.flags = static_cast<std::uint8_t>((frame.brs ? CANFD_BRS : 0) | (frame.fd ? CANFD_FDF : 0));
  if (!frame.remote) std::memcpy(c.data, frame.data.data(), frame.len);
  const std::size_t size = frame.fd ? CANFD_MTU : CAN_MTU;
  const ssize_t n = write(fd_, &c, size);
  if (n == static_cast<ssize_t>(size)) {
    ++counters_.sent;
    return HalStatus::Ok;
  }
  errno_ = n < 0 ? errno : EIO;
  if (errno_ == EAGAIN || errno_ == EWOULDBLOCK || errno_ == ENOBUFS) {
    ++counters_.tx_refused;
    return HalStatus::WouldBlock;
  }
  return HalStatus::IoError;
}

HalStatus SocketCanBus::restart() noexcept { return can_link_attribute(IFLA_CAN_RESTART, 1); }

HalStatus SocketCanBus::set_restart_ms(std::uint32_t ms) noexcept { return can_link_attribute(IFLA_CAN_RESTART_MS, ms); }

// One RTM_NEWLINK request: ifinfomsg, IFLA_LINKINFO { IFLA_INFO_KIND "can", IFLA_INFO_DATA
// { type: u32 } }, then the kernel's NLMSG_ERROR answer (error 0 = acknowledged).
HalStatus SocketCanBus::can_link_attribute(unsigned short type, std::uint32_t value) noexcept {
  const unsigned index = if_nametoindex(ifname_.data());
  if (index == 0) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  struct Request {
    nlmsghdr h;
    ifinfomsg i;
    alignas(4) unsigned char attrs[64];
  } req{};
  std::size_t len = 0;
  auto put = [&](unsigned short t, const void* data, std::size_t n) -> rtattr* {
    auto* a = reinterpret_cast<rtattr*>(req.attrs + len);
    a->rta_type = t;
    a->rta_len = static_cast<unsigned short>(RTA_LENGTH(n));
    if (n > 0) std::memcpy(req.attrs + len + RTA_LENGTH(0), data, n);
    len += RTA_ALIGN(a->rta_len);
    return a;
  };
  rtattr* info = put(IFLA_LINKINFO, nullptr, 0);
  const std::size_t info_start = len - RTA_ALIGN(info->rta_len);
  put(IFLA_INFO_KIND, "can", 4);
  rtattr* data = put(IFLA_INFO_DATA, nullptr, 0);
  const std::size_t data_start = len - RTA_ALIGN(data->rta_len);
  put(type, &value, sizeof value);
  data->rta_len = static_cast<unsigned short>(len - data_start);
  info->rta_len = static_cast<unsigned short>(len - info_start);
  req.h.nlmsg_len = static_cast<std::uint32_t>(NLMSG_LENGTH(sizeof(ifinfomsg)) + len);
  req.h.nlmsg_type = RTM_NEWLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
  req.h.nlmsg_seq = 1;
  req.i.ifi_family = AF_UNSPEC;
  req.i.ifi_index = static_cast<int>(index);
  const int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) {
    errno_ = errno;
    return HalStatus::IoError;
  }
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  int err = 0;
  if (sendto(fd, &req, req.h.nlmsg_len, 0, reinterpret_cast<sockaddr*>(&kernel), sizeof kernel) < 0) {
    err = errno;
  } else {
    alignas(nlmsghdr) unsigned char answer[512];
    const ssize_t n = recv(fd, answer, sizeof answer, 0);
    const auto* h = reinterpret_cast<const nlmsghdr*>(answer);
    if (n < 0) err = errno;
    else if (n < static_cast<ssize_t>(NLMSG_LENGTH(sizeof(nlmsgerr))) || h->nlmsg_type != NLMSG_ERROR) err = EPROTO;
    else {
      nlmsgerr e{};
      std::memcpy(&e, answer + NLMSG_HDRLEN, sizeof e);
      err = -e.error;
    }
  }
  close(fd);
  if (err != 0) {
    errno_ = err;
    return HalStatus::IoError;
  }
  return HalStatus::Ok;
}

bool write_error_frame(const char* ifname, std::uint32_t err_class, std::uint8_t controller) noexcept {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, ifname, IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFINDEX, &ifr) == 0;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  ok = ok && ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  can_frame f{};
  f.can_id = CAN_ERR_FLAG | (err_class & CAN_ERR_MASK);
  f.len = CAN_ERR_DLC;
  f.data[1] = controller;
  ok = ok && ::write(fd, &f, sizeof f) == static_cast<ssize_t>(sizeof f);
  ::close(fd);
  return ok;
}

}  // namespace lieact::hal
