/* The production MXT controller image on QEMU mps2-an385 (Cortex-M3, no FPU;
 * boards/apps/controller_mps2_mxt.cpp with LIEACT_CONTROLLER_FIXED): the board's memory map
 * (SSRAM1 at 0 the image, SSRAM2/3 at 0x20000000 the data) cut to the image's budget, so that an
 * image outgrowing it does not link (docs/mxt.md, "The Cortex-M3 production image"). The
 * issue's goal, 64 KiB of flash and 16 KiB of RAM with the stack, is not reached (110.0 KB /
 * 27.2 KB with the fixed-point task, wire v2, lwIP, XYZ moves): the budget is the image of
 * today and some room, 120 KiB and 28 KiB.
 * The stack: the deepest use measured, 4 240 B (hil_m3_mxt_production and its XYZ twin: four
 * runs 4 208 - 4 216 B, and 4 192 / 4 240 B once a default Fixed was no longer zeroed; 2026-12-24,
 * after the servo's step, its slowed branch and the inverse's solve got
 * frames of their own, LIEACT_OWN_FRAME, and the robot model's chain was built in place; 4 344 B
 * with the step and the solve only, 5 688 B in the run just before), plus the same 1 192 B as
 * before.
 * Before: 5 976 B (hil_m3_mxt_production in CI after the fixed
 * motion law's warm-started search, which inlines a little deeper; before it the largest
 * stack_high_water_bytes of four runs of it and its XYZ twin, 5 800 - 5 864 B; wire
 * v2, the whole scenario with stop, reset and rejected input; 5 428 B without LTO, and the
 * first measurement with a 16 KiB stack painted), plus 1 192 B (20 %) for what the runs did not
 * reach: an exception entry on the deepest call (8 words, no FPU context on the M3), the
 * LAN9118 / UART / SysTick handlers' frames (under 200 B), the fault report's path (under
 * 512 B). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 120K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 28K
}
LIEACT_STACK_SIZE = 5432;  /* 4 240 B measured + 1 192 B */
LIEACT_MEMORY_DEFINED = 1;
