// Board qemu-mps2-an386: Cortex-M4F with single-precision FPU (QEMU mps2-an386), the default embedded board.
#include <lieact/board/board.hpp>

#include "../cortex-m/mps2_vectors.hpp"

extern "C" const char* lieact_board_name(void) { return "qemu-mps2-an386"; }

__attribute__((section(".vectors"), used)) constexpr lieact::board::VectorTable<lieact::board::mps2::kDeviceIrqs>
    lieact_vector_table = lieact::board::make_mps2_vector_table();
