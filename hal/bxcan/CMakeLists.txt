# lieact::hal_bxcan — the STM32F4 bxCAN CanBus driver (header-only template on the register
# access); the board supplies MMIO, the host tests a register model.
add_library(lieact_hal_bxcan INTERFACE)
add_library(lieact::hal_bxcan ALIAS lieact_hal_bxcan)
target_include_directories(lieact_hal_bxcan INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_hal_bxcan INTERFACE lieact::hal)
