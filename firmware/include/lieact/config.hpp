#pragma once
/// Project-wide configuration included first by every lieact header.
///
/// Programmer errors (violated preconditions, Eigen's own asserts) go to one handler,
/// `lieact_assert_failed`, which every board provides (semihosting report and exit on the
/// QEMU boards; stderr + abort in the host library's weak default). Nothing here pulls in
/// printf, malloc or exceptions.

#include <cstdint>

/// The motion law's hot-path helpers are always inlined (the cycle's instruction counts depend
/// on it); an image built for size first (LIEACT_SIZE_OVER_SPEED: the production MXT image,
/// -Os) leaves the choice to the compiler.
#if defined(LIEACT_SIZE_OVER_SPEED)
#define LIEACT_HOT_INLINE inline
#else
#define LIEACT_HOT_INLINE [[gnu::always_inline]] inline
#endif
/// A function with a large frame of its own that an image built for size keeps out of line, so
/// its locals are on the stack only while it runs, not in its caller's frame for the whole
/// caller (the production MXT image's run loop, into which link-time optimisation inlines the
/// task's cycle). Other builds: no attribute, the compiler decides as before.
#if defined(LIEACT_SIZE_OVER_SPEED)
#define LIEACT_OWN_FRAME [[gnu::noinline]]
#else
#define LIEACT_OWN_FRAME
#endif
/// A small helper called from many places that an image built for size keeps out of line (one
/// body, each use a call), where inlining it everywhere costs more code than the call. Other
/// builds: no attribute, the compiler decides as before.
#if defined(LIEACT_SIZE_OVER_SPEED)
#define LIEACT_SIZE_OUTLINE [[gnu::noinline]]
#else
#define LIEACT_SIZE_OUTLINE
#endif

extern "C" [[noreturn]] void lieact_assert_failed(const char* expr, const char* file, int line);

#if defined(NDEBUG) && !defined(LIEACT_KEEP_ASSERTS)
#define LIEACT_ASSERT(cond) static_cast<void>(0)
#else
#define LIEACT_ASSERT(cond) \
  ((cond) ? static_cast<void>(0) : ::lieact_assert_failed(#cond, __FILE__, __LINE__))
#endif

// Route Eigen's internal checks to the same handler (only effective when this header is seen
// before the first Eigen include, which every lieact header guarantees).
#ifndef eigen_assert
#define eigen_assert(x) LIEACT_ASSERT(x)
#endif

#include <Eigen/Core>
