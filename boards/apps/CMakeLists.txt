# Board applications. Release images (NDEBUG, own instantiation): the no_heap guard and the
# size report apply to them as to the debug test images.
add_executable(lieact_lie_demo lie_demo.cpp)
target_compile_definitions(lieact_lie_demo PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES)
target_link_libraries(lieact_lie_demo PRIVATE lieact::core lieact_strict_warnings)
lieact_board_image(lieact_lie_demo)
if(CMAKE_CROSSCOMPILING AND LIEACT_BUILD_TESTS)
  add_test(NAME lie_demo_runs COMMAND lieact_lie_demo)
  set_tests_properties(lie_demo_runs PROPERTIES PASS_REGULAR_EXPRESSION "all errors within tolerance" TIMEOUT 120)
endif()

# The controller: control task + simulated arm and gripper + wire stream. On the MPS2 boards
# (UART0), and on the Linux board (unix socket or pty). A release image like the Lie demo.
if(LIEACT_BOARD MATCHES "^qemu-mps2-an38[56]$" AND TARGET lieact_hal_sim)
  add_executable(lieact_controller controller_mps2.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact_strict_warnings)
  lieact_board_image(lieact_controller)
elseif(LIEACT_BOARD STREQUAL "linux" AND TARGET lieact_hal_posix AND TARGET lieact_hal_sim)
  add_executable(lieact_controller controller_linux.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_posix lieact_strict_warnings)
  lieact_board_image(lieact_controller)
endif()
