# Control-cycle cost on the boards (issue 16): ControlTask::cycle() of the float, double and
# fixed task, instructions per cycle under QEMU -icount (p50 / p99 / max), and the image the
# per-function profile of tests/bench/profile_cycle.py traces. docs/fixed_point.md has the table.
if(LIEACT_CORTEX_M)
  add_executable(bench_control_target control_target.cpp)
  target_compile_definitions(bench_control_target PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
  target_link_libraries(bench_control_target PRIVATE lieact::core lieact_test_support lieact_test_warnings)
  # Full debug information (inlined frames) for the profile's attribution; code unchanged.
  target_compile_options(bench_control_target PRIVATE -g)
  lieact_board_image(bench_control_target)
  add_test(NAME bench_control_target_smoke COMMAND bench_control_target warm=20 cycles=20)
  set_tests_properties(bench_control_target_smoke PROPERTIES PASS_REGULAR_EXPRESSION "control cycle cost: done"
                       FAIL_REGULAR_EXPRESSION "NOT FOLLOWING|config refused")
endif()
