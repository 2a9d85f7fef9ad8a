#pragma once
/// ARM semihosting over `bkpt 0xAB` (Thumb, M profile). QEMU must run with
/// `-semihosting-config enable=on,target=native`, otherwise the breakpoint locks up the core.

#include <cstdint>

namespace lieact::board::semihosting {

enum Op : std::uint32_t {
  kOpen = 0x01,
  kClose = 0x02,
  kWrite0 = 0x04,
  kWrite = 0x05,
  kRead = 0x06,
  kGetCmdline = 0x15,
  kExitExtended = 0x20,
};

inline std::uint32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace lieact::board::semihosting
