# lieact::hal_canopen — CANopen (CiA 301) master, the CiA 402 gripper backend on it, and the
# gripper node simulator (used in-process by the unit tests and by lieact_gripper_sim).
# Allocation-free and exception-free: builds for the host and for the Cortex-M boards.
add_library(lieact_hal_canopen STATIC src/sdo_client.cpp src/master.cpp src/gripper.cpp src/node_sim.cpp)
add_library(lieact::hal_canopen ALIAS lieact_hal_canopen)
target_include_directories(lieact_hal_canopen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_canopen PUBLIC lieact::hal lieact::core PRIVATE lieact_strict_warnings)
