# Unit suites. lie_accuracy needs the extended-precision reference (x86-64 long double), so it
# runs on the host only; the boards check the same zones against host-generated tables
# (tests/target).
file(GLOB _lie_unit CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lie_*.cpp)
list(REMOVE_ITEM _lie_unit ${CMAKE_CURRENT_SOURCE_DIR}/lie_accuracy.cpp)
if(_lie_unit)
  lieact_add_suite(test_lie_unit SOURCES ${_lie_unit} TIMEOUT 600)
endif()
lieact_add_suite(test_lie_accuracy HOST_ONLY SOURCES lie_accuracy.cpp ${PROJECT_SOURCE_DIR}/tests/support/src/reference.cpp)
if(TARGET test_lie_accuracy)
  target_link_libraries(test_lie_accuracy PRIVATE quadmath)
endif()
