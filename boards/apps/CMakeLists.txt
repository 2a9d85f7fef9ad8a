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
# A production image's size line and its check (check_production_image.cmake): the issue's
# budget (64 KiB flash, 16 KiB RAM with the stack), the stack high-water a HIL run measured and
# which one, and the ratchet: the build fails above FLASH / RAM (today's sizes + about 1 KiB;
# lower them when the image shrinks, raise them only with the reason in docs/mxt.md).
function(lieact_production_image_check target)
  # FLASH_GOAL / RAM_GOAL: issue 17's goal, the M4F image's (64 KiB, 16 KiB with the stack);
  # without them the size is printed alone.
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "STACK_MEASURED;MEASURED_BY;FLASH_CEILING;RAM_CEILING;FLASH_GOAL;RAM_GOAL" "")
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DSIZE=${CMAKE_SIZE} -DIMAGE=$<TARGET_FILE:${target}>
            -DFLASH_BUDGET=${arg_FLASH_GOAL} -DRAM_BUDGET=${arg_RAM_GOAL} -DSTACK_MEASURED=${arg_STACK_MEASURED}
            -DSTACK_MEASURED_BY=${arg_MEASURED_BY} -DFLASH_CEILING=${arg_FLASH_CEILING}
            -DRAM_CEILING=${arg_RAM_CEILING} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_production_image.cmake
    VERBATIM)
