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
