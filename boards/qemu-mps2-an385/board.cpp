// Board qemu-mps2-an385: Cortex-M3 without FPU (QEMU mps2-an385): the fixed-point board.
#include <lieact/board/board.hpp>

#include "../cortex-m/vectors.hpp"

extern "C" const char* lieact_board_name(void) { return "qemu-mps2-an385"; }

__attribute__((section(".vectors"), used)) constexpr lieact::board::VectorTable<32> lieact_vector_table =
    lieact::board::make_vector_table<32>();
