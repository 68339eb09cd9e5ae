/* Memory map of QEMU's netduinoplus2 machine (STM32F405: 1 MiB flash, 128 KiB SRAM), for the C-ABI
 * test firmware. The vector table sits at the start of flash, where the core reads its reset vector. */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_stack_top = ORIGIN(RAM) + LENGTH(RAM);
/* Kept free for the stack: newlib's sbrk refuses to grow the heap into it. */
_stack_size = 16K;

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text .text.*) *(.rodata .rodata.*) . = ALIGN(4); } > FLASH
  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  _sidata = LOADADDR(.data);
  .data : { . = ALIGN(8); _sdata = .; *(.data .data.*) . = ALIGN(8); _edata = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { . = ALIGN(8); _sbss = .; *(.bss .bss.* COMMON) . = ALIGN(8); _ebss = .; } > RAM

  /* newlib's heap starts here (sbrk uses `end`). */
  end = .; _end = .; __end__ = .;
  __HeapLimit = _stack_top - _stack_size;
  ASSERT(end <= __HeapLimit, "RAM overflow: no room left for the stack")
}
