# The board images' key=value word parser and the controllers' table (lieact/board/options.hpp,
# boards/apps/controller_options.hpp): on the host and on the boards (no heap there); < 0.1 s.
lieact_add_suite(test_board_options SOURCES board_options.cpp LIBS lieact_board_api TIMEOUT 30)
if(TARGET test_board_options)
  target_include_directories(test_board_options PRIVATE ${PROJECT_SOURCE_DIR}/boards/apps)
endif()
# Host tools' libraries (reports). Host builds only.
if(TARGET lieact_host_report)
  lieact_add_suite(test_host_report HOST_ONLY SOURCES host_report.cpp LIBS lieact_host_report TIMEOUT 60)
endif()
# The command lines of the host tools on CLI11 (host/include/lieact/host/cli.hpp): --help, unknown
# options, missing values and bad numbers of each converted tool (and lieact_controller's
# key=value words); some 280 runs, about 8 s of CPU time (the OpenCV tools take ~0.2 s each to
# load; 25 s wall on a machine at load 20; lieact_controller's run against a socket nobody
# listens on waits its 2 s of connection retries).
if(LIEACT_HOST_NATIVE AND TARGET lieact_keygen)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    set(_cli_tools)
    foreach(_t lieact_keygen gen_robot_models lieact_assoc lieact_attention lieact_workspace_bench lieact_gripper_sim
               lieact_gripper_hil lieact_timing lieact_bridge lieact_stream lieact_dds_bench lieact_hil lieact_mxt_sim
               lieact_controller)
      if(TARGET ${_t})
        list(APPEND _cli_tools "${_t}=$<TARGET_FILE:${_t}>")
      endif()
    endforeach()
    add_test(NAME host_tools_cli
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/host_tools_cli.py ${CMAKE_CURRENT_BINARY_DIR}/host_tools_cli
                     ${_cli_tools})
    set_tests_properties(host_tools_cli PROPERTIES TIMEOUT 120)
  endif()
endif()
