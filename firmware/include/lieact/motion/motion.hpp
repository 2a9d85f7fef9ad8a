#pragma once
#include <lieact/config.hpp>
/// Umbrella header of the motion module: profiles, the online 1-D law, the 3-D axis, the SE(3)
/// generator and the joint-space generator.
#include <lieact/motion/generator.hpp>
#include <lieact/motion/joint.hpp>
#include <lieact/motion/profiles.hpp>
#include <lieact/motion/sramp.hpp>
#include <lieact/motion/vector_axis.hpp>
