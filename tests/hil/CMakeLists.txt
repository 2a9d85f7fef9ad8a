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

if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  add_test(NAME hil_m4f
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_hil
            --board m4f --qemu-run ${LIEACT_QEMU_RUN} --image $<TARGET_FILE:lieact_controller>
            --report ${CMAKE_BINARY_DIR}/reports/hil-m4f)
  set_tests_properties(hil_m4f PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
endif()

# CAN HIL: the CANopen master (lieact_gripper_hil) and lieact_gripper_sim in an x86-64 Linux VM
# under QEMU, on vcan0 and on two emulated SJA1000 controllers on one bus, candump logging
# every frame, and the control task driving the gripper (tests/hil/can_vm/run.sh,
# docs/gripper.md). About 25 s wall time; the Debian
# kernel / can-utils / busybox-static packages are fetched once into the build tree.
if(LIEACT_HOST_NATIVE AND TARGET lieact_gripper_sim AND TARGET lieact_gripper_hil)
  add_test(NAME hil_can_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/can_vm/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/can-vm-cache)
  set_tests_properties(hil_can_vm PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
    PASS_REGULAR_EXPRESSION "CAN HIL result 0" LABELS hil)
endif()
