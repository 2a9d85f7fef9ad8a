/// Explicit instantiation of the motion module for double; generator.hpp declares these extern.

#include <lieact/motion/motion.hpp>

namespace lieact {

template class MotionGenerator<double>;
template class JointMotionGenerator<double, 6>;

}  // namespace lieact