endfunction()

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
  # lwIP for link=udp (the wire stream over the LAN9118, datagram_serial.hpp; docs/hil.md).
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::mbedcrypto
    lieact::lwip lieact_strict_warnings)
  # Wire v2 key at build time (optional; else key=<file> over semihosting at boot): docs/wire.md.
  set(LIEACT_WIRE_KEY_FILE "" CACHE FILEPATH "Wire v2 key file embedded into the MPS2 controller image (keep it outside the sources)")
  if(LIEACT_WIRE_KEY_FILE)
    lieact_wire_key(lieact_controller ${LIEACT_WIRE_KEY_FILE})
  endif()
  lieact_board_image(lieact_controller)
  # The same control task driving a robot controller over Ethernet (LAN9118 + lwIP + MXT).
  # lieact_controller_mxt: the production image (no simulator, no test scenario; features on
  # UART0), built for size with its own template instantiations, linked into its budget
  # (linker/memory/mps2-an386-mxt.ld) and checked sim-free after the link, which prints its
  # flash and RAM against the budget (docs/mxt.md, "Production image"). Only the task's
  # configuration comes from controller_node.hpp, whose includes name the simulator's headers.
  # lieact_controller_mxt_test: the HIL image (self-fed circle, limit monitor). Both on the
  # image's own IPv4 stack (hal/ipv4; lwIP stays for link=udp above).
  if(TARGET lieact_mbedcrypto_small)
    add_executable(lieact_controller_mxt controller_mps2_mxt.cpp)
    target_compile_definitions(lieact_controller_mxt PRIVATE NDEBUG LIEACT_NO_EXTERN_TEMPLATES LIEACT_WIRE_CRC32C_NIBBLE EIGEN_UNROLLING_LIMIT=0
      LIEACT_FAST_SINCOSF LIEACT_SIZE_OVER_SPEED LIEACT_NO_SOFT_DOUBLE)
    # For size: -Os, link-time optimisation over the image and lwIP (one copy of each inlined
    # helper, unused paths dropped across files), no errno from the maths (sqrtf is the FPU's
    # instruction), newlib-nano (small string functions and reentrancy block); no soft double
    # (LIEACT_NO_SOFT_DOUBLE: the unit conversions and the gripper limits in float).
    # -fno-ipa-modref: GCC 12.2's mod/ref propagation at the LTO link can mark a reference
    # parameter unread while the function reads through it and delete the stores that fill
    # it (a compiler bug, reduced in docs/mxt.md, "Link-time optimisation and
    # -fno-ipa-modref"; it miscompiles the M3 image's fixed point): off in every LTO image.
    target_compile_options(lieact_controller_mxt PRIVATE -Os -flto -fno-ipa-modref -fno-math-errno)
    # One LTO partition: every function in one unit, so the helpers each partition kept its own
    # copy of go once more (-640 B).
    target_link_options(lieact_controller_mxt PRIVATE -Os -flto -flto-partition=one -fno-ipa-modref -fno-math-errno
      --specs=nano.specs)
    target_include_directories(lieact_controller_mxt PRIVATE $<TARGET_PROPERTY:lieact_hal_sim,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(lieact_controller_mxt PRIVATE lieact::core lieact::hal lieact::hal_mxt lieact::hal_ipv4
      lieact::mbedcrypto_small lieact_strict_warnings)
    if(LIEACT_WIRE_KEY_FILE)
      lieact_wire_key(lieact_controller_mxt ${LIEACT_WIRE_KEY_FILE})
    endif()
    lieact_board_image(lieact_controller_mxt MEMORY ${PROJECT_SOURCE_DIR}/linker/memory/mps2-an386-mxt.ld SMALL)
    # The ratchet: today's sizes + about 1 KiB (flash 77 988 B, kept at 77 908 + 1 KiB; static
    # RAM 12 556 B after the histograms' floor, lwIP's one REF pbuf and the task's servo
    # without update()'s target; 13 068 B after the configuration-once and stack round;
    # 78 236 B, 14 420 B before; flash 78 884 B + 1 KiB with -fno-ipa-modref, +896 B for
    # not being miscompiled by GCC 12.2; flash 73 360 B + 1 KiB, static RAM 12 408 B + 1 KiB
    # after the flash round of 2026-12-25: no libgcc 64-bit division, no gripper, the board's
    # code at -Os with LTO, the image's own motion generator, one TimingStats::add, the small
    # memcpy & co., the report's lines from one table; flash 72 836 B + 1 KiB with the robot
    # model's table in float at compile time; 71 916 B + 1 KiB with only the timing fields
    # validated at boot (FixedPartChecked); flash 71 308 B, static RAM 12 400 B + 1 KiB with the
    # task's configuration built in place (ConfigMaker); flash 71 092 B + 1 KiB with the model
    # copied from its table whole; flash 66 420 B, static RAM 10 808 B + 1 KiB on the image's
    # own IPv4 stack (hal/ipv4 instead of lwIP); 65 420 B after the round of small steps that
    # followed, docs/mxt.md). Now the ceilings are the goal itself: the flash stays within
    # 64 KiB, the static RAM within 16 KiB less the stack's reserve (3 952 B).
    lieact_production_image_check(lieact_controller_mxt STACK_MEASURED 3048 MEASURED_BY hil_m4f_mxt_production
      FLASH_CEILING 65536 RAM_CEILING 12432 FLASH_GOAL 65536 RAM_GOAL 16384)
    add_executable(lieact_controller_mxt_test controller_mps2_mxt_test.cpp)
    target_compile_definitions(lieact_controller_mxt_test PRIVATE NDEBUG)
    target_link_libraries(lieact_controller_mxt_test PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_mxt
      lieact::hal_ipv4 lieact_strict_warnings)
    lieact_board_image(lieact_controller_mxt_test)
  endif()
elseif(LIEACT_BOARD STREQUAL "qemu-mps2-an385" AND TARGET lieact_hal_sim AND TARGET lieact_mbedcrypto)
  # The Cortex-M3 (no FPU): the same application on the fixed-point task, arm and monitor
  # (controller_node_fixed.hpp), the same wire v2 link; no_float_in_app_images checks the image.
  add_executable(lieact_controller controller_mps2.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG LIEACT_CONTROLLER_FIXED)
  # lwIP (integer code) for link=udp, as on the M4F image.
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::mbedcrypto
    lieact::lwip lieact_strict_warnings)
  lieact_board_image(lieact_controller)
  # lieact_controller_mxt: the production MXT image of this board (controller_mps2_mxt.cpp on the
  # fixed-point task, no simulator, joint moves; docs/mxt.md, "The Cortex-M3 production image"):
  # built for size as the M4F's, linked into its budget, checked sim-free and float-free.
  if(TARGET lieact_mbedcrypto_small)
    add_executable(lieact_controller_mxt controller_mps2_mxt.cpp)
    target_compile_definitions(lieact_controller_mxt PRIVATE NDEBUG LIEACT_CONTROLLER_FIXED LIEACT_NO_EXTERN_TEMPLATES
      LIEACT_WIRE_CRC32C_NIBBLE EIGEN_UNROLLING_LIMIT=0 LIEACT_SIZE_OVER_SPEED)
    # -Os and link-time optimisation as on the M4F, without GCC's interprocedural mod/ref
    # analysis (-fno-ipa-modref): with it, this LTO build ends every run in a protective stop
    # (solver failure) right after the sync, stream or not: GCC 12.2 deletes the stores into
    # temporaries passed by reference to a function it wrongly marks as not reading them (a
    # compiler bug, reduced to 13 lines in docs/mxt.md, "Link-time optimisation and
    # -fno-ipa-modref").
    target_compile_options(lieact_controller_mxt PRIVATE -Os -flto -fno-ipa-modref)
    target_link_options(lieact_controller_mxt PRIVATE -Os -flto -fno-ipa-modref --specs=nano.specs)
    target_include_directories(lieact_controller_mxt PRIVATE $<TARGET_PROPERTY:lieact_hal_sim,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(lieact_controller_mxt PRIVATE lieact::core lieact::hal lieact::hal_mxt lieact::hal_ipv4
      lieact::mbedcrypto_small lieact_strict_warnings)
    lieact_board_image(lieact_controller_mxt MEMORY ${PROJECT_SOURCE_DIR}/linker/memory/mps2-an385-mxt.ld SMALL)
    # The ratchet, as on the M4F: today's sizes + about 1 KiB (flash 111 132 B with the fixed
    # motion law's warm-started search, +888 B on 109 956 B plus the M4F diet's shared changes,
    # 111 684 B now; static RAM 16 568 B after the session and inbox round, from 18 296 B;
    # after the configuration-once and stack round flash 111 700 B, under the ceiling kept,
    # and static RAM 15 288 B + 1 KiB; flash 110 612 B + 1 KiB once a default Fixed was no
    # longer zeroed (no memset per Eigen matrix of Fixed); static RAM 14 776 B + 1 KiB after
    # the histograms' floor round, flash 110 452 B under the ceiling kept; flash 112 276 B +
    # 1 KiB after the fixed cycle's round (g) of issue 16, -8.9 % instructions a cycle for
    # +1 760 B: the fast paths keep the general ones beside them; flash 108 708 B + 1 KiB,
    # static RAM 14 736 B + 1 KiB after the M4F's flash round of 2026-12-25; flash 108 588 B +
    # 1 KiB with the model's table and the Q40 rates in fixed point at compile time; 107 772 B
    # + 1 KiB with only the timing fields validated at boot (FixedPartChecked); 107 172 B +
    # 1 KiB with the task's configuration built in place (ConfigMaker; static RAM 14 752 B,
    # under the RAM ceiling kept); 107 004 B + 1 KiB with the model copied from its table
    # whole; flash 102 396 B, static RAM 13 160 B + 1 KiB on the image's own IPv4 stack
    # (hal/ipv4 instead of lwIP); 101 184 B, 13 176 B + 1 KiB after the M4F's small steps
    # (101 272 B with the shared datagram ring and the fault report's next_name);
    # docs/mxt.md).
    lieact_production_image_check(lieact_controller_mxt STACK_MEASURED 4240 MEASURED_BY hil_m3_mxt_production
      FLASH_CEILING 102208 RAM_CEILING 14200)
  endif()
elseif(LIEACT_BOARD STREQUAL "linux" AND TARGET lieact_hal_posix AND TARGET lieact_hal_sim)
  add_executable(lieact_controller controller_linux.cpp)
  target_compile_definitions(lieact_controller PRIVATE NDEBUG)
  target_link_libraries(lieact_controller PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_posix lieact::hal_mxt lieact_strict_warnings)
  # Its command line on CLI11 (header-only, Debian libcli11-dev; host/include/lieact/host/board_words.hpp).
  find_package(CLI11 CONFIG QUIET)
  if(NOT CLI11_FOUND)
    find_package(CLI11 CONFIG QUIET NO_CMAKE_FIND_ROOT_PATH)
  endif()
  if(NOT CLI11_FOUND)
    message(FATAL_ERROR "lieact_controller (linux board): CLI11 not found (Debian libcli11-dev; host/tools/install-deps.sh)")
  endif()
  target_include_directories(lieact_controller PRIVATE ${PROJECT_SOURCE_DIR}/host/include)
  target_link_libraries(lieact_controller PRIVATE CLI11::CLI11)
  lieact_board_image(lieact_controller)
endif()
