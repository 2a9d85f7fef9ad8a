# Fuzzing of every wire decoder (feature, command, status, clock-sync frames; COBS), of the
# controller's communication side that dispatches them (WireLink), and of the MXT datagram
# decoder with the robot controller model behind it (mxt), and of the IPv4 stack's frame input
# (ipv4: hal/ipv4 with a bound socket, clock steps and sends; every sent frame checked).
#
# With LIEACT_FUZZ=ON (preset host-fuzz: clang++-14) each target is a libFuzzer binary with
# AddressSanitizer and UBSan; its CTest test (label "fuzz") runs it for a bounded time from
# the committed seed corpus corpus/<decoder>/. New inputs go to a scratch directory in the
# build tree, never into the committed corpus.
# Without LIEACT_FUZZ, on the host, the same sources link with a replay driver that runs the
# seed corpus once (label "fuzz-replay"), so the targets build with g++ and every seed is
# checked by each host build.
option(LIEACT_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

# diff_<decoder>: the fixed-point (Q28) decoder against the double one on the same bytes
# (fuzz_diff.hpp); seeded from the decoder's own corpus.
set(LIEACT_FUZZ_DECODERS feature command status clock_sync cobs wire_link diff_feature diff_command diff_status canopen mxt ipv4)
set(LIEACT_FUZZ_RUNS 200000 CACHE STRING "libFuzzer -runs per target in the fuzz tests")
set(LIEACT_FUZZ_MAX_TIME 10 CACHE STRING "libFuzzer -max_total_time (s) per target in the fuzz tests")

if(LIEACT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LIEACT_FUZZ needs clang (libFuzzer); use the host-fuzz preset")
  endif()
  foreach(_d ${LIEACT_FUZZ_DECODERS})
    string(REGEX REPLACE "^diff_" "" _corpus ${_d})
    add_executable(fuzz_${_d} fuzz_${_d}.cpp)
    target_link_libraries(fuzz_${_d} PRIVATE lieact::core lieact::hal_sim lieact::hal_canopen lieact::hal_mxt lieact::hal_ipv4)
    target_compile_options(fuzz_${_d} PRIVATE -fsanitize=fuzzer,address,undefined
                           -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(fuzz_${_d} PRIVATE -fsanitize=fuzzer,address,undefined)
    set(_work ${CMAKE_CURRENT_BINARY_DIR}/work/${_d})
    file(MAKE_DIRECTORY ${_work} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
    add_test(NAME fuzz_${_d}
      COMMAND fuzz_${_d} -runs=${LIEACT_FUZZ_RUNS} -max_total_time=${LIEACT_FUZZ_MAX_TIME}
              -seed=1 -print_final_stats=1
              -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${_d}-
              ${_work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_corpus})
    set_tests_properties(fuzz_${_d} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
elseif(LIEACT_HOST_NATIVE)
  foreach(_d ${LIEACT_FUZZ_DECODERS})
    string(REGEX REPLACE "^diff_" "" _corpus ${_d})
    add_executable(fuzz_replay_${_d} fuzz_${_d}.cpp replay_main.cpp)
    target_link_libraries(fuzz_replay_${_d} PRIVATE lieact::core lieact::hal_sim lieact::hal_canopen lieact::hal_mxt lieact::hal_ipv4 lieact_test_warnings)
    file(GLOB _seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_corpus}/*)
    add_test(NAME fuzz_replay_${_d} COMMAND fuzz_replay_${_d} ${_seeds})
    set_tests_properties(fuzz_replay_${_d} PROPERTIES LABELS fuzz-replay TIMEOUT 60)
  endforeach()
  add_executable(fuzz_make_corpus make_corpus.cpp)
  target_link_libraries(fuzz_make_corpus PRIVATE lieact::core lieact_test_warnings)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/session.cmake)
