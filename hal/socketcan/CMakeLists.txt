# lieact::hal_socketcan — CanBus over a Linux raw CAN socket. Host and LIEACT_BOARD=linux only.
if(LIEACT_CORTEX_M OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
add_library(lieact_hal_socketcan STATIC src/socketcan.cpp)
add_library(lieact::hal_socketcan ALIAS lieact_hal_socketcan)
target_include_directories(lieact_hal_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_socketcan PUBLIC lieact::hal PRIVATE lieact_strict_warnings)
