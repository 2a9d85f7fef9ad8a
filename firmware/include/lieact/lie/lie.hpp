#pragma once
#include <lieact/config.hpp>

/// Convenience header: the whole Lie-group core.

#include <lieact/lie/bch.hpp>
#include <lieact/lie/conversions.hpp>
#include <lieact/lie/distance.hpp>
#include <lieact/lie/dual_quaternion.hpp>
#include <lieact/lie/jacobians.hpp>
#include <lieact/lie/mean.hpp>
#include <lieact/lie/quaternion.hpp>
#include <lieact/lie/result.hpp>
#include <lieact/lie/se2.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so2.hpp>
#include <lieact/lie/so3.hpp>
#include <lieact/lie/types.hpp>
