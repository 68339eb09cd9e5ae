/* STM32F405RG as emulated by QEMU's netduinoplus2: 1 MiB flash, 128 KiB main SRAM (SRAM1+SRAM2,
   contiguous at 0x2000_0000). The 64 KiB CCM RAM at 0x1000_0000 is left unused. The stack sits at
   the top of RAM and grows down towards .bss (cortex-m-rt's default). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
