# Fixed-point scalar (firmware/include/lieact/scalar/fixed*.hpp): arithmetic and math
# functions, on the host and every board.
lieact_add_suite(test_fixed SOURCES fixed_arith.cpp fixed_math.cpp fixed_traits.cpp TIMEOUT 300)
