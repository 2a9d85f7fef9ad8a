# Test suites. The same sources build as cmocka executables on the host and as board images
# run under QEMU (or qemu-aarch64) through CMAKE_CROSSCOMPILING_EMULATOR.
add_library(lieact_test_support INTERFACE)
target_include_directories(lieact_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support/include)

# DDS domain ids of the transport tests (docs/transport.md): a base derived from the build
# directory, so that two builds testing at the same time on one machine (several worktrees)
# never share a domain; the tests use base + 0 .. base + 6 (valid ids: 0 .. 232).
string(MD5 _lieact_dir_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${_lieact_dir_hash}" 0 4 _lieact_dir_hash)
math(EXPR LIEACT_DDS_DOMAIN_BASE "0x${_lieact_dir_hash} % 220")
foreach(_i RANGE 6)
  math(EXPR LIEACT_DDS_DOMAIN_${_i} "${LIEACT_DDS_DOMAIN_BASE} + ${_i}")
endforeach()

set(LIEACT_HOST_NATIVE OFF)
if(LIEACT_BOARD STREQUAL "host")
  set(LIEACT_HOST_NATIVE ON)
  find_library(LIEACT_CMOCKA_LIB cmocka REQUIRED)
  find_path(LIEACT_CMOCKA_INCLUDE cmocka.h REQUIRED)
endif()

# lieact_add_suite(<name> SOURCES ... [HOST_ONLY] [TARGET_ONLY] [SMOKE] [FIXED] [NO_SANITIZE]
#                  [LIBS ...] [TIMEOUT s] [ARGS ...])
# SMOKE: also built when LIEACT_TEST_SET=smoke (presets whose ISA another preset tests fully).
# FIXED: also built when LIEACT_TEST_SET=fixed (the FPU-less board: fixed-point suites + SMOKE).
# NO_SANITIZE: skipped in sanitizer builds (pure fixed-size arithmetic, run by the plain host
# build; the sanitizer build is for memory and undefined behaviour in input handling).
function(lieact_add_suite name)
  cmake_parse_arguments(S "HOST_ONLY;TARGET_ONLY;SMOKE;FIXED;NO_SANITIZE" "TIMEOUT" "SOURCES;LIBS;ARGS" ${ARGN})
  if(LIEACT_TEST_SET STREQUAL "smoke" AND NOT S_SMOKE)
    return()
  endif()
  if(LIEACT_TEST_SET STREQUAL "fixed" AND NOT S_SMOKE AND NOT S_FIXED)
    return()
  endif()
  if(LIEACT_SANITIZE AND S_NO_SANITIZE)
    return()
  endif()
  if(S_HOST_ONLY AND NOT LIEACT_HOST_NATIVE)
    return()
  endif()
  if(S_TARGET_ONLY AND LIEACT_HOST_NATIVE)
    return()
  endif()
  add_executable(${name} ${S_SOURCES} ${PROJECT_SOURCE_DIR}/tests/support/src/registry.cpp
                 ${PROJECT_SOURCE_DIR}/tests/support/src/helpers.cpp)
  target_link_libraries(${name} PRIVATE lieact::core lieact_test_support lieact_test_warnings ${S_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/src)
  if(LIEACT_HOST_NATIVE)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/src/runner_cmocka.cpp)
    target_include_directories(${name} SYSTEM PRIVATE ${LIEACT_CMOCKA_INCLUDE})
    target_link_libraries(${name} PRIVATE ${LIEACT_CMOCKA_LIB})
  else()
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/src/runner_board.cpp)
    target_link_libraries(${name} PRIVATE lieact_board_api)
    lieact_board_image(${name})
  endif()
  add_test(NAME ${name} COMMAND ${name} ${S_ARGS})
  if(NOT S_TIMEOUT)
    set(S_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${S_TIMEOUT})
endfunction()

file(GLOB _subdirs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(_f unit property target hil bench install fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_f}/CMakeLists.txt)
    add_subdirectory(${_f})
  endif()
endforeach()
