# Motion suites (issue 5): profiles and the 1-D law, the generators, and the trajectory fuzz
# whose case count scales with LIEACT_TEST_SCALE / scale=N (docs/motion.md).
lieact_add_suite(test_motion_unit SOURCES motion_profiles.cpp motion_generator.cpp motion_feedforward.cpp TIMEOUT 600)
lieact_add_suite(test_motion_fuzz SOURCES motion_fuzz.cpp TIMEOUT 900)
