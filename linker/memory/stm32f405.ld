/* STM32F405RG as QEMU's netduinoplus2 models it: 1 MiB flash, 128 KiB SRAM (the 64 KiB CCM
 * RAM is left unused: not reachable by DMA, so not a general data region). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}
LIEACT_STACK_SIZE = 16K;
LIEACT_MEMORY_DEFINED = 1;
