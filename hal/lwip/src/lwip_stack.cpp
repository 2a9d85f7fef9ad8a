#include <lieact/hal/lwip/lwip_stack.hpp>
#include <lieact/util/divide.hpp>

#include "lwip/etharp.h"
#include "lwip/init.h"
#include "lwip/netif.h"
#include "lwip/pbuf.h"
#include "lwip/timeouts.h"
#include "lwip/udp.h"
#include "netif/ethernet.h"

extern "C" [[noreturn]] void lieact_assert_failed(const char* expr, const char* file, int line);

namespace {
const lieact::hal::Clock* g_clock = nullptr;
struct netif g_netif;

ip4_addr_t to_ip(std::uint32_t host_order) noexcept {
  ip4_addr_t a;
  a.addr = lwip_htonl(host_order);
  return a;
}
}  // namespace

extern "C" void lieact_lwip_assert(const char* msg, const char* file, int line) { lieact_assert_failed(msg, file, line); }

/// lwIP's clock (NO_SYS): milliseconds of the board clock.
/// ns / 10^6 = (ns / 64) / 15625, without the C runtime's 64-bit divide (util/divide.hpp).
extern "C" u32_t sys_now(void) {
  return g_clock != nullptr
             ? static_cast<u32_t>(lieact::util::udiv64_small(static_cast<std::uint64_t>(g_clock->now()) >> 6, 15625u).quot)
             : 0u;
}

namespace lieact::hal::lwip {

signed char StackBase::netif_init(struct netif* n) noexcept {
  auto* self = static_cast<StackBase*>(n->state);
  n->name[0] = 'e';
  n->name[1] = 'n';
  n->output = etharp_output;
  n->linkoutput = &StackBase::link_output;
  n->mtu = 1500;
  n->hwaddr_len = 6;
  for (std::size_t k = 0; k < 6; ++k) n->hwaddr[k] = self->cfg_.mac[k];
  n->flags = NETIF_FLAG_BROADCAST | NETIF_FLAG_ETHARP | NETIF_FLAG_ETHERNET | NETIF_FLAG_LINK_UP;
  return ERR_OK;
}

signed char StackBase::link_output(struct netif* n, struct pbuf* p) noexcept {
  auto* self = static_cast<StackBase*>(n->state);
  if (p->tot_len > self->frame_bytes_) return ERR_BUF;
  const u16_t len = pbuf_copy_partial(p, self->frame_, p->tot_len, 0);
  if (self->dev_->send_frame(self->frame_, len) != HalStatus::Ok) {
    ++self->counters_.out_busy;
    return ERR_IF;
  }
  ++self->counters_.frames_out;
  return ERR_OK;
}

HalStatus StackBase::start(const NetConfig& c, FrameDevice& dev, const Clock& clock) noexcept {
  if (started_) return HalStatus::AlreadyStarted;
  if (c.address == 0) return HalStatus::BadArgument;
  cfg_ = c;
  dev_ = &dev;
  g_clock = &clock;
  lwip_init();
  const ip4_addr_t ip = to_ip(c.address), mask = to_ip(c.netmask), gw = to_ip(c.gateway);
  if (netif_add(&g_netif, &ip, &mask, &gw, this, &StackBase::netif_init, ethernet_input) == nullptr) return HalStatus::IoError;
  netif_set_default(&g_netif);
  netif_set_up(&g_netif);
  netif_set_link_up(&g_netif);
  started_ = true;
  return HalStatus::Ok;
}

void StackBase::poll() noexcept {
  if (!started_) return;
  for (int k = 0; k < kFramesPerPoll; ++k) {
    std::size_t n = 0;
    if (dev_->receive_frame(frame_, frame_bytes_, n) != HalStatus::Ok) break;
    struct pbuf* p = pbuf_alloc(PBUF_RAW, static_cast<u16_t>(n), PBUF_POOL);
    if (p == nullptr) {
      ++counters_.in_no_pbuf;
      continue;
    }
    static_cast<void>(pbuf_take(p, frame_, static_cast<u16_t>(n)));
    ++counters_.frames_in;
    if (g_netif.input(p, &g_netif) != ERR_OK) pbuf_free(p);
  }
  sys_check_timeouts();
}

namespace {
void on_udp(void* arg, struct udp_pcb*, struct pbuf* p, const ip_addr_t* addr, u16_t port) {
  static_cast<UdpSocketBase*>(arg)->deliver(p, lwip_ntohl(ip_2_ip4(addr)->addr), port);
}
}  // namespace

void UdpSocketBase::deliver(struct pbuf* p, std::uint32_t from_addr, std::uint16_t from_port) noexcept {
  if (std::uint8_t* slot = ring_.push(p->tot_len, Endpoint{from_addr, from_port}))
    static_cast<void>(pbuf_copy_partial(p, slot, p->tot_len, 0));
  pbuf_free(p);
}

HalStatus UdpSocketBase::open(const Endpoint& local) noexcept {
  if (pcb_ != nullptr) return HalStatus::AlreadyStarted;
  if (!stack_.started()) return HalStatus::IoError;
  pcb_ = udp_new();
  if (pcb_ == nullptr) return HalStatus::IoError;
  const ip4_addr_t any = to_ip(local.address);
  if (udp_bind(pcb_, &any, local.port) != ERR_OK) {
    udp_remove(pcb_);
    pcb_ = nullptr;
    return HalStatus::IoError;
  }
  udp_recv(pcb_, &on_udp, this);
  local_ = Endpoint{local.address, pcb_->local_port};
  ring_.clear();
  return HalStatus::Ok;
}

void UdpSocketBase::close() noexcept {
  if (pcb_ != nullptr) udp_remove(pcb_);
  pcb_ = nullptr;
  local_ = Endpoint{};
  ring_.clear();
}

HalStatus UdpSocketBase::send_to(const Endpoint& peer, const std::uint8_t* data, std::size_t n) noexcept {
  if (pcb_ == nullptr) return HalStatus::NotStarted;
  if (n == 0 || n > kMaxDatagram || data == nullptr || peer.port == 0) return HalStatus::BadArgument;
  struct pbuf* p = pbuf_alloc(PBUF_TRANSPORT, static_cast<u16_t>(n), PBUF_RAM);
  if (p == nullptr) return HalStatus::WouldBlock;
  static_cast<void>(pbuf_take(p, data, static_cast<u16_t>(n)));
  const ip4_addr_t to = to_ip(peer.address);
  const err_t e = udp_sendto(pcb_, p, &to, peer.port);
  pbuf_free(p);
  if (e == ERR_OK) return HalStatus::Ok;
  ++tx_errors_;
  return e == ERR_MEM ? HalStatus::WouldBlock : HalStatus::IoError;
}

HalStatus UdpSocketBase::receive(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept {
  n_out = 0;
  if (pcb_ == nullptr) return HalStatus::NotStarted;
  if (ring_.empty()) stack_.poll();
  return ring_.pop(buf, cap, n_out, from_out);
}

}  // namespace lieact::hal::lwip
