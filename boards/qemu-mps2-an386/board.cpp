// Board qemu-mps2-an386: Cortex-M4F with single-precision FPU (QEMU mps2-an386), the default embedded board.
#include <lieact/board/board.hpp>

#include "../cortex-m/vectors.hpp"

extern "C" const char* lieact_board_name(void) { return "qemu-mps2-an386"; }

__attribute__((section(".vectors"), used)) constexpr lieact::board::VectorTable<32> lieact_vector_table =
    lieact::board::make_vector_table<32>();
