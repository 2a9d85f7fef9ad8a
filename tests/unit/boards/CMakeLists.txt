# The board images' key=value word parser and the controllers' table (lieact/board/options.hpp,
# boards/apps/controller_options.hpp): on the host and on the boards (no heap there); < 0.1 s.
lieact_add_suite(test_board_options SOURCES board_options.cpp LIBS lieact_board_api TIMEOUT 30)
if(TARGET test_board_options)
  target_include_directories(test_board_options PRIVATE ${PROJECT_SOURCE_DIR}/boards/apps)
endif()
