# Wire v2 session cost per frame on the M4F board (session_target.cpp; docs/wire.md).
if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact::mbedcrypto)
  add_executable(bench_session_target session_target.cpp)
  target_compile_definitions(bench_session_target PRIVATE NDEBUG)
  target_link_libraries(bench_session_target PRIVATE lieact::core lieact::mbedcrypto lieact_test_support lieact_test_warnings)
  lieact_board_image(bench_session_target)
  add_test(NAME bench_session_target_smoke COMMAND bench_session_target calls=4)
  set_tests_properties(bench_session_target_smoke PROPERTIES PASS_REGULAR_EXPRESSION "seal status")
endif()
