# Board applications. Release images (NDEBUG, own instantiation): the no_heap guard and the
# size report apply to them as to the debug test images.
#
# lieact_lie_demo: float and double on boards with an FPU; on the cortex-m3 (no FPU, the
# fixed-point build) it is the fixed-point demo, since application images there must contain
# no floating-point code. lieact_lie_demo_fixed: the fixed-point demo on every board.
add_executable(lieact_lie_demo_fixed lie_demo_fixed.cpp)
if(LIEACT_BOARD STREQUAL "qemu-mps2-an385")
  add_executable(lieact_lie_demo lie_demo_fixed.cpp)
else()
  add_executable(lieact_lie_demo lie_demo.cpp)
endif()
foreach(_app lieact_lie_demo lieact_lie_demo_fixed)
  target_compile_definitions(${_app} PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
  target_link_libraries(${_app} PRIVATE lieact::core lieact_strict_warnings)
  lieact_board_image(${_app})
endforeach()

# The demos run as tests on the boards; registered at the end of the top-level configure
# (enable_testing() comes after the boards directory there).
function(lieact_add_demo_tests)
  foreach(_app lieact_lie_demo lieact_lie_demo_fixed)
    string(REPLACE "lieact_" "" _name ${_app})
    add_test(NAME ${_name}_runs COMMAND ${_app})
    set_tests_properties(${_name}_runs PROPERTIES PASS_REGULAR_EXPRESSION "all errors within tolerance" TIMEOUT 120)
  endforeach()
endfunction()
if(CMAKE_CROSSCOMPILING AND LIEACT_BUILD_TESTS)
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL lieact_add_demo_tests)
endif()

# The controller: control task + simulated arm and gripper + wire stream. On the MPS2 boards
# (UART0), and on the Linux board (unix socket or pty). A release image like the Lie demo.
if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_hal_sim AND TARGET lieact_mbedcrypto)
  add_executable(lieact_controller controller_mps2.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::mbedcrypto
    lieact_strict_warnings)
  # Wire v2 key at build time (optional; else key=<file> over semihosting at boot): docs/wire.md.
  set(LIEACT_WIRE_KEY_FILE "" CACHE FILEPATH "Wire v2 key file embedded into the MPS2 controller image (keep it outside the sources)")
  if(LIEACT_WIRE_KEY_FILE)
    lieact_wire_key(lieact_controller ${LIEACT_WIRE_KEY_FILE})
  endif()
  lieact_board_image(lieact_controller)
  # The same control task driving a robot controller over Ethernet (LAN9118 + lwIP + MXT).
  if(TARGET lieact_lwip)
    add_executable(lieact_controller_mxt controller_mps2_mxt.cpp)
    target_compile_definitions(lieact_controller_mxt PRIVATE NDEBUG)
    target_link_libraries(lieact_controller_mxt PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_mxt
      lieact::lwip lieact_strict_warnings)
    lieact_board_image(lieact_controller_mxt)
  endif()
elseif(LIEACT_BOARD STREQUAL "linux" AND TARGET lieact_hal_posix AND TARGET lieact_hal_sim)
  add_executable(lieact_controller controller_linux.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_posix lieact::hal_mxt lieact_strict_warnings)
  lieact_board_image(lieact_controller)
endif()
