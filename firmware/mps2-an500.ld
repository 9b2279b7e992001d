/* The firmware's memory: the code and its constant tables in the board's boot memory (ZBT
 * SSRAM1 at 0, 4 MiB: the flash of a real part), and everything it writes in 256 KiB of RAM at
 * 0x20000000 (SSRAM2): data, bss, the heap the canvas is allocated from at start, and the
 * stack. The linker refuses an image whose RAM does not fit: the bound of docs/FIRMWARE.md. */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 256K
}

ENTRY(reset_handler)
STACK_SIZE = 32K;

SECTIONS
{
  .text :
  {
    KEEP(*(.vectors))
    *(.text .text.*)
  } > FLASH
  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

  .data : ALIGN(8)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(8)
  {
    __bss_start = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(8);
    __bss_end = .;
  } > RAM

  /* The heap is what lies between the bss and the stack. */
  .heap (NOLOAD) : ALIGN(8)
  {
    __heap_start = .;
    . = ORIGIN(RAM) + LENGTH(RAM) - STACK_SIZE;
    __heap_end = .;
  } > RAM

  .stack (NOLOAD) :
  {
    __stack_bottom = .;
    . += STACK_SIZE;
    __stack_top = .;
  } > RAM
}
