# Cross toolchain for the Cortex-M boards (arm-none-eabi-gcc 12, newlib).
# The CPU flags come from LIEACT_ARM_CPU_FLAGS, set by the preset (one toolchain file for
# Cortex-M3, Cortex-M4F and STM32F405).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_AR arm-none-eabi-ar)
set(CMAKE_RANLIB arm-none-eabi-ranlib)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")

list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES LIEACT_ARM_CPU_FLAGS)
if(NOT LIEACT_ARM_CPU_FLAGS)
  message(FATAL_ERROR "toolchains/arm-none-eabi.cmake: set LIEACT_ARM_CPU_FLAGS "
                      "(e.g. -mcpu=cortex-m3 -mthumb) — use a preset")
endif()

set(CMAKE_C_FLAGS_INIT "${LIEACT_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${LIEACT_ARM_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${LIEACT_ARM_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${LIEACT_ARM_CPU_FLAGS} -nostartfiles -Wl,--gc-sections")

# try_compile cannot link without our startup and linker script.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
