/* lieact linker script template for Cortex-M boards.
 *
 * A board supplies only its memory definitions in linker/memory/<board>.ld:
 *   MEMORY { FLASH (rx) : ...  RAM (rwx) : ... }
 *   LIEACT_STACK_SIZE = <bytes>;
 *   LIEACT_MEMORY_DEFINED = 1;
 * and the build passes it with -Wl,-L<dir> as "lieact_board_memory.ld" (a copy made by CMake).
 * This template refuses to link when a definition is missing, when the stack does not fit,
 * and when anything pulled in a heap (no_heap guard, see also no_heap.ld).
 */
INCLUDE lieact_board_memory.ld

ASSERT(DEFINED(LIEACT_MEMORY_DEFINED), "linker: the board memory file does not set LIEACT_MEMORY_DEFINED")
ASSERT(DEFINED(LIEACT_STACK_SIZE), "linker: the board memory file does not set LIEACT_STACK_SIZE")

ENTRY(lieact_reset_handler)

SECTIONS
{
  .vectors ORIGIN(FLASH) :
  {
    KEEP(*(.vectors))
  } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx :
  {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  . = ALIGN(4);
  __data_load = LOADADDR(.data);
  .data :
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH

  /* Same load and run address: QEMU would otherwise zero-fill into flash. */
  .bss (NOLOAD) :
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM AT > RAM

  .stack (NOLOAD) :
  {
    . = ALIGN(8);
    __stack_limit = .;
    . = . + LIEACT_STACK_SIZE;
    . = ALIGN(8);
    __stack_top = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) }
}

ASSERT(__stack_top <= ORIGIN(RAM) + LENGTH(RAM), "linker: data + bss + stack do not fit in RAM")
ASSERT(LIEACT_STACK_SIZE >= 1024, "linker: LIEACT_STACK_SIZE below 1 KiB")
ASSERT(__data_load + (__data_end - __data_start) <= ORIGIN(FLASH) + LENGTH(FLASH), "linker: image does not fit in FLASH")

INCLUDE no_heap.ld
