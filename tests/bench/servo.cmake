# Servo stop bench (docs/control.md, "Joint limits that always hold"): stop path deviation and
# slowdown of the joint filter against the Cartesian-only plan; `count` mode for callgrind.
if(LIEACT_HOST_NATIVE)
  add_executable(bench_servo_stops servo_stops.cpp)
  target_compile_options(bench_servo_stops PRIVATE -O3 -march=x86-64 -mtune=generic)
  target_compile_definitions(bench_servo_stops PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
  target_link_libraries(bench_servo_stops PRIVATE lieact::core lieact_test_support lieact_test_warnings)
  add_test(NAME bench_servo_stops_smoke COMMAND bench_servo_stops 5)
  set_tests_properties(bench_servo_stops_smoke PROPERTIES PASS_REGULAR_EXPRESSION "ur5")
endif()
