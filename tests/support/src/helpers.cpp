#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cstring>

namespace lieact::test {

int cases(int host, int board) noexcept {
  return static_cast<int>(scale()) * (on_target() ? board : host);
}

bool bytes_equal(const std::uint8_t* a, std::size_t na, const std::uint8_t* b, std::size_t nb) noexcept {
  return na == nb && (na == 0 || std::memcmp(a, b, na) == 0);
}

}  // namespace lieact::test
