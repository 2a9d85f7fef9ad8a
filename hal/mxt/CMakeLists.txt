# lieact::hal_mxt — the MXT protocol of Mitsubishi CR controllers (codec, the RobotArm backend
# over any DatagramSocket, the controller model the simulator and the tests use). Header-only,
# allocation-free: builds for the host, the Linux board and the Cortex-M boards.
add_library(lieact_hal_mxt INTERFACE)
add_library(lieact::hal_mxt ALIAS lieact_hal_mxt)
target_include_directories(lieact_hal_mxt INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_mxt INTERFACE lieact::hal)
