/// Explicit instantiation of the motion module for float; generator.hpp declares these extern.

#include <lieact/motion/motion.hpp>

namespace lieact {

template class MotionGenerator<float>;
template class JointMotionGenerator<float, 6>;

// The closed-form rest-to-rest profiles (profiles.hpp).
template struct motion::ConstantVelocityProfile<float>;
template struct motion::TrapezoidalProfile<float>;
template struct motion::MinimumJerkProfile<float>;
template struct motion::SRampProfile<float>;

}  // namespace lieact
