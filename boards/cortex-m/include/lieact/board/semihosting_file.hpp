#pragma once
/// Files of the debug host over ARM semihosting (SYS_OPEN, SYS_READ, SYS_WRITE, SYS_CLOSE):
/// how the QEMU Cortex-M boards read provisioning input that a real board keeps in flash or
/// OTP (the wire v2 key file, the persistent boot counter; docs/wire.md). Paths are the host's
/// (relative ones to QEMU's working directory). Thread mode, before the control loop starts
/// (each call stops the emulated core for a host round trip). No allocation.
#include <cstddef>

namespace lieact::board {

/// Reads at most cap bytes of the file at `path` into buf; the number read, or -1 when the
/// file cannot be opened or read.
int semihosting_read_file(const char* path, char* buf, std::size_t cap) noexcept;
/// Replaces the file at `path` with n bytes of data (created when absent); false on error.
bool semihosting_write_file(const char* path, const char* data, std::size_t n) noexcept;

}  // namespace lieact::board
