# Boards: startup, vectors, console and fault/assert handlers per board, and the function that
# turns an executable into a board image (linker script, memory map, size report, no_heap).
add_library(lieact_board_api INTERFACE)
target_include_directories(lieact_board_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common/include)

set(LIEACT_QEMU_RUN ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m/qemu-run.sh CACHE INTERNAL "")

if(LIEACT_CORTEX_M)
  if(LIEACT_BOARD STREQUAL "qemu-mps2-an385")
    set(_mem mps2-an385)
    set(LIEACT_QEMU_MACHINE mps2-an385 CACHE INTERNAL "")
  elseif(LIEACT_BOARD STREQUAL "qemu-mps2-an386")
    set(_mem mps2-an386)
    set(LIEACT_QEMU_MACHINE mps2-an386 CACHE INTERNAL "")
  else()
    set(_mem stm32f405)
    set(LIEACT_QEMU_MACHINE netduinoplus2 CACHE INTERNAL "")
  endif()
  set(LIEACT_LINKER_DIR ${CMAKE_BINARY_DIR}/linker CACHE INTERNAL "")
  configure_file(${PROJECT_SOURCE_DIR}/linker/memory/${_mem}.ld ${LIEACT_LINKER_DIR}/lieact_board_memory.ld COPYONLY)

  # lieact_board / lieact_board_drivers, and their _small twins for the production images
  # (lieact_board_image(... SMALL)): the same sources built for size (-Os).
  foreach(_v lieact_board lieact_board_small)
    add_library(${_v} OBJECT
      cortex-m/startup.cpp cortex-m/console.cpp cortex-m/fault.cpp cortex-m/handlers.cpp
      ${LIEACT_BOARD}/board.cpp)
    target_include_directories(${_v} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m/include)
    target_link_libraries(${_v} PUBLIC lieact_board_api PRIVATE lieact::core lieact_strict_warnings)
  endforeach()
  set_target_properties(lieact_board_small PROPERTIES EXCLUDE_FROM_ALL ON)
  target_compile_options(lieact_board_small PRIVATE -Os -flto -ffat-lto-objects -fno-ipa-modref)
  # The small C library functions of the production images (cortex-m/small_libc.cpp: memcpy,
  # memmove, memset, memcmp, strlen instead of newlib-nano's unrolled ones), out of LTO and
  # without builtins (no loop turned into a call of the function itself).
  target_sources(lieact_board_small PRIVATE cortex-m/small_libc.cpp)
  set_source_files_properties(cortex-m/small_libc.cpp TARGET_DIRECTORY lieact_board_small PROPERTIES
    COMPILE_OPTIONS "-fno-lto;-fno-builtin;-fno-tree-loop-distribute-patterns")

  # Drivers: a static library, so an image links a driver (and the interrupt entries it
  # defines, which replace the board's weak ones) only when it uses it.
  set(_drivers cortex-m/systick_clock.cpp cortex-m/semihosting_file.cpp)
  if(LIEACT_BOARD MATCHES "^qemu-mps2-an38[56]$")
    list(APPEND _drivers cortex-m/cmsdk_uart.cpp cortex-m/lan9118.cpp)
    set(_cpu_hz 25000000)   # MPS2 SYSCLK (QEMU hw/arm/mps2.c)
  else()
    set(_cpu_hz 168000000)  # STM32F405 SYSCLK as QEMU's netduinoplus2 models it
    list(APPEND _drivers cortex-m/stm32_can.cpp)
  endif()
  foreach(_v lieact_board_drivers lieact_board_drivers_small)
    add_library(${_v} STATIC ${_drivers})
    target_include_directories(${_v} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cortex-m/include)
    target_link_libraries(${_v} PUBLIC lieact_board_api lieact::hal PRIVATE lieact_strict_warnings)
    if(TARGET lieact_hal_bxcan)
      target_link_libraries(${_v} PUBLIC lieact::hal_bxcan)
    endif()
    # Processor clock of the board (SysTick input), for SysTickClock users.
    target_compile_definitions(${_v} PUBLIC LIEACT_BOARD_CPU_HZ=${_cpu_hz}u)
  endforeach()
  set_target_properties(lieact_board_drivers_small PROPERTIES EXCLUDE_FROM_ALL ON)
  target_compile_options(lieact_board_drivers_small PRIVATE -Os -flto -ffat-lto-objects -fno-ipa-modref)
elseif(LIEACT_BOARD STREQUAL "linux")
  add_library(lieact_board OBJECT linux/board.cpp)
  target_link_libraries(lieact_board PUBLIC lieact_board_api PRIVATE lieact::core lieact_strict_warnings)
