#pragma once
/// The main of every host tool (host/tools/): the tool's body runs inside a handler so that no
/// tool ends on an uncaught exception. An exception (a lost link, a peer that reset, a file
/// that cannot be read or written, ...) becomes one line `<tool>: error: <what>` on stderr and
/// exit status 3 (kExitError); what the tool printed or wrote before stays. Usage errors keep
/// each tool's own status (2).
#include <cstdio>
#include <exception>

namespace lieact::host {

inline constexpr int kExitError = 3;  ///< the tool ended on an error it reported in one line

template <class Body>
int guarded_main(const char* tool, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fflush(stdout);
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
  } catch (...) {
    std::fflush(stdout);
    std::fprintf(stderr, "%s: error: unknown exception\n", tool);
  }
  return kExitError;
}

}  // namespace lieact::host
