/// Explicit instantiation of the motion module for double; generator.hpp declares these extern.

#include <lieact/motion/motion.hpp>

namespace lieact {

template class MotionGenerator<double>;
template class JointMotionGenerator<double, 6>;

// The closed-form rest-to-rest profiles (profiles.hpp).
template struct motion::ConstantVelocityProfile<double>;
template struct motion::TrapezoidalProfile<double>;
template struct motion::MinimumJerkProfile<double>;
template struct motion::SRampProfile<double>;

}  // namespace lieact
