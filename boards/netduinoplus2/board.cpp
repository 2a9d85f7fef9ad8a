// Board netduinoplus2: STM32F405 (QEMU netduinoplus2): Cortex-M4F, 1 MiB flash, 128 KiB SRAM, 82 device interrupts.
#include <lieact/board/board.hpp>

#include "../cortex-m/vectors.hpp"

extern "C" const char* lieact_board_name(void) { return "netduinoplus2"; }

__attribute__((section(".vectors"), used)) constexpr lieact::board::VectorTable<82> lieact_vector_table =
    lieact::board::make_vector_table<82>();
