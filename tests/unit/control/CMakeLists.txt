# Control suites (docs/control.md): the task (state machine, validation, following, stops,
# jog, gripper), the timing statistics and the HAL glue run on the host and on the boards; the
# allocation count needs a host allocator hook.
lieact_add_suite(test_control_unit SOURCES control_task.cpp control_timing.cpp control_command_path.cpp
  control_single_precision.cpp TIMEOUT 600)
lieact_add_suite(test_control_loop SOURCES control_loop.cpp LIBS lieact::hal TIMEOUT 300)
lieact_add_suite(test_control_noalloc HOST_ONLY SOURCES control_noalloc.cpp TIMEOUT 120)
if(TARGET test_control_noalloc)
  # The test replaces the global operator new/delete with counting malloc/free wrappers; GCC
  # (at -O1, the sanitizer build) pairs the inlined new/delete and misreads them as mismatched.
  target_compile_options(test_control_noalloc PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>)
endif()
# The control task on fixed point (LieFixed poses, PlanFixed planning) against the double task
# on the same wire inputs, and the integer binary32 / ns / um conversions; host and the boards
# (cortex-m3: shorter scenarios).
lieact_add_suite(test_control_fixed FIXED SOURCES control_fixed.cpp TIMEOUT 900)
# The Cartesian servo: results, and the joint-limit fuzz over the four models (count argument
# scale=N; CI about 2 s, docs/control.md "Joint limits that always hold").
lieact_add_suite(test_control_servo HOST_ONLY SOURCES control_servo.cpp TIMEOUT 300)
if(LIEACT_HOST_NATIVE)
  lieact_add_suite(test_control_gripper_canopen HOST_ONLY SOURCES control_gripper_canopen.cpp
    LIBS lieact::hal_sim lieact::hal_canopen TIMEOUT 120)
endif()
