// Host files over semihosting (semihosting_file.hpp). A driver (static library): linked only
// into the images that use it.
#include <lieact/board/semihosting_file.hpp>

#include <cstdint>
#include <cstring>

#include "semihosting.hpp"

namespace lieact::board {
namespace {

// SYS_OPEN modes (ARM semihosting specification): 1 = "rb", 5 = "wb".
constexpr std::uint32_t kModeReadBinary = 1u;
constexpr std::uint32_t kModeWriteBinary = 5u;

int open_file(const char* path, std::uint32_t mode) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(path)), mode,
                                  static_cast<std::uint32_t>(std::strlen(path))};
  return static_cast<int>(semihosting::call(semihosting::kOpen, block));
}

void close_file(int fd) noexcept {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(fd)};
  static_cast<void>(semihosting::call(semihosting::kClose, block));
}

}  // namespace

int semihosting_read_file(const char* path, char* buf, std::size_t cap) noexcept {
  const int fd = open_file(path, kModeReadBinary);
  if (fd < 0) return -1;
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(fd),
                                  static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(buf)),
                                  static_cast<std::uint32_t>(cap)};
  // SYS_READ returns the number of bytes NOT read.
  const std::uint32_t left = semihosting::call(semihosting::kRead, block);
  close_file(fd);
  if (left > cap) return -1;
  return static_cast<int>(cap - left);
}

bool semihosting_write_file(const char* path, const char* data, std::size_t n) noexcept {
  const int fd = open_file(path, kModeWriteBinary);
  if (fd < 0) return false;
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(fd),
                                  static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(data)),
                                  static_cast<std::uint32_t>(n)};
  // SYS_WRITE returns the number of bytes NOT written.
  const std::uint32_t left = semihosting::call(semihosting::kWrite, block);
  close_file(fd);
  return left == 0;
}

}  // namespace lieact::board
