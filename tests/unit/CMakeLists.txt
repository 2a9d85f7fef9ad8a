# Unit suites, one folder per module: <module>/CMakeLists.txt registers that module's
# suites (lieact_add_suite, tests/CMakeLists.txt). Suite binaries stay in this build folder
# (build/<preset>/tests/unit/test_*) whatever folder their sources are in.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

add_subdirectory(lie)
add_subdirectory(kinematics)
add_subdirectory(motion)
add_subdirectory(scalar)
add_subdirectory(wire)
add_subdirectory(activation)
add_subdirectory(hal)
add_subdirectory(host)
add_subdirectory(control)
add_subdirectory(boards)
add_subdirectory(vision)
