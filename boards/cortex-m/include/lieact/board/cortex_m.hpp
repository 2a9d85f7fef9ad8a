#pragma once
/// Cortex-M core helpers shared by the board drivers: memory-mapped registers, the NVIC and an
/// interrupt lock. ARMv7-M (M3, M4F); no allocation, callable from any context unless noted.

#include <cstdint>

namespace lieact::board::cortex_m {

inline volatile std::uint32_t& reg32(std::uintptr_t addr) noexcept {
  return *reinterpret_cast<volatile std::uint32_t*>(addr);
}
inline volatile std::uint8_t& reg8(std::uintptr_t addr) noexcept {
  return *reinterpret_cast<volatile std::uint8_t*>(addr);
}

inline constexpr std::uintptr_t kNvicIser = 0xE000E100u;  ///< set-enable, one bit per IRQ
inline constexpr std::uintptr_t kNvicIcer = 0xE000E180u;  ///< clear-enable
inline constexpr std::uintptr_t kNvicIcpr = 0xE000E280u;  ///< clear-pending
inline constexpr std::uintptr_t kNvicIspr = 0xE000E200u;  ///< set-pending
inline constexpr std::uintptr_t kNvicIpr = 0xE000E400u;   ///< priority, one byte per IRQ
inline constexpr std::uintptr_t kScbIcsr = 0xE000ED04u;
inline constexpr std::uintptr_t kScbShpr3 = 0xE000ED20u;  ///< PendSV (byte 2), SysTick (byte 3)
inline constexpr std::uint32_t kIcsrPendStSet = 1u << 26;

inline void nvic_enable(unsigned irq) noexcept { reg32(kNvicIser + 4u * (irq / 32u)) = 1u << (irq % 32u); }
inline void nvic_disable(unsigned irq) noexcept {
  reg32(kNvicIcer + 4u * (irq / 32u)) = 1u << (irq % 32u);
  asm volatile("dsb\n\tisb" ::: "memory");
}
inline void nvic_clear_pending(unsigned irq) noexcept { reg32(kNvicIcpr + 4u * (irq / 32u)) = 1u << (irq % 32u); }
/// Makes the IRQ pending as if its device had raised it (it runs once enabled and unmasked).
inline void nvic_set_pending(unsigned irq) noexcept { reg32(kNvicIspr + 4u * (irq / 32u)) = 1u << (irq % 32u); }
/// Priority 0 is the most urgent; the core implements the upper bits only.
inline void nvic_set_priority(unsigned irq, std::uint8_t prio) noexcept { reg8(kNvicIpr + irq) = prio; }
inline void systick_set_priority(std::uint8_t prio) noexcept { reg8(kScbShpr3 + 3u) = prio; }

/// Masks interrupts (PRIMASK) for the lifetime of the object and restores the previous mask,
/// so locks nest. Keep the locked section short and bounded.
class InterruptLock {
 public:
  InterruptLock() noexcept {
    asm volatile("mrs %0, primask" : "=r"(primask_));
    asm volatile("cpsid i" ::: "memory");
  }
  ~InterruptLock() { asm volatile("msr primask, %0" ::"r"(primask_) : "memory"); }
  InterruptLock(const InterruptLock&) = delete;
  InterruptLock& operator=(const InterruptLock&) = delete;

 private:
  std::uint32_t primask_ = 0;
};

inline void wait_for_interrupt() noexcept { asm volatile("wfi" ::: "memory"); }

}  // namespace lieact::board::cortex_m
