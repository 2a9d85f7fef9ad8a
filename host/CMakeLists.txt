# Host tools (OS, heap, exceptions allowed). Only in host builds.
if(NOT LIEACT_BOARD STREQUAL "host")
  return()
endif()

# Command-line parsing of the host tools (host/include/lieact/host/cli.hpp on CLI11, header-only).
find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  message(FATAL_ERROR "lieact host: CLI11 not found (Debian libcli11-dev; host/tools/install-deps.sh)")
endif()
add_library(lieact_host_cli INTERFACE)
add_library(lieact::host_cli ALIAS lieact_host_cli)
target_include_directories(lieact_host_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host_cli INTERFACE CLI11::CLI11)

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
target_link_libraries(lieact_keygen PRIVATE lieact_host_session lieact_host_cli lieact_test_warnings)
# The host end of an authenticated link (stream::Link + wire v2 session).
if(TARGET lieact::mbedcrypto)
  add_library(lieact_host_secure_link STATIC src/secure_link.cpp)
  add_library(lieact::host_secure_link ALIAS lieact_host_secure_link)
  target_link_libraries(lieact_host_secure_link PUBLIC lieact_host_session lieact_host_stream lieact::mbedcrypto
                        PRIVATE lieact_test_warnings)
  target_link_libraries(lieact_stream PRIVATE lieact_host_secure_link)
  target_compile_definitions(lieact_stream PRIVATE LIEACT_HOST_V2=1)
  # lieact_controller --key (boards/apps/wire_v2_linux.hpp): the key file parser and the MAC.
  if(TARGET lieact_controller)
    target_link_libraries(lieact_controller PRIVATE lieact_host_session lieact::mbedcrypto)
    target_compile_definitions(lieact_controller PRIVATE LIEACT_CONTROLLER_V2=1)
  endif()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/vision.cmake)

# The association layer (docs/association.md) and its replay tool lieact_assoc.
add_library(lieact_host_association STATIC association/association.cpp)
add_library(lieact::host_association ALIAS lieact_host_association)
target_include_directories(lieact_host_association PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_host_association PUBLIC lieact::core PRIVATE lieact_host_stream lieact_test_warnings)
add_executable(lieact_assoc tools/lieact_assoc.cpp)
target_link_libraries(lieact_assoc PRIVATE lieact_host_association lieact_host_cli lieact_test_warnings)

# Transport over Cyclone DDS (docs/transport.md): IDL types, the participant / QoS library, the
# bridge to a board's wire link, and lieact_assoc's DDS mode.
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  # idlc_generate gives an INTERFACE library whose sources would be compiled into every
  # consumer: compile them once, in lieact_dds_types.
  idlc_generate(TARGET lieact_dds_idl FILES transport/idl/lieact.idl transport/idl/ros2.idl)
  add_library(lieact_dds_types STATIC)
  target_link_libraries(lieact_dds_types PRIVATE lieact_dds_idl PUBLIC CycloneDDS::ddsc)
  target_include_directories(lieact_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
  # The DDS Security plugins (Debian: a private folder of libddsc0debian).
  find_path(LIEACT_DDS_SECURITY_DIR libdds_security_auth.so
            PATHS /usr/lib/x86_64-linux-gnu/libddsc0debian /usr/lib/aarch64-linux-gnu/libddsc0debian /usr/lib)
  add_library(lieact_host_transport STATIC transport/dds.cpp transport/bridge.cpp)
  add_library(lieact::host_transport ALIAS lieact_host_transport)
  target_include_directories(lieact_host_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(lieact_host_transport PUBLIC lieact::core lieact_host_stream lieact_dds_types PRIVATE lieact_test_warnings)
  if(LIEACT_DDS_SECURITY_DIR)
    target_compile_definitions(lieact_host_transport PUBLIC LIEACT_DDS_SECURITY_DIR="${LIEACT_DDS_SECURITY_DIR}")
  endif()
  add_executable(lieact_bridge tools/lieact_bridge.cpp)
  target_link_libraries(lieact_bridge PRIVATE lieact_host_transport lieact_host_stream lieact_test_warnings)
  if(TARGET lieact_host_secure_link)
    target_link_libraries(lieact_bridge PRIVATE lieact_host_secure_link)
    target_compile_definitions(lieact_bridge PRIVATE LIEACT_HOST_V2=1)
  endif()
  target_sources(lieact_assoc PRIVATE tools/lieact_assoc_dds.cpp)
  target_compile_definitions(lieact_assoc PRIVATE LIEACT_ASSOC_DDS=1)
  target_link_libraries(lieact_assoc PRIVATE lieact_host_transport)
  # lieact_controller --dds: the Linux controller (boards/, built before host/) subscribes itself.
  if(TARGET lieact_controller)
    target_sources(lieact_controller PRIVATE ${PROJECT_SOURCE_DIR}/boards/apps/controller_dds.cpp)
    target_compile_definitions(lieact_controller PRIVATE LIEACT_CONTROLLER_DDS=1)
    target_link_libraries(lieact_controller PRIVATE lieact_host_transport)
  endif()
  add_executable(lieact_dds_bench tools/lieact_dds_bench.cpp)
  target_link_libraries(lieact_dds_bench PRIVATE lieact_host_transport lieact_test_warnings)
else()
  message(STATUS "lieact host: Cyclone DDS not found (host/tools/install-deps.sh); transport skipped")
endif()

# The robot controller simulator (MXT over UDP, docs/mxt.md): the HIL and fault runs.
if(TARGET lieact_hal_posix AND TARGET lieact_hal_mxt)
  add_executable(lieact_mxt_sim tools/lieact_mxt_sim.cpp)
  target_link_libraries(lieact_mxt_sim PRIVATE lieact::core lieact::hal_mxt lieact::hal_posix lieact::host_cli lieact_test_warnings)
  target_include_directories(lieact_mxt_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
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
# The figure renderer the reports call (draw_plots); $LIEACT_PLOT_SCRIPT overrides it.
target_compile_definitions(lieact_host_report PRIVATE
  LIEACT_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/tools/lieact_plot.py")
target_compile_features(lieact_host_report PUBLIC cxx_std_20)

add_executable(gen_robot_models tools/gen_robot_models.cpp)
target_link_libraries(gen_robot_models PRIVATE lieact_host lieact_host_cli lieact_test_warnings)

# The hardware-in-the-loop driver (tests/hil, the README main job).
add_executable(lieact_hil tools/lieact_hil.cpp)
target_link_libraries(lieact_hil PRIVATE lieact_host_stream lieact_host_report lieact::host_cli lieact_test_warnings)
if(TARGET lieact_host_secure_link)
  target_link_libraries(lieact_hil PRIVATE lieact_host_secure_link)
  target_compile_definitions(lieact_hil PRIVATE LIEACT_HOST_V2=1)
endif()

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

# The CiA 402 gripper node simulator on a SocketCAN interface (the HIL peer of the CANopen master).
if(TARGET lieact_hal_socketcan AND TARGET lieact_hal_canopen)
  add_executable(lieact_gripper_sim tools/lieact_gripper_sim.cpp)
  target_link_libraries(lieact_gripper_sim PRIVATE lieact::hal_canopen lieact::hal_socketcan lieact_host_cli lieact_test_warnings)
  add_executable(lieact_gripper_hil tools/lieact_gripper_hil.cpp)
  target_link_libraries(lieact_gripper_hil PRIVATE lieact::core lieact::hal_sim lieact::hal_posix lieact::hal_canopen lieact::hal_socketcan lieact_host_cli lieact_test_warnings)
  target_include_directories(lieact_gripper_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(lieact_gripper_hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
endif()
