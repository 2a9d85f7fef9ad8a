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

# A user's build with other flags: lieact_core configured with -march=native (AVX-512 where
# the machine has it: GCC 12 raises a false -Wuninitialized inside Eigen's AVX-512 code) and
# LIEACT_WERROR at its default, off. The warnings are printed; the build must not fail on
# them. GCC host builds without sanitizers only (the flags are the point, not the checks).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT LIEACT_SANITIZE AND NOT LIEACT_FUZZ)
  set(_native_build ${CMAKE_CURRENT_BINARY_DIR}/native-build)
  set(_launcher "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(_launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  add_test(NAME build_march_native
    COMMAND sh -c "rm -rf '${_native_build}' && '${CMAKE_COMMAND}' -S '${PROJECT_SOURCE_DIR}' -B '${_native_build}' -G '${CMAKE_GENERATOR}' -DCMAKE_CXX_COMPILER='${CMAKE_CXX_COMPILER}' -DCMAKE_C_COMPILER='${CMAKE_C_COMPILER}' ${_launcher} -DCMAKE_BUILD_TYPE=Release '-DCMAKE_CXX_FLAGS=-march=native' -DLIEACT_BUILD_TESTS=OFF -DLIEACT_BUILD_BENCH=OFF >/dev/null && '${CMAKE_COMMAND}' --build '${_native_build}' --target lieact_core -j2 && echo 'native: ok'")
  set_tests_properties(build_march_native PROPERTIES TIMEOUT 900 PASS_REGULAR_EXPRESSION "native: ok")
endif()
