/// boards/cortex-m/small_libc.cpp (the production images' memcpy, memmove, memset, memcmp,
/// strlen), compiled here under other names (small_*), against the host's C library: seeded
/// sizes 0-259 at every alignment, memmove over overlaps in both directions, memcmp's sign.
#include <lieact_test/test.hpp>

#include <cstddef>
#include <cstring>

extern "C" {
void* small_memcpy(void*, const void*, std::size_t);
void* small_memmove(void*, const void*, std::size_t);
void* small_memset(void*, int, std::size_t);
int small_memcmp(const void*, const void*, std::size_t);
std::size_t small_strlen(const char*);
}

LIEACT_TEST(board_small_libc_matches_the_c_library) {
  lieact::test::Rng rng = lieact::test::rng_for(0x5113C);
  static unsigned char a[600], b[600];
  int bad = 0;
  for (int it = 0; it < 100000; ++it) {
    for (unsigned char& x : a) x = static_cast<unsigned char>(rng.below(256));
    std::memcpy(b, a, sizeof a);
    const std::size_t n = rng.below(260), s = rng.below(300), d = rng.below(300);
    const int c = static_cast<int>(rng.below(512)) - 256;
    switch (it % 5) {
      case 0:
        if (s + n <= d || d + n <= s) {
          if (small_memcpy(a + d, a + s, n) != a + d) ++bad;
          std::memcpy(b + d, b + s, n);
        }
        break;
      case 1:
        if (small_memmove(a + d, a + s, n) != a + d) ++bad;
        std::memmove(b + d, b + s, n);
        break;
      case 2:
        if (small_memset(a + d, c, n) != a + d) ++bad;
        std::memset(b + d, c, n);
        break;
      case 3: {
        a[s + n] = b[s + n] = 0;
        for (std::size_t k = s; k < s + n; ++k)
          if (a[k] == 0) a[k] = b[k] = 1;
        if (small_strlen(reinterpret_cast<const char*>(a + s)) != std::strlen(reinterpret_cast<const char*>(b + s))) ++bad;
        break;
      }
      default: {
        std::memmove(a + d, a + s, n / 2);  // equal prefixes of any length (the ranges may overlap)
        std::memmove(b + d, b + s, n / 2);
        const int x = small_memcmp(a + s, a + d, n), y = std::memcmp(b + s, b + d, n);
        if ((x > 0) != (y > 0) || (x < 0) != (y < 0)) ++bad;
      }
    }
    if (std::memcmp(a, b, sizeof a) != 0) ++bad;
  }
  LIEACT_CHECK(bad == 0);
}
