/* QEMU mps2-an386 (Cortex-M4F): 4 MiB code at 0, 4 MiB SRAM at 0x20000000 (no more: a larger
   RAM region runs into a mirror and hangs). A real stand MCU (e.g. STM32F4, 1 MiB flash,
   128 KiB SRAM) gets its own figures here. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
