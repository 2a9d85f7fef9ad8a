# Examples of the library's use, built and run as CTest tests on the host (README, "Using the
# library").
add_executable(example_servo_follow servo_follow.cpp)
target_link_libraries(example_servo_follow PRIVATE lieact::core lieact_test_warnings)
add_test(NAME example_servo_follow COMMAND example_servo_follow)
set_tests_properties(example_servo_follow PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "servo: reached")
