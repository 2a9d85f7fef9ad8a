// The C library's memory and string functions the production images call (memcpy, memmove,
// memset, memcmp, strlen), small: newlib-nano's are the Cortex-M's unrolled ones, 1 040 B
// together on the M4F image; these are about 200 B, a word at a time where both pointers are
// word-aligned, else a byte at a time (docs/mxt.md, "Production image"). Linked only into the
// images built with lieact_board_image(... SMALL) (an object of lieact_board_small, so the C
// library's members are not pulled in); built without LTO and without builtins, so that the
// compiler neither turns these loops into calls of themselves nor inlines them away.
// Same results as the C standard's; memcpy's and memcmp's contracts as there (memcpy: no
// overlap; memmove: any overlap).
#include <cstddef>
#include <cstdint>

namespace {
typedef std::uint32_t __attribute__((may_alias)) Word;  // NOLINT: the attribute needs a typedef
inline Word* word(unsigned char* p) noexcept { return static_cast<Word*>(static_cast<void*>(p)); }
inline const Word* word(const unsigned char* p) noexcept { return static_cast<const Word*>(static_cast<const void*>(p)); }
inline bool aligned(const void* a, const void* b) noexcept {
  return ((reinterpret_cast<std::uintptr_t>(a) | reinterpret_cast<std::uintptr_t>(b)) & 3u) == 0u;
}
inline void copy_forward(unsigned char* d, const unsigned char* s, std::size_t n) noexcept {
  if (aligned(d, s)) {
    for (; n >= 4u; n -= 4u, d += 4, s += 4) *word(d) = *word(s);
  }
  for (; n != 0u; --n) *d++ = *s++;
}
}  // namespace

extern "C" {

void* memcpy(void* __restrict dst, const void* __restrict src, std::size_t n) {
  copy_forward(static_cast<unsigned char*>(dst), static_cast<const unsigned char*>(src), n);
  return dst;
}

void* memmove(void* dst, const void* src, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
  if (reinterpret_cast<std::uintptr_t>(d) - reinterpret_cast<std::uintptr_t>(s) >= n) {
    copy_forward(d, s, n);  // d before s, or after its end: a forward copy reads before it writes
  } else {
    while (n != 0u) {  // d inside [s, s + n): from the end
      --n;
      d[n] = s[n];
    }
  }
  return dst;
}

void* memset(void* dst, int c, std::size_t n) {
  auto* d = static_cast<unsigned char*>(dst);
  const auto b = static_cast<unsigned char>(c);
  if ((reinterpret_cast<std::uintptr_t>(d) & 3u) == 0u) {
    const std::uint32_t w = 0x01010101u * b;
    for (; n >= 4u; n -= 4u, d += 4) *word(d) = w;
  }
  for (; n != 0u; --n) *d++ = b;
  return dst;
}

int memcmp(const void* a, const void* b, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(a);
  const auto* q = static_cast<const unsigned char*>(b);
  for (; n != 0u; --n, ++p, ++q)
    if (*p != *q) return *p < *q ? -1 : 1;
  return 0;
}

std::size_t strlen(const char* s) {
  const char* e = s;
  while (*e != '\0') ++e;
  return static_cast<std::size_t>(e - s);
}

}  // extern "C"
