#pragma once
/// One control cycle's kinematics on fixed pseudo-random inputs (RV-6S, 64 configurations
/// within limits and small spatial increments), shared by the host instruction counter and the
/// board benchmark. Ops: baseline (copy + keep), FK, FK + spatial Jacobian, the full cycle
/// (FK + Jacobian + damped least squares with sigma_min, manipulability and singularity
/// report), and the cycle plus joint-limit rescaling (limit_scale; limit_scale_cycle for Fixed).
#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact_test/test.hpp>

namespace lieact::bench {

inline constexpr int kKinInputs = 64;

template <typename T>
inline void keep_kin(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

template <typename S>
struct KinInputs {
  RobotModel<S, 6> model;
  InverseConfig<S, 6> cfg;
  CycleLimits<S, 6> cycle_limits;  ///< per-cycle limits (the fixed-point rescaling)
  JointVector<S, 6> q[kKinInputs];
  SpatialIncrement<S> dx[kKinInputs];

  explicit KinInputs(std::uint64_t seed) : model(models::rv6s<S>()) {
    lieact::test::Rng rng(seed);
    cfg.geometry = model.geometry;
    cycle_limits = make_cycle_limits(cycle_limit_table<S, 6>(models::rv6s_table, 0.00711));
    for (int i = 0; i < kKinInputs; ++i) {
      for (int k = 0; k < 6; ++k) {
        q[i](k) = static_cast<S>(rng.uniform(static_cast<double>(model.limits.lower(k)) + 0.1,
                                             static_cast<double>(model.limits.upper(k)) - 0.1));
        dx[i].twist(k) = static_cast<S>(rng.uniform(-1e-3, 1e-3));
      }
    }
  }
};

enum class KinOp : int { baseline, fk, fk_jacobian, cycle, cycle_limits, count };

inline const char* kin_op_name(KinOp op) {
  switch (op) {
    case KinOp::baseline: return "baseline";
    case KinOp::fk: return "FK";
    case KinOp::fk_jacobian: return "FK + Jacobian";
    case KinOp::cycle: return "FK + Jacobian + DLS solve";
    case KinOp::cycle_limits: return "cycle + limit rescaling";
    case KinOp::count: break;
  }
  return "?";
}

template <typename S>
__attribute__((noinline)) void run_kin(KinOp op, const KinInputs<S>& in, int n) {
  const S dt = S(0.00711);
  JointState<S, 6> st;
  switch (op) {
    case KinOp::baseline:
      for (int i = 0; i < n; ++i) {
        const JointVector<S, 6> q = in.q[i & (kKinInputs - 1)];
        keep_kin(q);
      }
      break;
    case KinOp::fk:
      for (int i = 0; i < n; ++i) {
        const SE3<S> t = in.model.chain.forward(in.q[i & (kKinInputs - 1)]);
        keep_kin(t);
      }
      break;
    case KinOp::fk_jacobian:
      for (int i = 0; i < n; ++i) {
        SE3<S> t;
        Jacobian<S, 6> j;
        in.model.chain.forward_and_jacobian(in.q[i & (kKinInputs - 1)], t, j);
        keep_kin(t);
        keep_kin(j);
      }
      break;
    case KinOp::cycle:
      for (int i = 0; i < n; ++i) {
        SE3<S> t;
        Jacobian<S, 6> j;
        in.model.chain.forward_and_jacobian(in.q[i & (kKinInputs - 1)], t, j);
        const InverseResult<S, 6> r = solve_increment<S, 6>(j, in.dx[i & (kKinInputs - 1)], in.cfg);
        keep_kin(t);
        keep_kin(r);
      }
      break;
    case KinOp::cycle_limits:
      for (int i = 0; i < n; ++i) {
        SE3<S> t;
        Jacobian<S, 6> j;
        st.q = in.q[i & (kKinInputs - 1)];
        in.model.chain.forward_and_jacobian(st.q, t, j);
        const InverseResult<S, 6> r = solve_increment<S, 6>(j, in.dx[i & (kKinInputs - 1)], in.cfg);
        if constexpr (ScalarTraits<S>::bounded) {
          // SI rate limits do not fit Q28: the per-cycle form (same constraints).
          CycleState<S, 6> cs;
          cs.q = st.q;
          const LimitScale<S> s = limit_scale_cycle(in.cycle_limits, cs, r.dq);
          keep_kin(s);
        } else {
          const LimitScale<S> s = limit_scale(in.model.limits, st, r.dq, dt);
          keep_kin(s);
        }
        keep_kin(t);
        keep_kin(r);
      }
      break;
    case KinOp::count:
      break;
  }
  (void)dt;
}

}  // namespace lieact::bench
