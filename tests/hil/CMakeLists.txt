# Hardware-in-the-loop: the controller (control task + simulated arm and gripper) driven by the
# host tool lieact_hil over its byte stream: the Linux controller process natively (host
# preset), and the Cortex-M4F image under QEMU with UART0 on a unix socket (cortex-m4f preset,
# using the lieact_hil the host preset built). RUN_SERIAL: both run in real time.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hil AND TARGET lieact_controller)
  add_test(NAME hil_linux
    COMMAND lieact_hil --board linux --controller $<TARGET_FILE:lieact_controller>
            --report ${CMAKE_BINARY_DIR}/reports/hil-linux)
  set_tests_properties(hil_linux PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
  # The same beside two CPU hogs, 2 runs (docs/hil.md, "Under load"; 10 by hand).
  add_test(NAME hil_linux_loaded
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 2 $<TARGET_FILE:lieact_hil> --board linux
            --controller $<TARGET_FILE:lieact_controller>)
  set_tests_properties(hil_linux_loaded PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load")
endif()

if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  add_test(NAME hil_m4f
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_hil
            --board m4f --qemu-run ${LIEACT_QEMU_RUN} --image $<TARGET_FILE:lieact_controller>
            --report ${CMAKE_BINARY_DIR}/reports/hil-m4f)
  set_tests_properties(hil_m4f PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
  # Beside two CPU hogs the M4F run does not pass yet (docs/hil.md, "Under load"): no CTest;
  # by hand: tests/hil/run-loaded.sh <runs> <the hil_m4f command>.
endif()
