# Unit suites. lie_accuracy needs the extended-precision reference (x86-64 long double), so it
# runs on the host only; the boards check the same zones against host-generated tables
# (tests/target).
lieact_add_suite(test_lie_unit NO_SANITIZE SOURCES lie_bad_input.cpp lie_fast_math.cpp TIMEOUT 600)
lieact_add_suite(test_lie_accuracy NO_SANITIZE HOST_ONLY SOURCES lie_accuracy.cpp ${PROJECT_SOURCE_DIR}/tests/support/src/reference.cpp)
if(TARGET test_lie_accuracy)
  target_link_libraries(test_lie_accuracy PRIVATE quadmath)
endif()
