/* STM32F405RG: 1 MiB flash at 0x08000000, 128 KiB SRAM1+SRAM2 at 0x20000000 (the 64 KiB CCM
   RAM at 0x10000000 is not used). The firmware's budget is far smaller: 64 KiB flash and
   16 KiB RAM (tools/board-size.sh checks both). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
