#pragma once
// DatagramRing: the received datagrams a DatagramSocket backend holds until receive() takes
// them (hal/ipv4's and hal/lwip's UDP sockets): a ring of equal slots over storage it does not
// own (BasicDatagramRing<Depth, SlotBytes> owns it). Allocation-free; control-task context
// (the stacks deliver into it from their poll, never from an interrupt).
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <lieact/hal/datagram_socket.hpp>
#include <lieact/hal/status.hpp>

namespace lieact::hal {

class DatagramRing {
 public:
  struct SlotInfo {     ///< one received datagram's length and sender
    std::size_t n = 0;  ///< slot bytes + 1: the datagram was larger (taken as Overflow)
    Endpoint from{};
  };

  constexpr DatagramRing(std::uint8_t* data, SlotInfo* info, std::size_t depth, std::size_t slot_bytes) noexcept
      : data_(data), info_(info), depth_(depth), slot_bytes_(slot_bytes) {}

  /// Where a datagram of n bytes from `from` goes (the caller copies its n bytes there), or
  /// nullptr: the ring is full (the datagram is dropped, dropped() counts it; the older ones
  /// stay), or n is larger than a slot (recorded: receive() takes it as Overflow; nothing to
  /// copy).
  std::uint8_t* push(std::size_t n, const Endpoint& from) noexcept {
    if (size_ == depth_) {
      ++dropped_;
      return nullptr;
    }
    const std::size_t k = (head_ + size_) % depth_;
    ++size_;
    info_[k].from = from;
    info_[k].n = n > slot_bytes_ ? slot_bytes_ + 1 : n;
    return n > slot_bytes_ ? nullptr : data_ + k * slot_bytes_;
  }

  /// The oldest datagram, DatagramSocket::receive's results: Ok with it in buf[0..n_out);
  /// WouldBlock when empty; Overflow (n_out = 0, from_out its sender) when it was larger than
  /// its slot or than cap: it is dropped either way.
  HalStatus pop(std::uint8_t* buf, std::size_t cap, std::size_t& n_out, Endpoint& from_out) noexcept {
    n_out = 0;
    if (size_ == 0) return HalStatus::WouldBlock;
    const SlotInfo& s = info_[head_];
    const std::uint8_t* const d = data_ + head_ * slot_bytes_;
    head_ = (head_ + 1) % depth_;
    --size_;
    from_out = s.from;
    if (s.n > slot_bytes_ || s.n > cap) return HalStatus::Overflow;
    std::memcpy(buf, d, s.n);
    n_out = s.n;
    return HalStatus::Ok;
  }

  bool empty() const noexcept { return size_ == 0; }
  void clear() noexcept { head_ = size_ = 0; }
  std::uint32_t dropped() const noexcept { return dropped_; }

 private:
  std::uint8_t* data_;  ///< depth_ slots of slot_bytes_
  SlotInfo* info_;
  std::size_t depth_, slot_bytes_;
  std::size_t head_ = 0, size_ = 0;
  std::uint32_t dropped_ = 0;
};

namespace detail {
/// A ring's storage, the first base of the socket that owns it (so it exists before the socket
/// takes its address). The datagrams' bytes are written before they are read: not
/// value-initialised (a global's are zero in .bss anyway).
template <std::size_t Depth, std::size_t SlotBytes>
struct DatagramSlots {
  static_assert(Depth >= 1 && SlotBytes >= 1 && SlotBytes <= DatagramSocket::kMaxDatagram, "a ring of datagrams");
  std::array<std::array<std::uint8_t, SlotBytes>, Depth> data;
  std::array<DatagramRing::SlotInfo, Depth> info{};
};
}  // namespace detail

}  // namespace lieact::hal
