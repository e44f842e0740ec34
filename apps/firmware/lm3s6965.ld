/* Memory map of the TI Stellaris LM3S6965 (Cortex-M3), the board QEMU
   emulates as lm3s6965evb: 256 KiB flash at 0, 64 KiB SRAM at 0x20000000. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 64K
}

_stack_top = ORIGIN(RAM) + LENGTH(RAM);
_stack_size = 2K;   /* reserved below _stack_top; the link fails if RAM cannot hold it */

ENTRY(Reset_Handler)

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > FLASH
  .text : {
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  _data_load = LOADADDR(.data);
  .data : {
    . = ALIGN(4);
    _data_start = .;
    *(.data*)
    . = ALIGN(4);
    _data_end = .;
  } > RAM AT > FLASH
  .bss (NOLOAD) : {
    . = ALIGN(4);
    _bss_start = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    _bss_end = .;
  } > RAM
  .stack (NOLOAD) : {
    . = ALIGN(8);
    . = . + _stack_size;
  } > RAM
  ASSERT(. <= _stack_top, "RAM overflow: data, bss and stack do not fit")
  /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
