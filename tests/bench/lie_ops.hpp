#pragma once
/// The Lie-group operations whose cost lieact tracks, on fixed pseudo-random inputs, shared by
/// the host benchmarks (callgrind instruction counts, Google Benchmark ns) and the board
/// benchmark (QEMU -icount). Each op runs `n` calls over 64 prepared inputs; results are
/// forced to memory so nothing is optimised away. The `baseline` op does the same loop and
/// forcing with a copy instead of the operation: its cost is subtracted per call.
#include <lieact/lie/bch.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>

namespace lieact::bench {

inline constexpr int kInputs = 64;

template <typename T>
inline void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

template <typename S>
struct LieInputs {
  Twist<S> x[kInputs];
  Twist<S> y[kInputs];
  SE3<S> a[kInputs];
  SE3<S> b[kInputs];
  Vec3<S> w[kInputs];
  SO3<S> r[kInputs];

  explicit LieInputs(std::uint64_t seed) {
    lieact::test::Rng rng(seed);
    for (int i = 0; i < kInputs; ++i) {
      // Angles spread over [0, pi] (a few tiny and near-pi ones), translations up to 1 m.
      Twist<double> xd, yd;
      for (int k = 0; k < 6; ++k) {
        xd(k) = rng.uniform(-1.0, 1.0);
        yd(k) = rng.uniform(-1.0, 1.0);
      }
      const double angle = (i % 8 == 0) ? 1e-6 : (i % 8 == 1) ? 3.14159 : rng.uniform(0.0, 3.14);
      xd.head<3>() *= angle / xd.head<3>().norm();
      yd.head<3>() *= 0.5 * rng.uniform(0.0, 3.14) / yd.head<3>().norm();
      x[i] = xd.cast<S>();
      y[i] = yd.cast<S>();
      a[i] = SE3<S>::exp(x[i]);
      b[i] = SE3<S>::exp(y[i]);
      w[i] = x[i].template head<3>();
      r[i] = SO3<S>::exp(w[i]);
    }
  }
};

enum class Op : int { baseline, se3_exp, se3_log, se3_compose_log, bch, so3_exp, so3_log, count };

inline const char* op_name(Op op) {
  switch (op) {
    case Op::baseline: return "baseline";
    case Op::se3_exp: return "SE3 exp";
    case Op::se3_log: return "SE3 log";
    case Op::se3_compose_log: return "SE3 compose+log";
    case Op::bch: return "bch (exact)";
    case Op::so3_exp: return "SO3 exp";
    case Op::so3_log: return "SO3 log";
    case Op::count: break;
  }
  return "?";
}

/// Runs `n` calls of `op`. noinline so that instruction counts and call sites are stable.
template <typename S>
__attribute__((noinline)) void run(Op op, const LieInputs<S>& in, int n) {
  switch (op) {
    case Op::baseline:
      for (int i = 0; i < n; ++i) {
        const SE3<S> t = in.a[i & (kInputs - 1)];
        keep(t);
      }
      break;
    case Op::se3_exp:
      for (int i = 0; i < n; ++i) {
        const SE3<S> t = SE3<S>::exp(in.x[i & (kInputs - 1)]);
        keep(t);
      }
      break;
    case Op::se3_log:
      for (int i = 0; i < n; ++i) {
        const Twist<S> t = in.a[i & (kInputs - 1)].log();
        keep(t);
      }
      break;
    case Op::se3_compose_log:
      for (int i = 0; i < n; ++i) {
        const Twist<S> t = (in.a[i & (kInputs - 1)] * in.b[i & (kInputs - 1)]).log();
        keep(t);
      }
      break;
    case Op::bch:
      for (int i = 0; i < n; ++i) {
        const Twist<S> t = bch(in.x[i & (kInputs - 1)], in.y[i & (kInputs - 1)]);
        keep(t);
      }
      break;
    case Op::so3_exp:
      for (int i = 0; i < n; ++i) {
        const SO3<S> t = SO3<S>::exp(in.w[i & (kInputs - 1)]);
        keep(t);
      }
      break;
    case Op::so3_log:
      for (int i = 0; i < n; ++i) {
        const Vec3<S> t = in.r[i & (kInputs - 1)].log();
        keep(t);
      }
      break;
    case Op::count:
      break;
  }
}

}  // namespace lieact::bench
