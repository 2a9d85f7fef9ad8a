# Board-level checks: the runner itself, fault and assert reporting, the no_heap guard.
lieact_add_suite(test_support SMOKE SOURCES format_tests.cpp TIMEOUT 120)
if(LIEACT_CORTEX_M AND TARGET test_support)
  # The board runner refuses a word it does not read (a typo, a bad seed, another suite's word)
  # with one line and exit 64, and runs no case; test_systick_clock_icount runs its own word.
  function(lieact_runner_refuses name word)
    string(REPLACE ";" " " _words "${ARGN}")
    add_test(NAME test_support_refuses_${name}
      COMMAND ${CMAKE_COMMAND} -DRUN=${LIEACT_QEMU_RUN} -DMACHINE=${LIEACT_QEMU_MACHINE}
              -DIMAGE=$<TARGET_FILE:test_support> "-DWORDS=${_words}" -DWORD=${word}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/refuses_word.cmake)
    set_tests_properties(test_support_refuses_${name} PROPERTIES TIMEOUT 60)
  endfunction()
  lieact_runner_refuses(typo sedd=5 scale=1 sedd=5)  # the word, then the command line
  lieact_runner_refuses(bad_seed seed=12x seed=12x)
  lieact_runner_refuses(other_suite icount=1 icount=1)
endif()
if(NOT LIEACT_CORTEX_M AND TARGET test_support AND NOT CMAKE_CROSSCOMPILING)
  # The host (cmocka) runner refuses the same way: exit 64, the word named, no case run.
  foreach(_w sedd=5 seed=12x icount=1)
    string(MAKE_C_IDENTIFIER "${_w}" _id)
    add_test(NAME test_support_refuses_host_${_id}
      COMMAND sh -c "'$<TARGET_FILE:test_support>' scale=1 ${_w}; rc=$?; [ $rc -eq 64 ] || { echo \"exit $rc, not 64\"; exit 1; }")
    set_tests_properties(test_support_refuses_host_${_id} PROPERTIES TIMEOUT 30
                         PASS_REGULAR_EXPRESSION "unknown word '${_w}'" FAIL_REGULAR_EXPRESSION "lieact tests: seed=|not 64")
  endforeach()
endif()

if(LIEACT_CORTEX_M)
  # An image that faults or asserts on request; the report must name what happened.
  add_executable(test_fault_probe fault_probe.cpp)
  target_link_libraries(test_fault_probe PRIVATE lieact::core lieact_test_warnings)
  lieact_board_image(test_fault_probe)
  foreach(_kind udf divzero badread assert eigen)
    add_test(NAME fault_report_${_kind} COMMAND test_fault_probe ${_kind})
  endforeach()
  set_tests_properties(fault_report_udf PROPERTIES PASS_REGULAR_EXPRESSION "UsageFault.*UNDEFINSTR")
  set_tests_properties(fault_report_divzero PROPERTIES PASS_REGULAR_EXPRESSION "UsageFault.*DIVBYZERO")
  set_tests_properties(fault_report_badread PROPERTIES PASS_REGULAR_EXPRESSION "BusFault.*PRECISERR.*BFAR = 0x")
  set_tests_properties(fault_report_assert PROPERTIES PASS_REGULAR_EXPRESSION "ASSERT FAILED: probe_value == 42")
  set_tests_properties(fault_report_eigen PROPERTIES PASS_REGULAR_EXPRESSION "ASSERT FAILED: .*index")

  # no_heap: an image that calls malloc must not link. The target is excluded from the build
  # and built by the test, which passes when the build fails with the guard's message.
  add_executable(test_no_heap_canary EXCLUDE_FROM_ALL no_heap_canary.cpp)
  target_link_libraries(test_no_heap_canary PRIVATE lieact::core)
  lieact_board_image(test_no_heap_canary)
  add_test(NAME no_heap_guard_refuses_malloc
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target test_no_heap_canary)
  set_tests_properties(no_heap_guard_refuses_malloc PROPERTIES PASS_REGULAR_EXPRESSION "no_heap: malloc is referenced")
endif()

# Accuracy on every platform against tables generated on the host with a __float128 reference
# (no wide floating type exists on the boards). The host also regenerates the table and checks
# that the committed one is current.
lieact_add_suite(test_lie_target_accuracy NO_SANITIZE SMOKE SOURCES lie_target_accuracy.cpp TIMEOUT 300)
if(LIEACT_HOST_NATIVE AND NOT LIEACT_SANITIZE)
  add_executable(gen_lie_tables gen_lie_tables.cpp)
  target_link_libraries(gen_lie_tables PRIVATE lieact_test_support quadmath)
  add_test(NAME lie_reference_tables_are_current
    COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:gen_lie_tables> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/lie_reference_tables.inc
            -DCOMMITTED=${CMAKE_CURRENT_SOURCE_DIR}/lie_reference_tables.inc -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tables.cmake)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/boards.cmake)
