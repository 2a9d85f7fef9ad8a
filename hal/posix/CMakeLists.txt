# lieact::hal_posix — POSIX backends: CLOCK_MONOTONIC clock, loopback-guarded UDP socket,
# pseudo-terminal and file-descriptor serial ports. Host and LIEACT_BOARD=linux only.
if(LIEACT_CORTEX_M)
  return()
endif()
add_library(lieact_hal_posix STATIC src/posix_clock.cpp src/udp_socket.cpp src/serial.cpp)
add_library(lieact::hal_posix ALIAS lieact_hal_posix)
target_include_directories(lieact_hal_posix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_posix PUBLIC lieact::hal PRIVATE lieact_strict_warnings)
target_compile_definitions(lieact_hal_posix PUBLIC LIEACT_HAL_POSIX=1)
