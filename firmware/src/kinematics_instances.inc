// Explicit instantiations of the kinematics module for one scalar and the shipped sizes (6 and 7
// joints); chain.hpp declares the Chain instances extern. Included by the three-line
// kinematics_<scalar>.cpp after `#define LIEACT_INSTANCE_SCALAR <scalar>`. The fixed-point unit
// (LIEACT_INSTANCE_FIXED, S = LieFixed = Fixed<28>) also instantiates the free functions and
// IncrementalFk (no extern declarations: other units may still instantiate them implicitly), so
// its object holds the whole fixed-point kinematics and the cortex-m3 test
// `fixed_objects_are_float_free` can check it for floating-point code. The range-aware forms for
// bounded scalars are documented in docs/kinematics.md.
#include <lieact/kinematics/chain.hpp>
#if defined(LIEACT_INSTANCE_FIXED)
#include <lieact/kinematics/incremental.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/kinematics/models.hpp>
#endif

namespace lieact {

using S = LIEACT_INSTANCE_SCALAR;

template class Chain<S, 6>;
template class Chain<S, 7>;

#if defined(LIEACT_INSTANCE_FIXED)
template class IncrementalFk<S, 6>;
template class IncrementalFk<S, 7>;
template RobotModel<S, 6> make_model<S, 6>(const RobotModelTable<6>&) noexcept;
template RobotModel<S, 7> make_model<S, 7>(const RobotModelTable<7>&) noexcept;
template InverseResult<S, 6> solve_increment<S, 6>(const Jacobian<S, 6>&, const SpatialIncrement<S>&,
                                                   const InverseConfig<S, 6>&, const JointVector<S, 6>*,
                                                   SigmaWarmStart<S>*) noexcept;
template InverseResult<S, 7> solve_increment<S, 7>(const Jacobian<S, 7>&, const SpatialIncrement<S>&,
                                                   const InverseConfig<S, 7>&, const JointVector<S, 7>*,
                                                   SigmaWarmStart<S>*) noexcept;
template LimitScale<S> limit_scale_cycle<S, 6>(const CycleLimits<S, 6>&, const CycleState<S, 6>&,
                                               const JointVector<S, 6>&) noexcept;
template LimitScale<S> limit_scale_cycle<S, 7>(const CycleLimits<S, 7>&, const CycleState<S, 7>&,
                                               const JointVector<S, 7>&) noexcept;
template JointVector<S, 6> joint_limit_avoidance<S, 6>(const JointVector<S, 6>&, const JointLimits<S, 6>&, S) noexcept;
template JointVector<S, 7> joint_limit_avoidance<S, 7>(const JointVector<S, 7>&, const JointLimits<S, 7>&, S) noexcept;
template CycleLimits<S, 6> make_cycle_limits<S, 6>(const CycleLimitTable<S, 6>&) noexcept;
template CycleLimits<S, 7> make_cycle_limits<S, 7>(const CycleLimitTable<S, 7>&) noexcept;
#endif

}  // namespace lieact
