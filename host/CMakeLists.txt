# Host tools (OS, heap, exceptions allowed). Only in host builds.
if(NOT LIEACT_BOARD STREQUAL "host")
  return()
endif()

# Streaming library (links, COBS framing, scenarios, sessions) and the lieact_stream tool:
# reused by the hardware-in-the-loop tests.
add_library(lieact_host_stream STATIC src/stream/link.cpp src/stream/scenario.cpp src/stream/session.cpp)
add_library(lieact::host_stream ALIAS lieact_host_stream)
target_include_directories(lieact_host_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host_stream PUBLIC lieact::core PRIVATE lieact_test_warnings)
add_executable(lieact_stream tools/lieact_stream.cpp)
target_link_libraries(lieact_stream PRIVATE lieact_host_stream lieact_test_warnings)

# Wire v2 key provisioning: the key file parser and the key generator (docs/wire.md).
add_library(lieact_host_session STATIC src/session_key.cpp)
add_library(lieact::host_session ALIAS lieact_host_session)
target_include_directories(lieact_host_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host_session PUBLIC lieact::core PRIVATE lieact_test_warnings)
add_executable(lieact_keygen tools/lieact_keygen.cpp)
target_link_libraries(lieact_keygen PRIVATE lieact_host_session lieact_test_warnings)
# The host end of an authenticated link (stream::Link + wire v2 session).
if(TARGET lieact::mbedcrypto)
  add_library(lieact_host_secure_link STATIC src/secure_link.cpp)
  add_library(lieact::host_secure_link ALIAS lieact_host_secure_link)
  target_link_libraries(lieact_host_secure_link PUBLIC lieact_host_session lieact_host_stream lieact::mbedcrypto
                        PRIVATE lieact_test_warnings)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/vision.cmake)

# The robot controller simulator (MXT over UDP, docs/mxt.md): the HIL and fault runs.
if(TARGET lieact_hal_posix AND TARGET lieact_hal_mxt)
  add_executable(lieact_mxt_sim tools/lieact_mxt_sim.cpp)
  target_link_libraries(lieact_mxt_sim PRIVATE lieact::core lieact::hal_mxt lieact::hal_posix lieact_test_warnings)
endif()

find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(STATUS "lieact host: nlohmann-json not found (host/tools/install-deps.sh); robot model loader skipped")
  return()
endif()

add_library(lieact_host STATIC src/robot_model.cpp)
add_library(lieact::host ALIAS lieact_host)
target_include_directories(lieact_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host PUBLIC lieact::core nlohmann_json::nlohmann_json PRIVATE lieact_test_warnings)
target_compile_definitions(lieact_host PUBLIC LIEACT_HOST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/robots")

# Reports: order statistics, SVG plots, the cyclictest baseline.
add_library(lieact_host_report STATIC src/report.cpp)
add_library(lieact::host_report ALIAS lieact_host_report)
target_include_directories(lieact_host_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host_report PUBLIC nlohmann_json::nlohmann_json PRIVATE lieact_test_warnings)
target_compile_features(lieact_host_report PUBLIC cxx_std_20)

add_executable(gen_robot_models tools/gen_robot_models.cpp)
target_link_libraries(gen_robot_models PRIVATE lieact_host lieact_test_warnings)

# The hardware-in-the-loop driver (tests/hil, the README main job).
add_executable(lieact_hil tools/lieact_hil.cpp)
target_link_libraries(lieact_hil PRIVATE lieact_host_stream lieact_host_report lieact_test_warnings)

# The timing and jitter report (docs/timing.md): the controller node on the Linux board
# runtime, the cyclictest baseline, instructions per cycle of the M4F image under QEMU.
if(TARGET lieact_board_linux_rt AND TARGET lieact_hal_posix AND TARGET lieact_hal_sim)
  add_executable(lieact_timing tools/lieact_timing.cpp ${PROJECT_SOURCE_DIR}/boards/linux/board.cpp)
  target_compile_definitions(lieact_timing PRIVATE NDEBUG)
  target_link_libraries(lieact_timing PRIVATE lieact::core lieact::hal lieact::hal_sim lieact::hal_posix
    lieact::board_linux_rt lieact_board_api lieact_host_stream lieact_host_report lieact_test_warnings)
  # The tool replaces the global operator new/delete (malloc/free) to count allocations in the
  # timed cycle; GCC then misreads the inlined pairs as mismatched.
  target_compile_options(lieact_timing PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-mismatched-new-delete>)
endif()