endif()

# lieact_board_image(<target> [MEMORY <file>] [SMALL]): link <target> as an image for the
# configured board; MEMORY: this image's own memory definitions instead of the board's (e.g. a
# budget); SMALL: with the board's start-up, handlers and drivers built for size (-Os).
function(lieact_board_image target)
  cmake_parse_arguments(PARSE_ARGV 1 _img "SMALL" "MEMORY" "")
  if(NOT TARGET lieact_board)
    return()
  endif()
  set(_sfx "")
  if(_img_SMALL AND TARGET lieact_board_small)
    set(_sfx "_small")
  endif()
  target_link_libraries(${target} PRIVATE lieact_board${_sfx})
  if(TARGET lieact_board_drivers)
    target_link_libraries(${target} PRIVATE lieact_board_drivers${_sfx})
  endif()
  # Application images (names without "test" or "bench") of a board without an FPU must
  # contain no floating-point code: collected for the no_float_in_app_images test.
  if(NOT target MATCHES "test|bench")
    set_property(GLOBAL APPEND PROPERTY LIEACT_APP_IMAGES ${target})
  endif()
  if(LIEACT_CORTEX_M)
    set(_memdir ${LIEACT_LINKER_DIR})
    if(_img_MEMORY)
      set(_memdir ${LIEACT_LINKER_DIR}/${target})
      configure_file(${_img_MEMORY} ${_memdir}/lieact_board_memory.ld COPYONLY)
    endif()
    target_link_options(${target} PRIVATE
      -T${PROJECT_SOURCE_DIR}/linker/cortex-m.ld
      -L${_memdir} -L${PROJECT_SOURCE_DIR}/linker
      -Wl,--print-memory-usage -Wl,-Map=$<TARGET_FILE:${target}>.map)
    set_target_properties(${target} PROPERTIES SUFFIX ".elf"
      LINK_DEPENDS "${PROJECT_SOURCE_DIR}/linker/cortex-m.ld;${PROJECT_SOURCE_DIR}/linker/no_heap.ld;${_memdir}/lieact_board_memory.ld")
    add_custom_command(TARGET ${target} POST_BUILD
      COMMAND ${CMAKE_SIZE} --format=berkeley $<TARGET_FILE:${target}>
      COMMENT "size of ${target} (${LIEACT_BOARD})" VERBATIM)
  endif()
endfunction()

if(TARGET lieact_board)
  add_subdirectory(apps)
endif()

# The native Linux controller, built in the host preset too (the host is a Linux PC): the same
# application as on the linux board, for the hardware-in-the-loop run on this machine.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hal_posix AND TARGET lieact_hal_sim)
  add_executable(lieact_controller apps/controller_linux.cpp linux/board.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_posix
    lieact::hal_mxt lieact_board_api lieact_strict_warnings)
  # Its command line on CLI11 (host/include/lieact/host/board_words.hpp; lieact_host_cli: host/).
  target_link_libraries(lieact_controller PRIVATE lieact_host_cli)
endif()

# Linux board runtime (periodic real-time runner): for the Linux board and the host, where its
# unit test runs.
if(LIEACT_BOARD STREQUAL "linux" OR LIEACT_BOARD STREQUAL "host")
  find_package(Threads REQUIRED)
  add_library(lieact_board_linux_rt STATIC linux/periodic_runner.cpp)
  add_library(lieact::board_linux_rt ALIAS lieact_board_linux_rt)
  target_include_directories(lieact_board_linux_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/linux/include)
  target_link_libraries(lieact_board_linux_rt PUBLIC lieact::hal Threads::Threads PRIVATE lieact_strict_warnings)
endif()

# The cortex-m3 (mps2-an385, no FPU) rule: no floating point in application images. Defined
# at the end of the top-level configure so that images added anywhere are included; checks
# the linked images with nm (build them first: the test reports an image that is missing).
function(lieact_add_no_float_test)
  get_property(_apps GLOBAL PROPERTY LIEACT_APP_IMAGES)
  set(_files "")
  foreach(_t IN LISTS _apps)
    list(APPEND _files $<TARGET_FILE:${_t}>)
  endforeach()
  list(JOIN _files "|" _files)
  add_test(NAME no_float_in_app_images
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DIMAGES=${_files}"
            -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/check_no_float.cmake)
  set_tests_properties(no_float_in_app_images PROPERTIES FAIL_REGULAR_EXPRESSION "no_float: .*links")
endfunction()
if(LIEACT_BOARD STREQUAL "qemu-mps2-an385" AND LIEACT_BUILD_TESTS)
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL lieact_add_no_float_test)
endif()
