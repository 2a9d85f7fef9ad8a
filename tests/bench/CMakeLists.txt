# Benchmarks: reported, never asserted (shared, noisy machines). Host: instruction counts
# under callgrind and ns with Google Benchmark, built -O3 for the baseline x86-64 ISA. Boards:
# instructions per call under QEMU -icount. tests/bench/run-bench.sh produces the tables.
# The timing report's smoke test runs in every host build (the tool is a host tool).
include(${CMAKE_CURRENT_SOURCE_DIR}/timing.cmake)
if(NOT LIEACT_BUILD_BENCH)
  return()
endif()

if(LIEACT_HOST_NATIVE)
  set(_bench_flags -O3 -march=x86-64 -mtune=generic)
  add_executable(bench_lie_count lie_count.cpp)
  find_package(benchmark QUIET)
  set(_bench_targets bench_lie_count)
  if(benchmark_FOUND)
    add_executable(bench_lie_gbench lie_gbench.cpp)
    target_link_libraries(bench_lie_gbench PRIVATE benchmark::benchmark)
    list(APPEND _bench_targets bench_lie_gbench)
  endif()
  foreach(t ${_bench_targets})
    # Own instantiation with -O3 (no extern templates), asserts off, like a release image.
    target_compile_options(${t} PRIVATE ${_bench_flags})
    target_compile_definitions(${t} PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
    target_link_libraries(${t} PRIVATE lieact::core lieact_test_support lieact_test_warnings)
  endforeach()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_table.cpp)
    add_executable(bench_accuracy_table accuracy_table.cpp ${PROJECT_SOURCE_DIR}/tests/support/src/reference.cpp)
    target_link_libraries(bench_accuracy_table PRIVATE quadmath)
    target_link_libraries(bench_accuracy_table PRIVATE lieact::core lieact_test_support lieact_test_warnings)
  endif()
  # Smoke: the counting program runs (its numbers come from run-bench.sh).
  add_test(NAME bench_lie_count_smoke COMMAND bench_lie_count double 1 10)
elseif(LIEACT_CORTEX_M)
  add_executable(bench_lie_target lie_target.cpp)
  target_compile_definitions(bench_lie_target PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
  target_link_libraries(bench_lie_target PRIVATE lieact::core lieact_test_support lieact_test_warnings)
  lieact_board_image(bench_lie_target)
  add_test(NAME bench_lie_target_smoke COMMAND bench_lie_target calls=8)
  set_tests_properties(bench_lie_target_smoke PROPERTIES PASS_REGULAR_EXPRESSION "SE3 exp")
endif()

foreach(_module kinematics motion)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${_module}.cmake OPTIONAL)
endforeach()
