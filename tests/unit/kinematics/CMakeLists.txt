# Kinematics suites. kinematics_unit runs on the host and on the boards (fewer cases there);
# the KDL comparison and the model-file tests need host libraries.
lieact_add_suite(test_kinematics_unit NO_SANITIZE SOURCES kinematics_chain.cpp kinematics_inverse.cpp kinematics_limits.cpp TIMEOUT 300)
# Kinematics on Fixed<28> against double (host and the cortex-m3 board; fewer cases there).
lieact_add_suite(test_kinematics_fixed FIXED NO_SANITIZE SOURCES kinematics_fixed.cpp TIMEOUT 300)
# The servo's form of the fixed solve (no manipulability, the increment's exponent carried
# from the last call) against the full procedure, on paths through each singularity.
lieact_add_suite(test_kinematics_fixed_servo_solve FIXED NO_SANITIZE SOURCES kinematics_fixed_servo_solve.cpp TIMEOUT 300)

if(LIEACT_HOST_NATIVE)
  find_package(orocos_kdl QUIET)
  if(orocos_kdl_FOUND)
    lieact_add_suite(test_kinematics_kdl NO_SANITIZE HOST_ONLY SOURCES kinematics_kdl.cpp TIMEOUT 120)
    if(TARGET test_kinematics_kdl)
      target_include_directories(test_kinematics_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
      target_link_libraries(test_kinematics_kdl PRIVATE ${orocos_kdl_LIBRARIES})
    endif()
  else()
    message(WARNING "orocos-kdl not found (liborocos-kdl-dev): KDL comparison suite skipped")
  endif()
endif()

if(LIEACT_HOST_NATIVE AND TARGET gen_robot_models)
  add_test(NAME kinematics_models_are_current
    COMMAND ${CMAKE_COMMAND} -DGEN=$<TARGET_FILE:gen_robot_models> -DDATA=${PROJECT_SOURCE_DIR}/host/data/robots
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated_models
            -DCOMMITTED=${PROJECT_SOURCE_DIR}/firmware/include/lieact/kinematics/models
            -P ${CMAKE_CURRENT_SOURCE_DIR}/kinematics_models_current.cmake)
endif()

if(LIEACT_HOST_NATIVE AND TARGET lieact_host)
  lieact_add_suite(test_kinematics_models HOST_ONLY SOURCES kinematics_models.cpp LIBS lieact_host TIMEOUT 60)
endif()
