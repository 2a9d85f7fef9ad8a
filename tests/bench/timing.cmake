# Timing report smoke (host): lieact_timing runs a short control run at 1 ms, without the QEMU
# part (cyclictest for 1 s if installed), exits 0 and writes timing.md. Numbers are not checked (shared,
# noisy machines); tests/bench/run-timing.sh produces the real report.
if(TARGET lieact_timing)
  set(_timing_out ${CMAKE_CURRENT_BINARY_DIR}/timing_smoke)
  add_test(NAME timing_report_smoke
    COMMAND ${CMAKE_COMMAND} -E env sh -c
      "rm -rf '${_timing_out}' && '$<TARGET_FILE:lieact_timing>' --period-us 1000 --cycles 200 --out '${_timing_out}' && test -s '${_timing_out}/timing.md'")
  set_tests_properties(timing_report_smoke PROPERTIES TIMEOUT 60)
endif()
