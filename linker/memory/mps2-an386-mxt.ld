/* The production MXT controller image on QEMU mps2-an386 (boards/apps/controller_mps2_mxt.cpp):
 * the board's memory map (SSRAM1 at 0 holds the image, SSRAM2/3 at 0x20000000 the data) cut to
 * the image's budget, so that an image outgrowing it does not link (docs/mxt.md, "Production
 * image"). The issue's goal is 64 KiB of flash and 16 KiB of RAM with the stack; the image with
 * wire v2 is 84.3 KB / 23.5 KB today (the control task's code and state: docs/mxt.md), so the
 * budget here is the goal not yet reached: 96 KiB and 24 KiB.
 * The stack: the deepest use measured on this image, 4 228 B (the largest
 * stack_high_water_bytes of three HIL runs hil_m4f_mxt_production, 4 204 - 4 228 B, wire v2:
 * the key read, the handshake and the whole scenario with stop, reset and rejected input; the
 * first measured with a 14 KiB stack so nothing was clipped), plus 892 B (21 %) for what the
 * runs did not reach: an exception entry on the deepest call
 * (26 words with the FPU context), the LAN9118 / UART / SysTick handlers' frames (under 200 B),
 * the fault report's path (under 512 B). Deepest frames (-fstack-usage at the LTO link): the
 * controller's construction 2 144 B + the robot model's 1 288 B, the run loop 2 072 B + the MXT
 * receive path 912 B. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 96K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 24K
}
LIEACT_STACK_SIZE = 5120;  /* 4 228 B measured + 892 B */
LIEACT_MEMORY_DEFINED = 1;
