#pragma once
/// The control task: cycle, state machine, limits, faults, timing statistics (docs/control.md).
#include <lieact/control/task.hpp>
#include <lieact/control/timing.hpp>
#include <lieact/control/types.hpp>
