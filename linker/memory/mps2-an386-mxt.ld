/* The production MXT controller image on QEMU mps2-an386 (boards/apps/controller_mps2_mxt.cpp):
 * the board's memory map (SSRAM1 at 0 holds the image, SSRAM2/3 at 0x20000000 the data) cut to
 * the image's budget, so that an image outgrowing it does not link (docs/mxt.md, "Production
 * image"). The issue's goal is 64 KiB of flash and 16 KiB of RAM with the stack; the image with
 * wire v2 is 78.4 KB / 20.6 KB today (the control task's code and state: docs/mxt.md), so the
 * budget here is the goal not yet reached: 96 KiB and 24 KiB.
 * The stack: the deepest use measured on this image, 3 964 B (stack_high_water_bytes of four
 * HIL runs hil_m4f_mxt_production{,_xyz}, wire v2, 2026-12-24: the same figure in each; the run
 * loop is now the deepest path: 2 412 B after the boot, 3 220 B after the construction, both
 * read once with a probe), plus 900 B (23 %) for what the runs did not reach: an exception
 * entry on the deepest call (26 words with the FPU context), the LAN9118 / UART / SysTick
 * handlers' frames (under 200 B), the fault report's path (under 512 B). Deepest frames
 * (-fstack-usage at the LTO link): the run loop 2 040 B + the MXT receive path 888 B; the
 * construction 1 336 B + the robot model's 1 288 B (before 2026-12-24: 2 144 B, with a robot
 * model and a servo configuration temporary, and 4 228 B measured; docs/mxt.md). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 96K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 24K
}
LIEACT_STACK_SIZE = 4864;  /* 3 964 B measured + 900 B */
LIEACT_MEMORY_DEFINED = 1;
