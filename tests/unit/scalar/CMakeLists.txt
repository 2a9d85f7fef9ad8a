# Fixed-point scalar (firmware/include/lieact/scalar/fixed*.hpp): arithmetic and math
# functions, on the host and every board.
lieact_add_suite(test_fixed FIXED SOURCES fixed_arith.cpp fixed_math.cpp fixed_traits.cpp TIMEOUT 300)
# The Lie core on Fixed<28> (SO3fx, SE3fx): accuracy against double, LSB properties, saturation
# status, composition drift. Host: 2e4 cases per zone; boards: ~200 (scale=N for more).
# lie_{se3,so3,se2,quaternion}_scalars.cpp: the one SE3, SO3, SE2 / SO2 and quaternion sets over
# double, float and Fixed<28> (with the boards).
lieact_add_suite(test_fixed_lie FIXED SOURCES fixed_lie.cpp ${PROJECT_SOURCE_DIR}/tests/unit/lie/lie_se3_scalars.cpp
                 ${PROJECT_SOURCE_DIR}/tests/unit/lie/lie_so3_scalars.cpp
                 ${PROJECT_SOURCE_DIR}/tests/unit/lie/lie_se2_scalars.cpp
                 ${PROJECT_SOURCE_DIR}/tests/unit/lie/lie_quaternion_scalars.cpp TIMEOUT 300)
# The rest of the Lie room on Fixed<28> (SO2fx/SE2fx, DualQuaternionfx, Jacobians, distance,
# mean): accuracy against double, saturation status. Host ~1e4 cases per check; boards ~200.
lieact_add_suite(test_fixed_lie_ext FIXED SOURCES fixed_lie_ext.cpp TIMEOUT 300)

# The fixed-point objects of the cortex-m3 library (lie_fixed, kinematics_fixed, motion_fixed,
# control_fixed: every class instantiated on Fixed<28> / WideFixed<40>) link no floating-point code: constants
# fold at compile time (detail::lit, consteval), model tables convert by integer code. This
# guards what an application on the FPU-less board may use, beyond the demo images that
# no_float_in_app_images checks.
if(LIEACT_CORTEX_M AND LIEACT_TEST_SET STREQUAL "fixed" AND CMAKE_NM)
  set(_objs "")
  foreach(_m lie_fixed kinematics_fixed motion_fixed control_fixed)
    list(APPEND _objs ${PROJECT_BINARY_DIR}/firmware/CMakeFiles/lieact_core.dir/src/${_m}.cpp${CMAKE_CXX_OUTPUT_EXTENSION})
  endforeach()
  list(JOIN _objs "|" _objs)
  add_test(NAME fixed_objects_are_float_free
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DIMAGES=${_objs}
            -P ${PROJECT_SOURCE_DIR}/boards/check_no_float.cmake)
  set_tests_properties(fixed_objects_are_float_free PROPERTIES FAIL_REGULAR_EXPRESSION "no_float: .*links")
endif()
# The motion module on fixed point (docs/motion.md "Fixed point"): the planning scalar
# PlanFixed = WideFixed<40> (int64 raw, 128-bit intermediates) and the generators instantiated with it.
lieact_add_suite(test_wide_fixed FIXED SOURCES wide_fixed.cpp TIMEOUT 300)
