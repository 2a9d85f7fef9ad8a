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
# The MXT cycle of the report (docs/timing.md): 140 cycles (1 s) of the Linux controller against
# lieact_mxt_sim over loopback. Checks that both figures come out: the simulator's log has an
# interval for every pair of consecutive moves (at least 130 of the 140) and the controller timed
# round trips; the values themselves are not checked. About 3 s.
if(TARGET lieact_timing AND TARGET lieact_mxt_sim AND TARGET lieact_controller)
  set(_timing_mxt ${CMAKE_CURRENT_BINARY_DIR}/timing_mxt)
  add_test(NAME timing_report_mxt
    COMMAND ${CMAKE_COMMAND} -E env sh -c
      "rm -rf '${_timing_mxt}' && '$<TARGET_FILE:lieact_timing>' --period-us 1000 --cycles 10 --no-cyclictest --mxt-sim '$<TARGET_FILE:lieact_mxt_sim>' --mxt-controller '$<TARGET_FILE:lieact_controller>' --mxt-cycles 140 --out '${_timing_mxt}' && grep -q '^## The MXT cycle' '${_timing_mxt}/timing.md' && grep -q '^| round-trip time, us | [1-9]' '${_timing_mxt}/timing.md'")
  set_tests_properties(timing_report_mxt PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE
    PASS_REGULAR_EXPRESSION "mxt: period error n (1[3-9][0-9]|[2-9][0-9][0-9]) .* round trip n [1-9]")
endif()
