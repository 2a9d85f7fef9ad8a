# lieact::hal_sim — simulated backends (arm, gripper, CAN network, serial link, datagram
# network, manual clock). Allocation-free and exception-free: builds for the host and for the
# Cortex-M boards, where it runs inside firmware images.
add_library(lieact_hal_sim STATIC src/sim_gripper.cpp src/sim_instantiate.cpp)
add_library(lieact::hal_sim ALIAS lieact_hal_sim)
target_include_directories(lieact_hal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_sim PUBLIC lieact::hal lieact::core PRIVATE lieact_strict_warnings)
