# Control suites (docs/control.md): the task (state machine, validation, following, stops,
# jog, gripper) and the timing statistics run on the host and on the boards.
lieact_add_suite(test_control_unit SOURCES control_task.cpp control_timing.cpp TIMEOUT 600)
