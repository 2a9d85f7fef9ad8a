# DDS transport benchmark, short (about 28 s): ddsperf's round trip beside lieact's one-way
# feature latency publisher -> lieact_controller --dds's inbox and -> a bare DDS reader (plain
# and secured), and 10 000 features/s for 1 s. Asserts only zero loss (reliable topic, every
# feature in the controller's inbox); the latency figures and the goal (median <= 1.5 x
# ddsperf's half round trip) are reported. The long run: tests/bench/run-dds-bench.sh without --short.
if(TARGET lieact_dds_bench AND TARGET lieact_controller AND LIEACT_DDS_SECURITY_DIR)
  find_program(LIEACT_DDSPERF ddsperf)
  find_program(LIEACT_OPENSSL_BENCH openssl)
  if(LIEACT_DDSPERF AND LIEACT_OPENSSL_BENCH)
    add_test(NAME bench_dds_short
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-dds-bench.sh $<TARGET_FILE:lieact_dds_bench>
              ${PROJECT_SOURCE_DIR}/host/transport/make-security.sh ${CMAKE_CURRENT_BINARY_DIR}/dds ${LIEACT_DDS_DOMAIN_3} $<TARGET_FILE:lieact_controller> --short)
    set_tests_properties(bench_dds_short PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "dds bench: PASS")
  endif()
endif()
