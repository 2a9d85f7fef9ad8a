# Install test: install lieact into a scratch prefix, then configure, build and run a separate
# project that finds it with find_package(lieact) and links lieact::core.
if(NOT LIEACT_HOST_NATIVE)
  return()
endif()
set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(_consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
add_test(NAME install_and_find_package
  COMMAND ${CMAKE_COMMAND}
    -DLIEACT_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DPREFIX=${_prefix}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCONSUMER_BUILD=${_consumer_build}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCONSUMER_FLAGS=$<$<BOOL:${LIEACT_SANITIZE}>:-fsanitize=address,undefined>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "consumer: ok")
