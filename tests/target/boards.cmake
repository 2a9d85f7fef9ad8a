# Board drivers under QEMU: the CMSDK UART end to end against a host harness on a unix socket
# (mps2 boards), and the SysTick clock.
if(LIEACT_BOARD MATCHES "^qemu-mps2-an38[56]$")
  find_package(Python3 COMPONENTS Interpreter)
  add_executable(test_uart_loopback uart_loopback.cpp)
  target_link_libraries(test_uart_loopback PRIVATE lieact::core lieact::hal lieact_strict_warnings)
  lieact_board_image(test_uart_loopback)
  if(Python3_Interpreter_FOUND)
    add_test(NAME test_uart_loopback
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/uart_harness.py
              --run ${LIEACT_QEMU_RUN} --machine ${LIEACT_QEMU_MACHINE} --image $<TARGET_FILE:test_uart_loopback>)
    set_tests_properties(test_uart_loopback PROPERTIES TIMEOUT 300 PASS_REGULAR_EXPRESSION "uart_harness: PASS")
  endif()
endif()

# The LAN9118 Ethernet driver (mps2 boards) in PHY loopback: no network needed.
if(LIEACT_BOARD MATCHES "^qemu-mps2-an38[56]$")
  lieact_add_suite(test_lan9118 SMOKE FIXED TARGET_ONLY SOURCES lan9118_loopback.cpp LIBS lieact_board_drivers TIMEOUT 120)
endif()
# The DatagramSocket contract on lwIP over the LAN9118 (PHY loopback), the M4F (hal/lwip).
if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_lwip)
  lieact_add_suite(test_lwip_udp TARGET_ONLY SOURCES lwip_udp_contract.cpp
                   LIBS lieact_board_drivers lieact::lwip lieact::hal_sim TIMEOUT 120)
  if(TARGET test_lwip_udp)
    target_include_directories(test_lwip_udp PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/hal)
  endif()
endif()

if(LIEACT_CORTEX_M)
  lieact_add_suite(test_systick_clock FIXED TARGET_ONLY SOURCES systick_clock_tests.cpp LIBS lieact::hal TIMEOUT 300)
  if(TARGET test_systick_clock)
    add_test(NAME test_systick_clock_icount COMMAND test_systick_clock icount=1)
    set_tests_properties(test_systick_clock_icount PROPERTIES ENVIRONMENT "LIEACT_QEMU_ICOUNT=0" TIMEOUT 300)
  endif()
endif()

# Linux board runtime: on the host (cmocka) and on the Linux board presets.
if(TARGET lieact_board_linux_rt)
  lieact_add_suite(test_periodic_runner SOURCES periodic_runner_tests.cpp LIBS lieact::board_linux_rt TIMEOUT 120)
endif()
