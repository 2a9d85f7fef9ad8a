# Motion suites (issue 5): profiles and the 1-D law, the generators, and the trajectory fuzz
# whose case count scales with LIEACT_TEST_SCALE / scale=N (docs/motion.md).
lieact_add_suite(test_motion_unit SOURCES motion_profiles.cpp motion_generator.cpp motion_feedforward.cpp TIMEOUT 600)
lieact_add_suite(test_motion_fuzz SOURCES motion_fuzz.cpp TIMEOUT 900)
# Sensor-driven targets (issue 12): random walks and white-noise jitter set every cycle,
# against a per-axis time-optimal reference follower; the jitter fuzz.
lieact_add_suite(test_motion_jitter SOURCES motion_jitter.cpp TIMEOUT 600)
lieact_add_suite(test_motion_jitter_fixed FIXED SOURCES motion_jitter_fixed.cpp TIMEOUT 600)
# NO_SANITIZE: 65 s under host-asan (ran clean there once, 2026-12-14); the integer arithmetic
# underneath stays sanitized through test_wide_fixed.
lieact_add_suite(test_motion_fixed FIXED NO_SANITIZE SOURCES motion_fixed.cpp TIMEOUT 600)
# The closed-form profiles (profiles.hpp) on PlanFixed against double: durations, samples,
# limits, exact ends, the normalising roots and the min-jerk phase inference.
lieact_add_suite(test_motion_profiles_fixed FIXED SOURCES motion_profiles_fixed.cpp TIMEOUT 300)
# The stop-surface search's secant point on PlanFixed (issue 16, round (j)): inside the
# bracket and within its documented bound of the exact secant point.
lieact_add_suite(test_motion_secant_fixed FIXED SOURCES motion_secant_fixed.cpp TIMEOUT 300)
# The fixed law in the forms of the images built for size (LIEACT_SIZE_OVER_SPEED, config.hpp:
# the production image lieact_controller_mxt): no Newton step in the warm start, no early
# rejection in the dead-beat test, both acceleration bounds of the interval formed, the Q40
# product's portable form. The assertions of test_motion_fixed and test_motion_jitter_fixed on
# that law (host only; the target images run the fast forms).
foreach(_suite fixed jitter_fixed)
  lieact_add_suite(test_motion_${_suite}_size FIXED NO_SANITIZE HOST_ONLY SOURCES motion_${_suite}.cpp TIMEOUT 600)
  if(TARGET test_motion_${_suite}_size)
    target_compile_definitions(test_motion_${_suite}_size PRIVATE LIEACT_SIZE_OVER_SPEED)
  endif()
endforeach()
