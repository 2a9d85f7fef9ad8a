/// Explicit instantiation of the motion module for float; generator.hpp declares these extern.

#include <lieact/motion/motion.hpp>

namespace lieact {

template class MotionGenerator<float>;
template class JointMotionGenerator<float, 6>;

}  // namespace lieact
