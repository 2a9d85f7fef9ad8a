/// Host only: a counting global operator new / malloc proves that ControlTask::cycle() (and
/// the bench around it) allocates nothing over many cycles of motion, stops,
/// rejections, jogs and gripper requests.

#include "control_support.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::uint64_t> g_allocs{0};
}

#if !defined(__SANITIZE_ADDRESS__)
// glibc: interpose malloc / calloc / realloc and forward to the libc implementation.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
#endif

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace lieact;
using namespace lieact::control;
using namespace lieact::control_test;

namespace {

template <typename S>
std::uint64_t drive(Task<S>& t, Bench<S>& b, int n) {
  const SE3<S> home = b.tool();
  const std::uint64_t before = g_allocs.load();
  for (int k = 0; k < n; ++k) {
    const int phase = k % 700;
    if (phase == 1) static_cast<void>(t.push_command(absolute(shifted(home, S(0.1), S(0.05), S(-0.05)), b.now)));
    if (phase == 100) static_cast<void>(t.push_command(simple<S>(wire::CommandKind::Stop, b.now)));
    if (phase == 300) static_cast<void>(t.push_command(simple<S>(wire::CommandKind::Reset, b.now)));
    if (phase == 301) {
      Twist<S> s = Twist<S>::Zero();
      s(4) = S(0.03);
      static_cast<void>(t.push_feature(feature(s, home, b.now, b.now)));
      static_cast<void>(t.push_feature(feature(s, home, 0, 1)));  // stale: rejected
    }
    if (phase == 500) {
      wire::Command<S> jog = simple<S>(wire::CommandKind::JointJog, b.now);
      jog.joint_count = 6;
      jog.joint_velocity[5] = S(0.3);
      jog.jog_duration = 200000000;
      static_cast<void>(t.push_command(jog));
      wire::Command<S> g = simple<S>(wire::CommandKind::Gripper, b.now);
      g.gripper_width = S(0.02);
      g.gripper_force = S(5);
      static_cast<void>(t.push_command(g));
    }
    if (phase == 650) b.feedback = false;  // watchdog fault, then back
    if (phase == 680) {
      b.feedback = true;
      static_cast<void>(t.push_command(simple<S>(wire::CommandKind::Reset, b.now)));
    }
    b.cycle();
  }
  return g_allocs.load() - before;
}

}  // namespace

LIEACT_TEST(control_cycle_allocates_nothing) {
  const int n = 7000 * static_cast<int>(lieact::test::scale());
  {
    Task<double>& t = fresh_task(ur5_config<double>());
    Bench<double> b(t);
    b.cycle();
    const std::uint64_t a = drive(t, b, n);
    lieact::test::print_u64("allocations in double cycles", a);
    LIEACT_CHECK(a == 0u);
    LIEACT_CHECK(t.counters().features_accepted > 0u);
    LIEACT_CHECK(t.counters().rejected_total() > 0u);
  }
  {
    Task<float>& t = fresh_task(ur5_config<float>());
    Bench<float> b(t);
    b.cycle();
    const std::uint64_t a = drive(t, b, n);
    lieact::test::print_u64("allocations in float cycles", a);
    LIEACT_CHECK(a == 0u);
  }
  // The counter works: an allocation is seen.
  const std::uint64_t before = g_allocs.load();
  int* p = new int(3);
  LIEACT_CHECK(g_allocs.load() > before);
  delete p;
}
