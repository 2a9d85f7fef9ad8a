# Hardware-in-the-loop: the controller (control task + simulated arm and gripper) driven by the
# host tool lieact_hil over its byte stream: the Linux controller process natively (host
# preset), and the Cortex-M4F image under QEMU with UART0 on a unix socket (cortex-m4f preset,
# using the lieact_hil the host preset built). RUN_SERIAL: both run in real time.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hil AND TARGET lieact_controller)
  add_test(NAME hil_linux
    COMMAND lieact_hil --board linux --controller $<TARGET_FILE:lieact_controller>
            --report ${CMAKE_BINARY_DIR}/reports/hil-linux)
  set_tests_properties(hil_linux PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
endif()

# MXT: the Linux controller drives lieact_mxt_sim over loopback (tests/hil/run-mxt.sh,
# docs/hil.md "MXT runs"): the HIL scenario, then one fault run each (about 3.5 s of 420
# controller cycles at 7.11 ms): name, expected end, simulator fault options.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hil AND TARGET lieact_controller AND TARGET lieact_mxt_sim)
  set(_mxt_run ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt.sh)
  add_test(NAME hil_linux_mxt
    COMMAND ${_mxt_run} hil $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_hil> $<TARGET_FILE:lieact_controller>
            ${CMAKE_BINARY_DIR}/reports/hil-linux-mxt)
  set_tests_properties(hil_linux_mxt PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "run-mxt: PASS")
  set(_mxt_faults
    "drop_1pct|continue|--drop,0.01"
    "drop_10pct|drops|--drop,0.10"
    "drop_burst_2|continue|--drop-burst,2@200"
    "drop_burst_4|lost|--drop-burst,4@200"
    "delay_1_cycle|continue|--delay-cycles,1"
    "delay_3_cycles|lost|--delay-cycles,3"
    "late_20ms|lost|--late-us,20000"
    "duplicate|continue|--duplicate,0.2"
    "reorder|continue|--reorder,0.1"
    "corrupt|continue|--corrupt,0.05"
    "killed|killed|--exit-after,200"
    "silent|lost|--silent-after,200"
    "refused|refused|--speed-scale,0.02")
  foreach(_f ${_mxt_faults})
    string(REPLACE "|" ";" _parts "${_f}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _expect)
    list(GET _parts 2 _opts)
    string(REPLACE "," ";" _opts "${_opts}")
    add_test(NAME hil_mxt_${_name}
      COMMAND ${_mxt_run} fault $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_controller>
              ${CMAKE_BINARY_DIR}/reports/mxt-faults ${_name} 420 ${_expect} ${_opts})
    set_tests_properties(hil_mxt_${_name} PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE LABELS mxt PASS_REGULAR_EXPRESSION "run-mxt: PASS")
  endforeach()
endif()

if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  add_test(NAME hil_m4f
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_hil
            --board m4f --qemu-run ${LIEACT_QEMU_RUN} --image $<TARGET_FILE:lieact_controller>
            --report ${CMAKE_BINARY_DIR}/reports/hil-m4f)
  set_tests_properties(hil_m4f PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
endif()

# The M4F image driving the simulator over its emulated LAN9118 + lwIP, in a network namespace
# the test creates (tests/hil/run-mxt-m4f.sh; skipped, with the reason printed, where network
# namespaces cannot be created). The simulator comes from the host preset's build.
if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller_mxt)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  add_test(NAME hil_m4f_mxt
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim ${LIEACT_QEMU_RUN}
            $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt 700)
  set_tests_properties(hil_m4f_mxt PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS")
  # Two fault runs of the board: a burst of N + 1 lost replies, and a move the controller refuses.
  foreach(_f "drop_burst_4|lost|--drop-burst,4@300" "refused|refused|--speed-scale,0.02")
    string(REPLACE "|" ";" _parts "${_f}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _expect)
    list(GET _parts 2 _opts)
    string(REPLACE "," ";" _opts "${_opts}")
    add_test(NAME hil_m4f_mxt_${_name}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim ${LIEACT_QEMU_RUN}
              $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-${_name} 500 ${_expect} ${_opts})
    set_tests_properties(hil_m4f_mxt_${_name} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                         PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS")
  endforeach()
endif()
