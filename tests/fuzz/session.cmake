# Wire v2 session fuzz target (fuzz_session.cpp): libFuzzer with LIEACT_FUZZ, a seed-corpus
# replay on the plain host build. Long runs: fuzz_session -runs=10000000 -max_len=512 <dir> corpus/session.
if(NOT TARGET lieact::mbedcrypto)
  return()
endif()
if(LIEACT_FUZZ)
  add_executable(fuzz_session fuzz_session.cpp)
  target_link_libraries(fuzz_session PRIVATE lieact::core lieact::mbedcrypto)
  target_compile_options(fuzz_session PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(fuzz_session PRIVATE -fsanitize=fuzzer,address,undefined)
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/work/session)
  file(MAKE_DIRECTORY ${_work} ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
  add_test(NAME fuzz_session
    COMMAND fuzz_session -runs=${LIEACT_FUZZ_RUNS} -max_total_time=${LIEACT_FUZZ_MAX_TIME}
            -max_len=512 -seed=1 -print_final_stats=1
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/artifacts/session-
            ${_work} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/session)
  set_tests_properties(fuzz_session PROPERTIES LABELS fuzz TIMEOUT 120)
elseif(LIEACT_HOST_NATIVE)
  add_executable(fuzz_replay_session fuzz_session.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_session PRIVATE lieact::core lieact::mbedcrypto lieact_test_warnings)
  file(GLOB _seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/session/*)
  add_test(NAME fuzz_replay_session COMMAND fuzz_replay_session ${_seeds})
  set_tests_properties(fuzz_replay_session PROPERTIES LABELS fuzz-replay TIMEOUT 60)
endif()
