# Fixed-point scalar (firmware/include/lieact/scalar/fixed*.hpp): arithmetic and math
# functions, on the host and every board.
lieact_add_suite(test_fixed FIXED SOURCES fixed_arith.cpp fixed_math.cpp fixed_traits.cpp TIMEOUT 300)
# The Lie core on Fixed<28> (SO3q, SE3q): accuracy against double, LSB properties, saturation
# status, composition drift. Host: 2e4 cases per zone; boards: ~200 (scale=N for more).
lieact_add_suite(test_fixed_lie FIXED SOURCES fixed_lie.cpp TIMEOUT 300)
# The rest of the Lie room on Fixed<28> (SO2q/SE2q, DualQuaternionq, Jacobians, distance,
# mean): accuracy against double, saturation status. Host ~1e4 cases per check; boards ~200.
lieact_add_suite(test_fixed_lie_ext FIXED SOURCES fixed_lie_ext.cpp TIMEOUT 300)
