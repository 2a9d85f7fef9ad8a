#pragma once
// All simulated HAL backends (lieact::hal_sim).
#include <lieact/hal/sim/sim_arm.hpp>
#include <lieact/hal/sim/sim_can.hpp>
#include <lieact/hal/sim/sim_clock.hpp>
#include <lieact/hal/sim/sim_datagram.hpp>
#include <lieact/hal/sim/sim_gripper.hpp>
#include <lieact/hal/sim/sim_serial.hpp>
