cmake_minimum_required(VERSION 3.25)
project(lieact VERSION 0.1.0 DESCRIPTION "Sensor-based robot control on Lie algebras" LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Test and firmware builds keep asserts on (they go to the board's assert handler);
# release images and benchmarks define NDEBUG per target.
# Debug information: full (-g, the default: variables for gdb) or lines (-g1: line tables
# for backtraces and sanitizer reports; about a third less compile time on the Eigen-heavy
# units). tests/run.sh builds with lines.
set(LIEACT_DEBUG_INFO "full" CACHE STRING "Debug information: full (-g) or lines (-g1)")
set_property(CACHE LIEACT_DEBUG_INFO PROPERTY STRINGS full lines)
if(LIEACT_DEBUG_INFO STREQUAL "lines")
  set(_lieact_g "-g1")
elseif(LIEACT_DEBUG_INFO STREQUAL "full")
  set(_lieact_g "-g")
else()
  message(FATAL_ERROR "LIEACT_DEBUG_INFO must be full or lines, not '${LIEACT_DEBUG_INFO}'")
endif()
set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O2 ${_lieact_g}" CACHE STRING "" FORCE)
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 ${_lieact_g}" CACHE STRING "" FORCE)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

set(LIEACT_BOARD "host" CACHE STRING
    "Board to build for: host, qemu-mps2-an385, qemu-mps2-an386, netduinoplus2, linux")
set_property(CACHE LIEACT_BOARD PROPERTY STRINGS host qemu-mps2-an385 qemu-mps2-an386 netduinoplus2 linux)
option(LIEACT_SANITIZE "Build with address and undefined-behaviour sanitizers (host)" OFF)
option(LIEACT_BUILD_TESTS "Build the test suites" ON)
option(LIEACT_BUILD_BENCH "Build the benchmarks (host and boards)" ON)
# Warnings as errors: the project's presets and CI turn it on; a user's own build (another
# compiler version, -march=native, other flags) gets the warnings without failing on them.
option(LIEACT_WERROR "Treat warnings as errors (on in the project's presets)" OFF)
set(LIEACT_TEST_SET "full" CACHE STRING
    "Suites to build: full (every suite), smoke (the suites marked SMOKE: boards that share an ISA with a fully tested one) or fixed (SMOKE + FIXED: the FPU-less board)")
set_property(CACHE LIEACT_TEST_SET PROPERTY STRINGS full smoke fixed)

if(LIEACT_BOARD MATCHES "^(qemu-mps2-an38[56]|netduinoplus2)$")
  set(LIEACT_CORTEX_M ON)
else()
  set(LIEACT_CORTEX_M OFF)
endif()
if(LIEACT_CORTEX_M AND NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "LIEACT_BOARD=${LIEACT_BOARD} needs the arm-none-eabi toolchain: use its preset")
endif()

# Eigen 3.4, header-only. On the host the exported package target; for cross builds the same
# headers from the build machine (fixed-size use only, no system library involved).
find_package(Eigen3 3.4 QUIET NO_MODULE)
if(NOT TARGET Eigen3::Eigen)
  find_path(LIEACT_EIGEN_INCLUDE_DIR Eigen/Core PATHS /usr/include/eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${LIEACT_EIGEN_INCLUDE_DIR}")
endif()

# Warning policy: firmware and board code is warning-clean under the strict set.
set(LIEACT_WERROR_FLAG $<$<BOOL:${LIEACT_WERROR}>:-Werror>)
add_library(lieact_strict_warnings INTERFACE)
target_compile_options(lieact_strict_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wdouble-promotion -Wcast-align
  -Wnon-virtual-dtor -Wold-style-cast ${LIEACT_WERROR_FLAG})
add_library(lieact_test_warnings INTERFACE)
target_compile_options(lieact_test_warnings INTERFACE -Wall -Wextra -Wshadow -Wdouble-promotion ${LIEACT_WERROR_FLAG})

if(LIEACT_SANITIZE)
  # -O1 keeps sanitizer builds of the Eigen-heavy suites affordable in CI; the bugs they look
  # for do not depend on the optimisation level (the -O2 host build runs the same suites).
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 ${_lieact_g}" CACHE STRING "" FORCE)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 ${_lieact_g}" CACHE STRING "" FORCE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(boards)
if(EXISTS ${PROJECT_SOURCE_DIR}/host/CMakeLists.txt)
  add_subdirectory(host)
endif()
if(LIEACT_BUILD_TESTS OR LIEACT_BUILD_BENCH)
  enable_testing()
  add_subdirectory(tests)
  if(LIEACT_BOARD STREQUAL "host")
    add_subdirectory(examples)
  endif()
endif()
