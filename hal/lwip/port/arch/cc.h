/* lwIP architecture glue of lieact's boards: little-endian Cortex-M, diagnostics off (no
   printf on the boards), assertions through the board's assert handler. */
#ifndef LIEACT_LWIP_ARCH_CC_H
#define LIEACT_LWIP_ARCH_CC_H

#ifdef __cplusplus
extern "C" {
#endif
void lieact_lwip_assert(const char* msg, const char* file, int line) __attribute__((noreturn));
#ifdef __cplusplus
}
#endif

#define LWIP_PLATFORM_DIAG(x) do { } while (0)
#define LWIP_PLATFORM_ASSERT(x) lieact_lwip_assert((x), __FILE__, __LINE__)
#define LWIP_NO_INTTYPES_H 0

#endif
