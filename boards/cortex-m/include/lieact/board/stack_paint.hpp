#pragma once
/// Stack high-water mark for the Cortex-M images (linker/cortex-m.ld's .stack: __stack_limit
/// up to __stack_top, growing down, .bss right below it). paint_stack() fills the unused stack
/// below the caller's frame with a pattern once, at the start of main; stack_used_bytes()
/// bounds the deepest use since then by the lowest word that lost the pattern;
/// stack_guard_intact() checks the lowest kStackGuardWords words (cheap enough for every
/// cycle): false once the stack came within that many words of running into .bss.
/// Thread mode only, interrupts included in the measure (they run on the same main stack).
#include <cstdint>

extern "C" std::uint32_t __stack_limit[];
extern "C" std::uint32_t __stack_top[];

namespace lieact::board {

inline constexpr std::uint32_t kPaint = 0x57ACC0DEu;
inline constexpr int kStackGuardWords = 64;  ///< 256 bytes

inline void paint_stack() noexcept {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* w = __stack_limit; w < sp - 64; ++w) *w = kPaint;
}

inline std::uint32_t stack_used_bytes() noexcept {
  const volatile std::uint32_t* w = __stack_limit;
  while (w < __stack_top && *w == kPaint) ++w;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - reinterpret_cast<std::uintptr_t>(w));
}

inline std::uint32_t stack_size_bytes() noexcept {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__stack_limit));
}

inline bool stack_guard_intact() noexcept {
  const volatile std::uint32_t* w = __stack_limit;
  for (int i = 0; i < kStackGuardWords; ++i)
    if (w[i] != kPaint) return false;
  return true;
}

}  // namespace lieact::board
