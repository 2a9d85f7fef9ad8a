#pragma once
#include <lieact/config.hpp>

/// Umbrella header of the kinematics module: product-of-exponentials chains and their
/// Jacobians, DH construction, joint limits and rescaling, incremental FK, the Jacobian inverse
/// with singularity classification, and the shipped robot models. The fixed-point forms in
/// kinematics/detail/ come in through the headers that use them.
#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/dh.hpp>
#include <lieact/kinematics/error.hpp>
#include <lieact/kinematics/incremental.hpp>
#include <lieact/kinematics/inverse.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/kinematics/models.hpp>
#include <lieact/kinematics/models/panda.hpp>
#include <lieact/kinematics/models/rv6s.hpp>
#include <lieact/kinematics/models/rv6sl.hpp>
#include <lieact/kinematics/models/ur5.hpp>
