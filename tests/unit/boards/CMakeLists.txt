# The board images' key=value word parser and the controllers' table (lieact/board/options.hpp,
# boards/apps/controller_options.hpp): on the host and on the boards (no heap there); < 0.1 s.
lieact_add_suite(test_board_options SOURCES board_options.cpp LIBS lieact_board_api TIMEOUT 30)
if(TARGET test_board_options)
  target_include_directories(test_board_options PRIVATE ${PROJECT_SOURCE_DIR}/boards/apps)
endif()
# The production images' small C library functions (boards/cortex-m/small_libc.cpp) under other
# names against the host's; host only (on a board they are the C library).
lieact_add_suite(test_board_small_libc HOST_ONLY SOURCES board_small_libc.cpp
  ${PROJECT_SOURCE_DIR}/boards/cortex-m/small_libc.cpp TIMEOUT 30)
if(TARGET test_board_small_libc)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/boards/cortex-m/small_libc.cpp TARGET_DIRECTORY test_board_small_libc
    PROPERTIES COMPILE_DEFINITIONS "memcpy=small_memcpy;memmove=small_memmove;memset=small_memset;memcmp=small_memcmp;strlen=small_strlen"
    COMPILE_OPTIONS "-fno-builtin;-fno-tree-loop-distribute-patterns")
endif()
# The MXT production images' compiled-in task configurations: their constant part passes
# validate(), so validate_timing (FixedPartChecked) gives validate()'s result; host only.
lieact_add_suite(test_board_mxt_config HOST_ONLY SOURCES board_mxt_config.cpp LIBS lieact_board_api lieact::hal_sim TIMEOUT 60)
if(TARGET test_board_mxt_config)
  target_include_directories(test_board_mxt_config PRIVATE ${PROJECT_SOURCE_DIR}/boards/apps)
endif()
# The MPS2 clock's delay-loop idle (lieact/board/spin_pacer.hpp) against a simulated loop and
# counter; host and boards; < 1 s on the host.
lieact_add_suite(test_board_spin_pacer SOURCES board_spin_pacer.cpp LIBS lieact_board_api TIMEOUT 60)
