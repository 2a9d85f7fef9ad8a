/* The production MXT controller image on QEMU mps2-an385 (Cortex-M3, no FPU;
 * boards/apps/controller_mps2_mxt.cpp with LIEACT_CONTROLLER_FIXED): the board's memory map cut
 * to the image's budget (docs/mxt.md, "The Cortex-M3 production image"). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 128K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 48K
}
LIEACT_STACK_SIZE = 16384;  /* measurement run */
LIEACT_MEMORY_DEFINED = 1;
